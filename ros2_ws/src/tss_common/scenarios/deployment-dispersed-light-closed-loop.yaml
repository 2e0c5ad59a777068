# deployment-dispersed-closed-loop with the subsatellite 20 % LIGHTER than planned,
# feedback winch (docs/closed-loop.md).
description: "Default deployment, subsatellite -20 %, ejection and drag dispersions, feedback winch (ANCF-ALE), to 5000 s"
base: deployment-dispersed-closed-loop
dispersion:
  subsatellite_mass_scale: 0.8
