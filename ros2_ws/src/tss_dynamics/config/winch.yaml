# Parameters of winch_controller_node (copy and pass with --ros-args --params-file FILE).
winch_controller:
  ros__parameters:
    scenario: default               # scenario name or YAML path
    source: planner                 # planner (service) | profile (CSV) | scenario (its deployment)
    objective: ""                   # optimal | improved; "" = the scenario's planner.objective
    profile_file: ""                # profile CSV for source=profile ("" = scenario deployment.profile_file)
    service_name: tss/plan_deployment  # relative: in the node's namespace
    service_timeout_s: 60.0         # wall time to wait for the planner service to appear [s]
    plan_timeout_s: 600.0           # wall time the planner may take to answer [s]; 0 = no limit
    # Commented out below: the values a node takes from its scenario.  Set one only to
    # override that scenario value (a copy of this file must not pin another scenario's).
    # plan request (source=planner), by default the scenario's initial/planner sections
    # initial_length_m: 10.0        # L0 [m]; default the scenario's initial.length_m
    # final_length_m: 600.0         # Lf [m]; default the scenario's planner.final_length_m
    # duration_s: 3000.0            # deployment duration [s]; default the scenario's planner.duration_s
    # tension_min_n: 0.0            # lower tension bound of the plan [N]; default the scenario's planner.tension_min_n
    # tension_max_n: 0.4            # upper tension bound of the plan [N]; default the scenario's planner.tension_max_n
    # limits, by default the scenario's winch section (shown: the shipped default.yaml's)
    # control_period_s: 0.1         # one command per period of simulation time [s]
    # velocity_min_m_s: -10.0       # most negative (retrieving) pay-out velocity [m/s]
    # velocity_max_m_s: 10.0        # largest pay-out velocity [m/s]
    # acceleration_max_m_s2: 1.0    # largest |feed-forward acceleration| [m/s^2]
    # mode: open_loop               # open_loop | feedback (the scenario's winch.mode; docs/closed-loop.md)
    # feedback_rate_hz: 1.0         # feedback: state sampling rate, <= 1 / control_period_s [Hz]
    state_wait_s: 2.0               # feedback: longest wall-time wait for an output instant's state before its command goes out [s]
    horizon_s: 0.0                  # time one command message covers [s]; 0 = the scenario's winch.horizon_s
    lead_horizons: 50               # horizons streamed ahead of the /clock period (0: only the current one)
    end_time_s: 0.0                 # last commanded time [s]; 0 = the scenario's end_time_s
    min_subscribers: 0              # send only when the command topic has this many subscribers
    stats_file: ""                  # JSON with the messages published, written at exit
