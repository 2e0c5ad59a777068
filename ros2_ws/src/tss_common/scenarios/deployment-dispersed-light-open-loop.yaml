# deployment-dispersed-open-loop with the subsatellite 20 % LIGHTER than planned (the
# other dispersions the same: ejected 0.05 m/s faster, a winch 1 % fast, drag), open
# loop.  Compare deployment-dispersed-light-closed-loop.
description: "Default deployment, subsatellite -20 %, ejection, winch and drag dispersions, open loop (ANCF-ALE), to 5000 s"
base: deployment-dispersed-open-loop
dispersion:
  subsatellite_mass_scale: 0.8
