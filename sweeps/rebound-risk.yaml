# How likely is rebound over the dispersions, and which profile is safer?
#
# Both of the paper's deployment profiles (Sec. 5.2.1 "optimal", planned by the classical
# GPM as the paper did, and Sec. 5.2.2 "improved"), each flown with the ANCF-ALE tether
# against the same Monte Carlo draws (common random numbers) of
#   - the subsatellite mass: +-20 % about its nominal 43.5 kg (uniform factor), and
#   - the ejection velocity error: the initial separation rate minus the planned pay-out
#     velocity at t = 0 (2.32 m/s optimal, 0.80 m/s improved), normal with 5 cm/s
#     standard deviation, truncated at +-15 cm/s.
# Each profile is planned once for the nominal subsatellite (plan: nominal) and flown by
# every dispersed run: the dispersions are what the plan did not know.  The dumbbell
# cannot rebound (a rigid rod never goes slack), hence the ANCF-ALE model.
#
# summary.md gives P(rebound.detected) per profile with its 95 % Wilson interval.
# Cost on this project's 2-core machine: a run of the optimal profile (slack and
# rebound, step halving at every snap) takes 30-60 s of one core, one of the improved
# profile 10-15 s.  `./tss sweep sweeps/rebound-risk.yaml --samples 8` is a quick look
# (the first 8 draws of the same streams, reused when the full sweep runs later).
name: rebound-risk
description: "P(rebound) of the paper's two profiles under subsatellite mass and ejection velocity dispersions (ANCF-ALE)"
model: ancf
plan: nominal
grid:
  base: [paper-5.2.1-optimal, paper-5.2.2-improved]
set:
  # Deployment to 3000 s plus 2000 s of station keeping (two 1000 s rebound windows):
  # a rebound starts at the stop and is there in the first window; 10000.0 is the
  # paper's full run at twice the cost.
  end_time_s: 5000.0
monte_carlo:
  seed: 2022
  samples: 100
  parameters:
    subsatellite.mass_kg: {distribution: uniform, low: 0.8, high: 1.2, mode: factor}
    initial.separation_rate_m_s: {distribution: normal, mean: 0.0, std: 0.05, low: -0.15, high: 0.15, mode: offset}
metrics:
  - rebound.detected
  - rebound.max_shortfall_m
  - rebound.amplitude_max_m
  - slack.count
  - slack.total_duration_s
  - slack.station_keeping_slack_to_taut
  - tension_n.master.overall.max
  - swing.deployment_max_m
  - swing.station_keeping_in_plane_amplitude_deg
  - run.final_time
keep_bags: {worst: 2, by: rebound.max_shortfall_m}
plots:
  - {kind: probability, metric: rebound.detected}
  - {kind: line, x: subsatellite.mass_kg, metric: rebound.max_shortfall_m, by: base}
