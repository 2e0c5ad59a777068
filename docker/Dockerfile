# TSS mission simulator on the official ROS 2 Jazzy image, set up the stock way: rosdep
# installs what the package.xml files declare, colcon builds, nothing else. The README's
# "Stock install" section lists exactly these commands (tests/test_docker.py compares
# them). Not exercised by CI: the development machines have no Docker engine.
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
# DEBIAN_FRONTEND: no apt prompts in the build. PIP_BREAK_SYSTEM_PACKAGES=1: rosdep's
# -pip keys (casadi, rosbags, mcap-ros2-support) install with pip into the system Python,
# which Ubuntu 24.04 refuses otherwise (PEP 668, "externally-managed-environment").
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_BREAK_SYSTEM_PACKAGES=1 \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST

WORKDIR /tss
COPY tools/fastdds_loopback.xml tools/
ENV FASTRTPS_DEFAULT_PROFILES_FILE=/tss/tools/fastdds_loopback.xml
COPY ros2_ws/src ros2_ws/src
WORKDIR /tss/ros2_ws

# Dependencies: rosdep's pip installer needs pip, which the ros-base image lacks.
RUN source /opt/ros/jazzy/setup.bash \
    && apt-get update \
    && apt-get install -y --no-install-recommends python3-pip \
    && rosdep update --rosdistro jazzy \
    && rosdep install --from-paths src -i -y \
    && rm -rf /var/lib/apt/lists/*

RUN source /opt/ros/jazzy/setup.bash \
    && colcon build --event-handlers console_cohesion-

# Numba warm-up: a 5 s ANCF-ALE run compiles the kernels and caches them in
# ~/.cache/tss_dynamics/numba, so that no container spends 30-80 s compiling.
RUN source install/setup.bash \
    && python3 -m tss_bringup.simulate --scenario smoke --model ancf --end-time 5 --out /tmp/tss-warmup \
    && rm -rf /tmp/tss-warmup*

RUN echo 'source /tss/ros2_ws/install/setup.bash' >> /root/.bashrc
COPY docker/entrypoint.sh /entrypoint.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["ros2", "launch", "tss_bringup", "mission.launch.py"]
