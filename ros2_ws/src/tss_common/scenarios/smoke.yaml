# Smoke test: a short, cheap mission that needs no planner.  The tether is paid out
# from 10 m to 100 m in 250 s at a linearly decreasing velocity (0.72 m/s -> 0), so the
# winch brakes the subsatellite throughout and the tether stays taut while paying out
# (dumbbell tension ~0.12 N), then 50 s of station keeping.  The braking tension is more
# than twice the 0.015 N rest tension at 100 m, so the flexible tether rebounds and goes
# briefly slack after the stop.  Output at 2 Hz.
base: default
description: "Smoke test: 10 m -> 100 m in 250 s with a braking table profile, 300 s in all, 2 Hz output"
end_time_s: 300.0
deployment:
  kind: table
  table:                     # [t_s, v_m_s]; integral 0.5 * 0.72 * 250 = 90 m
    - [0.0, 0.72]
    - [250.0, 0.0]
output:
  rate_hz: 2.0
