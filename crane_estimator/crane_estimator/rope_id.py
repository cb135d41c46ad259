"""Rope length from the hook IMU and the trolley encoder, for a crane whose rope no joint measures (ROS-free).

A single pendulum's hook IMU, mounted ``h`` above the hook point on the rope line, measures in the swing plane the
tangential specific force (the measurement model of :mod:`crane_estimator.pendulum`)

    f_t = a cos θ + (l − h) θ'' + g sin θ,

a kinematic identity of the rigid rope: it holds whatever force acts on the load (a gust shows in f_t, not as a
model error), so the rope identified from it is not biased by wind or a push — unlike an identification on the
pendulum's equation of motion (θ'' = −(g θ + a)/l + u/l with an unknown u) or the EKF's own estimate, which is
built on the rope it was told (both tried in issue 17: through the EKF 1.34–1.38 m for 1.44 m; 1.24–1.36 m for
1.2 m under the gust). Small angles, integrated once over a window from t0 (θ' = r − b from the gyro rate r
with a constant bias b, θ = θ0 + ∫θ'):

    (l − h) r(t) + k0 + k1 τ + k2 τ² = ∫f_t − g ∫∫r − (v(t) − v(t0)),      τ = t − t0,

linear least squares in (l − h, k0, k1, k2) (k0 takes the initial rate and the bias, k1 g θ0 and an
accelerometer bias, k2 the bias drift of the double integral); v is the trolley speed (encoder). Every column is
smoothed by the same moving average (``smooth_s``) first: the relation is linear, so it holds for the smoothed
columns, and the gyro noise in the regressor r (errors in variables: an estimate biased low by 1/(1 + σ²/r²),
14 % at a microspeed press's 0.006 rad/s RMS on a BMI088) drops by √n.

A window's estimate is taken only when its standard error (from the fit residual, the smoothing's correlation
counted) is within ``max_rel_std`` of it and it lies in the crane's rope range; the identified rope is the
inverse-variance mean of the last ``memory`` windows taken. A window without a swing (the crane at rest, a
sway-free shaped move) has a large standard error and is not taken, so the rope is what the last excited
windows said.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from crane_description.physics import pendulum_period


WINDOW_PERIODS = 0.9  #: :meth:`RopeIdConfig.for_crane`: the window in pendulum periods of the description's rope
SMOOTH_PERIODS = 0.05  #: :meth:`RopeIdConfig.for_crane`: the moving average in periods (its gain at ω: 0.996)


def identifiable(crane) -> bool:
    """A single pendulum (no hook block) whose rope no hoist joint measures: where the identification is used."""
    return crane.hook is None and crane.hoist is None


def refusal(crane, method: str = "pendulum", adaptive: bool = False) -> str:
    """Why the rope of ``crane`` cannot be identified with this estimator, '' when it can — the one rule that
    estimator_node (``identify_rope``), crane_testing's ``RopeIdSway``, a sweep point and a sweep spec apply, each
    prefixing its own parameter name: the pendulum EKF without the adaptive rope, on :func:`identifiable` cranes."""
    why = ([f"estimator {method!r}"] if method != "pendulum" else []) + (["adaptive on"] if adaptive else []) + \
        (["a hook block"] if crane.hook is not None else []) + (["a hoist joint"] if crane.hoist is not None else [])
    if not why:
        return ""
    return (f"needs the pendulum estimator (adaptive off) and a single-pendulum crane whose rope no hoist joint "
            f"measures (crane {crane.name!r}: {', '.join(why)})")


@dataclass(frozen=True)
class RopeIdConfig:
    window_s: float = 2.0  #: s, length of one window's fit
    every_s: float = 0.25  #: s, a window ends every this often
    smooth_s: float = 0.1  #: s, moving average applied to every column of the fit
    max_rel_std: float = 0.03  #: a window's estimate is taken when its standard error is ≤ this fraction of it
    memory: int = 8  #: the identified rope is the inverse-variance mean of the last this many windows taken
    gravity: float = 9.81
    imu_height: float = 0.0  #: m, IMU above the hook point along the rope
    min_length: float = 0.0  #: m, the crane's rope range: estimates outside it are not taken
    max_length: float = math.inf

    @classmethod
    def for_crane(cls, crane, **changes) -> RopeIdConfig:
        """From a crane description: gravity, IMU height, rope range; the window ``WINDOW_PERIODS`` of the
        pendulum period at the description's rope (a window shorter than a period has too little of the swing
        to separate the rope from the bias terms: ornl_overhead, T = 6.3 s, with a 2 s window took none)."""
        period = pendulum_period(crane.rope.length, crane.gravity)
        base = dict(window_s=WINDOW_PERIODS * period, smooth_s=SMOOTH_PERIODS * period, gravity=crane.gravity,
                    imu_height=crane.imu.offset[2],
                    min_length=crane.rope.min_length, max_length=crane.rope.max_length)
        return cls(**{**base, **changes})

    def check(self) -> None:
        for k in ("window_s", "every_s", "smooth_s", "max_rel_std", "gravity"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"rope_id.{k}: must be a finite number > 0, got {v!r}")
        if self.memory < 1:
            raise ValueError(f"rope_id.memory: must be >= 1, got {self.memory!r}")


class RopeIdentifier:
    """Feed :meth:`sample` per IMU sample of one swing plane; :attr:`rope` is the identified length (None until
    a window has been taken), :attr:`std` its standard error."""

    def __init__(self, cfg: RopeIdConfig) -> None:
        cfg.check()
        self.cfg = cfg
        self._rows: deque = deque()  #: (t, r, ∫f, ∫∫r, v)
        self._t_prev: float | None = None
        self._F = self._R = self._RR = 0.0
        self._r_prev = self._f_prev = 0.0
        self._next_fit: float | None = None
        self._taken: deque = deque(maxlen=cfg.memory)
        self.rope: float | None = None
        self.std: float | None = None
        self.windows = 0  #: windows fitted
        self.taken = 0  #: windows taken

    def for_model(self, told: float) -> float:
        """The rope a model should use: the identified one when it differs from the ``told`` (the description's)
        by more than ``max_rel_std`` (the error a window may have when it is taken), else ``told`` — a rope
        within the identification's own uncertainty is no evidence against the description (with the gust on
        hoang_lab the windows said 1.18–1.21 m of 1.2 m; the EKF and the shaper moved to those added up to
        0.004° to the gust's residual)."""
        if self.rope is None or abs(self.rope / told - 1.0) <= self.cfg.max_rel_std:
            return told
        return self.rope

    def imu(self, t: float, accel, gyro, speed: float) -> float | None:
        """One hook IMU sample in the hook frame (REP-145 specific force, gyro; the trolley's x–z plane: θ' is
        −gyro y, the tangential specific force accel x — :mod:`crane_estimator.pendulum`'s convention) and the
        trolley speed (m/s) at its measurement time t."""
        return self.sample(t, -float(gyro[1]), float(accel[0]), speed)

    def sample(self, t: float, rate: float, tangential: float, speed: float) -> float | None:
        """One IMU sample: t (s), the gyro rate about the plane's normal as θ' (rad/s), the tangential specific
        force (m/s²) and the trolley speed at t (m/s). Returns the identified rope when a window was taken."""
        if not all(math.isfinite(x) for x in (t, rate, tangential, speed)):
            return None
        if self._t_prev is not None:
            dt = t - self._t_prev
            if not dt > 0:
                return None
            if dt > 0.5:  # a silence: the integrals start again
                self._rows.clear()
            else:
                r_mid = 0.5 * (rate + self._r_prev)
                self._RR += dt * (self._R + 0.5 * dt * r_mid)
                self._R += dt * r_mid
                self._F += dt * 0.5 * (tangential + self._f_prev)
        self._t_prev, self._r_prev, self._f_prev = t, rate, tangential
        self._rows.append((t, rate, self._F, self._RR, speed))
        while self._rows and self._rows[0][0] < t - self.cfg.window_s - 1e-9:
            self._rows.popleft()
        if self._next_fit is None:
            self._next_fit = t + self.cfg.window_s
        if t + 1e-9 < self._next_fit:
            return None
        self._next_fit = t + self.cfg.every_s
        return self._fit()

    def _fit(self) -> float | None:
        c = self.cfg
        A = np.array(self._rows)
        if len(A) < 20 or A[-1, 0] - A[0, 0] < 0.9 * c.window_s:
            return None
        t, r, F, RR, v = A.T
        tau = (t - t[0]) / c.window_s  # scaled for the conditioning
        y = F - c.gravity * RR - (v - v[0])
        X = np.column_stack([r, np.ones_like(tau), tau, tau * tau])
        n = max(1, int(round(c.smooth_s / max(np.mean(np.diff(t)), 1e-6))))
        if n > 1:
            k = np.ones(n) / n
            X = np.column_stack([np.convolve(X[:, j], k, "valid") for j in range(X.shape[1])])
            y = np.convolve(y, k, "valid")
        self.windows += 1
        try:
            theta, *_ = np.linalg.lstsq(X, y, rcond=None)
            e = y - X @ theta
            dof = max(len(y) - X.shape[1], 1)
            cov = np.linalg.inv(X.T @ X) * (e @ e / dof) * n  # n: the smoothed residuals are n-correlated
        except np.linalg.LinAlgError:
            return None
        length, std = float(theta[0]) + c.imu_height, math.sqrt(max(float(cov[0, 0]), 0.0))
        if not (length > 0 and std <= c.max_rel_std * length and c.min_length <= length <= c.max_length):
            return None
        self.taken += 1
        self._taken.append((length, std))
        w = np.array([1.0 / s**2 for _, s in self._taken])
        ls = np.array([x for x, _ in self._taken])
        self.rope, self.std = float(w @ ls / w.sum()), float(1.0 / math.sqrt(w.sum()))
        return self.rope


class RopeFeed:
    """estimator_node's use of a :class:`RopeIdentifier` (ROS-free): each processed IMU sample, at its measurement
    time, with the trolley speed of the estimator's own encoder tracker; a taken window puts
    :meth:`RopeIdentifier.for_model` into the EKF. The estimate then carries that rope (``rope_length``,
    ``natural_frequency``), which controller_node's ``use_identified_rope`` gives to its law."""

    def __init__(self, crane) -> None:
        self.told = float(crane.rope.length)
        self.rid = RopeIdentifier(RopeIdConfig.for_crane(crane))
        self.applied: float | None = None  #: m, the rope last put into the EKF (None: the description's)

    def sample(self, est, stamp: float, accel, gyro) -> float | None:
        """After ``est.imu`` processed the sample stamped ``stamp``: the rope newly put into ``est`` (else None)."""
        t_meas = stamp - est.cfg.latency_s
        speed = est.tracker.axes["trolley"].state_at(t_meas)[1]
        if self.rid.imu(t_meas, accel, gyro, speed) is None:
            return None
        rope = self.rid.for_model(self.told)
        if self.applied is not None and abs(rope - self.applied) < 1e-9 or self.applied is None and rope == self.told:
            return None
        est.set_rope(rope)
        self.applied = rope
        return rope
