# Paper Sec. 5.1.2, verification with tether tension: constant length L = 600 m in
# station keeping, released at theta0 = 9.7 deg with theta0' = 0 (libration period
# 2 pi / (sqrt(3) w) ~ 3270 s).  The tether starts straight and unstretched.
base: default
description: "Paper Sec. 5.1.2: L = 600 m constant, theta0 = 9.7 deg, theta0' = 0"
initial:
  length_m: 600.0
  in_plane_angle_rad: 0.16929693744345   # 9.7 deg
  separation_rate_m_s: 0.0
deployment:
  kind: constant             # with the default velocity_m_s: 0 (constant length)
