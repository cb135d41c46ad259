"""The [imu2020] §III hook-attitude EKF: quaternion process model driven by the gyro and a gravity-only
accelerometer output model. Built on filterpy's :class:`~filterpy.kalman.ExtendedKalmanFilter` (4 states, one
filter: filterpy fits; its per-call cost is reported by benchmarks/bench_estimator.py).

- Process, eq. 18: q' = ½ A(ω) q, q = [q1..q4] = [w, x, y, z] (hook-to-world rotation, body rates ω); discretised
  exactly for ω held over the sample: q_{k+1} = (cos(|ω|T/2) I + sin(|ω|T/2)/|ω| · A(ω)) q_k.
- Output, eq. 19: y = R(q)ᵀ [0, 0, g] (the paper's R(q)[0, 0, −g] in its own sign convention; here the specific
  force reads +g on the hook z axis at rest, REP-145). Gravity only: the tangential and centripetal specific
  force of a swinging hook is treated as measurement noise — the weakness the tests quantify.
- Sway angles from q: the hook z axis z_w = R(q) e_z points up the rope; sway_x = atan2(−z_w,x, z_w,z),
  sway_y = atan2(−z_w,y, z_w,z). Rates from the gyro: sway_x' = −ω_y, sway_y' = ω_x / cos(sway_x) (the Cardan
  rates of crane_sim's hook frame).
The quaternion is renormalised after every update (the EKF's additive correction leaves the unit sphere).
[reconstructed] The paper prints no covariances: gyro noise enters as process noise (T/2)² Ξ(q) σ_ω² Ξ(q)ᵀ and the
accelerometer variance is ``accel_std``² (default 0.5 m/s², a typical gravity-only tuning that admits the
unmodelled hook accelerations).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class QuaternionConfig:
    gravity: float = 9.81
    gyro_noise: float = 1e-3  #: rad/s, std per sample
    accel_std: float = 0.5  #: m/s², std of the gravity-only output model
    initial_std: float = 0.1  #: 1, quaternion component std
    gate: float = 0.0  #: Mahalanobis gate on the 3-D innovation (sigmas), 0 = off


def omega_matrix(w: np.ndarray) -> np.ndarray:
    """[imu2020] eq. 18 A(ω) (without the ½)."""
    wx, wy, wz = w
    return np.array([[0.0, -wx, -wy, -wz], [wx, 0.0, wz, -wy], [wy, -wz, 0.0, wx], [wz, wy, -wx, 0.0]])


def rotation(q: np.ndarray) -> np.ndarray:
    """R(q), hook to world, q = [w, x, y, z] unit."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def gravity_output(q: np.ndarray, g: float) -> np.ndarray:
    """eq. 19: R(q)ᵀ [0, 0, g]."""
    w, x, y, z = q
    return g * np.array([2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z])


def gravity_jacobian(q: np.ndarray, g: float) -> np.ndarray:
    w, x, y, z = q
    return 2.0 * g * np.array([[-y, z, -w, x], [x, w, z, y], [w, -x, -y, z]])


def tilt_quaternion(sway_x: float, sway_y: float) -> np.ndarray:
    """q of R = Rx(sway_y) Ry(−sway_x) (crane_sim's hook frame at these sway angles)."""
    qx = np.array([math.cos(sway_y / 2), math.sin(sway_y / 2), 0.0, 0.0])
    qy = np.array([math.cos(-sway_x / 2), 0.0, math.sin(-sway_x / 2), 0.0])
    w1, x1, y1, z1 = qx
    w2, x2, y2, z2 = qy
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


class QuaternionEKF:
    """Hook attitude from gyro + accelerometer ([imu2020] eqs 18–19)."""

    def __init__(self, cfg: QuaternionConfig) -> None:
        # imported here, not at module level: filterpy.kalman pulls in scipy.stats (~1.7 s of start-up CPU), and
        # an estimator node running the default pendulum filter never needs it
        from filterpy.kalman import ExtendedKalmanFilter

        self.cfg = cfg
        self.ekf = ExtendedKalmanFilter(dim_x=4, dim_z=3)
        self.rejected = 0
        self.last_nis = 0.0
        self.reset()

    def reset(self, sway: tuple[float, float] = (0.0, 0.0)) -> None:
        self.ekf.x = tilt_quaternion(*sway)
        self.ekf.P = np.eye(4) * self.cfg.initial_std**2
        self.gyro = np.zeros(3)

    @property
    def q(self) -> np.ndarray:
        return self.ekf.x

    def predict(self, dt: float, gyro: np.ndarray, gyro_var: float | None = None) -> None:
        """eq. 18 over dt (s) with the body rates ``gyro`` (rad/s) held."""
        if dt <= 0.0:
            return
        w = np.asarray(gyro, float)
        self.gyro = w
        n = float(np.linalg.norm(w))
        A = omega_matrix(w)
        half = 0.5 * n * dt
        F = math.cos(half) * np.eye(4) + (math.sin(half) / n * A if n > 1e-12 else 0.5 * dt * A)
        q = self.ekf.x
        xi = 0.5 * dt * np.array([[-q[1], -q[2], -q[3]], [q[0], -q[3], q[2]], [q[3], q[0], -q[1]],
                                  [-q[2], q[1], q[0]]])
        var = self.cfg.gyro_noise**2 if gyro_var is None else gyro_var
        self.ekf.F = F
        self.ekf.Q = var * xi @ xi.T + 1e-12 * np.eye(4)
        self.ekf.predict()
        self.ekf.x = self.ekf.x / np.linalg.norm(self.ekf.x)

    def update(self, accel: np.ndarray, accel_var: float | None = None) -> float:
        """eq. 19 update with the specific force (m/s², hook frame). Returns the NIS (3 dof)."""
        g = self.cfg.gravity
        r = max(self.cfg.accel_std**2, accel_var or 0.0)
        z = np.asarray(accel, float)
        H = gravity_jacobian(self.ekf.x, g)
        y = z - gravity_output(self.ekf.x, g)
        S = H @ self.ekf.P @ H.T + r * np.eye(3)
        nis = float(y @ np.linalg.solve(S, y))
        self.last_nis = nis
        if self.cfg.gate > 0 and nis > 3.0 * self.cfg.gate**2:
            self.rejected += 1
            return nis
        self.ekf.update(z, lambda x: gravity_jacobian(x, g), lambda x: gravity_output(x, g), R=r * np.eye(3))
        self.ekf.x = self.ekf.x / np.linalg.norm(self.ekf.x)
        return nis

    def sway(self) -> tuple[np.ndarray, np.ndarray]:
        """(angles (sway_x, sway_y), rates) from q and the last gyro sample."""
        R = rotation(self.ekf.x)
        zx, zy, zz = R[:, 2]
        ax, ay = math.atan2(-zx, zz), math.atan2(-zy, zz)
        rates = np.array([-self.gyro[1], self.gyro[0] / max(math.cos(ax), 1e-6)])
        return np.array([ax, ay]), rates

    def covariance(self) -> np.ndarray:
        """4x4 of [sway_x, sway_y, rates]: angles by the linearisation (sway ≈ 2 × the quaternion's x/y part);
        rates from the gyro noise."""
        P = self.ekf.P
        out = np.zeros((4, 4))
        J = np.array([[0.0, 0.0, -2.0, 0.0], [0.0, 2.0, 0.0, 0.0]])
        out[:2, :2] = J @ P @ J.T
        v = self.cfg.gyro_noise**2
        out[2, 2] = out[3, 3] = v
        return out
