"""Sway metrics, one definition for the project (docs/architecture.md "Metrics").

move time: the first time after which the axis stays within the position tolerance of its goal (settle_time);
max sway: max |sway| during the move; residual sway: max |sway| over the 3 pendulum periods after the move ends.
"Pendulum period" is 2π/ω with ω = sqrt(g/l) at the rope length when the move ends (single pendulum) or the lower
mode of the hook–load double pendulum (crane_description.double_pendulum_modes).
"""
from __future__ import annotations

import math

import numpy as np


def sway_series(sway_x: np.ndarray, sway_y: np.ndarray, axis: str = "both") -> np.ndarray:
    """|sway| per sample: "x", "y" or "both" (the angle magnitude hypot(sway_x, sway_y))."""
    if axis == "x":
        return np.abs(sway_x)
    if axis == "y":
        return np.abs(sway_y)
    if axis == "both":
        return np.hypot(sway_x, sway_y)
    raise ValueError(f"axis must be 'x', 'y' or 'both', got {axis!r}")


def max_in_window(t: np.ndarray, values: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """max over samples with t0 <= t <= t1 along the last axis (values (..., K))."""
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    if not sel.any():
        raise ValueError(f"no samples in the window [{t0:.4g}, {t1:.4g}] s")
    return values[..., sel].max(axis=-1)


def residual_window(move_end: float, period: float, periods: float, t_last: float) -> tuple[float, float]:
    """The window [move_end, move_end + periods·period]; a clear error if the run is shorter."""
    t1 = move_end + periods * period
    if t_last + 1e-9 < t1:
        raise ValueError(f"residual sway needs samples up to {t1:.3f} s ({periods} periods of {period:.3f} s after "
                         f"the move ends at {move_end:.3f} s) but the run ends at {t_last:.3f} s: "
                         f"simulate with extra_time >= {t1 - move_end:.3f} s")
    return move_end, t1


def settle_time(t: np.ndarray, position: np.ndarray, goal: float, tolerance: float, t0: float) -> float:
    """s after ``t0``: the first time after which |position − goal| <= tolerance for every later sample
    (nan if the run ends outside the tolerance)."""
    outside = np.abs(position - goal) > tolerance
    if outside[-1]:
        return math.nan
    idx = np.nonzero(outside)[0]
    first_inside = 0 if idx.size == 0 else idx[-1] + 1
    return max(0.0, float(t[first_inside]) - t0)
