# retrieval-open-loop flown with the feedback winch (winch.mode: feedback, the
# time-varying LQR of docs/closed-loop.md): same plan, same dispersions.
description: "Retrieval 600 m -> 10 m in 6000 s under dispersions, feedback winch (dumbbell)"
base: retrieval-open-loop
winch:
  mode: feedback
