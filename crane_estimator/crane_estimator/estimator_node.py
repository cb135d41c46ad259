"""``estimator_node`` — thin ROS adapter over :class:`crane_estimator.core.Estimator`.

Subscribes (namespace /crane) ``hook/imu`` (sensor_msgs/Imu) and ``joint_states`` (sensor_msgs/JointState,
transient-local like sim_node's); publishes ``sway`` (crane_msgs/SwayEstimate) once per accepted IMU sample,
stamped with the IMU stamp, and health on ``/diagnostics``. With ``hold_for_joints`` (default) a sample is
processed as soon as the joint readings up to its measurement time are in — in lockstep that is the same step
(sim_node publishes the step's IMU samples, then its joint_states) — so the result equals the offline
:class:`~crane_estimator.core.Estimator` on the same messages whatever order DDS delivers the two topics in. IMU silence longer than imu_timeout_s (in message time, measured by joint_states stamps, or
in wall time) publishes an invalid estimate with a growing covariance and a warning.

Silence is judged only after the IMU reader has been drained: a busy single-threaded executor takes one message
per ready subscription per turn, so with 4 IMU samples per joint_states message a lagging node sees joint_states
run ahead of IMU samples that are already queued. On each joint_states message the node therefore first takes
every IMU sample waiting in its reader, and declares silence only when no IMU sample newer than
t_js − imu_timeout_s has been received at all. Likewise a held sample is processed without its joint readings only
after the joint_states reader has been drained. Estimates are published in strictly increasing stamp order.
"""
from __future__ import annotations

import time
from collections import deque

from crane_description import load
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from crane_msgs.msg import SwayEstimate

from .core import Estimate, Estimator, config_for_crane
from .params import PARAMS

#: deep and reliable readers: a briefly slow estimator (5 s of 200 Hz samples, 20 s of 50 Hz joint readings) loses
#: nothing; a joint_states reader of sim_node's depth 10 would overwrite the readings of a node lagging > 10 steps,
#: and the IMU samples of those steps would be estimated with the axis tracker extrapolated from stale readings
IMU_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
JOINTS_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: writer history of sway: 10 s of 200 Hz estimates, for a subscriber outside the lockstep loop (the recorder) whose
#: receive thread is starved under load (a KEEP_LAST writer drops samples not yet acknowledged once it is full)
SWAY_DEPTH = 2000
REJECT_KEYS = ("non_finite", "stamp_backwards", "stamp_repeated", "stamp_late", "wrong_frame")


def _sec(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def _stamp_msg(msg: SwayEstimate, t: float) -> None:
    ns = int(round(t * 1e9))
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000


class EstimatorNode(Node):
    def __init__(self) -> None:
        super().__init__("estimator_node", namespace="crane")
        p = declare_parameters(self, PARAMS)
        try:
            crane = load(p["crane"])
        except ValueError as exc:
            raise ValueError(f"crane: {exc}") from None
        latency = p["imu_latency_s"] if p["imu_latency_s"] >= 0 else 1.0 / crane.imu.rate
        cfg = config_for_crane(crane, method=p["method"], adaptive=p["adaptive"], gate=p["gate"],
                               quaternion_accel_std=p["quaternion_accel_std"], latency_s=latency,
                               imu_timeout_s=p["imu_timeout_s"], accel_source=p["accel_source"],
                               converge_time_s=p["converge_time_s"], gyro_noise=p["gyro_noise"],
                               accel_noise=p["accel_noise"])
        from dataclasses import replace

        cfg = replace(cfg, frame_id=p["frame_id"] or crane.imu.frame_id,
                      tracker=replace(cfg.tracker, encoder_resolution=p["encoder_resolution"]))
        self.cfg = cfg
        self.est = Estimator(cfg)
        self.crane_name = p["crane"]
        self.timeout_s = p["imu_timeout_s"]
        self.wall_timeout = p["wall_timeout"]
        self.hold, self.hold_limit_s = p["hold_for_joints"], p["hold_limit_s"]
        self._held: deque = deque()
        self._joint_stamp: float | None = None
        self._newest_rx: float | None = None  #: newest IMU stamp received (held or processed)
        self._draining: set[str] = set()  #: topics whose reader is being drained (no nested drain of the same)
        self._silence_checks: list[float] = []  #: joint_states stamps to judge IMU silence at (after a drain)
        self.published = 0
        self._rejected_before = 0
        self.received = 0
        self._last_wall = None
        self._rate_t0, self._rate_n0 = time.monotonic(), 0
        self.sway_pub = self.create_publisher(SwayEstimate, "sway", SWAY_DEPTH)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._imu_sub = self.create_subscription(Imu, "hook/imu", self._on_imu, IMU_QOS)
        self._js_sub = self.create_subscription(JointState, "joint_states", self._on_joints, JOINTS_QOS)
        self.create_timer(p["diagnostics_period_s"], self._diagnostics)
        self.create_timer(min(0.05, self.timeout_s / 2), self._watchdog)
        self.get_logger().info(f"crane '{crane.name}', method '{cfg.method}', "
                               f"{'double' if cfg.pendulum.double else 'single'} pendulum, latency {latency} s")

    def _drain(self, sub, callback) -> None:
        """Take every message already waiting in ``sub``'s reader and handle it now (not reentrant per topic)."""
        if sub.topic_name in self._draining:
            return
        self._draining.add(sub.topic_name)
        try:
            while True:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    return
                callback(taken[0])
        finally:
            self._draining.discard(sub.topic_name)

    def _restart(self, t: float, why: str) -> None:
        """Time went back (the sim was reset, a bag restarted): the filter starts afresh (counts are kept). Only
        joint_states — the plant's clock — decide this: an IMU sample from the past is a bad sample (counted as
        stamp_backwards), and after a reset the IMU sample at t = 0 may come before the joint_states of t = 0."""
        self.get_logger().warning(f"{why} jumped back to t = {t:.3f} s (a sim reset?): the estimator restarts")
        counts = self.est.counts
        self.est = Estimator(self.cfg)
        self.est.counts = counts  # the node's totals go on (diagnostics)
        counts["restarts"] += 1
        self._held.clear()
        self._joint_stamp = self._newest_rx = None
        self._silence_checks = []

    def _on_imu(self, m: Imu) -> None:
        self.received += 1
        t = _sec(m.header.stamp)
        self._newest_rx = t if self._newest_rx is None else max(self._newest_rx, t)
        if not self.hold:
            self._process(m)
            return
        self._held.append((m, time.monotonic()))
        self._flush()
        if not self._draining:
            self._judge_silence()

    def _flush(self, force: bool = False) -> None:
        """Process held samples whose measurement time the joint readings cover (or that waited too long)."""
        lat = self.est.cfg.latency_s
        drained = False
        while self._held:
            m, since = self._held[0]
            t = _sec(m.header.stamp)
            if not (force or self._joint_stamp is None or t - lat <= self._joint_stamp + 1e-9):
                overdue = (_sec(self._held[-1][0].header.stamp) - t > self.hold_limit_s
                           or time.monotonic() - since > self.hold_limit_s)
                if not overdue:
                    break
                if not drained:  # its readings may be waiting in the reader
                    drained = True
                    self._drain(self._js_sub, self._on_joints)
                    continue
                self.est.counts["released_without_joints"] += 1
            self._held.popleft()
            self._process(m)

    def _process(self, m: Imu) -> None:
        a, w = m.linear_acceleration, m.angular_velocity
        e = self.est.imu(_sec(m.header.stamp), (a.x, a.y, a.z), (w.x, w.y, w.z), m.header.frame_id,
                         list(m.linear_acceleration_covariance), list(m.angular_velocity_covariance))
        if e is None:
            self.get_logger().warning(f"imu sample rejected ({self._rejected_text()})", throttle_duration_sec=1.0)
            return
        if not e.valid and e.status.startswith("diverged"):
            self.get_logger().warning(f"{e.status} (divergences {self.est.counts['divergences']})",
                                      throttle_duration_sec=1.0)
        self._last_wall = time.monotonic()
        self._publish(e)

    def _on_joints(self, m: JointState) -> None:
        t = _sec(m.header.stamp)
        if len(m.position) != len(m.name):
            self.est.counts["joints_malformed"] += 1
            return
        if self._joint_stamp is not None and t < self._joint_stamp - 1e-9:
            self._restart(t, "joint_states time")  # (a transient-local history arrives oldest first)
        self.est.joints(t, m.name, m.position)
        self._joint_stamp = t if self._joint_stamp is None else max(self._joint_stamp, t)
        self._silence_checks.append(t)
        if not self._draining:  # (inside a drain, the code that started it judges silence afterwards)
            self._judge_silence()

    def _judge_silence(self) -> None:
        """IMU silence at the pending joint_states stamps t: only after every IMU sample waiting in the reader is
        in and the held ones the joints cover are processed, and only when no IMU sample newer than
        t − imu_timeout_s has been received."""
        self._drain(self._imu_sub, self._on_imu)  # samples up to these steps may still wait in the reader
        self._flush()
        checks, self._silence_checks = sorted(self._silence_checks), []
        for t in checks:
            if self._newest_rx is not None and t - self._newest_rx > self.timeout_s:
                self._check(t)

    def _watchdog(self) -> None:
        self._flush()  # samples that waited hold_limit_s of wall time
        if not self.wall_timeout or self._last_wall is None or self.est.last_stamp is None:
            return
        self._drain(self._imu_sub, self._on_imu)  # silence only when nothing waits in the reader
        silent = time.monotonic() - self._last_wall
        if silent > self.timeout_s:
            self._check(self.est.last_stamp + silent)

    def _check(self, now: float) -> None:
        e = self.est.check_timeout(now)
        if e is not None:
            self.get_logger().warning(f"{e.status}: estimate invalid", throttle_duration_sec=1.0)
            self._publish(e)

    def _publish(self, e: Estimate) -> None:
        msg = SwayEstimate()
        _stamp_msg(msg, e.stamp)
        msg.header.frame_id = self.est.cfg.frame_id
        msg.sway_x, msg.sway_y = float(e.sway[0]), float(e.sway[1])
        msg.sway_x_rate, msg.sway_y_rate = float(e.rate[0]), float(e.rate[1])
        msg.covariance = [float(v) for v in e.covariance.ravel()]
        msg.rope_length, msg.natural_frequency = e.rope_length, e.natural_frequency
        msg.valid, msg.status = bool(e.valid), e.status
        self.sway_pub.publish(msg)
        self.published += 1

    def _rejected_text(self) -> str:
        c = self.est.counts
        return ", ".join(f"{k} {c[k]}" for k in REJECT_KEYS if c[k])

    def _diagnostics(self) -> None:
        c = self.est.counts
        now = time.monotonic()
        rate = (c["processed"] - self._rate_n0) / max(now - self._rate_t0, 1e-9)
        self._rate_t0, self._rate_n0 = now, c["processed"]
        st = DiagnosticStatus(name="crane_estimator: estimator_node", hardware_id=self.crane_name)
        rejected = sum(c[k] for k in REJECT_KEYS)
        state = "no data" if self.est.last_stamp is None else ("imu timeout" if self.est.timed_out else "running")
        fresh = rejected + c["rejected_outliers"] - self._rejected_before  # in this period
        self._rejected_before = rejected + c["rejected_outliers"]
        st.level = DiagnosticStatus.OK if state == "running" and not fresh else DiagnosticStatus.WARN
        st.message = state if not fresh or state != "running" else "running, rejected samples"
        nis = self.est.mean_nis()
        self.est.reset_stats()
        values = [("state", state), ("method", self.est.cfg.method), ("update_rate_hz", f"{rate:.1f}"),
                  ("mean_nis", f"{nis:.3f}"), ("received", self.received), ("processed", c["processed"]),
                  ("published", self.published), ("rejected_samples", rejected),
                  ("rejected_outliers", c["rejected_outliers"]), ("timeouts", c["timeouts"]),
                  ("divergences", c["divergences"]), ("released_without_joints", c["released_without_joints"]),
                  ("restarts", c["restarts"])]
        values += [(k, c[k]) for k in REJECT_KEYS + (
                                       "missing_covariance", "joints_non_finite", "joints_malformed")]
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)


def main(argv: list[str] | None = None) -> int:
    return run_node(PARAMS, EstimatorNode, argv, executor="single")


if __name__ == "__main__":
    import sys

    sys.exit(main())
