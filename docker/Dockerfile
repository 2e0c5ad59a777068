# TSS mission simulator on the official ROS 2 Jazzy image, built the stock way
# (rosdep + colcon). Not exercised by CI: the development machines have no Docker
# engine. The steps mirror tools/setup.sh, minus the pip-wheel work-arounds.
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    MPLBACKEND=Agg

RUN apt-get update && apt-get install -y --no-install-recommends \
        python3-pip python3-numpy python3-scipy python3-yaml python3-matplotlib \
        ros-jazzy-rosbag2-storage-mcap ros-jazzy-visualization-msgs \
    && rm -rf /var/lib/apt/lists/*

# Python packages without Debian/rosdep keys, at the versions pinned for the pip set-up.
COPY requirements/requirements.txt /tmp/requirements.txt
RUN grep -E '^(numba|casadi|rosbags|mcap|mcap-ros2-support|zstandard)==' /tmp/requirements.txt > /tmp/pip.txt \
    && pip3 install --break-system-packages -r /tmp/pip.txt

WORKDIR /tss
COPY ros2_ws/src ros2_ws/src
COPY tools/fastdds_loopback.xml tools/
RUN source /opt/ros/jazzy/setup.bash \
    && cd ros2_ws \
    && rosdep install --from-paths src --ignore-src -y -r || true \
    && colcon build --event-handlers console_cohesion-

ENV FASTRTPS_DEFAULT_PROFILES_FILE=/tss/tools/fastdds_loopback.xml
RUN echo 'source /tss/ros2_ws/install/setup.bash' >> /root/.bashrc
COPY docker/entrypoint.sh /entrypoint.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["ros2", "launch", "tss_bringup", "mission.launch.py"]
