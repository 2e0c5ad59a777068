# Slack case: a deployment from rest with a linear ramp.  The subsatellite starts at rest
# relative to the master (separation rate 0) while the winch ramps up to 0.2 m/s in
# 300 s: the pay-out outruns the gravity gradient, so the tether goes slack (wholly or
# in part) again and again before it straightens under the gravity gradient.
base: default
description: "Slack case: deployment from rest, 0 -> 0.2 m/s ramp, 10 m -> ~550 m by 3000 s, slack early on"
end_time_s: 6000.0
initial:
  separation_rate_m_s: 0.0
deployment:
  kind: table
  table:                     # [t_s, v_m_s]; integral 0.2 * 2700 = 540 m
    - [0.0, 0.0]
    - [300.0, 0.2]
    - [2700.0, 0.2]
    - [3000.0, 0.0]
