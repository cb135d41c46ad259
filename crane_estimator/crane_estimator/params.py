"""estimator_node's parameter table (ROS-free, so the docs test can read it without rclpy)."""
from __future__ import annotations

from crane_description.params import Param, ParamTable

from .core import ACCEL_SOURCES, METHODS

PARAMS = ParamTable("estimator_node", "hook sway angle and rate from hook/imu and joint_states, published on sway", [
    Param("method", "pendulum", "estimator: pendulum (model-based EKF) | quaternion ([imu2020] eqs 18-19)",
          choices=METHODS),
    Param("crane", "hoang_lab", "crane description name (name or name:variant): rope, hook block, IMU mount"),
    Param("frame_id", "", "expected hook/imu frame_id ('' = the crane's imu.frame_id); other frames are rejected"),
    Param("accel_source", "joints", "suspension-point acceleration: joints (encoder tracker) | none (zero)",
          choices=ACCEL_SOURCES),
    Param("adaptive", False, "estimate the natural frequency online (single pendulum cranes)"),
    Param("identify_rope", False, "identify the rope length from the hook IMU and the trolley encoder "
                                  "(crane_estimator.rope_id; single pendulum, no hoist joint) and give it to the "
                                  "EKF when it differs from the description's by more than 3 %; not with adaptive"),
    Param("gyro_noise", 0.0, "gyro noise std per sample; 0 = from the message covariance, else the IMU class",
          unit="rad/s", min=0.0),
    Param("accel_noise", 0.0, "accelerometer noise std per sample; 0 = from the message covariance, else the "
          "IMU class", unit="m/s^2", min=0.0),
    Param("quaternion_accel_std", 0.5, "quaternion: std of the gravity-only accelerometer model", unit="m/s^2",
          min=0.0, min_inclusive=False),
    Param("gate", 20.0, "Mahalanobis gate of each innovation (0 = off); 3 in a row are accepted", unit="sigma", min=0.0),
    Param("imu_latency_s", -1.0, "IMU output delay predicted across (negative = one sample at the crane's imu.rate)",
          unit="s", min=-1.0, max=1.0),
    Param("imu_timeout_s", 0.2, "IMU silence before the estimate is invalid", unit="s", min=0.0,
          min_inclusive=False),
    Param("disturbance", True, "pendulum: estimate the external force on the load per plane (wind, gusts, a bump) "
          "so that it does not corrupt the sway"),
    Param("imu_qos", "loop", "hook/imu reader: loop (reliable + transient-local: sim_node, drive_bridge; nothing lost, "
          "start-up order free) | sensor (best-effort: an IMU driver's sensor-data QoS) | both (twins taken once)",
          choices=("loop", "sensor", "both")),
    Param("hold_for_joints", True, "process an IMU sample once joint_states up to its measurement time are in "
          "(deterministic whatever the DDS delivery order; adds at most one joint period of delay)"),
    Param("hold_limit_s", 0.5, "hold_for_joints: process a held sample anyway once it is this much older than the "
          "newest IMU sample received (sample time; reached only when joint_states stop)", unit="s", min=0.0),
    Param("mode", "lockstep", "lockstep: a step waits for its IMU samples (deterministic; docs/architecture.md "
          "'Time') | realtime: each joint_states step is answered at once with the newest estimate (a drive bridge, "
          "a realtime sim: stamps are wall-clock reads)", choices=("lockstep", "realtime")),
    Param("publish", "step", "step: one estimate per joint_states step, stamped with it, after every IMU sample up "
          "to it (the lockstep protocol, docs/architecture.md 'Time'); sample: one per IMU sample, stamped with it",
          choices=("step", "sample")),
    Param("step_wait_s", 1.0, "publish step: answer a step whose IMU samples have not come after this much wall "
          "time (an IMU dropout; later steps of the same silence go at once)", unit="s", min=0.0,
          min_inclusive=False),
    Param("converge_time_s", 1.0, "good IMU time before valid = true", unit="s", min=0.0),
    Param("encoder_resolution", 1e-4, "joint encoder resolution (measurement noise of the axis tracker)",
          unit="m", min=0.0, min_inclusive=False),
    Param("diagnostics_period_s", 1.0, "period of the /diagnostics report", unit="s", min=0.0,
          min_inclusive=False),
])
