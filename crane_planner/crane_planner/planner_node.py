"""``planner_node`` — serves crane_msgs/srv/PlanMove on ``plan_move`` and publishes the accepted plan on
``reference`` (crane_msgs/Reference, transient-local: a controller that subscribes late still gets the last plan).
A thin adapter: all planning is :func:`crane_planner.api.plan`. Parameters: :data:`crane_planner.params.PARAMS`
(``planner_node --help``).

The node never dies on a request: every failure is success=false with a message naming the PlanMove field.
"""
from __future__ import annotations

import math
import sys
import time

from crane_description import CraneConfigError, load
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

from crane_msgs.msg import Reference
from crane_msgs.srv import PlanMove

from .api import available_methods, plan, with_auto_tolerance
from .options import rename_error
from .params import PARAMS
from .plan import PlanningError
from .ros_convert import plan_to_trajectory, request_from_msg, unused_options


def service_field_names(message: str) -> str:
    """Rewrite a leading ``field:`` of a planner error to the PlanMove field name (one schema,
    :mod:`crane_planner.options`)."""
    return rename_error(message, "srv")


def _set_optional(msg, result) -> None:
    """Fill the load and nonlinear fields when the message definition has them (crane_msgs, lead's)."""
    nl = result.nonlinear or {}
    values = {"predicted_load_max_sway": result.predicted_load_max_sway,
              "predicted_load_residual_sway": result.predicted_load_residual_sway,
              "nonlinear_max_sway": max(nl.get("max_sway", 0.0), nl.get("load_max_sway", 0.0)) if nl else None,
              "nonlinear_residual_sway": (max(nl.get("residual_sway", 0.0), nl.get("load_residual_sway", 0.0))
                                          if nl else None)}
    for name, value in values.items():
        if value is not None and hasattr(msg, name):
            setattr(msg, name, float(value))


class PlannerNode(Node):
    def __init__(self) -> None:
        super().__init__("planner_node", namespace="crane")
        p = declare_parameters(self, PARAMS)
        self.default_crane = p["crane"]
        self.frame_id = p["frame_id"]
        self.publish_always = p["publish_reference"]
        self.predict_nonlinear = p["predict_nonlinear"]
        try:
            load(self.default_crane)
        except CraneConfigError as exc:
            raise ValueError(f"crane: {exc}") from None
        self._current: dict[str, float] = {}
        self._joints_raw: bytes | None = None  #: the newest joint_states, serialized (read when a request needs it)
        self.requests = 0
        self.failures = 0
        # transient local: get the sim's current (latched) state even if it was published before we started
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        # raw: 50 messages a second are only stored; one is decoded when a request (or the diagnostics) needs it
        self.create_subscription(JointState, p["joint_states_topic"], self._on_joints, latched, raw=True)
        self.reference_pub = self.create_publisher(Reference, "reference", latched)
        self.create_service(PlanMove, "plan_move", self._on_plan_move)
        self.last_compute_ms = 0.0
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_timer(p["diagnostics_period_s"], self._publish_diagnostics)
        self.get_logger().info(f"plan_move ready (crane '{self.default_crane}', methods: "
                               f"{', '.join(available_methods())})")

    def _on_joints(self, raw: bytes) -> None:
        self._joints_raw = raw

    @property
    def current(self) -> dict[str, float]:
        """The newest finite position of each axis (from the newest joint_states; an axis it lacks or gives as
        non-finite keeps its value from an earlier one)."""
        if self._joints_raw is not None:
            msg, self._joints_raw = deserialize_message(self._joints_raw, JointState), None
            for name, pos in zip(msg.name, msg.position):
                if name in ("trolley", "bridge", "hoist") and math.isfinite(pos):
                    self._current[name] = float(pos)
        return self._current

    def _on_plan_move(self, req: PlanMove.Request, res: PlanMove.Response) -> PlanMove.Response:
        self.requests += 1
        t0 = time.perf_counter()
        try:
            crane = load(req.crane or self.default_crane)
            if not req.use_start and "trolley" not in self.current:
                raise PlanningError("use_start: false, but no joint_states with a 'trolley' joint received yet; "
                                    "set use_start=true and start_trolley")
            request = request_from_msg(req, self.current, crane.rope.length)
            request = request.with_changes(predict_nonlinear=self.predict_nonlinear)
            request = with_auto_tolerance(request, crane, req.vibration_tolerance or None)
            result = plan(request, crane)
            res.success = True
            res.method = result.method
            res.message = "; ".join([*result.messages, *unused_options(req)])
            res.trajectory = plan_to_trajectory(result, self.frame_id)
            res.trajectory.header.stamp = self.get_clock().now().to_msg()
            res.duration = float(result.duration)
            res.rigid_body_time = float(result.rigid_body_time)
            res.predicted_max_sway = float(result.predicted_max_sway)
            res.predicted_residual_sway = float(result.predicted_residual_sway)
            res.design_frequency = float(result.design_frequency)
            _set_optional(res, result)
            if req.publish or self.publish_always:
                self._publish(result, res)
        except (PlanningError, CraneConfigError) as exc:
            self._fail(res, service_field_names(str(exc)))
        except Exception as exc:  # noqa: BLE001 - the node must never die on a request
            self._fail(res, f"internal error ({type(exc).__name__}): {exc}")
            self.get_logger().error(f"plan_move internal error: {exc!r}")
        self.last_compute_ms = 1e3 * (time.perf_counter() - t0)
        self.get_logger().debug(f"plan_move {req.method}: {res.success} in {self.last_compute_ms:.1f} ms")
        return res

    def _publish_diagnostics(self) -> None:
        st = DiagnosticStatus(name="crane_planner: planner_node", hardware_id=self.default_crane,
                              level=DiagnosticStatus.OK, message="ready")
        st.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ("requests", self.requests), ("rejected", self.failures),
            ("last_compute_ms", f"{self.last_compute_ms:.2f}"), ("have_joint_states", "trolley" in self.current))]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)

    def _fail(self, res: PlanMove.Response, message: str) -> None:
        self.failures += 1
        res.success = False
        res.message = message
        self.get_logger().warning(f"plan_move rejected: {message}", throttle_duration_sec=1.0)

    def _publish(self, result, res: PlanMove.Response) -> None:
        ref = Reference()
        ref.header = res.trajectory.header
        ref.method = result.method
        ref.trajectory = res.trajectory
        ref.duration = res.duration
        ref.rope_length = float(result.rope_length)
        ref.design_frequency = res.design_frequency
        ref.predicted_max_sway = res.predicted_max_sway
        ref.predicted_residual_sway = res.predicted_residual_sway
        _set_optional(ref, result)
        self.reference_pub.publish(ref)


def main(argv: list[str] | None = None) -> int:
    return run_node(PARAMS, PlannerNode, argv, executor="events")  # docs/performance.md: ~2x less CPU


if __name__ == "__main__":
    sys.exit(main())
