# Paper Sec. 5.2.1: deployment 10 m -> 600 m in 3000 s with the "optimal" profile
# (theta and theta' penalised only), station keeping to 10 000 s.
#
# Planned the way the paper plans it: the classical Gauss pseudospectral method, one
# interval of 36 Legendre-Gauss points, the tension bounds imposed at those points only
# and no mesh refinement.  The optimum is bang-bang; the single polynomial rings between
# the points, and the flown tension dips below zero there (the plan's message says so):
# the winch then pays out faster than the tether can be kept straight, and the ANCF-ALE
# tether goes slack late in the deployment and rebounds in station keeping - the
# paper's picture, which the dumbbell (a rod that can push) cannot show.  With the
# project's planner (control_bounds: bernstein) the same objective gives no rebound;
# see docs/calibration.md, "The rebound".
#
# The number of points (the paper's Table 2 is lost) sets the rebound's size: 36 is the
# N in 24-40 whose ANCF-ALE run comes closest to the paper's station-keeping numbers
# (28 m shortfall, 15 m by 8000 s, 1.83 deg swing; calibration study, last table).  The
# single polynomial misses the planned final state by 4.6 m when flown, hence the 5 m
# verification tolerance (the project's planner: 1 m).
base: default
description: "Paper Sec. 5.2.1: optimal profile by the paper's classical GPM (rebound with ANCF-ALE)"
planner:
  objective: optimal
  intervals: 1
  points_per_interval: 36
  clustering_ratio: 1.0
  control_bounds: lg
  max_refinements: 0
  tolerance_m: 5.0
