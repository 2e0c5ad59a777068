# Where do the numerics converge?  The HHT time step against the element length on the
# paper's rebounding case (Sec. 5.2.1, optimal profile by the classical GPM), ANCF-ALE.
#
# A 3 x 3 grid (the insert length scales with the element length), one run per cell (no Monte Carlo): the heat maps under plots/ show each
# metric per (step, element length); the converged value is where a refinement along
# either axis stops changing it (docs/calibration.md found the first shortfall and the
# swing converged at the default 0.05 s, the late decay of the rebound not).
# Cost: the finest cell (0.025 s, 15 m) has about 4-8 times the default cell's work
# (the table's cpu_time_s column says what each cell cost).
name: convergence
description: "Time step x element length on paper-5.2.1-optimal (ANCF-ALE): rebound and libration metrics"
base: paper-5.2.1-optimal
model: ancf
set:
  end_time_s: 4500.0          # deployment to 3000 s plus 1500 s of station keeping (as the calibration study)
grid:
  integrator.step_s: [0.1, 0.05, 0.025]
  # linked axis: the insert length stays 1.5 element lengths (the default 45 m / 30 m)
  tether.element_length_m, tether.insert_length_m: [[60.0, 90.0], [30.0, 45.0], [15.0, 22.5]]
metrics:
  - rebound.detected
  - rebound.max_shortfall_m
  - rebound.amplitude_first_m
  - slack.count
  - tension_n.master.overall.max
  - swing.deployment_max_m
  - swing.station_keeping_in_plane_amplitude_deg
  - run.final_time
