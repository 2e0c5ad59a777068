# Paper Sec. 5.1.1 with the dumbbell model, started at L0 = 1 m (paper Figs. 5, 6):
# away from the singularity, the dumbbell follows the CW solution from the same state.
base: paper-5.1.1
description: "Paper Sec. 5.1.1, dumbbell from L0 = 1 m"
model: dumbbell
initial:
  length_m: 1.0
