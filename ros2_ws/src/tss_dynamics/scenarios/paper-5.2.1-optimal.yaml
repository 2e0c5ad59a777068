# Paper Sec. 5.2.1: deployment 10 m -> 600 m in 3000 s with the "optimal" profile
# (theta and theta' penalised only), station keeping to 10 000 s.  The paper's
# ANCF-ALE run shows slack from ~2000 s and rebound in station keeping.
base: default
description: "Paper Sec. 5.2.1: optimal deployment profile (rebound expected with ANCF-ALE)"
planner:
  objective: optimal
