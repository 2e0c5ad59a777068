# State of one end body (rigid satellite or point mass) at one instant.
# stamp: simulation time; frame_id: "orbital" (x flight direction, z nadir, y = z x x).
std_msgs/Header header

# "master" (carries the winch) or "subsatellite".
string name

# position: centre of mass in the orbital frame [m];
# orientation: attitude quaternion of the body axes relative to the orbital frame
# (identity for a point-mass model).
geometry_msgs/Pose pose

# linear: velocity of the centre of mass relative to the orbital frame [m/s];
# angular: angular velocity of the body relative to the orbital frame, expressed in
# orbital-frame axes [rad/s].
geometry_msgs/Twist twist
