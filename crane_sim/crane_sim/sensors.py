"""Sensor models: the hook IMU (accelerometer + gyro) and the joint encoders.

Hook IMU ([imu2020]: IMU on the hook; its note says the accelerometer sees the full specific force, not gravity alone).
From the plant's :class:`crane_sim.kinematics.HookKinematics` of the hook point, the IMU at ``offset`` r (hook
frame, m) measures

    specific force  f = Rᵀ (a_p + α×(R r) + ω×(ω×(R r)) − g_world),   g_world = (0, 0, −g)   (REP-145: +g on z at rest)
    angular rate    w = Rᵀ ω

(``a_p`` contains the trolley/bridge acceleration, the tangential l θ'' and the centripetal l θ'² terms of the hook
point; the two cross products are the lever-arm terms of the mount offset). The error model per axis is the
standard one used by IMU datasheets (IEEE Std 952 terms):

    y_k = sat( x(t_k − d/f_s) + b_k + n_k ),   n_k ~ N(0, σ_w²),  σ_w = ND · sqrt(f_s / 2)
    b_{k+1} = b_k + K · sqrt(1/f_s) · N(0, 1)

ND is the datasheet's one-sided noise density (unit/√Hz; its two-sided ARW/VRW equivalent is ND/√2, which is why
ADIS16470's 0.008 °/s/√Hz matches its 0.34 °/√hr ARW), f_s the sample rate, d the latency in samples, sat a clip at
the full-scale range. The datasheets give the in-run bias *instability* B (the Allan-deviation minimum), not a
random-walk coefficient; [reconstructed] we use a random walk whose Allan deviation K·sqrt(τ/3) reaches B at
τ_B = ``bias_correlation_time`` (default 1000 s): K = B · sqrt(3/τ_B).

Encoders: position counts ``floor(q / resolution)`` (an incremental encoder counts edges), reported as count ×
resolution; velocity is the backward difference of the reported positions over the read interval (what a drive's
speed estimate from the same encoder gives).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Sequence

import numpy as np
# the datasheet table lives with the cranes (data): estimator and controller use it without the simulator
from crane_description.sensors import ADIS16470, BMI088, IMU_CLASSES, ImuSpec, imu_spec  # noqa: F401

from .kinematics import HookKinematics



def ideal_imu(kin: HookKinematics, offset_hook: Sequence[float], gravity: float) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free (specific force m/s², angular rate rad/s) in the hook frame at ``offset_hook`` (m, hook frame)."""
    _, _, acc = kin.point_kinematics(np.asarray(offset_hook, dtype=float))
    f_world = acc + np.array([0.0, 0.0, gravity])
    return kin.R_world_hook.T @ f_world, kin.angular_velocity_hook()


@dataclass(frozen=True)
class ImuSample:
    """One IMU output. ``stamp`` is when it is output (s); ``measured_at`` the physical instant it describes
    (stamp − latency). ``accel``: specific force (m/s²), ``gyro``: angular rate (rad/s), hook-IMU frame."""

    stamp: float
    measured_at: float
    accel: np.ndarray
    gyro: np.ndarray


class HookImu:
    """Sampled, noisy, saturating, delayed hook IMU (see module docstring for the model).

    Call :meth:`update` every physics step with the current time and hook kinematics; it returns an
    :class:`ImuSample` when a sample is due (every 1/rate s, first at t = 0) and ``None`` otherwise. Faults from
    :mod:`crane_sim.faults` (``apply(t, sample) -> sample | None``) are applied to each output in order.
    """

    def __init__(self, spec: ImuSpec, offset: Sequence[float] = (0.0, 0.0, 0.0), rate: float = 100.0,
                 gravity: float = 9.81, latency_samples: int = 1, seed: int | None = 0, noise: bool = True,
                 faults: Sequence = ()) -> None:
        if not rate > 0.0:
            raise ValueError(f"rate must be > 0 Hz, got {rate}")
        if int(latency_samples) != latency_samples or latency_samples < 0:
            raise ValueError(f"latency_samples must be an integer >= 0, got {latency_samples}")
        if not gravity > 0.0:
            raise ValueError(f"gravity must be > 0 m/s², got {gravity}")
        off = np.asarray(offset, dtype=float)
        if off.shape != (3,) or not np.all(np.isfinite(off)):
            raise ValueError(f"offset must be 3 finite numbers (m), got {offset}")
        self.spec, self.offset, self.rate, self.gravity = spec, off, float(rate), float(gravity)
        self.latency_samples, self.noise, self.faults = int(latency_samples), bool(noise), tuple(faults)
        self._rng = np.random.default_rng(seed)
        self._gb = [0.0, 0.0, 0.0]  # gyro_bias / accel_bias as floats
        self._ab = [0.0, 0.0, 0.0]
        self._buffer: deque[tuple[float, np.ndarray, np.ndarray]] = deque()
        self._k = 0  # index of the next sample
        # the noise draws in blocks: the same stream as four standard_normal(3) per sample (accel noise, gyro
        # noise, accel bias step, gyro bias step), taken in that order
        self._normals: list[float] = []
        self._next_normal = 0
        if noise:
            s, half_fs, sq = spec, math.sqrt(self.rate / 2.0), math.sqrt(1.0 / self.rate)
            self._scales = (s.accel_noise_density * half_fs, s.gyro_noise_density * half_fs,
                            s.accel_bias_random_walk * sq, s.gyro_bias_random_walk * sq)

    @property
    def gyro_bias(self) -> np.ndarray:
        """rad/s, current bias state (starts at 0: turn-on bias assumed calibrated)."""
        return np.array(self._gb)

    @gyro_bias.setter
    def gyro_bias(self, value) -> None:
        self._gb = [float(v) for v in value]

    @property
    def accel_bias(self) -> np.ndarray:
        """m/s², current bias state."""
        return np.array(self._ab)

    @accel_bias.setter
    def accel_bias(self, value) -> None:
        self._ab = [float(v) for v in value]

    @property
    def period(self) -> float:
        """s between samples."""
        return 1.0 / self.rate

    @property
    def latency(self) -> float:
        """s: output delay."""
        return self.latency_samples / self.rate

    def next_sample_time(self) -> float:
        return self._k / self.rate

    def _measure(self, kin: HookKinematics) -> tuple[np.ndarray, np.ndarray]:
        """The error model in its numpy form (one noise draw per use): the reference :meth:`update`'s float
        form (:meth:`_measure_ideal`) is tested against (crane_sim/test/test_sim_fastpath.py)."""
        f, w = ideal_imu(kin, self.offset, self.gravity)
        if self.noise:
            s = self.spec
            half_fs = math.sqrt(self.rate / 2.0)
            f = f + self.accel_bias + s.accel_noise_density * half_fs * self._rng.standard_normal(3)
            w = w + self.gyro_bias + s.gyro_noise_density * half_fs * self._rng.standard_normal(3)
            sq = math.sqrt(self.period)
            self.accel_bias = self.accel_bias + s.accel_bias_random_walk * sq * self._rng.standard_normal(3)
            self.gyro_bias = self.gyro_bias + s.gyro_bias_random_walk * sq * self._rng.standard_normal(3)
        return (np.clip(f, -self.spec.accel_range, self.spec.accel_range),
                np.clip(w, -self.spec.gyro_range, self.spec.gyro_range))

    def _measure_ideal(self, f: list, w: list) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_measure` from the ideal reading (f, w as floats), on plain floats: the same operations written
        out per axis, the clip as comparisons (``min(max(v, -r), r)``, NaN kept), the normals drawn 3072 at a
        time (the same stream)."""
        ra, rg = self.spec.accel_range, self.spec.gyro_range
        f0, f1, f2 = f
        w0, w1, w2 = w
        if self.noise:
            i = self._next_normal
            if i + 12 > len(self._normals):
                self._normals, i = self._rng.standard_normal(12 * 256).tolist(), 0
            self._next_normal = i + 12
            n0, n1, n2, n3, n4, n5, n6, n7, n8, n9, n10, n11 = self._normals[i:i + 12]
            sa, sg, sba, sbg = self._scales
            a0, a1, a2 = self._ab
            g0, g1, g2 = self._gb
            f0, f1, f2 = (f0 + a0) + sa * n0, (f1 + a1) + sa * n1, (f2 + a2) + sa * n2
            w0, w1, w2 = (w0 + g0) + sg * n3, (w1 + g1) + sg * n4, (w2 + g2) + sg * n5
            self._ab = [a0 + sba * n6, a1 + sba * n7, a2 + sba * n8]
            self._gb = [g0 + sbg * n9, g1 + sbg * n10, g2 + sbg * n11]
        return (np.array((-ra if f0 < -ra else ra if f0 > ra else f0, -ra if f1 < -ra else ra if f1 > ra else f1,
                          -ra if f2 < -ra else ra if f2 > ra else f2)),
                np.array((-rg if w0 < -rg else rg if w0 > rg else w0, -rg if w1 < -rg else rg if w1 > rg else w1,
                          -rg if w2 < -rg else rg if w2 > rg else w2)))

    def update(self, t: float, kin: HookKinematics) -> ImuSample | None:
        """Sample if one is due at time ``t`` (s); returns the (delayed, faulted) output or ``None``."""
        if t + 1e-9 < self.next_sample_time():
            return None
        f, w = ideal_imu(kin, self.offset, self.gravity)
        return self.update_ideal(t, f.tolist(), w.tolist())

    def update_ideal(self, t: float, f: list, w: list) -> ImuSample | None:
        """:meth:`update` from the noise-free reading at ``t`` (specific force f, rate w: lists of 3 floats,
        hook frame at the mount) — e.g. the compiled plant's, which computes it with the physics."""
        t_k = self._k / self.rate  # next_sample_time()
        if t + 1e-9 < t_k:
            return None
        self._k += 1
        f, w = self._measure_ideal(f, w)
        buffer = self._buffer
        buffer.append((t_k, f, w))
        if len(buffer) <= self.latency_samples:
            return None  # the first outputs are still in the pipeline
        t_meas, f_out, w_out = buffer.popleft()
        sample: ImuSample | None = ImuSample(stamp=t_k, measured_at=t_meas, accel=f_out, gyro=w_out)
        for fault in self.faults:
            if sample is None:
                break
            sample = fault.apply(t_k, sample)
        return sample

    def covariances(self) -> tuple[float, float]:
        """Per-axis white-noise variances ((m/s²)², (rad/s)²) for sensor_msgs/Imu covariance fields."""
        half_fs = self.rate / 2.0
        return self.spec.accel_noise_density**2 * half_fs, self.spec.gyro_noise_density**2 * half_fs


@dataclass(frozen=True)
class EncoderReading:
    position: float  #: m, quantized
    velocity: float  #: m/s, backward difference of quantized positions


class Encoder:
    """Joint encoder with ``resolution`` (m per count). ``faults`` act on the reading (e.g. a frozen encoder)."""

    def __init__(self, resolution: float, faults: Sequence = ()) -> None:
        if not resolution > 0.0:
            raise ValueError(f"resolution must be > 0 m/count, got {resolution}")
        self.resolution, self.faults = float(resolution), tuple(faults)
        self._last: tuple[float, float] | None = None

    def quantize(self, position: float) -> float:
        """m: floor(q / resolution) × resolution."""
        return math.floor(position / self.resolution + 1e-9) * self.resolution

    def read(self, t: float, position: float) -> EncoderReading:
        pos = self.quantize(position)
        last, velocity = self._last, 0.0
        if self.faults:
            reading = EncoderReading(pos, 0.0)
            for fault in self.faults:
                reading = fault.apply(t, reading)
            pos, velocity = reading.position, reading.velocity
        if last is not None and t > last[0]:
            velocity = (pos - last[1]) / (t - last[0])
        self._last = (t, pos)
        return EncoderReading(pos, velocity)
