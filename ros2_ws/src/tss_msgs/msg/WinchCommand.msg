# Command to the master satellite's winch for one control period.
# stamp: the simulation time from which the command applies; frame_id: "orbital".
std_msgs/Header header

# Commanded pay-out velocity, positive deploys, negative retrieves [m/s].
float64 velocity
# Feed-forward acceleration of the pay-out over the control period [m/s^2];
# the winch applies velocity + acceleration * (t - stamp) until the next command.
float64 acceleration
