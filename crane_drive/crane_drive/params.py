"""drive_bridge's parameter table — the one declaration of the bridge's settings (ROS-free)."""
from __future__ import annotations

from crane_description.params import Param, ParamTable

PARAMS = ParamTable("drive_bridge", "the crane's drives and hook IMU over Modbus TCP, as sim_node's topics", [
    Param("crane", "industrial_overhead_5t", "crane description (name or name:variant): axes, rated speeds "
          "(limits.max_velocity = 20000 counts), ramps, IMU frame; force-controlled drives are refused"),
    Param("host", "127.0.0.1", "the PLC's address (Modbus TCP server)"),
    Param("port", 5020, "the PLC's Modbus TCP port", min=1, max=65535),
    Param("cycle_period_s", 0.04, "bridge cycle: write references, read everything, publish", unit="s",
          min=0.005, max=1.0),
    Param("layout", "image", "Modbus requests per cycle: image = one function-23 request to the PLC image (unit "
          "255: all drives and the hook IMU); units = one per device (units 1-4, a gateway without the image)",
          choices=("image", "units")),
    Param("modbus_timeout_s", 0.1, "answer timeout of one Modbus request (a timeout takes the link down)",
          unit="s", min=0.001, max=5.0),
    Param("cmd_timeout_s", 0.3, "drop a cmd whose stamp is older than this; no accepted cmd for this long: "
          "ramp the references to zero (0.3 = the controller's sway_timeout_s: a cmd answers an IMU stamp, so its age "
          "includes the estimator and controller)", unit="s", min=0.0, min_inclusive=False),
    Param("reconnect_min_s", 0.1, "first reconnect back-off after a lost link (doubles per failure)", unit="s",
          min=0.01),
    Param("reconnect_max_s", 2.0, "longest reconnect back-off", unit="s", min=0.01),
    Param("require_safe_comm_loss", True, "refuse drives whose COMM_LOSS_ACTION does not stop them (none, "
          "hold speed)"),
    Param("autostart", True, "configure and activate at start (retrying configure with the back-off); false: "
          "wait for lifecycle change_state requests"),
    Param("diagnostics_period_s", 1.0, "period of the /diagnostics status (also sent at once on a link or "
          "drive change)", unit="s", min=0.05),
])
