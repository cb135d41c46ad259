"""The estimator as the node and the offline evaluation both use it (ROS-free): IMU samples and joint readings
in, one :class:`Estimate` per accepted IMU sample out; bad input is counted, never raised.

Input checks per IMU sample, in order: frame (``frame_id`` other than the configured one), non-finite fields
(NaN/inf), stamp not after the previous one (backwards or repeated). A rejected sample produces no estimate.
Covariances from the message replace the configured noise when present (sensor_msgs/Imu: −1 in element 0 or
all zeros = unknown). Outliers: each scalar innovation beyond ``gate`` sigmas is dropped (Mahalanobis gate).
Silence: :meth:`Estimator.check_timeout` with the current time predicts the state open-loop (covariance
grows) and marks the estimate invalid; the next good sample re-initialises the filter from that sample (angle
from the accelerometer through the measurement model, rate from the gyro, covariance back to its prior) rather
than continuing from the inflated covariance. Estimates come out in strictly increasing stamp order: a sample
not later than an estimate already emitted (one stamped before a silence estimate) ends the silence and
updates the filter but emits nothing (``stamp_late``). Divergence guard: a non-finite state or a hook angle beyond ``max_angle_rad`` resets the filter
from the current sample and the estimate is invalid (``divergences``) until it has re-converged.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from crane_description import Crane

from . import pendulum_c
from .pendulum import PendulumConfig, PendulumEKF, hook_covariance
from .quaternion import QuaternionConfig, QuaternionEKF
from .suspension import SuspensionTracker, TrackerConfig

METHODS = ("pendulum", "quaternion")
ACCEL_SOURCES = ("joints", "none")


@dataclass(frozen=True)
class EstimatorConfig:
    method: str = "pendulum"
    frame_id: str = "hook_imu"  #: expected IMU frame ("" = accept any)
    latency_s: float = 0.0  #: s, IMU output delay to predict across (stamp = measurement + latency)
    imu_timeout_s: float = 0.2
    accel_source: str = "joints"
    converge_time_s: float = 1.0  #: s of good samples before ``valid``
    max_angle_rad: float = 1.2  #: divergence guard: |hook angle| beyond this (or non-finite) resets the filter
    gyro_noise: float = 0.0  #: rad/s per sample (0 = from the message, else the IMU class)
    accel_noise: float = 0.0  #: m/s² per sample (0 = from the message, else the IMU class)
    pendulum: PendulumConfig = field(default_factory=PendulumConfig)
    quaternion: QuaternionConfig = field(default_factory=QuaternionConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)


def config_for_crane(crane: Crane, **changes) -> EstimatorConfig:
    """Configuration from a crane description: rope, hook block, IMU mount and the IMU class's noise."""
    from crane_description.sensors import imu_spec  # the datasheet table of the IMU classes (data)

    rate = crane.imu.rate
    try:
        spec = imu_spec(crane.imu.sensor_class)
        gyro, acc = (spec.gyro_noise_density * math.sqrt(rate / 2), spec.accel_noise_density * math.sqrt(rate / 2))
    except ValueError:
        gyro, acc = 1e-3, 1e-2
    adaptive = bool(changes.pop("adaptive", False))
    disturbance = bool(changes.pop("disturbance", True))
    hook = crane.hook
    pend = PendulumConfig(gravity=crane.gravity, rope_length=crane.rope.length, imu_height=crane.imu.offset[2],
                          double=hook is not None, hook_mass=hook.mass if hook else 0.0,
                          load_mass=crane.payload.mass, sling_length=hook.sling_length if hook else 0.5,
                          adaptive=adaptive and hook is None, disturbance=disturbance, gyro_noise=gyro,
                          accel_noise=acc,
                          gate=changes.pop("gate", 20.0))
    quat = QuaternionConfig(gravity=crane.gravity, gyro_noise=gyro,
                            accel_std=changes.pop("quaternion_accel_std", 0.5))
    return EstimatorConfig(frame_id=crane.imu.frame_id, pendulum=pend, quaternion=quat,
                           latency_s=changes.pop("latency_s", 1.0 / rate), **changes)


def _rows3(vectors) -> list[list[float]] | None:
    """3-vectors (arrays or sequences) as lists of floats; None when one is not of length 3."""
    out = [v.tolist() if type(v) is np.ndarray and v.dtype == np.float64 else [float(x) for x in v]
           for v in vectors]
    return out if all(len(v) == 3 for v in out) else None


@dataclass(frozen=True)
class Estimate:
    stamp: float  #: s
    sway: np.ndarray  #: (sway_x, sway_y) rad, the hook/rope
    rate: np.ndarray  #: rad/s
    covariance: np.ndarray  #: 4x4
    rope_length: float
    natural_frequency: float
    valid: bool
    status: str
    load_sway: np.ndarray | None = None  #: double pendulum: the load on the sling
    load_rate: np.ndarray | None = None
    nis: float = 0.0
    #: pendulum: estimated horizontal external force per unit load mass (u_x, u_y), m/s² (× load mass = N)
    disturbance: np.ndarray | None = None


class Estimator:
    def __init__(self, cfg: EstimatorConfig) -> None:
        if cfg.method not in METHODS:
            raise ValueError(f"method: must be one of {', '.join(METHODS)}; got {cfg.method!r}")
        if cfg.accel_source not in ACCEL_SOURCES:
            raise ValueError(f"accel_source: must be one of {', '.join(ACCEL_SOURCES)}; got {cfg.accel_source!r}")
        self.cfg = cfg
        self.pend = PendulumEKF(cfg.pendulum) if cfg.method == "pendulum" else None
        self.quat = QuaternionEKF(cfg.quaternion) if cfg.method == "quaternion" else None
        self.tracker = SuspensionTracker(cfg.tracker)
        self.counts: Counter[str] = Counter()
        self.t: float | None = None  #: stamp of the filter state (measurement time)
        self.last_stamp: float | None = None  #: stamp of the last accepted IMU sample
        self.last_out: float | None = None  #: stamp of the last estimate emitted (IMU or silence)
        self.good_since: float | None = None
        self.timed_out = False
        self.nis_sum, self.nis_n = 0.0, 0
        self._pending: list[tuple[float, list, list]] = []
        self._cov_cache: dict[tuple, float] = {}

    # ---- inputs ------------------------------------------------------------------------------------------
    def set_rope(self, length: float) -> None:
        """The pendulum model's rope (m) from an identification (:mod:`crane_estimator.rope_id`) on a crane whose
        rope no hoist joint measures; a hoist joint's reading replaces it as before."""
        if self.pend is not None and math.isfinite(length) and length > 0.05:
            self.pend.rope_length = float(length)

    def joints(self, stamp: float, names, positions) -> None:
        """A joint reading (stamp s, names, positions m). Readings are applied in stamp order up to the
        measurement time of the IMU sample being processed, so the result does not depend on whether a
        joint_states message arrives before or after the IMU messages of the same step."""
        if not math.isfinite(stamp) or not all(math.isfinite(float(p)) for p in positions):
            self.counts["joints_non_finite"] += 1
            return
        pending = self._pending
        pending.append((stamp, list(names), [float(p) for p in positions]))
        if len(pending) > 1 and stamp < pending[-2][0]:  # mostly in stamp order already (a stable sort)
            pending.sort(key=lambda r: r[0])

    def _apply_joints(self, t: float) -> None:
        while self._pending and self._pending[0][0] <= t + 1e-9:
            stamp, names, positions = self._pending.pop(0)
            self.tracker.update(stamp, names, positions)
        if self.pend is not None:
            stamp = t
            rope = self.tracker.rope(stamp)
            if rope is not None and rope[0] > 0.05:
                self.pend.rope_length, self.pend.rope_rate = rope

    def _noise(self, value: float, msg_cov, fallback: float) -> float:
        if value > 0:
            return value**2
        if msg_cov is not None:
            c = tuple(msg_cov)
            var = self._cov_cache.get(c)
            if var is not None:
                return var
            if len(c) == 9 and c[0] > 0 and all(math.isfinite(v) for v in c):
                var = (float(c[0]) + float(c[4]) + float(c[8])) / 3.0
                if len(self._cov_cache) < 16:  # a few distinct covariances per stream
                    self._cov_cache[c] = var
                return var
            self.counts["missing_covariance"] += 1
        return fallback**2

    def imu(self, stamp: float, accel, gyro, frame_id: str | None = None, accel_cov=None,
            gyro_cov=None) -> Estimate | None:
        """One IMU sample (stamp s, specific force m/s², rate rad/s, hook frame). None when rejected."""
        cfg = self.cfg
        if cfg.frame_id and frame_id is not None and frame_id != cfg.frame_id:
            self.counts["wrong_frame"] += 1
            return None
        accel, gyro = [float(v) for v in accel], [float(v) for v in gyro]
        if not (math.isfinite(stamp) and all(map(math.isfinite, accel)) and all(map(math.isfinite, gyro))):
            self.counts["non_finite"] += 1
            return None
        if self.last_stamp is not None and stamp <= self.last_stamp:
            self.counts["stamp_backwards" if stamp < self.last_stamp else "stamp_repeated"] += 1
            return None
        # older than a silence estimate already out: it ends the silence and updates the filter, but no
        # estimate is emitted for it (estimates leave in stamp order)
        late = self.last_out is not None and stamp <= self.last_out
        t_meas = stamp - cfg.latency_s
        dt = 0.0 if self.t is None else t_meas - self.t
        if self.t is not None and dt > cfg.imu_timeout_s and not self.timed_out:
            self.counts["gaps"] += 1
        recovering = self.timed_out
        if self.timed_out or self.good_since is None:
            self.good_since = stamp
        self.timed_out = False
        self.last_stamp = stamp
        self.t = t_meas
        self.counts["processed"] += 1
        self._apply_joints(t_meas)
        gv = self._noise(cfg.gyro_noise, gyro_cov, cfg.pendulum.gyro_noise)
        av = self._noise(cfg.accel_noise, accel_cov, cfg.pendulum.accel_noise)
        if recovering:
            self._reinitialise(t_meas, accel, gyro, gv, av)
            dt = 0.0
        if self.pend is not None:
            e = self._pendulum_step(stamp, t_meas, dt, accel, gyro, gv, av)
        else:
            e = self._quaternion_step(stamp, dt, accel, gyro, gv, av)
        if self._diverged(e):
            e = self._reset_diverged(e, stamp, t_meas, accel, gyro, gv, av)
        if late:
            self.counts["stamp_late"] += 1
            return None
        self.last_out = stamp
        return e

    def imu_batch(self, stamps, accels, gyros, frame_id: str | None = None) -> Estimate | None:
        """The IMU samples of one step at once (stamps s, specific forces and rates as k × 3): the filter,
        counters and statistics end exactly as after :meth:`imu` on each sample in turn, but only the last
        emitted estimate is built and returned (None when no sample emitted one). Runs of ordinary samples go
        to the compiled filter in one call each (:func:`crane_estimator.pendulum_c.steps`); a sample that takes
        a special path (the first one, the first after a silence, a rejected or late one) and the quaternion or
        numpy filters go through :meth:`imu` (the reference; crane_estimator/test/test_estimator_fastpath.py)."""
        n = len(stamps)
        p = self.pend
        if not n or p is None or not p.compiled or (self.cfg.frame_id and frame_id is not None
                                                     and frame_id != self.cfg.frame_id):
            return self._imu_each(stamps, accels, gyros, frame_id)
        S, Al, Gl = [float(s) for s in stamps], _rows3(accels), _rows3(gyros)
        # NaN and inf reach the sum (a huge finite value that overflows it only costs the slow path)
        if Al is None or Gl is None or not math.isfinite(sum(S) + sum(map(sum, Al)) + sum(map(sum, Gl))):
            return self._imu_each(stamps, accels, gyros, frame_id)
        last, i = None, 0
        while i < n:
            s = S[i]
            if (self.good_since is not None and not self.timed_out and self.last_stamp is not None
                    and s > self.last_stamp and (self.last_out is None or s > self.last_out)):
                i, e = self._pendulum_run(S, Al, Gl, i)
            else:
                e, i = self.imu(s, Al[i], Gl[i], frame_id), i + 1
            if e is not None:
                last = e
        return last

    def _imu_each(self, stamps, accels, gyros, frame_id) -> Estimate | None:
        last = None
        for s, a, g in zip(stamps, accels, gyros):
            e = self.imu(s, a, g, frame_id)
            if e is not None:
                last = e
        return last

    def _pendulum_run(self, S: list, Al: list, Gl: list, i: int) -> tuple[int, Estimate]:
        """Ordinary samples from ``i`` on (increasing stamps, after the last output, no joint reading falling
        due after the first) in one compiled call, stopping after a divergence: (next index, last estimate)."""
        cfg, p, tr = self.cfg, self.pend, self.tracker
        lat, timeout = cfg.latency_s, cfg.imu_timeout_s
        gv = self._noise(cfg.gyro_noise, None, cfg.pendulum.gyro_noise)
        av = self._noise(cfg.accel_noise, None, cfg.pendulum.accel_noise)
        self._apply_joints(S[i] - lat)
        due = self._pending[0][0] if self._pending else math.inf
        # the suspension acceleration is constant until the next reading (the tracker's constant-acceleration model)
        a0, a1 = self._accel_floats(S[i] - lat)
        hoist = tr.axes["hoist"].ready
        rows, qps, keep, gaps = [], [], [], []
        t_prev, last_dt, last_l, qp = self.t, None, None, 0
        q_cache, q_ptr = p._q_cache, p._q_ptr  # cleared in place, never replaced
        length, rate = p.rope_length, p.rope_rate  # p's, kept in step with it
        for j in range(i, len(S)):
            s = S[j]
            t_meas = s - lat
            if j > i:
                if due <= t_meas + 1e-9 or not s > S[j - 1]:
                    break  # a joint reading falls due (or a stamp repeats): the next run or imu() takes it
                if hoist:
                    rope = tr.rope(t_meas)
                    if rope is not None and rope[0] > 0.05:
                        p.rope_length, p.rope_rate = length, rate = rope
            dt = t_meas - t_prev
            gaps.append(dt > timeout)
            dt = min(dt, 1.0)
            if dt != last_dt or length != last_l:  # else the same Q (consecutive steps mostly agree)
                last_dt, last_l, qp = dt, length, 0
                if dt > 0.0:
                    key = (round(dt * 1e9), length)
                    Q = q_cache.get(key)
                    if Q is None:
                        Q = p._process_noise(dt)
                    keep.append(Q)
                    qp = q_ptr[key]
            qps.append(qp)
            g, f = Gl[j], Al[j]
            rows += (dt, a0, a1, g[1], g[0], f[0], f[1], gv, av, s - t_meas, length, rate)
            t_prev = t_meas
        m, bad, self.nis_sum, rejected, nis, ang, rate, cov = pendulum_c.steps(p, rows, qps, cfg.max_angle_rad,
                                                                                 self.nis_sum)
        k = i + m - 1
        self.counts["processed"] += m
        if any(gaps[:m]):
            self.counts["gaps"] += sum(gaps[:m])
        self.counts["rejected_outliers"] += rejected
        p.rejected += rejected
        p.last_nis = np.array(nis)
        self.nis_n += m
        self.last_stamp = self.last_out = S[k]
        self.t = S[k] - lat
        p.rope_length, p.rope_rate = rows[pendulum_c.BATCH_ROW * m - 2:pendulum_c.BATCH_ROW * m]
        e = self._estimate(S[k], np.array(ang), np.array(rate), hook_covariance(*cov), p.effective_rope_length(),
                           p.natural_frequency(), p.load_state(), nis[0] + nis[1],
                           p.disturbance() if p.cfg.disturbance else None)
        if bad:
            e = self._reset_diverged(e, S[k], self.t, Al[k], Gl[k], gv, av)
        return k + 1, e

    def _reset_diverged(self, e: Estimate, stamp, t_meas, accel, gyro, gv, av) -> Estimate:
        """After a step whose estimate ``e`` diverged: restart the filter from this sample, invalid estimate."""
        self.counts["divergences"] += 1
        self._reinitialise(t_meas, accel, gyro, gv, av)
        self.good_since = stamp
        ang, rate = self.pend.hook_state() if self.pend is not None else self.quat.sway()
        cov = self.pend.hook_covariance() if self.pend is not None else self.quat.covariance()
        return Estimate(stamp, ang, rate, cov, e.rope_length, e.natural_frequency, False,
                        "diverged: filter reset", None, None, e.nis)

    def _diverged(self, e: Estimate) -> bool:
        ang, rate = e.sway.tolist(), e.rate.tolist()
        if not all(map(math.isfinite, ang + rate)) or not bool(np.isfinite(e.covariance).all()):
            return True
        return max(abs(ang[0]), abs(ang[1])) > self.cfg.max_angle_rad

    def _reinitialise(self, t_meas: float, accel, gyro, gv: float, av: float) -> None:
        """Restart the filter from one sample: angle from the accelerometer, rate from the gyro, prior covariance."""
        if self.pend is not None:
            self.pend.reinitialise(np.array([gyro[1], gyro[0]]), np.array([accel[0], accel[1]]),
                                   self._accel(t_meas), gv, av)
        else:
            g = self.cfg.quaternion.gravity  # gravity-only model ([imu2020] eq. 19): f = R(q)ᵀ g
            ax = math.atan2(accel[0], accel[2]) if accel[2] > 0.1 * g else 0.0
            ay = math.atan2(accel[1], accel[2]) if accel[2] > 0.1 * g else 0.0
            lim = self.cfg.max_angle_rad / 2
            self.quat.reset((min(max(ax, -lim), lim), min(max(ay, -lim), lim)))
            self.quat.gyro = np.asarray(gyro, float)

    def _accel(self, t: float) -> np.ndarray:
        return np.array(self._accel_floats(t))

    def _accel_floats(self, t: float) -> tuple[float, float]:
        """(a_x, a_y) m/s², the suspension acceleration the filter is driven with at t."""
        return (0.0, 0.0) if self.cfg.accel_source == "none" else self.tracker.acceleration_floats(t)

    def _pendulum_step(self, stamp, t_meas, dt, accel, gyro, gv, av) -> Estimate:
        p = self.pend
        a = self._accel(t_meas)
        before = p.rejected
        # predict, update and the state at the stamp (across the output latency) in one call
        ang, rate, nis = p.step(min(dt, 1.0), a, (gyro[1], gyro[0]), (accel[0], accel[1]), gv, av, stamp - t_meas)
        self.counts["rejected_outliers"] += p.rejected - before
        nis_sum = nis[0] + nis[1]
        self._nis(nis_sum)
        load = p.load_state()
        return self._estimate(stamp, ang, rate, p.hook_covariance(), p.effective_rope_length(),
                              p.natural_frequency(), load, nis_sum,
                              p.disturbance() if p.cfg.disturbance else None)

    def _quaternion_step(self, stamp, dt, accel, gyro, gv, av) -> Estimate:
        q = self.quat
        q.predict(min(dt, 1.0), np.array(gyro), gv)
        before = q.rejected
        nis = q.update(np.array(accel), av)
        self.counts["rejected_outliers"] += q.rejected - before
        self._nis(nis)
        ang, rate = q.sway()
        rope = self.tracker.rope(stamp)
        length = rope[0] if rope else self.cfg.pendulum.rope_length
        w = math.sqrt(self.cfg.quaternion.gravity / length)
        return self._estimate(stamp, ang, rate, q.covariance(), length, w, None, nis)

    def _nis(self, v: float) -> None:
        self.nis_sum += v
        self.nis_n += 1

    def _estimate(self, stamp, ang, rate, cov, length, w, load, nis, disturbance=None) -> Estimate:
        converging = stamp - (self.good_since or stamp) < self.cfg.converge_time_s
        return Estimate(stamp, ang, rate, cov, float(length), float(w), not converging,
                        "converging" if converging else "ok", load[0] if load else None,
                        load[1] if load else None, nis, disturbance)

    # ---- silence -----------------------------------------------------------------------------------------
    def check_timeout(self, now: float) -> Estimate | None:
        """At time ``now`` (s, same clock as the stamps): an invalid, open-loop estimate when the IMU has been
        silent longer than imu_timeout_s (the covariance grows with the prediction), else None."""
        if self.last_stamp is None or now - self.last_stamp <= self.cfg.imu_timeout_s:
            return None
        if self.last_out is not None and now <= self.last_out:  # estimates go out in stamp order
            return None
        if not self.timed_out:
            self.counts["timeouts"] += 1
        self.timed_out = True
        t_meas = now - self.cfg.latency_s
        self._apply_joints(t_meas)
        dt = t_meas - (self.t or t_meas)
        if self.pend is not None:
            a = self._accel(t_meas)
            self.pend.predict(min(dt, 1.0), a)
            ang, rate = self.pend.hook_state()
            cov, length, w = self.pend.hook_covariance(), self.pend.effective_rope_length(), \
                self.pend.natural_frequency()
        else:
            self.quat.predict(min(dt, 1.0), self.quat.gyro)
            ang, rate = self.quat.sway()
            cov, length, w = self.quat.covariance(), self.cfg.pendulum.rope_length, 0.0
            cov = cov + np.eye(4) * (now - self.last_stamp)  # no rate information without the gyro
        self.t = t_meas
        if not (np.all(np.isfinite(ang)) and np.all(np.isfinite(rate))):
            ang, rate = np.zeros(2), np.zeros(2)
        est = Estimate(now, ang, rate, cov, float(length), float(w), False,
                       f"no imu for {now - self.last_stamp:.2f} s")
        self.last_out = now
        return est

    def mean_nis(self) -> float:
        return self.nis_sum / self.nis_n if self.nis_n else 0.0

    def reset_stats(self) -> None:
        self.nis_sum, self.nis_n = 0.0, 0

