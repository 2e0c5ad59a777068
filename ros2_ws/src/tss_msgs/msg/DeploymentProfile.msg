# A planned deployment (or retrieval) profile, sampled in time.
# stamp: when the plan was made (simulation time); frame_id: "orbital".
std_msgs/Header header

# Objective the profile minimises: "optimal" or "improved".
string objective

# Sample times in mission time [s]: from 0 for a plan from the scenario's start, from the
# request's start_time for a re-plan (PlanDeployment.srv, from_state).
float64[] time
# Deployed (unstretched) tether length L [m].
float64[] length
# Deployment velocity L' (positive deploys) [m/s].
float64[] velocity
# Deployment acceleration L'' [m/s^2].
float64[] acceleration
# Tether tension T of the dumbbell model along the plan [N].
float64[] tension
# In-plane angle theta from the local vertical [rad].
float64[] in_plane_angle
# In-plane angular rate theta' relative to the orbital frame [rad/s].
float64[] in_plane_rate

# Value of the objective at the solution (non-dimensional, scaled time w t).
float64 cost
# Final-state error of the forward-integrated dumbbell against the targets [m].
float64 final_state_error
