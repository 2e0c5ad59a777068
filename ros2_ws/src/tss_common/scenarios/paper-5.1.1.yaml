# Paper Sec. 5.1.1, verification without tether tension: the subsatellite leaves the
# master along the local vertical (z, theta0 = 0) at 0.2 m/s from L0 = 0 and moves
# freely (tension ignored) for one orbit (period ~5670 s at 500 km, physics.md §1);
# the distance returns to ~0 near t ~ 5670 s.  Compare with the analytic CW solution
# (model analytic) and the dumbbell (which is singular at L = 0 and starts at L0 = 0.01
# or 1 m: paper-5.1.1-dumbbell-L0-0.01, paper-5.1.1-dumbbell-L0-1).
base: default
description: "Paper Sec. 5.1.1: tension ignored, L0 = 0, 0.2 m/s along z, one orbit"
end_time_s: 5700.0
tether:
  tension_ignored: true
initial:
  length_m: 0.0
deployment:
  kind: constant
  velocity_m_s: 0.2          # the winch pays out at the separation rate
