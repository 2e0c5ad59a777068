# Command to the master satellite's winch for one control period or a horizon of them.
# stamp: the simulation time from which the command applies (the start of its first
# control period); frame_id: "orbital".
#
# Protocol (the dynamics node in lockstep, tss_dynamics/horizon.py):
# - a single command (velocities empty) holds over the control period its stamp falls
#   in: velocity + acceleration * (t - stamp);
# - a horizon (velocities not empty) carries n = len(velocities) consecutive control
#   periods of length control_period: period i covers
#   [stamp + i * control_period, stamp + (i + 1) * control_period) with
#   velocities[i] + accelerations[i] * (t - start of period i); velocity and acceleration
#   repeat velocities[0] and accelerations[0] for readers of single commands.
# The winch controller streams horizons of winch.horizon_s (whole periods) up to
# lead_horizons ahead of the /clock it has seen (config/winch.yaml); the dynamics node
# integrates as long as it holds commands and waits only when its horizon runs out.
# Each period's command is still checked alone by the dynamics node's limiter: a
# refused period is logged and held, the others of the horizon apply.
std_msgs/Header header

# Commanded pay-out velocity, positive deploys, negative retrieves [m/s].
float64 velocity
# Feed-forward acceleration of the pay-out over the control period [m/s^2];
# the winch applies velocity + acceleration * (t - stamp) until the next command.
float64 acceleration

# Length of each control period of the horizon [s]; 0 for a single command.
float64 control_period
# Pay-out velocity at the start of each period of the horizon [m/s]; empty = single command.
float64[] velocities
# Feed-forward acceleration of each period of the horizon [m/s^2]; as long as velocities.
float64[] accelerations
