# Open loop against feedback over the dispersions of a retrieval (docs/closed-loop.md).
#
# A 600 m -> 100 m retrieval in 3000 s on the dumbbell, planned once on the nominal
# system (plan: nominal) and flown open loop and with the feedback winch against the
# same Monte Carlo draws (common random numbers) of
#   - the subsatellite mass: +-20 % (uniform factor of dispersion.subsatellite_mass_scale),
#   - the initial angle error: normal, 1 deg standard deviation, truncated at +-3 deg,
#   - the winch velocity scale: normal about 1 with 1 % standard deviation, truncated at +-3 %,
# and drag at 500 km.  Reeling in pumps the libration up (Coriolis), so the open loop
# ends with the angle error amplified; the feedback holds the plan.
# Cost: a run takes 5-10 s of one core (0.5 s control periods).
name: closed-loop-retrieval
description: "Retrieval 600 m -> 100 m under mass, angle and winch dispersions: open loop vs feedback (dumbbell)"
base: retrieval-open-loop
model: dumbbell
plan: nominal
grid:
  winch.mode: [open_loop, feedback]
set:
  end_time_s: 3200.0
  winch.control_period_s: 0.5
  planner.final_length_m: 100.0
  planner.duration_s: 3000.0
  dispersion.winch.delay_s: 0.0
monte_carlo:
  seed: 18
  samples: 10
  parameters:
    dispersion.subsatellite_mass_scale: {distribution: uniform, low: 0.8, high: 1.2}
    dispersion.initial_angle_error_rad: {distribution: normal, mean: 0.0, std: 0.017453292519943295, low: -0.05235987755982989, high: 0.05235987755982989}
    dispersion.winch.velocity_scale: {distribution: normal, mean: 1.0, std: 0.01, low: 0.97, high: 1.03}
metrics:
  - final_length_m
  - swing.station_keeping_in_plane_max_abs_deg
  - tension_n.master.overall.max
  - tension_n.master.overall.min
  - slack.total_duration_s
  - run.final_time
plots:
  - {kind: line, x: dispersion.initial_angle_error_rad, metric: swing.station_keeping_in_plane_max_abs_deg, by: winch.mode}
