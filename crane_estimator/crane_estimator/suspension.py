"""Suspension-point motion from the joint encoders: position, velocity and acceleration of each axis.

The pendulum EKF needs the trolley/bridge acceleration and the rope length and rate. The commanded acceleration
is not the true one with the simulator's velocity drives (first-order lag, acceleration limit, N:1 speed
quantizer) or with force drives, and a reference says even less; the encoders measure what the suspension point
actually did. Each axis runs a constant-acceleration Kalman filter (state [q, q', q''], white jerk of spectral
density ``jerk_psd``) on the encoder positions, whose quantization error is uniform: variance res²/12.
The acceleration estimate lags the truth by roughly its bandwidth; ``jerk_psd`` trades that lag against noise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TrackerConfig:
    encoder_resolution: float = 1e-4  #: m per count
    jerk_psd: float = 50.0  #: (m/s³)²/Hz, white-jerk spectral density
    max_gap_s: float = 0.5  #: s, a longer gap between readings restarts the axis at rest


class AxisTracker:
    """Constant-acceleration KF of one axis on encoder positions (3 states; the state and covariance held as
    plain floats: the step is a handful of scalar products, which numpy's per-call cost makes ~10x slower)."""

    #: False: the numpy form of the same step (the reference the float step is tested against,
    #: crane_estimator/test/test_estimator_fastpath.py; they differ by the matrix products' summation order)
    floats = True

    def __init__(self, cfg: TrackerConfig = TrackerConfig()) -> None:
        self.cfg = cfg
        self.t: float | None = None
        self._x = [0.0, 0.0, 0.0]
        self._P = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]  # row-major 3x3
        self._xf = (0.0, 0.0, 0.0)  # x as floats after the last reading (state_at runs per IMU sample)
        self._fq: dict[float, tuple] = {}

    @property
    def x(self) -> np.ndarray:
        """[q, q', q''] after the last reading."""
        return np.array(self._x)

    @property
    def P(self) -> np.ndarray:
        """3x3 covariance of :attr:`x`."""
        return np.array(self._P).reshape(3, 3)

    def _transition(self, dt: float) -> tuple:
        """(F, Q) of a step of dt as numpy arrays and Q as a row-major tuple; one per distinct dt (the readings
        come at a fixed period)."""
        FQ = self._fq.get(dt)
        if FQ is None:
            F = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
            q = self.cfg.jerk_psd
            Q = q * np.array([[dt**5 / 20, dt**4 / 8, dt**3 / 6], [dt**4 / 8, dt**3 / 3, dt**2 / 2],
                              [dt**3 / 6, dt**2 / 2, dt]])
            if len(self._fq) > 32:
                self._fq.clear()
            FQ = self._fq[dt] = (F, Q, tuple(Q.reshape(-1).tolist()))
        return FQ

    def _predict(self, dt: float) -> None:
        F, Q, q = self._transition(dt)
        if not self.floats:
            x, P = np.array(self._x), np.array(self._P).reshape(3, 3)
            self._x, self._P = (F @ x).tolist(), (F @ P @ F.T + Q).reshape(-1).tolist()
            return
        h = 0.5 * dt * dt  # F = [[1, dt, h], [0, 1, dt], [0, 0, 1]]
        x0, x1, x2 = self._x
        self._x = [x0 + dt * x1 + h * x2, x1 + dt * x2, x2]
        p00, p01, p02, p10, p11, p12, p20, p21, p22 = self._P
        m00, m01, m02 = p00 + dt * p10 + h * p20, p01 + dt * p11 + h * p21, p02 + dt * p12 + h * p22  # F P
        m10, m11, m12 = p10 + dt * p20, p11 + dt * p21, p12 + dt * p22
        self._P = [m00 + dt * m01 + h * m02 + q[0], m01 + dt * m02 + q[1], m02 + q[2],  # (F P) Fᵀ + Q
                   m10 + dt * m11 + h * m12 + q[3], m11 + dt * m12 + q[4], m12 + q[5],
                   p20 + dt * p21 + h * p22 + q[6], p21 + dt * p22 + q[7], p22 + q[8]]

    def update(self, t: float, position: float) -> None:
        """Encoder position ``position`` (m) read at time ``t`` (s)."""
        if not (math.isfinite(t) and math.isfinite(position)):
            return
        if self.t is None or t - self.t > self.cfg.max_gap_s or t < self.t:
            self.t, self._x = t, [float(position), 0.0, 0.0]
            self._P = [self.cfg.encoder_resolution**2, 0.0, 0.0, 0.0, 1e-2, 0.0, 0.0, 0.0, 1e-2]
            self._xf = tuple(self._x)
            return
        dt = t - self.t
        if dt > 0:
            self._predict(dt)
        r = self.cfg.encoder_resolution**2 / 12.0
        p00, p01, p02, p10, p11, p12, p20, p21, p22 = self._P
        S = p00 + r
        k0, k1, k2 = p00 / S, p10 / S, p20 / S
        x0, x1, x2 = self._x
        y = position - x0
        self._x = [x0 + k0 * y, x1 + k1 * y, x2 + k2 * y]
        self._P = [p00 - k0 * p00, p01 - k0 * p01, p02 - k0 * p02, p10 - k1 * p00, p11 - k1 * p01, p12 - k1 * p02,
                   p20 - k2 * p00, p21 - k2 * p01, p22 - k2 * p02]
        self.t = t
        self._xf = tuple(self._x)

    def state_at(self, t: float) -> tuple[float, float, float]:
        """(q, q', q'') extrapolated to ``t`` (constant acceleration; at most max_gap_s ahead)."""
        if self.t is None:
            return 0.0, 0.0, 0.0
        dt = min(max(t - self.t, 0.0), self.cfg.max_gap_s)
        q, v, a = self._xf
        return q + v * dt + 0.5 * a * dt * dt, v + a * dt, a

    @property
    def ready(self) -> bool:
        return self.t is not None


class SuspensionTracker:
    """Trackers for trolley (x), bridge (y) and hoist (rope length) by joint name."""

    AXES = ("trolley", "bridge", "hoist")

    def __init__(self, cfg: TrackerConfig = TrackerConfig()) -> None:
        self.axes = {a: AxisTracker(cfg) for a in self.AXES}
        self.last_stamp: float | None = None

    def update(self, t: float, names, positions) -> int:
        """One joint_states reading; returns how many known axes it carried."""
        used = 0
        for name, pos in zip(names, positions):
            if name in self.axes:
                self.axes[name].update(t, float(pos))
                used += 1
        if used:
            self.last_stamp = t
        return used

    def acceleration(self, t: float) -> np.ndarray:
        """(a_x, a_y) suspension-point acceleration (m/s²) at t."""
        return np.array(self.acceleration_floats(t))

    def acceleration_floats(self, t: float) -> tuple[float, float]:
        """:meth:`acceleration` as two floats."""
        return self.axes["trolley"].state_at(t)[2], self.axes["bridge"].state_at(t)[2]

    def rope(self, t: float) -> tuple[float, float] | None:
        """(rope length m, rate m/s) from the hoist joint, None without one."""
        h = self.axes["hoist"]
        if not h.ready:
            return None
        q, v, _ = h.state_at(t)
        return q, v
