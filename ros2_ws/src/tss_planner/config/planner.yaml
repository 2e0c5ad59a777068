# Parameters of planner_node (copy and pass with --ros-args --params-file FILE).
planner:
  ros__parameters:
    scenario: default                    # supplies orbit, masses, weights, mesh and tolerance
    service_name: tss/plan_deployment    # tss_msgs/srv/PlanDeployment (relative: in the node's namespace)
