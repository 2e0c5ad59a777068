# Parameters of dynamics_node (copy and pass with --ros-args --params-file FILE).
dynamics:
  ros__parameters:
    scenario: default          # shipped scenario name or path of a scenario YAML
    model: ""                  # ancf | dumbbell | analytic | lumped; "" = the scenario's model
    publish_rate_hz: 0.0       # state rate in simulation time [Hz]; 0 = scenario output.rate_hz
    real_time_factor: 0.0      # simulated s per wall s; 0 = as fast as possible
    lockstep: true             # wait for the winch command of every control period
    command_timeout_s: 10.0    # wall time a lockstep period may wait for its command [s]
    first_command_timeout_s: 60.0  # wall time to wait for the first command [s]; 0 = no limit
    end_time_s: 0.0            # 0 = the scenario's end_time_s [s]
    exit_at_end: true          # shut down at the end time (missions)
    min_subscribers: 0         # start once every state topic has this many subscribers
    stats_file: ""             # JSON with the messages published per topic, written at exit
