"""``estimator_node`` — thin ROS adapter over :class:`crane_estimator.core.Estimator`.

Subscribes (namespace /crane) ``hook/imu`` (sensor_msgs/Imu) and ``joint_states`` (sensor_msgs/JointState);
publishes ``sway`` (crane_msgs/SwayEstimate) and health on ``/diagnostics``. All loop topics are reliable and
transient-local (docs/architecture.md "Time"), so a node that starts late still gets every sample.

When a sample is processed and when a step is answered is :class:`crane_estimator.sync.StepSync`'s decision:
with ``publish:=step`` (default) one estimate per joint_states step t_k, stamped t_k, once every IMU sample up
to t_k is in (the controller answers step k with it); with ``publish:=sample`` one per accepted IMU sample,
stamped with it. A step without IMU samples for longer than ``imu_timeout_s`` (message time) is answered with an
invalid estimate whose covariance grows; a shorter gap repeats the last estimate at the step's stamp, invalid
(stale; status says since when). Estimates go out in strictly increasing stamp order.
"""
from __future__ import annotations

import time
from collections import deque
from dataclasses import replace
from typing import NamedTuple

import numpy as np
from crane_description import load
from crane_description.cdr import Codec
from crane_description.ros_common import NS, Timeline, diagnostics, stamp_ns, wall_timer
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from crane_msgs.msg import SwayEstimate

from .core import Estimate, Estimator, config_for_crane
from .params import PARAMS
from .rope_id import RopeFeed, refusal
from .sync import StepSync

#: readers: reliable, transient-local and deep (10 s of a 200 Hz IMU, 20 s of 50 Hz joint readings), so a node
#: that starts late or lags loses nothing (the loop's writers keep that much history too). ``imu_qos``: sensor
#: reads the IMU best-effort + volatile, which matches any IMU driver (sensor-data QoS); both reads it both ways
#: (each message then costs twice; a sample that arrives on both is taken once)
IMU_QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
IMU_SENSOR_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
JOINTS_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: writer: 2000 estimates, reliable + transient-local (a late controller or recorder gets the history)
SWAY_QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
REJECT_KEYS = ("non_finite", "stamp_backwards", "stamp_repeated", "stamp_late", "wrong_frame")
#: every topic is taken raw and (de)serialized by crane_description.cdr: no Python message objects per message
#: (docs/performance.md "Idle stack")
IMU_CDR, JOINTS_CDR, SWAY_CDR = Codec(Imu), Codec(JointState), Codec(SwayEstimate)
_IMU_AT = [IMU_CDR.names.index(n) for n in ("angular_velocity.x", "angular_velocity_covariance[0]",
                                             "linear_acceleration.x", "linear_acceleration_covariance[0]")]


class ImuIn(NamedTuple):
    """One received IMU message: what the filter takes of it."""

    stamp_ns: int
    stamp: float  #: seconds (ros_common.stamp_s's arithmetic)
    frame_id: str
    accel: tuple[float, float, float]
    gyro: tuple[float, float, float]
    accel_cov: list[float]
    gyro_cov: list[float]

    @classmethod
    def from_cdr(cls, raw: bytes) -> ImuIn:
        v = IMU_CDR.decode(raw)
        g, gc, a, ac = _IMU_AT
        return cls(v[0] * NS + v[1], v[0] + v[1] * 1e-9, v[2], tuple(v[a:a + 3]), tuple(v[g:g + 3]), v[ac:ac + 9], v[gc:gc + 9])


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
                               accel_noise=p["accel_noise"], disturbance=p["disturbance"])
        cfg = replace(cfg, frame_id=p["frame_id"] or crane.imu.frame_id,
                      tracker=replace(cfg.tracker, encoder_resolution=p["encoder_resolution"]))
        self.cfg = cfg
        self.est = Estimator(cfg)
        self.crane = crane
        why = refusal(crane, cfg.method, p["adaptive"]) if p["identify_rope"] else ""
        if why:
            raise ValueError(f"identify_rope: {why}")
        self.rope_feed = RopeFeed(crane) if p["identify_rope"] else None
        self.crane_name = p["crane"]
        self.per_step = p["publish"] == "step"
        self.sync = StepSync(latency, p["hold_limit_s"], p["step_wait_s"], 1.0 / crane.imu.rate,
                             hold_for_joints=p["hold_for_joints"], wait=p["mode"] == "lockstep")
        self.lockstep = p["mode"] == "lockstep"
        self.timeline = Timeline()
        self.last: Estimate | None = None  #: the newest estimate of an IMU sample
        self.last_published = float("-inf")
        self.published = 0
        self.received = 0
        self._rejected_before = 0
        self._rate_t0, self._rate_n0 = time.monotonic(), 0
        self.sway_pub = self.create_publisher(SwayEstimate, "sway", SWAY_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._twins: dict[str, deque] = {"reliable": deque(maxlen=256), "sensor": deque(maxlen=256)}
        if p["imu_qos"] == "both":
            self.create_subscription(Imu, "hook/imu", lambda r: self._on_imu_from("reliable", ImuIn.from_cdr(r)),
                                     IMU_QOS, raw=True)
            self.create_subscription(Imu, "hook/imu", lambda r: self._on_imu_from("sensor", ImuIn.from_cdr(r)),
                                     IMU_SENSOR_QOS, raw=True)
        else:
            self.create_subscription(Imu, "hook/imu", lambda r: self._on_imu(ImuIn.from_cdr(r)),
                                     IMU_QOS if p["imu_qos"] == "loop" else IMU_SENSOR_QOS, raw=True)
        self.create_subscription(JointState, "joint_states", self._on_joints, JOINTS_QOS, raw=True)
        wall_timer(self, p["diagnostics_period_s"], self._diagnostics)
        # a step that waits for its samples (an IMU dropout) is answered within 1/8 s after step_wait_s
        self._poll_timer = wall_timer(self, min(0.125, p["step_wait_s"] / 2), self._poll)
        self.get_logger().info(f"crane '{crane.name}', method '{cfg.method}', "
                               f"{'double' if cfg.pendulum.double else 'single'} pendulum, latency {latency} s, "
                               f"one estimate per {'joint_states step' if self.per_step else 'IMU sample'}"
                               f"{', rope identification on' if self.rope_feed is not None else ''}")

    # ---- inputs ------------------------------------------------------------------------------------------
    def _on_imu_from(self, source: str, m: ImuIn) -> None:
        """One IMU message from one of the two readers; its twin from the other reader is dropped."""
        other = self._twins["sensor" if source == "reliable" else "reliable"]
        key = m.stamp_ns
        if key in other:
            other.remove(key)
            return
        self._twins[source].append(key)
        self._on_imu(m)

    def _on_imu(self, m: ImuIn) -> None:
        self.received += 1
        self._apply(self.sync.imu(m.stamp, m, time.monotonic()))

    def _on_joints(self, raw: bytes) -> None:
        sec, nanosec, _frame, names, position, _vel, _eff = JOINTS_CDR.decode(raw)
        t = sec + nanosec * 1e-9
        if len(position) != len(names):
            self.est.counts["joints_malformed"] += 1
            return
        if self.timeline.jumped_back(t):
            self._restart(t)
        self.est.joints(t, names, position)
        self._apply(self.sync.joints(t, time.monotonic()))

    def _poll(self) -> None:
        if self.sync.waiting():
            self._apply(self.sync.poll(time.monotonic()))

    def _restart(self, t: float) -> None:
        """Time went back (the sim was reset, a bag played again): the filter starts afresh (counts are kept).
        Only joint_states — the plant's clock — decide this: an IMU sample from the past is a bad sample."""
        self.get_logger().warning(f"joint_states time jumped back to t = {t:.3f} s (a sim reset?): the estimator "
                                  "restarts")
        counts = self.est.counts
        self.est = Estimator(self.cfg)
        self.est.counts = counts  # the node's totals go on (diagnostics)
        counts["restarts"] += 1
        self.sync.reset()
        self.last, self.last_published = None, float("-inf")
        if self.rope_feed is not None:
            self.rope_feed = RopeFeed(self.crane)

    # ---- processing --------------------------------------------------------------------------------------
    def _apply(self, ready) -> None:
        self.est.counts["released_without_joints"] += ready.without_joints
        self.est.counts["steps_without_samples"] += ready.steps_without_samples
        self.est.counts["stale_timeline"] += ready.stale_timeline
        for kind, item in ready.events:  # a step after its own samples and before later ones
            if kind == "sample":
                self._process(item)
            else:
                self._answer_step(item)

    def _process(self, m: ImuIn) -> None:
        e = self.est.imu(m.stamp, m.accel, m.gyro, m.frame_id, m.accel_cov, m.gyro_cov)
        if e is None:
            self.get_logger().warning(f"imu sample rejected ({self._rejected_text()})", throttle_duration_sec=1.0)
            return
        if self.rope_feed is not None:
            logged = self.rope_feed.applied or self.rope_feed.told
            rope = self.rope_feed.sample(self.est, m.stamp, m.accel, m.gyro)
            if rope is not None and abs(rope / logged - 1.0) > 0.01:  # each window refines it: log 1 % moves
                self.get_logger().info(f"rope identified: {rope:.3f} m (the description says "
                                       f"{self.rope_feed.told:.3f} m); the EKF uses it from t = {m.stamp:.3f} s")
        if not e.valid and e.status.startswith("diverged"):
            self.get_logger().warning(f"{e.status} (divergences {self.est.counts['divergences']})",
                                      throttle_duration_sec=1.0)
        self.last = e
        if not self.per_step:
            self._publish(e)

    def _answer_step(self, t: float) -> None:
        """The estimate of step ``t``: after a gap longer than imu_timeout_s an invalid prediction, else the
        newest sample's estimate at the step's stamp — invalid if that sample is older than the step (stale) —
        (``publish:=sample``: only the invalid prediction)."""
        e = self.est.check_timeout(t)
        if e is not None:
            self.get_logger().warning(f"{e.status}: estimate invalid", throttle_duration_sec=1.0)
        elif not self.per_step:
            return
        elif self.last is not None:
            # the newest sample's estimate at the step's stamp (a drive bridge stamps IMU and joints apart, within
            # one IMU period); invalid when that sample is older (a dropout, a rejected sample: it is stale)
            # lockstep: no sample in the step's last IMU period is a missing sample; realtime: the age check above
            stale = self.lockstep and self.last.stamp < t - self.sync.period_s - 1e-6
            e = self.last if abs(self.last.stamp - t) < 1e-6 else replace(
                self.last, stamp=t, valid=self.last.valid and not stale,
                status=f"no imu sample since t = {self.last.stamp:.3f} s" if stale else self.last.status)
        else:
            e = Estimate(t, np.zeros(2), np.zeros(2), np.eye(4), self.cfg.pendulum.rope_length, 0.0, False,
                         "no imu sample yet")
        self._publish(e)

    def _publish(self, e: Estimate) -> None:
        if e.stamp <= self.last_published + 1e-9:
            return  # strictly increasing stamps (a step answered at the stamp of its own sample)
        ux, uy = (0.0, 0.0) if e.disturbance is None else e.disturbance  # the pendulum EKF's external force
        self.sway_pub.publish(SWAY_CDR.encode([                         # per unit load mass (else 0)
            *divmod(stamp_ns(e.stamp), NS), self.est.cfg.frame_id, float(e.sway[0]), float(e.sway[1]),
            float(e.rate[0]), float(e.rate[1]), *e.covariance.ravel().tolist(), float(ux), float(uy),
            float(e.rope_length), float(e.natural_frequency), bool(e.valid), e.status]))
        self.last_published = e.stamp
        self.published += 1

    # ---- health ------------------------------------------------------------------------------------------
    def _rejected_text(self) -> str:
        c = self.est.counts
        return ", ".join(f"{k} {c[k]}" for k in REJECT_KEYS if c[k])

    def _diagnostics(self) -> None:
        c = self.est.counts
        now = time.monotonic()
        rate = (c["processed"] - self._rate_n0) / max(now - self._rate_t0, 1e-9)
        self._rate_t0, self._rate_n0 = now, c["processed"]
        rejected = sum(c[k] for k in REJECT_KEYS)
        state = "no data" if self.est.last_stamp is None else ("imu timeout" if self.est.timed_out else "running")
        fresh = rejected + c["rejected_outliers"] - self._rejected_before  # in this period
        self._rejected_before = rejected + c["rejected_outliers"]
        level = "ok" if state == "running" and not fresh else "warn"
        message = state if not fresh or state != "running" else "running, rejected samples"
        nis = self.est.mean_nis()
        self.est.reset_stats()
        values = [("state", state), ("ready", self.last is not None), ("method", self.est.cfg.method),
                  ("update_rate_hz", f"{rate:.1f}"), ("mean_nis", f"{nis:.3f}"), ("received", self.received),
                  ("processed", c["processed"]), ("published", self.published), ("rejected_samples", rejected),
                  ("rejected_outliers", c["rejected_outliers"]), ("timeouts", c["timeouts"]),
                  ("divergences", c["divergences"]), ("released_without_joints", c["released_without_joints"]),
                  ("steps_without_samples", c["steps_without_samples"]), ("restarts", c["restarts"]),
                  ("stale_timeline", c["stale_timeline"])]
        if self.rope_feed is not None:
            rid = self.rope_feed.rid
            values += [("identified_rope_m", "none" if rid.rope is None else f"{rid.rope:.4f}"),
                       ("rope_windows_taken", f"{rid.taken} of {rid.windows}")]
        values += [(k, c[k]) for k in REJECT_KEYS + ("missing_covariance", "joints_non_finite", "joints_malformed")]
        self.diag_pub.publish(diagnostics(self, "crane_estimator: estimator_node", self.crane_name, level,
                                          message, values))


def main(argv: list[str] | None = None) -> int:
    """EventsExecutor: about 2x less CPU per message than the SingleThreadedExecutor (docs/performance.md)."""
    return run_node(PARAMS, EstimatorNode, argv, executor="events")


if __name__ == "__main__":
    import sys

    sys.exit(main())
