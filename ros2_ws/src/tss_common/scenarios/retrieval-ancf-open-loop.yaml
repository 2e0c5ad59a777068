# Retrieval 600 m -> 100 m in 3000 s on the ANCF-ALE flexible tether, planned on the
# nominal dumbbell and flown OPEN LOOP on a dispersed system: subsatellite 20 % heavier,
# the tether 3 deg ahead of the plan's start, a winch 1 % fast, and drag at 500 km on
# the subsatellite.  The winch element merges with its neighbour each time it falls
# below tether.merge_length_m (tss_dynamics/tether.py), 16 times (21 nodes -> 5).
# Reeling in pumps the libration up (Coriolis, docs/closed-loop.md).  Shorter than the
# dumbbell's retrieval-open-loop (600 m -> 10 m in 6000 s) so that a run and its test take
# seconds (15 s of wall time for ANCF-ALE here).  Compare retrieval-ancf-closed-loop.
description: "Retrieval 600 m -> 100 m in 3000 s under dispersions, open loop (ANCF-ALE)"
base: retrieval-open-loop
model: ancf
end_time_s: 3200.0
initial:
  static_pretension: true    # start at the quasi-static tension (no start-up axial snap)
planner:
  final_length_m: 100.0
  duration_s: 3000.0
winch:
  control_period_s: 0.5
dispersion:
  initial_angle_error_rad: 0.05235987755982989   # 3 deg
  winch:
    delay_s: 0.0
