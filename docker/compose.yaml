# One container per node, sharing the host's loopback network and a bags volume.
# Not exercised by CI (no Docker engine on the development machines).
#   docker compose -f docker/compose.yaml up --build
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
    command: ["ros2", "run", "tss_dynamics", "dynamics_node",
              "--ros-args", "--params-file", "/tss/ros2_ws/install/tss_dynamics/share/tss_dynamics/config/dynamics.yaml"]
  winch:
    <<: *tss
    depends_on: [planner, dynamics]
    command: ["ros2", "run", "tss_dynamics", "winch_controller_node",
              "--ros-args", "--params-file", "/tss/ros2_ws/install/tss_dynamics/share/tss_dynamics/config/winch.yaml"]
  recorder:
    <<: *tss
    command: ["ros2", "run", "tss_bringup", "recorder_node",
              "--ros-args", "-p", "bag:=/tss/bags/mission"]

volumes:
  bags:
