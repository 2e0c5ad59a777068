# Paper Sec. 5.1.1 with the dumbbell model, started at L0 = 0.01 m (the paper's choice
# "in view of its singularity"); it passes close to L = 0 again near t ~ 5670 s.
base: paper-5.1.1
description: "Paper Sec. 5.1.1, dumbbell from L0 = 0.01 m"
model: dumbbell
initial:
  length_m: 0.01
