# Stress case: deployment-dispersed-open-loop (subsatellite 20 % heavier, ejected
# 0.05 m/s faster, drag) with a winch 1 % fast on top, open loop.  Compare
# deployment-dispersed-winch-error-closed-loop.  The 1 % error is not in issue 18's
# evidence set; it is the case where the feedback cannot start slack-free
# (docs/closed-loop.md, "Deployment under dispersions": the hand-over).
description: "Default deployment under mass, ejection, winch and drag dispersions, open loop (ANCF-ALE), to 5000 s"
base: deployment-dispersed-open-loop
dispersion:
  winch:
    velocity_scale: 1.01
