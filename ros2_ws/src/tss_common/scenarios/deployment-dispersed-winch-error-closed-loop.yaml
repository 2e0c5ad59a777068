# Stress case: deployment-dispersed-closed-loop with a winch 1 % fast on top (the feedback
# does not know the error before its first command has run through the winch: 0.8 s of
# slack in the first second, docs/closed-loop.md, "Deployment under dispersions").
description: "Default deployment under mass, ejection, winch and drag dispersions, feedback winch (ANCF-ALE), to 5000 s"
base: deployment-dispersed-closed-loop
dispersion:
  winch:
    velocity_scale: 1.01
