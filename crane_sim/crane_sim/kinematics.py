"""Hook kinematics handed from the plant models to the sensor models (IMU).

Frames (docs/architecture.md, REP-103): world x along the trolley girder, y along the gantry rails, z up.
Hook frame (crane_description.ImuMount): z along the rope toward the trolley, x toward world +x when the hook
hangs at rest; so at rest ``R_world_hook`` is the identity and an accelerometer on the hook reads +g on z.

Every plant model in :mod:`crane_sim.registry` returns one of these from ``hook_kinematics(q, qd, qdd)``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Gravity vector direction in the world frame (z up): g_world = -g * e_z.
_E_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class HookKinematics:
    """World-frame kinematics of the hook point (the rope end), all SI.

    position, velocity, acceleration: (3,) m, m/s, m/s² of the hook point in the world frame.
    R_world_hook: (3, 3) rotation taking hook-frame vectors to world-frame vectors.
    angular_velocity, angular_acceleration: (3,) rad/s, rad/s² of the hook frame, expressed in the WORLD frame.
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    R_world_hook: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray

    def specific_force_world(self, gravity: float) -> np.ndarray:
        """m/s²: what an ideal accelerometer at the hook point measures, in the world frame (a − g_world)."""
        return self.acceleration + gravity * _E_Z

    def specific_force_hook(self, gravity: float) -> np.ndarray:
        """m/s²: ideal accelerometer reading at the hook point in the hook frame (+g on z at rest)."""
        return self.R_world_hook.T @ self.specific_force_world(gravity)

    def angular_velocity_hook(self) -> np.ndarray:
        """rad/s: ideal gyro reading (body rate in the hook frame)."""
        return self.R_world_hook.T @ self.angular_velocity

    def point_kinematics(self, offset_hook: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World position, velocity, acceleration of a point rigidly attached to the hook at ``offset_hook``
        (hook frame, m), e.g. an IMU mounted off the hook point: p + R r, v + ω×Rr, a + α×Rr + ω×(ω×Rr)."""
        r = self.R_world_hook @ np.asarray(offset_hook, dtype=float)
        w, al = self.angular_velocity, self.angular_acceleration
        return (self.position + r, self.velocity + cross(w, r),
                self.acceleration + cross(al, r) + cross(w, cross(w, r)))


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for 3-vectors (…, 3); the single-vector case without np.cross's axis handling (~10x faster)."""
    if a.ndim == 1 and b.ndim == 1:
        a0, a1, a2 = a
        b0, b1, b2 = b
        return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    return np.cross(a, b)
