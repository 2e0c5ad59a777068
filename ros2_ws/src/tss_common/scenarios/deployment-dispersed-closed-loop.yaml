# deployment-dispersed-open-loop flown with the feedback winch (winch.mode: feedback,
# docs/closed-loop.md): same plan, same dispersions.
description: "Default deployment under mass, ejection, winch and drag dispersions, feedback winch (ANCF-ALE), to 5000 s"
base: deployment-dispersed-open-loop
winch:
  mode: feedback
