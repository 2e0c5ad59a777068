# Paper Sec. 5.2.2: deployment 10 m -> 600 m in 3000 s with the "improved" profile
# (plus the rate of the tether velocity), station keeping to 10 000 s: no rebound.
# Identical to `default`.
base: default
description: "Paper Sec. 5.2.2: improved deployment profile (no rebound)"
