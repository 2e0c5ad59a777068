# The cause of the paper's rebound, checked: the objective of Sec. 5.2.1 ("optimal")
# planned with the project's planner instead of the paper's classical GPM - eight
# clustered intervals, the tension bounded everywhere (Bernstein coefficients) and
# mesh refinement - so the flown tension stays within 0 <= T <= 0.4 N between the
# collocation points too.  The ANCF-ALE tether then stays taut through the deployment
# and shows no metre-scale rebound (`./tss reproduce`, Sec. 5.2.1).  It keeps the
# verified-error refinement the reproduction used (`refinement: error`), so its plan
# and the reproduced numbers stay as they are.
base: paper-5.2.1-optimal
description: "Sec. 5.2.1 objective with the tension bounded everywhere (no rebound expected)"
planner:
  intervals: 8
  points_per_interval: 12
  clustering_ratio: 2.0
  control_bounds: bernstein
  max_refinements: 5
  refinement: error          # the plan of the reproduction (docs/reproduction): no switch resolution
  tolerance_m: 0.1
