# retrieval-lumped-open-loop flown with the feedback winch (docs/closed-loop.md).
description: "Retrieval 600 m -> 100 m in 3000 s under dispersions, feedback winch (lumped)"
base: retrieval-lumped-open-loop
winch:
  mode: feedback
