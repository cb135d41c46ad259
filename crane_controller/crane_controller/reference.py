"""The trajectory being executed: validated samples per axis, looked up per control step (ROS-free).

Validation (an invalid reference is rejected with a message naming what is wrong): at least one point, finite
numbers, strictly increasing time from 0, positions inside the rails of the crane. The sway the plan predicts
(the nominal the sway feedback acts around) is the linear pendulum response at the design rope length to the
planned acceleration ([hoang2014] eq. 4), integrated once at load time.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np
from crane_description.pendulum_response import sway_response

from .types import TRAVEL_AXES, AxisRef


class ReferenceError(ValueError):
    """An invalid reference; the message names the offending field."""


_KEYS = ("position", "velocity", "acceleration", "sway", "sway_rate")


@dataclass
class Reference:
    """The samples are read-only once sampled: :meth:`sample` keeps them as float lists (it runs every control
    step, where numpy's per-element indexing cost more than the interpolation)."""

    t: np.ndarray  #: s from the start of the move
    axes: dict[str, dict[str, np.ndarray]]  #: axis -> {position, velocity, acceleration, sway, sway_rate}
    method: str = ""
    _lists: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def _as_lists(self) -> tuple[list, dict[str, tuple]]:
        c = self._lists
        if c is None or c[0] is not self.t or c[1] is not self.axes:  # built again if t or axes are replaced
            c = self._lists = (self.t, self.axes, np.asarray(self.t, dtype=float).tolist(),
                               {a: tuple(np.asarray(s[k], dtype=float).tolist() for k in _KEYS)
                                for a, s in self.axes.items()})
        return c[2], c[3]

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @property
    def goal(self) -> dict[str, float]:
        return {a: float(v["position"][-1]) for a, v in self.axes.items()}

    def sample(self, t: float) -> dict[str, AxisRef]:
        """Linear interpolation inside the plan; the last sample (at rest) after it, the first before it."""
        tt, axes = self._as_lists()
        if t <= tt[0]:
            i, f = 0, 0.0
        elif t >= tt[-1]:  # at rest at the goal; the nominal sway is zero (what the feedback should reach)
            return {a: AxisRef(s[0][-1], s[1][-1], 0.0) for a, s in axes.items()}
        else:
            i = bisect.bisect_right(tt, t) - 1
            f = (t - tt[i]) / (tt[i + 1] - tt[i])
        out = {}
        for a, s in axes.items():
            if f == 0.0:
                out[a] = AxisRef(s[0][i], s[1][i], s[2][i], s[3][i], s[4][i])
            else:
                out[a] = AxisRef(*[float(x[i] + f * (x[i + 1] - x[i])) for x in s])
        return out


def hold(positions: dict[str, float]) -> Reference:
    """A reference that holds the given positions (idle)."""
    t = np.array([0.0, 1.0])
    z = np.zeros(2)
    return Reference(t, {a: {"position": np.full(2, p), "velocity": z, "acceleration": z, "sway": z,
                             "sway_rate": z} for a, p in positions.items()}, "hold")


def predicted_sway(t: np.ndarray, accel: np.ndarray, rope_length: float, gravity: float,
                   held: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """θ, θ̇ of θ̈ + (g/l) θ = −a/l from rest ([hoang2014] eq. 4), exact per sample
    (:func:`crane_description.pendulum_response.sway_response`): ``held`` False, the acceleration linearly
    interpolated between samples (the sway feedback's nominal); True, ``accel[k]`` held over [t_k, t_k+1) (the
    planner's convention, each sample is the interval's acceleration: the exact sway of the plan, which the force
    feedforward needs; the linear form ramps every step over one sample and lags the sway by about half a
    sample)."""
    t = np.asarray(t, dtype=float)
    if len(t) < 2 or not np.any(accel):
        return np.zeros_like(t), np.zeros_like(t)
    return sway_response(t, accel, math.sqrt(gravity / rope_length), gravity, hold="zoh" if held else "linear")


def from_arrays(t, axes: dict[str, dict[str, np.ndarray]], crane, rope_length: float | None = None,
                method: str = "", soft_margin: float = 0.0) -> Reference:
    """Validate and build. ``axes``: axis -> {"position": …, optional "velocity", "acceleration"} sampled on t."""
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 1:
        raise ReferenceError("trajectory: has no points")
    if not np.all(np.isfinite(t)):
        raise ReferenceError("trajectory.time_from_start: is not finite")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmax(~(np.diff(t) > 0))) + 1
        raise ReferenceError(f"trajectory.time_from_start: not strictly increasing at point {k} "
                             f"({t[k - 1]:.6g} s then {t[k]:.6g} s)")
    l = crane.rope.length if not rope_length else float(rope_length)
    out: dict[str, dict[str, np.ndarray]] = {}
    for axis, s in axes.items():
        if axis not in TRAVEL_AXES:
            if axis == "hoist":
                continue  # hoisting during the move is held by the sim's brake; the controller drives travel axes
            raise ReferenceError(f"trajectory.joint_names: unknown joint '{axis}' (trolley, bridge, hoist)")
        try:
            lim = crane.axis(axis).limits
        except KeyError:
            raise ReferenceError(f"trajectory.joint_names: crane '{crane.name}' has no axis '{axis}'") from None
        arr = {}
        for k in ("position", "velocity", "acceleration"):
            v = s.get(k)
            v = np.zeros_like(t) if v is None or len(v) == 0 else np.asarray(v, float)
            if v.shape != t.shape:
                raise ReferenceError(f"trajectory.{axis}.{k}: {v.size} values for {t.size} points")
            if not np.all(np.isfinite(v)):
                k_bad = int(np.argmax(~np.isfinite(v)))
                raise ReferenceError(f"trajectory.{axis}.{k}: not finite at point {k_bad} ({v[k_bad]})")
            arr[k] = v
        lo, hi = lim.position_min + soft_margin, lim.position_max - soft_margin
        p = arr["position"]
        if p.min() < lo - 1e-9 or p.max() > hi + 1e-9:
            bad = float(p.min() if p.min() < lo - 1e-9 else p.max())
            raise ReferenceError(f"trajectory.{axis}.position: {bad:.6g} m is outside the rails "
                                 f"[{lo:.6g}, {hi:.6g}] m (rail with the soft-limit margin)")
        arr["sway"], arr["sway_rate"] = predicted_sway(t, arr["acceleration"], l, crane.gravity)
        out[axis] = arr
    if not out:
        raise ReferenceError("trajectory.joint_names: no travel axis (trolley or bridge)")
    return Reference(t - t[0], out, method)


def with_held_sway(ref: Reference, rope_length: float, gravity: float) -> Reference:
    """A copy of ``ref`` whose nominal sway is the exact response to the held plan acceleration at
    ``rope_length`` (:func:`predicted_sway` with ``held``), for the force feedforward's inverse dynamics."""
    axes = {}
    for a, s in ref.axes.items():
        th, thd = predicted_sway(ref.t, s["acceleration"], rope_length, gravity, held=True)
        axes[a] = {**s, "sway": th, "sway_rate": thd}
    return Reference(ref.t, axes, ref.method)


def from_plan(plan, crane, soft_margin: float = 0.0) -> Reference:
    """From a crane_planner Plan."""
    ax = {a: {"position": tr.position, "velocity": tr.velocity, "acceleration": tr.acceleration}
          for a, tr in plan.axes.items()}
    t = next(iter(plan.axes.values())).t
    return from_arrays(t, ax, crane, plan.rope_length, plan.method, soft_margin)


def is_finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)
