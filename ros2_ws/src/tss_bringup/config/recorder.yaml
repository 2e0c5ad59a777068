# Parameters of recorder_node (copy and pass with --ros-args --params-file FILE).
recorder:
  ros__parameters:
    bag: bags/recording      # bag directory to create (must not exist)
    topics_prefix: tss/      # record topics under this prefix (relative: in the node's namespace),
                             # plus the namespace's clock; the namespace is stripped in the bag
    scan_period_s: 0.2       # wall time between graph scans for new topics [s]
    chunk_size: 262144       # MCAP chunk size [bytes]: the most a SIGKILL can lose
    scenario: ""             # written into the bag's custom_data (replay/report read it)
    model: ""                # idem
    scenario_file: ""        # idem (the scenario YAML's path)
    run_id: ""               # idem (the mission runner's run id)
    stats_file: ""           # JSON with the messages recorded per topic, written at close
