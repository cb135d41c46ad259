"""Rigid-body motion profiles with piecewise-constant acceleration, described exactly.

Every profile here is a *step profile*: the acceleration is a sum of steps ([hoang2014] eq. 14)

    x''(t) = Σ_i a_i σ(t − τ_i),   x'(t) = Σ_i a_i (t − τ_i)₊,   x(t) = Σ_i a_i (t − τ_i)₊² / 2,

with increments ``a_i`` at times ``τ_i`` (σ the unit step, (·)₊ = max(·, 0)). A trapezoid is four steps, a
staircase is 2(N+1) steps, and an input-shaped trapezoid is the trapezoid's steps convolved with the shaper's
impulses (steps at τ_i + t_k with increments a_i A_k) — so all are exact and share one sway prediction
(:mod:`crane_planner.pendulum`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StepProfile:
    """Piecewise-constant acceleration as steps: increment ``increments[i]`` (m/s²) at ``times[i]`` (s).

    Times are sorted and unique (use :func:`step_profile` to build one from unsorted/duplicate steps).
    The acceleration *levels* ([hoang2014]'s A_j) are the cumulative sums of the increments.
    """

    times: np.ndarray
    increments: np.ndarray

    @property
    def duration(self) -> float:
        """s: time of the last step (the acceleration is zero afterwards when the increments sum to zero)."""
        return float(self.times[-1]) if len(self.times) else 0.0

    @property
    def levels(self) -> np.ndarray:
        """m/s²: acceleration level after each step, A_j = Σ_{i<=j} a_i ([hoang2014] Sec. 3)."""
        return np.cumsum(self.increments)

    @property
    def max_acceleration(self) -> float:
        return float(np.max(np.abs(self.levels))) if len(self.times) else 0.0

    def acceleration(self, t: np.ndarray) -> np.ndarray:
        """m/s² at times ``t`` (right-continuous)."""
        t = np.asarray(t, dtype=float)
        idx = np.searchsorted(self.times, t, side="right")
        lv = np.concatenate(([0.0], self.levels))
        return lv[idx]

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """m/s at times ``t``: Σ a_i (t − τ_i)₊ (evaluated piecewise: exact, O(len(t) log n))."""
        return self._moment(np.asarray(t, dtype=float), 1)

    def position(self, t: np.ndarray) -> np.ndarray:
        """m (displacement from the start) at times ``t``: Σ a_i (t − τ_i)₊² / 2."""
        return self._moment(np.asarray(t, dtype=float), 2)

    def _moment(self, t: np.ndarray, order: int) -> np.ndarray:
        # On the interval after step j: Σ_{i<=j} a_i (t − τ_i)^k / k!, expanded in powers of t with cumulative sums.
        a, tau = self.increments, self.times
        c0 = np.concatenate(([0.0], np.cumsum(a)))
        c1 = np.concatenate(([0.0], np.cumsum(a * tau)))
        idx = np.searchsorted(tau, t, side="right")
        if order == 1:
            return c0[idx] * t - c1[idx]
        c2 = np.concatenate(([0.0], np.cumsum(a * tau**2)))
        return 0.5 * (c0[idx] * t**2 - 2.0 * c1[idx] * t + c2[idx])

    @property
    def final_velocity(self) -> float:
        return float(self.velocity(np.array([self.duration]))[0])

    @property
    def distance(self) -> float:
        """m: displacement once the acceleration has stopped (at :attr:`duration`)."""
        return float(self.position(np.array([self.duration]))[0])

    def max_velocity(self) -> float:
        """m/s: max |velocity|; velocity is piecewise linear, so its extremes are at the step times."""
        return float(np.max(np.abs(self.velocity(self.times)))) if len(self.times) else 0.0

    def scaled(self, factor: float) -> "StepProfile":
        return StepProfile(self.times.copy(), self.increments * factor)

    def shifted(self, offset: float) -> "StepProfile":
        return StepProfile(self.times + offset, self.increments.copy())

    def to_dict(self) -> dict[str, list[float]]:
        return {"times": self.times.tolist(), "increments": self.increments.tolist(),
                "levels": self.levels.tolist()}


def step_profile(times, increments, *, merge_tol: float = 1e-12, drop_tol: float = 1e-15) -> StepProfile:
    """Build a :class:`StepProfile`: sort, merge steps closer than ``merge_tol`` s, drop zero increments."""
    times = np.asarray(times, dtype=float).ravel()
    inc = np.asarray(increments, dtype=float).ravel()
    if times.shape != inc.shape:
        raise ValueError("times and increments must have the same length")
    order = np.argsort(times, kind="stable")
    times, inc = times[order], inc[order]
    out_t: list[float] = []
    out_a: list[float] = []
    for ti, ai in zip(times, inc):
        if out_t and ti - out_t[-1] <= merge_tol:
            out_a[-1] += ai
        else:
            out_t.append(float(ti))
            out_a.append(float(ai))
    t_arr, a_arr = np.array(out_t), np.array(out_a)
    keep = np.abs(a_arr) > drop_tol
    if len(a_arr) and not keep.any():
        keep[0] = True
    return StepProfile(t_arr[keep], a_arr[keep])


def concatenate(*profiles: StepProfile) -> StepProfile:
    """Superpose step profiles (their steps are added; times are absolute)."""
    return step_profile(np.concatenate([p.times for p in profiles]),
                        np.concatenate([p.increments for p in profiles]))


def convolve(profile: StepProfile, amplitudes, times) -> StepProfile:
    """Convolve a step profile with an impulse sequence Σ A_k δ(t − t_k): steps at τ_i + t_k, increments a_i A_k.

    With Σ A_k = 1 the final displacement is unchanged, and with A_k >= 0 the velocity and acceleration limits of
    the base profile still hold (the shaped signals are convex combinations of delayed copies).
    """
    amp = np.asarray(amplitudes, dtype=float)
    tk = np.asarray(times, dtype=float)
    t = (profile.times[:, None] + tk[None, :]).ravel()
    a = (profile.increments[:, None] * amp[None, :]).ravel()
    return step_profile(t, a)


@dataclass(frozen=True)
class Trapezoid:
    """Rigid-body time-optimal rest-to-rest profile under |v| <= v_max, |a| <= a_max (docs/architecture.md metrics).

    Triangular when the distance is too short to reach v_max. ``distance`` may be negative.
    """

    distance: float  #: m
    peak_velocity: float  #: m/s (signed), v_max or the triangle's peak
    acceleration: float  #: m/s² magnitude used
    accel_time: float  #: s, duration of each acceleration ramp
    cruise_time: float  #: s, constant-velocity phase (0 for a triangle)

    @property
    def duration(self) -> float:
        return 2.0 * self.accel_time + self.cruise_time

    def steps(self) -> StepProfile:
        s = math.copysign(1.0, self.distance) if self.distance else 0.0
        a = s * self.acceleration
        ta, tc = self.accel_time, self.cruise_time
        return step_profile([0.0, ta, ta + tc, 2 * ta + tc], [a, -a, -a, a])


def trapezoid(distance: float, v_max: float, a_max: float) -> Trapezoid:
    """The time-optimal trapezoid (or triangle) for ``distance`` under ``v_max``, ``a_max`` (exact)."""
    if not (v_max > 0 and a_max > 0):
        raise ValueError(f"v_max and a_max must be > 0 (got {v_max}, {a_max})")
    d = abs(distance)
    if d == 0.0:
        return Trapezoid(distance, 0.0, a_max, 0.0, 0.0)
    if d >= v_max**2 / a_max:
        ta = v_max / a_max
        tc = d / v_max - ta
        vp = v_max
    else:
        ta = math.sqrt(d / a_max)
        tc = 0.0
        vp = a_max * ta
    return Trapezoid(distance, math.copysign(vp, distance), a_max, ta, tc)


def rigid_body_time(distance: float, v_max: float, a_max: float) -> float:
    """s: minimum rest-to-rest time, D/v + v/a, or 2 sqrt(D/a) for the triangle (docs/architecture.md metrics)."""
    return trapezoid(distance, v_max, a_max).duration


def sample_grid(duration: float, dt: float) -> np.ndarray:
    """Uniform grid 0, dt, ..., covering ``duration`` (the last sample is >= duration)."""
    n = int(math.ceil(duration / dt - 1e-9)) + 1
    return np.arange(n) * dt


def sample(profile: StepProfile, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position displacement, velocity, acceleration) of a step profile at ``t``."""
    return profile.position(t), profile.velocity(t), profile.acceleration(t)
