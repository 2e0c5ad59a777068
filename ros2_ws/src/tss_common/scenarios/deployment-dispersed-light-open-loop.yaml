# deployment-dispersed-open-loop with the subsatellite 20 % LIGHTER than planned (the
# other dispersions the same: ejected 0.05 m/s faster, drag; exact winch), open loop.
# Compare deployment-dispersed-light-closed-loop.
description: "Default deployment, subsatellite -20 %, ejection and drag dispersions, open loop (ANCF-ALE), to 5000 s"
base: deployment-dispersed-open-loop
dispersion:
  subsatellite_mass_scale: 0.8
