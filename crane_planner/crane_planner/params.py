"""planner_node's parameter table (ROS-free, so the README/doc test can read it without rclpy)."""
from __future__ import annotations

from crane_description.params import Param, ParamTable

PARAMS = ParamTable("planner_node", "serves crane_msgs/srv/PlanMove on plan_move and publishes plans on reference", [
    Param("crane", "hoang_lab", "crane description (name or name:variant) for requests that leave `crane` empty"),
    Param("publish_reference", False, "publish every accepted plan on `reference` (a request can ask with `publish`)"),
    Param("frame_id", "world", "frame_id of the published trajectories"),
    Param("joint_states_topic", "joint_states",
          "topic with the measured axis positions (joints trolley, bridge, hoist) used when use_start is false"),
    Param("predict_nonlinear", True, "add predictions on the crane's nonlinear model (crane_sim) to every plan; "
          "the response's predicted_* fields stay the linear ones"),
    Param("diagnostics_period_s", 1.0, "period of the /diagnostics status", unit="s", min=0.0,
          min_inclusive=False),
])
