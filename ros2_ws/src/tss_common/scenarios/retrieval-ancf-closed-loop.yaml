# retrieval-ancf-open-loop flown with the feedback winch (winch.mode: feedback, the
# time-varying LQR of docs/closed-loop.md): same plan, same dispersions, ANCF-ALE tether.
description: "Retrieval 600 m -> 100 m in 3000 s under dispersions, feedback winch (ANCF-ALE)"
base: retrieval-ancf-open-loop
winch:
  mode: feedback
  feedback:
    tension_ripple_n: 0.02   # the 3 deg correction ramps in at the axial-mode rate limit (docs/closed-loop.md): within the plan's 0.4 N
