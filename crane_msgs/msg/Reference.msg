# A planned trajectory being executed (planner -> controller).
# Decision: the samples travel as a trajectory_msgs/JointTrajectory (joints "trolley", "bridge", "hoist"; positions
# [m], velocities [m/s], accelerations [m/s^2]; time_from_start relative to header.stamp), which RViz/Foxglove
# and the real ros2 tools understand; this message adds what the controller and the recorder need about the plan.

std_msgs/Header header                     # stamp = when the plan starts (t = 0 of time_from_start)
string method                              # planning method, e.g. "staircase", "zvd", "time_optimal"
trajectory_msgs/JointTrajectory trajectory  # the samples (see above)
float64 duration                           # [s]
float64 rope_length                        # [m] design rope length
float64 design_frequency                   # [rad/s] pendulum frequency the plan was designed for
float64 predicted_max_sway                 # [rad] sway sign: see crane_msgs/CraneState
float64 predicted_residual_sway            # [rad]
float64 predicted_load_residual_sway       # [rad] hook block + load cranes (0 otherwise)
float64 nonlinear_residual_sway            # [rad] on the crane's nonlinear model (0 = not computed)
