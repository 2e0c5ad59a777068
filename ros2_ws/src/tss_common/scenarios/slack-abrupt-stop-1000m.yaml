# Slack case: an abrupt winch stop at 1000 m.  The tether is paid out at a constant
# 0.37 m/s from 10 m and the winch stops within 5 s at about 1000 m.  The subsatellite
# keeps moving outwards, the tether goes slack and snaps taut again (about 1 Hz tension
# peaks) all through station keeping.  10 m elements (the slack bench case).
base: default
description: "Slack case: constant 0.37 m/s pay-out to 1000 m, abrupt stop within 5 s, 5000 s station keeping"
end_time_s: 7680.0
tether:
  element_length_m: 10.0
  insert_length_m: 15.0
deployment:
  kind: table
  table:                     # [t_s, v_m_s]; integral 0.37 * 2673 + 0.5 * 0.37 * 5 = 989.9 m
    - [0.0, 0.37]
    - [2673.0, 0.37]
    - [2678.0, 0.0]
