"""Model-based sway EKF: a pendulum per plane (x–z and y–z) driven by the suspension-point acceleration.

Both planes run as one batch of two small filters (numpy arrays with a leading plane axis of 2), so one predict
or update costs the same handful of numpy calls for both planes. filterpy's ``ExtendedKalmanFilter`` is not used
here: it handles one filter per object and allocates per call, which costs ~10x the 100 µs per-sample budget for
two planes; the equations below are the same textbook EKF (predict P = F P Fᵀ + Q, sequential scalar updates).
Per IMU sample :meth:`PendulumEKF.step` runs predict, update and the latency prediction in one call of a compiled
kernel (:mod:`crane_estimator.pendulum_c`, ~2 µs) when a C compiler is available; the numpy methods below are
the reference it is tested against and the path without a compiler.

Process model per plane (angle positive when the load is displaced toward +x resp. +y; suspension acceleration
``a`` of the trolley/bridge, rope length ``l`` and its rate from the hoist joint; ``u`` the horizontal external
force on the load per unit load mass, m/s², in that plane — wind, a gust, a bump):

- single pendulum (cranes without a hook block), [yusop2006] eq. 4.9 with hoisting and the external force:
  l θ'' + 2 l' θ' + (a − u) cos θ + g sin θ = 0, state [θ, θ', b_g] (+ κ when adaptive: l_eff = l / κ, so
  ω_n² = κ g / l; κ is a random walk that absorbs a rope-length error or a payload change) (+ u);
- double pendulum (hook block + load on a sling), [imu2020] eqs 10–13 with point masses (a1 = a2 = 1,
  J1 = J2 = 0) and the generalized forces of a horizontal force m2 u on the load (Q1 = m2 u l1 cos θ1,
  Q2 = m2 u l2 cos θ2), per plane:
  (m1+m2) l1 θ1'' + m2 l2 θ2'' cos(θ1−θ2) + m2 l2 θ2'² sin(θ1−θ2) + (m1+m2)(g sin θ1 + a cos θ1) = m2 u cos θ1,
  l2 θ2'' + l1 θ1'' cos(θ1−θ2) − l1 θ1'² sin(θ1−θ2) + g sin θ2 + a cos θ2 = u cos θ2,
  state [θ1, θ2, θ1', θ2', b_g] (+ u).

The disturbance u (``disturbance``, on by default) is a random walk, u' = w, E[w²] = q_u: wind and gusts
change over seconds, and a walk keeps a steady wind unbiased (a Gauss–Markov state would pull it to zero). q_u is
set from the force one must follow, not fitted to a run: a gust of ΔU = 5 % of g (0.4 N on hoang_lab's
0.85 kg is 4.8 %) rising within T = 0.5 s (the rise of a 1 s "1 − cos" gust) is a 1σ step of the walk,
√q_u = ΔU / √T = 0.7 m/s²/√s; the prior std (0.5 m/s², ~5 % of g) covers a steady wind at start-up. The
estimate is insensitive to the choice: 0.1 … 1.4 m/s²/√s give the same gust and benign errors to 0.0005°.

Measurement model of the hook IMU (mounted a height h above the hook point on the rope line; crane_sim's sensor
model): gyro about the plane's normal  y_g = s θ1' + b_g  (s = −1 in x–z: the hook frame turns about −y; +1 in
y–z), and the full tangential specific force
  f_t = a cos θ1 + (l1 − h) θ1'' + 2 l1' θ1' + g sin θ1        (suspension-point, tangential and gravity terms),
θ1'' from the process model (u included). For the single pendulum, with θ'' from the process model,
  f_t = (h/l)(a cos θ + g sin θ) + ((l − h)/l) u cos θ   (hoisting aside),
i.e. the rope carries no tangential force, so the accelerometer sees the external force per unit mass
directly (f_t → u cos θ for h ≪ l) and ∂f_t/∂u = (l − h) cos θ / l ≈ 1: this is why u is observable, and why
it is not confused with the suspension-acceleration input or a rope-length error (f_t sees those only with the
factor h/l). Without u a gust's F/m is read as an angle error ((h/l) g per rad): 0.6° RMS during a 0.4 N gust
on hoang_lab. For the double pendulum the hook IMU sees u only through the sling (∂θ1''/∂u ≈ 0 at small
angles: the force first accelerates the load), so u is estimated through the model's θ2 → θ1 coupling, more
slowly. A constant accelerometer bias b looks like a steady force (θ offset b/g, 0.001° for the assumed IMU
classes' 20 µg). The gravity-only model of [imu2020] eq. 19 (f_t = g sin θ) is biased on a swinging hook.
The radial (hook z) component g cos θ + (l − h) θ'² − a sin θ is not used: it is shared by the two per-plane
filters and its sensitivity to the angle vanishes at small angles (∂/∂θ = −g sin θ − a cos θ).

Reported sway under a steady force: θ is the rope angle from the vertical (the truth's definition, CraneState
sway), so a steady wind shows as its static deflection atan(u/g) about which the load swings; u is available as
:meth:`PendulumEKF.disturbance` for whoever wants the deflection separately.
"""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np

from . import pendulum_c

#: gyro sign per plane: x–z plane sees −θ' on the hook y axis, y–z plane +θ' on the hook x axis
GYRO_SIGN = np.array([-1.0, 1.0])


@dataclass(frozen=True)
class PendulumConfig:
    """Parameters of :class:`PendulumEKF` (SI)."""

    gravity: float = 9.81
    rope_length: float = 1.0  #: m, l1 nominal (replaced online by the hoist joint when the crane has one)
    imu_height: float = 0.0  #: m, IMU above the hook point along the rope (crane imu.offset z)
    double: bool = False  #: hook block + load (double pendulum)
    hook_mass: float = 0.0  #: kg, m1 (double only)
    load_mass: float = 1.0  #: kg, m2 (double only)
    sling_length: float = 0.5  #: m, l2 (double only)
    adaptive: bool = False  #: estimate κ = l_nominal / l_eff (single pendulum only)
    disturbance: bool = True  #: estimate the horizontal external force per unit load mass u (m/s²) per plane
    gyro_noise: float = 1e-3  #: rad/s, std per sample
    accel_noise: float = 1e-2  #: m/s², std per sample
    accel_input_noise: float = 0.05  #: m/s², std of the suspension-acceleration input error (process noise)
    model_noise: float = 1e-3  #: rad/s²/√Hz, unmodelled angular acceleration
    gyro_bias_walk: float = 1e-5  #: rad/s/√s
    kappa_walk: float = 2e-3  #: 1/√s, random walk of κ
    disturbance_walk: float = 0.7  #: m/s²/√s, random walk of u: a gust of 0.05 g rising within 0.5 s
    initial_angle_std: float = 0.05  #: rad
    initial_rate_std: float = 0.05  #: rad/s
    initial_bias_std: float = 5e-4  #: rad/s, residual turn-on bias of a calibrated MEMS gyro [assumed]
    initial_kappa_std: float = 0.3  #: 1
    initial_disturbance_std: float = 0.5  #: m/s², prior std of u (~5 % of g: a strong wind on a light load)
    gate: float = 20.0  #: Mahalanobis gate (sigmas) of each scalar innovation; 0 = off
    gate_recovery: int = 3  #: after this many consecutive rejections of one measurement, accept it (model off)


def hook_covariance(ax: float, bx: float, cx: float, ay: float, by: float, cy: float) -> np.ndarray:
    """The 4x4 covariance of [sway_x, sway_y, sway_x_rate, sway_y_rate] from each plane's angle variance a,
    rate variance b and angle–rate covariance c (the planes are independent)."""
    return np.array((ax, 0.0, cx, 0.0, 0.0, ay, 0.0, cy, cx, 0.0, bx, 0.0, 0.0, cy, 0.0, by)).reshape(4, 4)


class PendulumEKF:
    """EKF over both sway planes. Call :meth:`predict` then :meth:`update` per IMU sample."""

    #: the backend when none is given: "auto" (the compiled step when a C compiler is available) or "numpy"
    default_backend = "auto"

    def __init__(self, cfg: PendulumConfig, backend: str | None = None) -> None:
        """``backend``: "auto" (the compiled step when a C compiler is available), "numpy" (the reference);
        None: :attr:`default_backend`."""
        backend = self.default_backend if backend is None else backend
        if cfg.double and cfg.adaptive:
            raise ValueError("adaptive: only for the single pendulum model")
        if backend not in ("auto", "numpy"):
            raise ValueError(f"backend: must be 'auto' or 'numpy', got {backend!r}")
        self.cfg = cfg
        base = 5 if cfg.double else (4 if cfg.adaptive else 3)
        self.i_bias = 4 if cfg.double else 2
        self.i_dist = base if cfg.disturbance else -1  #: index of u, -1 without the disturbance state
        self.n = base + (1 if cfg.disturbance else 0)
        self.rope_length = cfg.rope_length
        self.rope_rate = 0.0
        self._q_cache: dict = {}
        self._q_ptr: dict = {}
        # the state lives in fixed buffers (``x``, ``P`` copy into them) that the compiled step updates in place
        self._x = np.zeros((2, self.n))
        self._P = np.zeros((2, self.n, self.n))
        self._streak = np.zeros((2, 2), dtype=np.intc)  # consecutive rejections per (measurement, plane)
        self._lib = pendulum_c.library() if backend == "auto" and self.n <= pendulum_c.NX else None
        if self._lib is not None:
            i_rate = 2 if cfg.double else 1
            self._icfg = np.array([self.n, cfg.double, cfg.adaptive, cfg.disturbance, max(self.i_dist, 0),
                                   self.i_bias, i_rate, cfg.gate_recovery], dtype=np.intc)
            self._dcfg = np.array([cfg.gravity, cfg.imu_height, cfg.hook_mass, cfg.load_mass, cfg.sling_length,
                                   cfg.gate**2])
            self._io = (ctypes.c_double * pendulum_c.IO_SIZE)()
            self._ptrs = (self._icfg.ctypes.data, self._dcfg.ctypes.data, self._x.ctypes.data,
                          self._P.ctypes.data)
            self._io_ptr, self._streak_ptr = ctypes.addressof(self._io), self._streak.ctypes.data
        self._eye = np.eye(self.n)
        self._h_gyro = np.zeros((2, self.n))  #: gyro measurement Jacobian: s θ1' + b_g (constant)
        self._h_gyro[:, 2 if cfg.double else 1] = GYRO_SIGN
        self._h_gyro[:, self.i_bias] = 1.0
        self._modes_cache: tuple[float, float] = (math.nan, math.nan)
        self.reset()

    @property
    def compiled(self) -> bool:
        """True when :meth:`step` runs the compiled kernel."""
        return self._lib is not None

    @property
    def x(self) -> np.ndarray:
        """State per plane (2, n); assigning copies into the filter's buffer."""
        return self._x

    @x.setter
    def x(self, value) -> None:
        self._x[...] = value

    @property
    def P(self) -> np.ndarray:
        """Covariance per plane (2, n, n); assigning copies into the filter's buffer."""
        return self._P

    @P.setter
    def P(self, value) -> None:
        self._P[...] = value

    def reset(self, angle: tuple[float, float] = (0.0, 0.0)) -> None:
        c, n = self.cfg, self.n
        self.x = 0.0
        self.x[:, 0] = angle
        if c.double:
            self.x[:, 1] = angle
        if c.adaptive:
            self.x[:, 3] = 1.0
        d = np.zeros(n)
        if c.double:
            d[:5] = (c.initial_angle_std, c.initial_angle_std, c.initial_rate_std, c.initial_rate_std,
                    c.initial_bias_std)
        else:
            d[:3] = (c.initial_angle_std, c.initial_rate_std, c.initial_bias_std)
            if c.adaptive:
                d[3] = c.initial_kappa_std
        if c.disturbance:
            d[self.i_dist] = c.initial_disturbance_std
        self.P = np.broadcast_to(np.diag(d**2), (2, n, n))
        self.last_nis = np.zeros(2)
        self.rejected = 0
        self._streak[...] = 0

    def reinitialise(self, gyro_plane: np.ndarray, accel_tangential: np.ndarray, a: np.ndarray,
                     gyro_var: float, accel_var: float, max_angle: float = 0.5) -> None:
        """Restart from one sample (after an IMU silence or a divergence): the rate from the gyro (minus the
        bias estimate, which is kept, as are κ and the external force u), the angle by solving the tangential measurement model f_t(θ) = f for θ
        (two Newton steps; for the single pendulum f_t = (h/l)(g sin θ + a cos θ + 2 l' θ')), the covariance
        back to the prior (angle variance at least what the accelerometer noise maps to)."""
        c, ib = self.cfg, self.i_bias
        bias, bias_var = self.x[:, ib].copy(), self.P[:, ib, ib].copy()
        if not (np.all(np.isfinite(bias)) and np.all(np.isfinite(bias_var))):
            bias, bias_var = np.zeros(2), np.full(2, c.initial_bias_std**2)
        kappa = (self.x[:, 3].copy(), self.P[:, 3, 3].copy()) if c.adaptive else None
        iu = self.i_dist
        dist = (self.x[:, iu].copy(), self.P[:, iu, iu].copy()) if c.disturbance else None
        rejected = self.rejected
        self.reset()
        self.rejected = rejected
        if dist is not None and np.all(np.isfinite(dist[0])) and np.all(np.isfinite(dist[1])):
            self.x[:, iu], self.P[:, iu, iu] = dist  # the force is conditioned on (the angle solve below uses it)
        if kappa is not None and np.all(np.isfinite(kappa[0])) and np.all(kappa[0] > 0):
            self.x[:, 3], self.P[:, 3, 3] = kappa
        i_rate = 2 if c.double else 1
        self.x[:, ib] = bias
        self.x[:, i_rate] = GYRO_SIGN * (np.asarray(gyro_plane, float) - bias)
        if c.double:
            self.x[:, 3] = self.x[:, 2]
        f = np.asarray(accel_tangential, float)
        h0 = np.ones(2)
        for _ in range(2):
            zhat, H = self._tangential(a)
            h0 = H[:, 0] + (H[:, 1] if c.double else 0.0)  # hook and load angle moved together
            step = np.where(np.abs(h0) > 1e-9, (f - zhat) / np.where(np.abs(h0) > 1e-9, h0, 1.0), 0.0)
            ang = np.clip(self.x[:, 0] + step, -max_angle, max_angle)
            if not np.all(np.isfinite(ang)):
                ang = np.zeros(2)
            self.x[:, 0] = ang
            if c.double:
                self.x[:, 1] = ang
        var = np.maximum(c.initial_angle_std**2, accel_var / np.maximum(h0 * h0, 1e-12))
        self.P[:, 0, 0] = np.minimum(var, max_angle**2)
        if c.double:
            self.P[:, 1, 1] = self.P[:, 0, 0]
        self.P[:, i_rate, i_rate] = np.maximum(self.P[:, i_rate, i_rate], gyro_var + bias_var)
        self.P[:, ib, ib] = bias_var

    # ---- model (plain floats per plane: numpy's per-call overhead dominates on 2-element arrays) ----------
    def _accel_plane(self, xs: list, a: float) -> tuple[float, float]:
        """(θ1'', θ2'') of one plane; θ2'' = 0 for the single pendulum. The external force per unit load mass u
        enters like a suspension acceleration of the opposite sign (a − u), see the module docstring."""
        c, g, l = self.cfg, self.cfg.gravity, self.rope_length
        u = xs[self.i_dist] if c.disturbance else 0.0
        if not c.double:
            le = l / xs[3] if c.adaptive else l
            t = xs[0]
            return -(g * math.sin(t) + (a - u) * math.cos(t)) / le - 2.0 * self.rope_rate / l * xs[1], 0.0
        m1, m2, l2 = c.hook_mass, c.load_mass, c.sling_length
        t1, t2, w1, w2 = xs[0], xs[1], xs[2], xs[3]
        s12, c12 = math.sin(t1 - t2), math.cos(t1 - t2)
        r1 = -m2 * l2 * w2 * w2 * s12 - (m1 + m2) * (g * math.sin(t1) + a * math.cos(t1)) + m2 * u * math.cos(t1)
        r2 = l * w1 * w1 * s12 - g * math.sin(t2) - (a - u) * math.cos(t2)
        a11, a12, a21, a22 = (m1 + m2) * l, m2 * l2 * c12, l * c12, l2
        det = a11 * a22 - a12 * a21
        return (a22 * r1 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det

    def _accel(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        """θ1'' (single, shape (2,)) or (θ1'', θ2'') (double, shape (2, 2)) per plane."""
        out = [self._accel_plane(xs, ap) for xs, ap in zip(x.tolist(), np.asarray(a, float).tolist())]
        return np.array(out) if self.cfg.double else np.array([o[0] for o in out])

    def _jacobian_plane(self, xs: list, a: float) -> list:
        """Rows of A = ∂ẋ/∂x of one plane as a dense list (double: small-angle coupling of the mass matrix)."""
        c, g, l, n = self.cfg, self.cfg.gravity, self.rope_length, self.n
        A = [[0.0] * n for _ in range(n)]
        iu = self.i_dist
        u = xs[iu] if c.disturbance else 0.0
        if not c.double:
            k = xs[3] if c.adaptive else 1.0
            st, ct = math.sin(xs[0]), math.cos(xs[0])
            ae = a - u
            A[0][1] = 1.0
            A[1][0] = -k * (g * ct - ae * st) / l
            A[1][1] = -2.0 * self.rope_rate / l
            if c.adaptive:
                A[1][3] = -(g * st + ae * ct) / l
            if c.disturbance:
                A[1][iu] = k * ct / l
            return A
        m1, m2, l2 = c.hook_mass, c.load_mass, c.sling_length
        s1, c1, s2, c2 = math.sin(xs[0]), math.cos(xs[0]), math.sin(xs[1]), math.cos(xs[1])
        k1 = -(m1 + m2) * (g * c1 - a * s1) - m2 * u * s1
        k2 = -(g * c2 - (a - u) * s2)
        a11, a12, a21, a22 = (m1 + m2) * l, m2 * l2, l, l2
        det = a11 * a22 - a12 * a21
        A[0][2] = A[1][3] = 1.0
        A[2][0], A[2][1] = a22 * k1 / det, -a12 * k2 / det
        A[3][0], A[3][1] = -a21 * k1 / det, a11 * k2 / det
        if c.disturbance:  # ∂r1/∂u = m2 cos θ1, ∂r2/∂u = cos θ2
            A[2][iu] = (a22 * m2 * c1 - a12 * c2) / det
            A[3][iu] = (a11 * c2 - a21 * m2 * c1) / det
        return A

    def _jacobian(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Continuous-time A per plane, (2, n, n)."""
        return np.array([self._jacobian_plane(xs, ap) for xs, ap in zip(x.tolist(), np.asarray(a, float).tolist())])

    # ---- filter ------------------------------------------------------------------------------------------
    def _propagate_plane(self, xs: list, a: float, dt: float) -> list:
        """One plane's state after dt with a held (velocity-Verlet / Heun step)."""
        xs = list(xs)
        i = 2 if self.cfg.double else 1  # index of the first rate
        d0 = self._accel_plane(xs, a)
        x1 = list(xs)
        x1[0] = xs[0] + xs[i] * dt + 0.5 * d0[0] * dt * dt
        x1[i] = xs[i] + d0[0] * dt
        if self.cfg.double:
            x1[1] = xs[1] + xs[3] * dt + 0.5 * d0[1] * dt * dt
            x1[3] = xs[3] + d0[1] * dt
        d1 = self._accel_plane(x1, a)
        x1[i] = xs[i] + 0.5 * (d0[0] + d1[0]) * dt
        if self.cfg.double:
            x1[3] = xs[3] + 0.5 * (d0[1] + d1[1]) * dt
        return x1

    def propagate(self, x: np.ndarray, a: np.ndarray, dt: float) -> np.ndarray:
        """State after dt (s) with suspension acceleration a (2,) held."""
        return np.array([self._propagate_plane(xs, ap, dt) for xs, ap in zip(x.tolist(), np.asarray(a, float).tolist())])

    def predict(self, dt: float, a: np.ndarray) -> None:
        """Propagate state and covariance by dt (s) with suspension acceleration a = (a_x, a_y) (m/s²)."""
        if dt <= 0.0:
            return
        A = self._jacobian(self.x, a)
        F = self._eye + A * dt + (A @ A) * (0.5 * dt * dt)
        self.x = self.propagate(self.x, a, dt)
        P = F @ self.P @ F.transpose(0, 2, 1)
        self.P = 0.5 * (P + P.transpose(0, 2, 1)) + self._process_noise(dt)  # symmetric after the updates

    def _process_noise(self, dt: float) -> np.ndarray:
        """Q for a step of dt at the current rope length (cached: both change rarely)."""
        c, l = self.cfg, self.rope_length
        key = (round(dt * 1e9), l)
        Q = self._q_cache.get(key)
        if Q is not None:
            return Q
        if len(self._q_cache) > 64:
            self._q_cache.clear()
            self._q_ptr.clear()
        Q = np.zeros((2, self.n, self.n))
        qa = (c.accel_input_noise / l) ** 2 * dt * dt + c.model_noise**2 * dt  # θ'' noise -> rate variance
        if c.double:
            Q[:, 2, 2] = Q[:, 3, 3] = qa
            Q[:, 0, 0] = Q[:, 1, 1] = qa * dt * dt / 4.0
        else:
            Q[:, 1, 1] = qa
            Q[:, 0, 0] = qa * dt * dt / 4.0
            Q[:, 0, 1] = Q[:, 1, 0] = qa * dt / 2.0
            if c.adaptive:
                Q[:, 3, 3] = c.kappa_walk**2 * dt
        Q[:, self.i_bias, self.i_bias] = c.gyro_bias_walk**2 * dt
        if c.disturbance:
            Q[:, self.i_dist, self.i_dist] = c.disturbance_walk**2 * dt
        self._q_cache[key] = Q
        self._q_ptr[key] = Q.ctypes.data  # the compiled step reads plane 0's Q (the planes share it)
        return Q

    def step(self, dt: float, a: np.ndarray, gyro_plane, accel_tangential, gyro_var: float | None = None,
             accel_var: float | None = None, ahead: float = 0.0) -> tuple[np.ndarray, np.ndarray, tuple]:
        """One IMU sample: :meth:`predict` by dt, :meth:`update` with the gyro and tangential specific force,
        then the hook state ``ahead`` s later (the output latency; <= 0: now) without changing the filter.
        Returns (angle (2,), rate (2,), NIS per plane). One compiled call when available (same results as the
        numpy methods to the rounding level)."""
        if self._lib is None:
            self.predict(dt, a)
            nis = self.update(gyro_plane, accel_tangential, a, gyro_var, accel_var)
            ang, rate = self.hook_state(self.propagate(self.x, a, ahead) if ahead > 0 else None)
            return ang, rate, (float(nis[0]), float(nis[1]))
        c, io = self.cfg, self._io
        io[0] = dt
        io[1], io[2] = (a.tolist() if isinstance(a, np.ndarray) else (float(a[0]), float(a[1])))
        io[3], io[4] = gyro_plane[0], gyro_plane[1]
        if accel_tangential is None:
            io[7] = 0.0
        else:
            io[5], io[6], io[7] = accel_tangential[0], accel_tangential[1], 1.0
        io[8] = c.gyro_noise**2 if gyro_var is None else gyro_var
        io[9] = c.accel_noise**2 if accel_var is None else accel_var
        io[10], io[11], io[12] = ahead, self.rope_length, self.rope_rate
        qp = 0
        if dt > 0.0:
            qp = self._q_ptr.get((round(dt * 1e9), self.rope_length))
            if qp is None:
                self._process_noise(dt)
                qp = self._q_ptr[(round(dt * 1e9), self.rope_length)]
        self._lib.pendulum_step(*self._ptrs, qp, self._streak_ptr, self._io_ptr)
        self.rejected += int(io[15])
        nis = (io[13], io[14])
        self.last_nis = np.array(nis)
        return np.array((io[16], io[17])), np.array((io[18], io[19])), nis

    def _scalar_update(self, z: np.ndarray, zhat: np.ndarray, H: np.ndarray, r: float, use: np.ndarray,
                       kind: int = 0) -> np.ndarray:
        """Sequential scalar update on both planes; H (2, n). Returns the per-plane NIS (0 where not used).

        Gate: an innovation beyond ``gate`` sigmas is dropped as an outlier unless it is the
        ``gate_recovery``-th in a row (then the model, e.g. a lagging suspension acceleration, is what is off,
        and the measurement is taken)."""
        PH = (self.P @ H[:, :, None])[:, :, 0]
        S = np.add.reduce(PH * H, axis=1) + r
        y = np.asarray(z, float) - zhat
        gate2 = self.cfg.gate ** 2
        weights, gains, nis_out = [], [], []
        for p, (yp, sp) in enumerate(zip(y.tolist(), S.tolist())):  # gating logic on plain floats
            ok = bool(use[p]) and math.isfinite(yp)
            nis = yp * yp / sp if ok else 0.0
            if ok and gate2 > 0:
                streak = self._streak[kind]
                if nis > gate2:
                    streak[p] += 1
                    if streak[p] < self.cfg.gate_recovery:
                        ok = False
                        self.rejected += 1
                else:
                    streak[p] = 0
            weights.append(1.0 / sp if ok else 0.0)
            gains.append(yp / sp if ok else 0.0)  # K y = P Hᵀ y / S
            nis_out.append(nis if ok else 0.0)
        self.x = self.x + PH * np.array(gains)[:, None]
        self.P = self.P - (PH * np.array(weights)[:, None])[:, :, None] * PH[:, None, :]
        return np.array(nis_out)

    def update(self, gyro_plane: np.ndarray, accel_tangential: np.ndarray | None, a: np.ndarray,
               gyro_var: float | None = None, accel_var: float | None = None) -> np.ndarray:
        """Fuse the raw hook-frame gyro rates per plane (ω_y for x–z, ω_x for y–z; rad/s) and the tangential
        specific force (f_x, f_y) (m/s²; None = gyro only). Returns the NIS per plane (gyro + accel)."""
        c = self.cfg
        rg = c.gyro_noise**2 if gyro_var is None else gyro_var
        ra = c.accel_noise**2 if accel_var is None else accel_var
        ib, i_rate = self.i_bias, (2 if c.double else 1)
        use = (True, True)
        zhat = GYRO_SIGN * self.x[:, i_rate] + self.x[:, ib]
        nis = self._scalar_update(np.asarray(gyro_plane, float), zhat, self._h_gyro, rg, use)
        if accel_tangential is not None:
            f = np.asarray(accel_tangential, float)
            zhat, H = self._tangential(a)
            nis = nis + self._scalar_update(f, zhat, H, ra, use, kind=1)
        self.last_nis = nis
        return nis

    def _tangential(self, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Predicted f_t per plane and its Jacobian H (2, n) (plain floats per plane, one array at the end)."""
        c, g, l, h = self.cfg, self.cfg.gravity, self.rope_length, self.cfg.imu_height
        i = 2 if c.double else 1
        single_adaptive = c.adaptive and not c.double
        zs, Hs = [], []
        for xs, ap in zip(self.x.tolist(), np.asarray(a, float).tolist()):
            d1 = self._accel_plane(xs, ap)[0]
            row = self._jacobian_plane(xs, ap)[i]
            le = l / xs[3] if single_adaptive else l
            st, ct = math.sin(xs[0]), math.cos(xs[0])
            zs.append(ap * ct + (le - h) * d1 + 2.0 * self.rope_rate * xs[i] + g * st)
            H = [(le - h) * v for v in row]
            H[0] += -ap * st + g * ct
            H[i] += 2.0 * self.rope_rate
            if single_adaptive:
                H[3] += -l / xs[3] ** 2 * d1
            Hs.append(H)
        return np.array(zs), np.array(Hs)

    # ---- outputs -----------------------------------------------------------------------------------------
    def hook_state(self, x: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(angle (2,), rate (2,)) of the rope/hook (x–z, y–z)."""
        x = self.x if x is None else x
        return x[:, 0].copy(), x[:, 2 if self.cfg.double else 1].copy()

    def load_state(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(angle, rate) of the load on the sling (double pendulum only)."""
        if not self.cfg.double:
            return None
        return self.x[:, 1].copy(), self.x[:, 3].copy()

    def hook_covariance(self) -> np.ndarray:
        """4x4 covariance of [sway_x, sway_y, sway_x_rate, sway_y_rate] (planes independent)."""
        i, j = 0, (2 if self.cfg.double else 1)
        (ax, bx), (ay, by) = ((P[i][i], P[j][j]) for P in self.P.tolist())
        return hook_covariance(ax, bx, self.P[0, i, j], ay, by, self.P[1, i, j])

    def natural_frequency(self) -> float:
        """rad/s used by the model: sqrt(κ g / l) (mean κ of both planes) or the double pendulum's first mode."""
        c = self.cfg
        if c.double:
            if self._modes_cache[0] != self.rope_length:
                from crane_description import double_pendulum_modes

                w1 = double_pendulum_modes(c.hook_mass, c.load_mass, self.rope_length, c.sling_length, c.gravity)[0]
                self._modes_cache = (self.rope_length, w1)
            return self._modes_cache[1]
        return math.sqrt(max(self.kappa(), 1e-6) * c.gravity / self.rope_length)

    def kappa(self) -> float:
        """κ = l / l_eff: the two planes' estimates of the one rope, fused by inverse variance (an unexcited plane
        keeps its prior and barely counts)."""
        if not self.cfg.adaptive:
            return 1.0
        w = 1.0 / np.maximum(self.P[:, 3, 3], 1e-12)
        return float(np.sum(w * self.x[:, 3]) / np.sum(w))

    def disturbance(self) -> np.ndarray:
        """(u_x, u_y): estimated horizontal external force per unit load mass (m/s²; zeros without the state).
        Times the load mass it is the force (N); atan(u/g) is the static deflection it holds the load at."""
        if not self.cfg.disturbance:
            return np.zeros(2)
        return self.x[:, self.i_dist].copy()

    def effective_rope_length(self) -> float:
        return self.rope_length / max(self.kappa(), 1e-6)
