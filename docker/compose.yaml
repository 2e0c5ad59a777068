# One container per node, sharing the host's loopback network and a bags volume.
# Not exercised by CI (no Docker engine on the development machines).
#
#   docker compose -f docker/compose.yaml up --build --abort-on-container-exit --exit-code-from dynamics
#
# The mission ends when the dynamics node reaches the scenario's end time and exits:
# --abort-on-container-exit then stops the other containers (the recorder gets SIGINT
# and closes its bag within stop_grace_period) and --exit-code-from dynamics makes the
# dynamics node's exit code compose's (non-zero for a failed run).
x-tss: &tss
  build: {context: .., dockerfile: docker/Dockerfile}
  image: tss-sim:jazzy
  network_mode: host
  ipc: host            # Fast DDS shared-memory transport between containers
  environment:
    ROS_DOMAIN_ID: "42"
  volumes:
    - bags:/tss/bags

services:
  planner:
    <<: *tss
    command: ["ros2", "run", "tss_planner", "planner_node",
              "--ros-args", "--params-file", "/tss/ros2_ws/install/tss_planner/share/tss_planner/config/planner.yaml"]
  dynamics:
    <<: *tss
    depends_on: [recorder]
    command: ["ros2", "run", "tss_dynamics", "dynamics_node",
              "--ros-args", "--params-file", "/tss/ros2_ws/install/tss_dynamics/share/tss_dynamics/config/dynamics.yaml",
              "-p", "min_subscribers:=1"]   # start once the recorder listens (as ./tss mission)
  winch:
    <<: *tss
    depends_on: [planner, dynamics]
    command: ["ros2", "run", "tss_dynamics", "winch_controller_node",
              "--ros-args", "--params-file", "/tss/ros2_ws/install/tss_dynamics/share/tss_dynamics/config/winch.yaml"]
  recorder:
    <<: *tss
    stop_signal: SIGINT      # the recorder closes its bag on SIGINT (tss_common.ros)
    stop_grace_period: 60s
    command: ["ros2", "run", "tss_bringup", "recorder_node",
              "--ros-args", "--params-file", "/tss/ros2_ws/install/tss_bringup/share/tss_bringup/config/recorder.yaml",
              "-p", "bag:=/tss/bags/mission", "-p", "scenario:=default"]

volumes:
  bags:
