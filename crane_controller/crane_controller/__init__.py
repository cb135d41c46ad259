"""crane_controller: anti-sway control laws (ROS-free core) and the controller node."""
