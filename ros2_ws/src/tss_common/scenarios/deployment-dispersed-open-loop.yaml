# The default deployment (paper Sec. 5.2.2, improved profile, ANCF-ALE tether), planned on
# the nominal system and flown OPEN LOOP on a dispersed one: subsatellite 20 % heavier,
# ejected 0.05 m/s faster than planned, and drag at 500 km on the subsatellite (6.4 uN,
# docs/closed-loop.md); the winch is exact (issue 18's evidence set).  Compare
# deployment-dispersed-closed-loop; deployment-dispersed-winch-error-* add a 1 % fast
# winch.  The ejection draws the tether off the reel: at t = 0 the winch turns at the
# flown separation rate (no strain rate in the tether, no snap before any command) and
# the tether holds its quasi-static tension; the controller then sees a pay-out
# 0.05 m/s faster than planned.
description: "Default deployment under mass, ejection and drag dispersions, open loop (ANCF-ALE), to 5000 s"
base: default
end_time_s: 5000.0
initial:
  static_pretension: true
dispersion:
  ejection_draws_tether: true
  subsatellite_mass_scale: 1.2
  ejection_velocity_error_m_s: 0.05
  disturbance:
    drag: true
