# Retrieval 600 m -> 10 m in 6000 s on the dumbbell, planned on the nominal system and
# flown OPEN LOOP on a dispersed one: subsatellite 20 % heavier, tether 1 deg ahead of
# the plan's start, a winch 1 % fast with a 0.5 s delay, and drag at 500 km.  Reeling
# in pumps the libration up (Coriolis, docs/closed-loop.md): the angle error grows
# and the tether misses its end state.  Compare retrieval-closed-loop.
description: "Retrieval 600 m -> 10 m in 6000 s under dispersions, open loop (dumbbell)"
base: default
model: dumbbell
end_time_s: 6500.0
initial:
  length_m: 600.0
planner:
  final_length_m: 10.0
  duration_s: 6000.0
  tension_min_n: 0.001       # a margin above slack (the 10 m end state at rest needs 3 m w^2 L = 1.5 mN)
dispersion:
  subsatellite_mass_scale: 1.2
  initial_angle_error_rad: 0.017453292519943295   # 1 deg
  disturbance:
    drag: true
  winch:
    velocity_scale: 1.01
    delay_s: 0.5
