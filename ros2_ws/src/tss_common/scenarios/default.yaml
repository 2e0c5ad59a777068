# Default mission: the paper's deployment (Zhang et al. 2022, Sec. 5.2.2) with the
# improved optimal profile, 10 m -> 600 m in 3000 s, then station keeping to 10 000 s,
# simulated with the ANCF-ALE flexible tether.  Every key of the scenario tree is
# listed here with its unit and meaning; other scenarios start with `base: NAME`
# and override only what differs.  SI units throughout; angles in rad.
# Frame: orbital frame Oxyz (x flight direction, z nadir, y = z x x), physics.md §1.
# Parameter set: physics.md §7, calibrated in docs/calibration.md (the paper's Table 1
# is lost; 500 km, m ~ 40 kg, 1 mm braided UHMWPE tether E = 30 GPa, c = 2000 N s,
# final angle band 1 deg).

# name: not set here on purpose: a scenario without `name` is named after its file
# (scenario name, used in bag and file names), so files based on this one do not
# inherit the name "default".
description: "Paper Sec. 5.2.2: improved optimal deployment 10 m -> 600 m in 3000 s, station keeping to 10 000 s (ANCF-ALE)"  # one line for listings
base: ""                     # shipped scenario to inherit from ("" = none)
model: ancf                  # ancf (ANCF-ALE flexible tether) | dumbbell (rigid massless rod) | analytic (tension-free CW) | lumped (bead-spring tether, the lumped section)
end_time_s: 10000.0          # simulated duration [s]

orbit:
  altitude_m: 500000.0       # reference circular orbit above the 6371 km mean Earth radius [m]; period ~5670 s
  field: hill                # hill: linearised CW forces (the paper's) | two_body: exact differential gravity | uniform: constant field, no frame rotation
  uniform_acceleration_m_s2: [0.0, 0.0, 9.81]   # field of `uniform` in the orbital frame [m/s^2] (unused by hill/two_body)

master:                      # master satellite S1, carries the winch
  mass_kg: 500.0             # [kg]
  inertia_kg_m2: [84.2, 92.1, 75.4]        # principal moments about body x, y, z [kg m^2]: uniform 1.0 x 0.9 x 1.1 m box (assumed, docs/attitude.md)
  attachment_offset_m: [0.0, 0.0, 0.0]     # tether exit point in body axes from the centre of mass [m] (paper Sec. 5.3: [0, 0, 0.2])
  attitude_xyzw: [0.0, 0.0, 0.0, 1.0]      # initial attitude quaternion relative to the orbital frame [x, y, z, w]
  angular_velocity_rad_s: [0.0, 0.0, 0.0]  # initial angular velocity relative to the orbital frame, orbital axes [rad/s]
  rigid: false               # integrate the attitude (rigid body) instead of a point mass

subsatellite:                # subsatellite S2 at the free end; reduced mass m1 m2/(m1+m2) = 40.0 kg
  mass_kg: 43.5              # [kg]
  inertia_kg_m2: [0.951, 1.05, 0.841]      # principal moments about body x, y, z [kg m^2]: uniform 0.36 x 0.32 x 0.40 m box (assumed, docs/attitude.md)
  attachment_offset_m: [0.0, 0.0, 0.0]     # tether attachment in body axes from the centre of mass [m] (paper Sec. 5.3: [0, 0, -0.2])
  attitude_xyzw: [0.0, 0.0, 0.0, 1.0]      # initial attitude quaternion relative to the orbital frame [x, y, z, w]
  angular_velocity_rad_s: [0.0, 0.0, 0.0]  # initial angular velocity relative to the orbital frame, orbital axes [rad/s]
  rigid: false               # integrate the attitude (rigid body) instead of a point mass

tether:
  diameter_m: 0.001          # diameter of the solid circular section [m]
  density_kg_m3: 970.0       # material density [kg/m^3] (UHMWPE); 0.76 g/m
  youngs_modulus_pa: 3.0e+10 # Young's modulus E [Pa]; effective modulus of a braided UHMWPE tether (~30 % of the fibre's), EA = 2.4e4 N
  damping_n_s: 2000.0        # Kelvin-Voigt coefficient c of N = EA eps + c eps_dot [N s]; ~4 % of critical on the 600 m axial mode
  bending: true              # include the bending term EJ kappa (J of the solid section); ancf: in the elements; lumped: a bending spring at every interior bead (physics.md §8)
  material_law: tension_only_gated  # tension_only_gated: N = max(0, EA eps + c eps_dot) and N = 0 while eps <= 0: a slack tether carries no force, damping included (physics.md) | tension_only: N = max(0, EA eps + c eps_dot) | symmetric: the tether may push
  slack_smoothing_strain: 1.0e-07   # half-width of the strain band smoothing the tension-only kink [-]
  tension_ignored: false     # switch the tether forces off (paper Sec. 5.1.1 verification)
  element_length_m: 30.0     # nominal length of every element but the winch element [m]
  insert_length_m: 45.0      # the winch element is split when longer than this [m]
  merge_length_m: 1.0        # on retrieval the winch element merges with its neighbour below this [m]
  gauss_points: 5            # Gauss-Legendre points per element (mass, forces, reported tension)

initial:                     # the tether starts straight and unstretched between the attachment points
  length_m: 10.0             # deployed length L0 at t = 0 [m]
  in_plane_angle_rad: 0.0    # theta0 from the local vertical (z), positive ahead in the flight direction [rad]
  in_plane_rate_rad_s: 0.0   # theta0' relative to the orbital frame [rad/s]
  out_of_plane_angle_rad: 0.0   # phi0 out of the orbital plane [rad]
  out_of_plane_rate_rad_s: 0.0  # phi0' [rad/s]
  separation_rate_m_s: null  # initial rate of change of the distance [m/s]; null = the deployment velocity at t = 0
  origin: center_of_mass     # O at t = 0: center_of_mass (stays at O under the hill field) | master
  static_pretension: false   # ancf only: start stretched to the quasi-static tension instead of at zero strain

deployment:                  # winch pay-out velocity v(t), positive deploys
  kind: plan                 # constant: velocity_m_s | table: piecewise linear | profile: a planner CSV | plan: solve `planner` at start
  velocity_m_s: 0.0          # velocity of kind `constant` [m/s]
  table: []                  # rows [t_s, v_m_s] of kind `table`, times increasing; first/last value held outside
  profile_file: ""           # planner profile CSV of kind `profile` (relative to this file)

planner:                     # optimal deployment by the Gauss pseudospectral method on the planar dumbbell (physics.md §5, §7)
  objective: improved        # optimal: theta and theta' penalised (paper Eq. 47) | improved: plus the rate of the tether velocity
  final_length_m: 600.0      # Lf [m]
  duration_s: 3000.0         # deployment time tf [s]; the velocity is held at its final value (0) afterwards
  tension_min_n: 0.0         # lower tension bound Tmin [N]
  tension_max_n: 0.4         # upper tension bound Tmax [N]
  initial_velocity_max_m_s: 10.0   # the initial pay-out velocity is free in [0, this] [m/s]
  monotone: true             # require L' >= 0 while deploying (<= 0 while retrieving)
  final_angle_band_rad: 0.017453292519943295  # |theta(tf)| and |d theta/d tau (tf)| may be up to this instead of 0 [rad] (1 deg)
  weights:                   # objective weights in scaled time tau = w t, Lambda = L / Lf [-]
    angle: 1.0               # weight of theta^2
    rate: 1.0                # weight of (d theta / d tau)^2
    acceleration: 0.1        # weight of (d^2 Lambda / d tau^2)^2 (improved objective only)
  intervals: 8               # mesh intervals [-]
  points_per_interval: 12    # Legendre-Gauss points per interval [-]
  clustering_ratio: 2.0      # geometric growth of the interval lengths from the start [-]
  control_bounds: bernstein  # where Tmin <= T <= Tmax holds: bernstein (everywhere) | dense (extra points) | lg (collocation points only: the classical GPM)
  max_refinements: 5         # mesh refinement passes allowed (switch, residual and verified-error passes) [-]
  refinement: switches       # switches (optimal objective): arcs of an lg probe, breaks at the switch times as NLP variables, stop once the collocation residual is < 1 m, else re-detect / residual refinement | error: verified-error refinement only
  strict: false              # true: IPOPT's Solved_To_Acceptable_Level counts as a failure
  tolerance_m: 0.1           # largest accepted final-state error of the verified plan [m]
  sample_rate_hz: 1.0        # sampling of the written profile [Hz]

winch:                       # winch controller: one command per control period, limits
  control_period_s: 0.1      # control period P [s]: the command (velocity, feed-forward acceleration) holds over [kP, (k+1)P)
  velocity_max_m_s: 10.0     # largest pay-out velocity [m/s]
  velocity_min_m_s: -10.0    # smallest (most negative = fastest retrieval) velocity [m/s]
  acceleration_max_m_s2: 1.0 # largest |feed-forward acceleration| [m/s^2]
  mode: open_loop            # open_loop: stream the planned velocity | feedback: planned acceleration + time-varying LQR correction from the measured (L, L', theta, theta') (docs/closed-loop.md)
  feedback:                  # mode feedback: Bryson weights 1/tolerance^2 of the LQR on the dumbbell linearised along the plan
    rate_hz: 1.0             # state sampling / correction update rate, <= 1 / control_period_s [Hz]
    length_tolerance_m: 1.0  # length error weighted as 1 [m]
    angle_tolerance_rad: 0.017453292519943295  # angle error weighted as 1 [rad] (1 deg)
    rate_tolerance_rad_s: 0.001   # angle-rate error weighted as 1 [rad/s]
    velocity_tolerance_m_s: 0.05  # velocity error weighted as 1 [m/s]
    acceleration_tolerance_m_s2: 0.001  # the control: acceleration correction weighted as 1 [m/s^2] (~0.04 N of tension at 40 kg)
    state_timeout_s: 5.0     # no state for longer than this: fall back to the open-loop plan (logged, recorded); must exceed 1 / output.rate_hz [s]
    replan_threshold_rad: 0.0  # an angle error from the plan above this asks the planner once for a plan from the measured state to the same end (logged, recorded); 0 = never [rad]
    slack_guard_fraction: 0.5  # tension guard: while the measured tension at the winch is below this fraction of the planned tension and the tether no more stretched than that tension would stretch it, pay out no faster than the measured separation rate (minus the shortfall taken up at slack_gain_1_s); above planner.tension_max_n no slower than it; 0 = no lower guard [-]
    slack_gain_1_s: 0.2        # rate at which the tension guard takes up a stretch shortfall or excess; below 2 rate_hz [1/s]
    start_velocity: plan       # the first command starts at: plan (the planned velocity at t = 0: the drive has been following the plan) | measured (the winch velocity of the state at t = 0: a reel running free until the controller takes over, e.g. drawn off by the ejection)
    tension_ripple_n: 0.0      # rate limit of the correction matched to the axial mode: it changes by at most pi dT / (m T_ax) per second (m reduced mass, T_ax = 2 pi sqrt(m L / EA) at the measured length), so it excites an axial tension oscillation of at most this amplitude [N]; 0 = no limit
  horizon_s: 1.0             # time one command message covers (a horizon, tss_msgs/WinchCommand.msg), rounded to whole periods, at least one [s]

integrator:                  # HHT-alpha for the index-3 DAE of the ANCF-ALE model (physics.md §4)
  step_s: 0.05               # nominal time step [s]
  alpha: -0.1                # HHT alpha in [-1/3, 0]; beta = (1 - alpha)^2/4, gamma = (1 - 2 alpha)/2
  newton_tolerance: 1.0e-06  # relative tolerance of the Newton correction [-]
  max_newton_iterations: 15  # Newton iterations before the step is halved [-]
  min_step_s: 1.0e-05        # a failing step is halved down to this, then the run fails [s]
  max_tension_change_n: 0.02 # ANCF: a step whose axial force changes by more than this + 25 % (or a slope by > 0.05) is halved, down to step/64 [N]
  jacobian_reuse_steps: 50   # ANCF: keep the factorised exact Jacobian up to this many steps while Newton contracts fast; 0 = full Newton

lumped:                      # the lumped-mass model (model: lumped): beads every tether.element_length_m, TR-BDF2 with error control and slack/taut event location
  rtol: 1.0e-06              # relative error tolerance on bead positions and velocities [-]
  atol_position_m: 1.0e-04   # absolute error tolerance on bead positions [m]
  atol_velocity_m_s: 1.0e-05 # absolute error tolerance on bead velocities [m/s]
  strain_tolerance: 1.0e-08  # error tolerance on each segment's strain [-] (EA eps: 0.2 mN at EA = 2.4e4 N)
  max_step_s: 1.0            # largest integration step [s]
  min_step_s: 1.0e-10        # the run fails when error control asks for a smaller step [s]
  max_events_per_advance: 200000  # most slack/taut transitions of segments in one winch period before the run fails [-]

output:
  rate_hz: 1.0               # rate of the state snapshots / topics [Hz of simulation time]

dispersion:                  # how the flown system differs from this nominal one (tss_dynamics/dispersion.py); the planner and the feedback design use the nominal values, the dynamics flies the dispersed ones; both sets go into the bag's custom_data (dispersion)
  subsatellite_mass_scale: 1.0        # flown subsatellite mass = this x subsatellite.mass_kg [-]
  tether_stiffness_scale: 1.0         # flown EA = this x nominal EA (Young's modulus scaled) [-]
  tether_damping_scale: 1.0           # flown damping c = this x tether.damping_n_s [-]
  ejection_velocity_error_m_s: 0.0    # added to the nominal initial separation rate (the ejection velocity) [m/s]
  ejection_direction_rad: 0.0         # tilt of the ejection velocity from the tether line in the orbital plane, positive ahead: L'(0) = v_e cos, theta'(0) += v_e sin / L0 [rad], |.| <= pi/2
  ejection_draws_tether: false        # true: at t = 0 the winch turns at the flown separation rate (the ejection draws the tether off the reel; no strain rate at t = 0, the winch controller absorbs the error) | false: at the planned initial velocity (the tether starts stretching at the mismatch rate)
  initial_angle_error_rad: 0.0        # added to initial.in_plane_angle_rad [rad]
  initial_rate_error_rad_s: 0.0       # added to initial.in_plane_rate_rad_s [rad/s]
  disturbance:                        # force on the subsatellite, orbital frame, sum of the terms (dumbbell, ancf, lumped; analytic refuses it)
    constant_force_n: [0.0, 0.0, 0.0] # constant force [N]
    periodic_force_n: [0.0, 0.0, 0.0] # amplitude A of A cos(w t + phase), w the orbit rate [N]
    periodic_phase_rad: 0.0           # phase at t = 0 [rad]
    drag: false                       # add drag -1/2 rho C_D A V^2 along -x: exponential atmosphere of Vallado (2013) Table 8-4 at orbit.altitude_m, V the circular orbit speed (500 km: rho = 6.97e-13 kg/m^3, ~6e-6 N)
    drag_coefficient: 2.2             # C_D [-]
    drag_area_m2: 0.144               # area facing the flow [m^2] (0.36 x 0.40 m face)
  winch:                              # the winch runs at v = velocity_scale v_cmd(t - delay_s) + velocity_bias_m_s
    velocity_bias_m_s: 0.0            # [m/s]
    velocity_scale: 1.0               # [-]
    delay_s: 0.0                      # [s]
