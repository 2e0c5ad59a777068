"""What tss_dynamics, tss_planner and tss_bringup share; it imports none of them.

``scenario``, ``settings``, ``dispersion_settings``  the scenario tree (``base:`` chains,
                      validation, the shipped ``scenarios/``).
``profile``           the profile CSV: its one reader and one writer, :class:`~tss_common.profile.Profile`.
``physics``           orbit rate and Earth constants, station-keeping tension.
``planar_dumbbell``   reduced mass and the planar dumbbell equations (planner, verify, feedback).
``ros``               the only ROS-aware module: topics, frames, QoS, the profile message,
                      parameters, the node main and the run guard.
"""
