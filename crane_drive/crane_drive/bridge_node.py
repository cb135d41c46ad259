"""``drive_bridge`` — the crane's drives and hook IMU over Modbus TCP as the topics sim_node publishes (a thin
lifecycle adapter over :class:`crane_drive.core.BridgeCore`).

Lifecycle (rclpy.lifecycle, services ``drive_bridge/change_state`` & co.): configure = connect and read every
device (refused: a drive whose RATED_SPEED differs from the crane's max_velocity, or whose comm-loss action does
not stop it); activate = enable the drives (refused while one is tripped); deactivate = ramp the references down,
then clear RUN; cleanup = disconnect. ``autostart`` (default) configures and activates at start, retrying
configure with the reconnect back-off while the PLC is not there.

Topics (namespace ``/crane``): subscribes ``cmd`` (crane_msgs/AxisCommand, volatile; velocity mode only),
publishes ``joint_states`` and ``hook/imu`` with sim_node's names, frames, QoS and covariances (joint positions
from the encoders, velocities the drives' actual speeds, stamped with the PLC's LATCH_TIME of the values; IMU
covariances from the IMU device's registers), and
``/diagnostics`` (link state, round-trip time, drive status, fault codes, counts: once per
``diagnostics_period_s`` and at once on a link or drive change). Service ``drive/reset_fault``
(std_srvs/Trigger): a RESET edge to the tripped drives. Wall time throughout (a real crane has no ``/clock``).
A lost link stops joint_states (so the controller's state watchdog trips), reports ERROR and reconnects with
back-off.
"""
from __future__ import annotations

import sys
import time
from collections import deque

from builtin_interfaces.msg import Time
from crane_description import load
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger

from crane_msgs.msg import AxisCommand

from .core import BridgeConfig, BridgeCore, CycleResult, axis_specs  # noqa: F401 - axis_specs re-exported
from .link import ModbusLink
from .params import PARAMS

#: sim_node's QoS (crane_sim/sim_node.py): joint_states and hook/imu reliable + transient-local, 500 and 2000 deep
STATE_QOS = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
IMU_QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


def _stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class DriveBridge(LifecycleNode):
    def __init__(self) -> None:
        super().__init__("drive_bridge", namespace="crane")
        p = declare_parameters(self, PARAMS)
        if p["reconnect_max_s"] < p["reconnect_min_s"]:
            raise ValueError("reconnect_max_s: must be >= reconnect_min_s")
        self.crane = load(p["crane"])
        cfg = BridgeConfig(axis_specs(p["crane"]), p["cycle_period_s"], p["cmd_timeout_s"], p["reconnect_min_s"],
                           p["reconnect_max_s"], p["require_safe_comm_loss"], layout=p["layout"])
        self.endpoint = f"{p['host']}:{p['port']}"
        self.core = BridgeCore(cfg, ModbusLink(p["host"], p["port"], p["modbus_timeout_s"]), time.time)
        self.period = cfg.cycle_period_s
        self.joint_pub = self.create_publisher(JointState, "joint_states", STATE_QOS)
        self.imu_pub = self.create_publisher(Imu, "hook/imu", IMU_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(AxisCommand, "cmd", self._on_cmd, 10)
        self.create_service(Trigger, "drive/reset_fault", self._on_reset)
        self._joints = JointState(name=[a.name for a in cfg.axes])
        self._imu = Imu()
        self._imu.header.frame_id = self.crane.imu.frame_id
        self._imu.orientation_covariance[0] = -1.0
        self._rtts: deque[float] = deque(maxlen=1500)  # one minute at 40 ms
        self.cycles = self.missed = 0
        self._last_tick: float | None = None
        self._last_signature: tuple = ()
        self._configure_failures = 0
        self._autostart = p["autostart"]
        self._want_active = p["autostart"]  #: autostart: (re-)activate once no drive is tripped
        self.create_timer(self.period, self._tick)
        self.create_timer(p["diagnostics_period_s"], self._publish_diagnostics)
        self.get_logger().info(f"crane '{self.crane.name}', axes {', '.join(a.name for a in cfg.axes)}, PLC "
                               f"{self.endpoint}, cycle {self.period} s" + ("" if self._autostart else
                                                                             "; waiting for configure"))
        self._retry_at = 0.0

    # ---- lifecycle -----------------------------------------------------------------------------------------
    def on_configure(self, state) -> TransitionCallbackReturn:
        ok, msg = self.core.configure(time.time())
        log = self.get_logger()
        if ok:
            log.info(f"configured: {msg}")
            self._set_imu_covariances()
            self._configure_failures = 0
        else:
            self._configure_failures += 1
            (log.error if self._configure_failures <= 1 else log.debug)(f"configure failed: {msg}")
        self._publish_diagnostics()
        return SUCCESS if ok else FAILURE

    def on_activate(self, state) -> TransitionCallbackReturn:
        ok, msg = self.core.activate(time.time())
        (self.get_logger().info if ok else self.get_logger().error)(f"activate: {msg}")
        return SUCCESS if ok else FAILURE

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self._want_active = False
        ok, msg = self.core.deactivate(time.time())
        self.get_logger().info(f"deactivate: {msg}")
        return SUCCESS if ok else FAILURE

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self.core.cleanup()
        return SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self.core.cleanup()
        return SUCCESS

    def _autostart_step(self, now: float) -> None:
        if now < self._retry_at:
            return
        if self.trigger_configure() == SUCCESS:
            self._autostart = False
            self._try_activate()
        else:
            self._retry_at = now + min(self.core.cfg.reconnect_max_s,
                                       self.core.cfg.reconnect_min_s * 2 ** min(self._configure_failures, 8))

    def _try_activate(self) -> None:
        """Activate (autostart) unless a drive is tripped: then after drive/reset_fault has cleared it."""
        core = self.core
        if any(r.tripped for r in core.readings.values()):
            if not getattr(self, "_told_tripped", False):
                self._told_tripped = True
                self.get_logger().error("not activating: " + "; ".join(
                    f"{a} {r.status_text()}" for a, r in core.readings.items() if r.tripped)
                    + "; call drive/reset_fault")
            return
        self._told_tripped = False
        self.trigger_activate()

    # ---- commands and services -----------------------------------------------------------------------------
    def _on_cmd(self, msg: AxisCommand) -> None:
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        why = self.core.on_cmd(msg.mode == AxisCommand.MODE_VELOCITY,
                               {"trolley": msg.trolley, "bridge": msg.bridge, "hoist": msg.hoist}, stamp, time.time())
        if why:
            c = self.core.counters
            self.get_logger().warning(
                f"cmd refused (mode {msg.mode}): {why} [refused: mode {c.refused_mode}, non-finite "
                f"{c.refused_nonfinite}, stale {c.stale_dropped}, inactive {c.refused_inactive}]",
                throttle_duration_sec=1.0)

    def _on_reset(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        res.success, res.message = self.core.request_reset()
        self.get_logger().info(f"drive/reset_fault: {res.message}")
        return res

    # ---- the cycle -----------------------------------------------------------------------------------------
    def _tick(self) -> None:
        if not self.context.ok():
            return
        now = time.time()
        if self._autostart:
            self._autostart_step(now)
            return
        if self._last_tick is not None and now - self._last_tick > 1.5 * self.period:
            self.missed += int((now - self._last_tick) / self.period + 0.5) - 1
        self._last_tick = now
        res = self.core.cycle(now)
        self.cycles += 1
        if self._want_active and self.core.state == "inactive" and self.core.link_up and not self.core.stopping:
            self._try_activate()
        if res.ok:
            self._rtts.append(res.rtt_s)
            self._publish(res)
        signature = (self.core.link_up, tuple(r.status_text() for r in self.core.readings.values()))
        if signature != self._last_signature:
            if self._last_signature and not self.core.link_up:
                self.get_logger().error(f"link to {self.endpoint} lost: {self.core.last_error}")
            elif self._last_signature and self.core.link_up and not self._last_signature[0]:
                self.get_logger().info(f"link to {self.endpoint} back")
            for a, r in self.core.readings.items():
                if r.tripped:
                    self.get_logger().error(f"{a} drive {r.status_text()}: call drive/reset_fault",
                                            throttle_duration_sec=2.0)
            self._last_signature = signature
            self._publish_diagnostics()

    def _publish(self, res: CycleResult) -> None:
        m = self._imu
        for s in res.imu:
            m.header.stamp = _stamp(s.stamp)
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = s.accel
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = s.gyro
            self.imu_pub.publish(m)
        j = self._joints
        j.header.stamp = _stamp(res.read_time)
        j.position = [res.axes[a].position for a in j.name]
        j.velocity = [res.axes[a].velocity for a in j.name]
        self.joint_pub.publish(j)

    def _set_imu_covariances(self) -> None:
        acc, gyro = self.core.imu_variances
        self._imu.linear_acceleration_covariance = [acc, 0.0, 0.0, 0.0, acc, 0.0, 0.0, 0.0, acc]
        self._imu.angular_velocity_covariance = [gyro, 0.0, 0.0, 0.0, gyro, 0.0, 0.0, 0.0, gyro]

    def rtt_p99(self) -> float:
        if not self._rtts:
            return 0.0
        s = sorted(self._rtts)
        return s[min(len(s) - 1, int(0.99 * len(s)))]

    def _publish_diagnostics(self) -> None:
        if not self.context.ok():
            return
        core, c = self.core, self.core.counters
        tripped = {a: r for a, r in core.readings.items() if r.tripped}
        st = DiagnosticStatus(name="crane_drive: drive_bridge", hardware_id=self.endpoint)
        if core.state == "unconfigured":
            st.level = DiagnosticStatus.ERROR if core.last_error else DiagnosticStatus.WARN
            st.message = f"unconfigured: {core.last_error}" if core.last_error else "unconfigured"
        elif not core.link_up:
            st.level, st.message = DiagnosticStatus.ERROR, f"link down: {core.last_error}"
        elif tripped:
            st.level = DiagnosticStatus.ERROR
            st.message = "; ".join(f"{a} {r.status_text()}" for a, r in tripped.items())
        else:
            problems = [m for m, n in (("refused commands", c.refused_mode + c.refused_nonfinite),
                                       ("stale commands dropped", c.stale_dropped), ("clamped commands", c.clamped),
                                       ("missed cycles", self.missed)) if n]
            st.level = DiagnosticStatus.WARN if problems else DiagnosticStatus.OK
            st.message = core.state + (": " + "; ".join(problems) if problems else "")
        values = [("link", "up" if core.link_up else "down"), ("state", core.state),
                  ("last_error", core.last_error or "none"),
                  ("round_trip_ms", f"{self._rtts[-1] * 1e3:.2f}" if self._rtts else "n/a"),
                  ("round_trip_p99_ms", f"{self.rtt_p99() * 1e3:.2f}"), ("cycles", self.cycles),
                  ("missed_cycles", self.missed)]
        for a, r in core.readings.items():
            values += [(f"{a}_status", r.status_text()), (f"{a}_fault_code", r.fault),
                       (f"{a}_status_word", f"0x{r.status:04x}")]
        values += [(k, getattr(c, k)) for k in ("refused_mode", "refused_nonfinite", "refused_inactive", "clamped",
                                                "stale_dropped", "link_errors", "reconnects", "trips",
                                                "imu_overflows")]
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)

    def destroy_node(self) -> None:
        self.core.cleanup()
        super().destroy_node()


def main(argv: list[str] | None = None) -> int:
    """``drive_bridge``: strict parameters (``--help``; unknown names exit 2), clean SIGINT/SIGTERM."""
    return run_node(PARAMS, DriveBridge, argv, executor="single")


if __name__ == "__main__":
    sys.exit(main())
