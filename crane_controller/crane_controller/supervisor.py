"""Safety supervision of the commands (ROS-free): saturation from the crane description, rail soft limits,
the controlled-stop profile and the watchdog verdict."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .reference import Reference


@dataclass(frozen=True)
class AxisLimits:
    max_velocity: float  #: m/s
    max_acceleration: float  #: m/s²
    max_force: float  #: N
    soft_min: float  #: m, rail minimum + margin
    soft_max: float  #: m, rail maximum − margin

    @classmethod
    def from_crane(cls, crane, axis: str, margin: float) -> "AxisLimits":
        lim = crane.axis(axis).limits
        return cls(lim.max_velocity, lim.max_acceleration, lim.max_force, lim.position_min + margin,
                   lim.position_max - margin)


def clamp(value: float, limit: float) -> tuple[float, bool]:
    if value > limit:
        return limit, True
    if value < -limit:
        return -limit, True
    return value, False


def soft_limit_velocity(v: float, x: float, lim: AxisLimits, dt: float = 0.0) -> tuple[float, bool]:
    """Cap the speed toward a rail end so the axis can stop at the soft limit at max deceleration (discrete
    braking curve for steps of ``dt``: v²/2a + v dt/2 ≤ distance)."""
    a = lim.max_acceleration
    h = 0.5 * a * dt
    up = math.sqrt(h * h + 2.0 * a * max(0.0, lim.soft_max - x)) - h
    down = -(math.sqrt(h * h + 2.0 * a * max(0.0, x - lim.soft_min)) - h)
    if v > up:
        return up, True
    if v < down:
        return down, True
    return v, False


def limit_velocity(v: float, v_prev: float, x: float, dt: float, lim: AxisLimits) -> tuple[float, bool]:
    """Velocity command: speed limit, acceleration limit (rate of change), rail soft limits."""
    v, s1 = clamp(v, lim.max_velocity)
    v, s3 = soft_limit_velocity(v, x, lim, dt)
    dv = lim.max_acceleration * dt
    s2 = False
    if v > v_prev + dv:
        v, s2 = v_prev + dv, True
    elif v < v_prev - dv:
        v, s2 = v_prev - dv, True
    return v, s1 or s2 or s3


def limit_force(f: float, x: float, v: float, mass: float, lim: AxisLimits) -> tuple[float, bool]:
    """Force command: the drive's force limit; past the soft-limit braking curve, brake at max deceleration."""
    v_cap, capped = soft_limit_velocity(v, x, lim)
    sat = False
    if capped:
        f, sat = -math.copysign(mass * lim.max_acceleration, v), True
    f, s = clamp(f, lim.max_force)
    return f, sat or s


def stop_reference(positions: dict[str, float], velocities: dict[str, float],
                   limits: dict[str, AxisLimits], dt: float) -> Reference:
    """Controlled stop: each axis decelerates at its limit from its current speed to rest, then holds."""
    t_stop = max([abs(velocities[a]) / limits[a].max_acceleration for a in positions] + [dt])
    n = max(2, int(math.ceil(t_stop / dt)) + 2)
    t = np.arange(n) * dt
    axes = {}
    for a, x0 in positions.items():
        v0, acc = velocities[a], limits[a].max_acceleration
        ts = abs(v0) / acc
        tau = np.minimum(t, ts)
        sgn = math.copysign(1.0, v0) if v0 else 0.0
        pos = x0 + v0 * tau - 0.5 * sgn * acc * tau**2
        vel = v0 - sgn * acc * tau
        accel = np.where(t < ts, -sgn * acc, 0.0)
        z = np.zeros(n)
        axes[a] = {"position": pos, "velocity": vel, "acceleration": accel, "sway": z, "sway_rate": z}
    return Reference(t, axes, "stop")
