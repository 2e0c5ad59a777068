# State of the tether and the relative motion of the two satellites at one instant.
# All vectors are in the orbital frame Oxyz (frame_id "orbital"): origin on the
# circular reference orbit, x along the flight direction, z towards the Earth's centre
# (nadir), y = z x x. SI units throughout.

# stamp: simulation time; frame_id: "orbital".
std_msgs/Header header

# Model that produced this state: "ancf" (ANCF-ALE flexible tether), "dumbbell"
# (massless rigid rod), "analytic" (tension-free Clohessy-Wiltshire solution) or
# "lumped" (beads and tension-only springs; elements are its segments).
string model

# Unstretched tether length paid out by the winch [m].
float64 deployed_length
# Winch pay-out velocity, positive deploys [m/s].
float64 deployment_velocity
# Distance between the satellites' centres of mass [m].
float64 distance
# Angle of the master->subsatellite vector from the local vertical (z) in the orbital
# plane, positive ahead in the flight direction: atan2(x, z) [rad].
float64 in_plane_angle
# Rate of in_plane_angle relative to the orbital frame: d/dt atan2(x, z) =
# (z x' - x z') / (x^2 + z^2) of the master->subsatellite position and velocity [rad/s].
float64 in_plane_angle_rate
# Angle of the master->subsatellite vector out of the orbital plane: asin(y / |r|) [rad].
float64 out_of_plane_angle

# Tether node positions, from the winch exit (index 0) to the subsatellite [m].
geometry_msgs/Point[] node_positions
# Tether node velocities relative to the orbital frame, same order [m/s].
geometry_msgs/Vector3[] node_velocities
# Unstretched arc-length coordinate of each node measured from the winch exit [m].
float64[] node_arc_length
# Axial force of each element (node i to node i+1), mean over its Gauss points;
# zero for a slack element [N].
float64[] axial_force
# Tension at the master (winch) end: the axial_force of the first element [N].
float64 tension_master
# Tension at the subsatellite end: the axial_force of the last element [N].
float64 tension_subsatellite
# Number of slack elements: elements whose axial_force is zero or negative, so an
# element counted here carries no force and an element that pulls is never counted.
# The report's slack events use the same definition (a sample is slack when this is > 0).
uint32 slack_elements
