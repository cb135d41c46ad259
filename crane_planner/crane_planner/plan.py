"""The one result type every planning method returns.

A :class:`Plan` holds, per axis, the sampled trajectory (t, position, velocity, acceleration), the exact piecewise
description where the method has one, and the predictions every method is compared by: duration, rigid-body
minimum time for the same limits, predicted maximum and residual sway at the design frequency, and the predicted
residual as a function of the frequency ratio ω/ω_design.

Sway convention (docs/architecture.md): ``sway_x`` is positive when the load is displaced toward +x, so a positive trolley
acceleration gives a negative sway ([hoang2014] eq. 4).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

#: axis names a plan may contain
AXES = ("trolley", "bridge", "hoist")


class PlanningError(ValueError):
    """A request that no plan can satisfy; the message names the field and the reason."""


@dataclass(frozen=True)
class PlanLimits:
    """Limits one axis must respect (SI)."""

    max_velocity: float  #: m/s
    max_acceleration: float  #: m/s²


@dataclass(frozen=True)
class AxisTrajectory:
    """One axis, sampled on a uniform grid starting at t = 0 (relative to the plan start)."""

    t: np.ndarray  #: s
    position: np.ndarray  #: m (absolute: start + displacement)
    velocity: np.ndarray  #: m/s
    acceleration: np.ndarray  #: m/s²
    #: exact description where the method has one, e.g. staircase {"amplitudes": [...], "times": [...]},
    #: impulse shaper {"amplitudes": [...], "times": [...]} — plain JSON-able data
    exact: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Plan:
    method: str
    axes: dict[str, AxisTrajectory]  #: keyed by axis name ("trolley", "bridge", "hoist")
    duration: float  #: s, until every axis is at rest at its goal
    rigid_body_time: float  #: s, trapezoid/triangle minimum time for the same distance and limits
    predicted_max_sway: float  #: rad, max |sway| during the move (linear pendulum at the design length)
    predicted_residual_sway: float  #: rad, residual amplitude after the move at the design frequency
    design_frequency: float  #: rad/s, the pendulum frequency the plan was designed for
    rope_length: float  #: m, design rope length (at the start, for hoisting moves)
    #: residual amplitude (rad) as a function of the frequency ratio r = ω/ω_design (vectorised)
    residual_vs_ratio: Callable[[np.ndarray], np.ndarray] | None = None
    parameters: dict[str, Any] = field(default_factory=dict)  #: the method's parameters as used
    messages: tuple[str, ...] = ()  #: notes for the user, e.g. "v_max reduced from 0.5 to 0.21 m/s"
    #: rad/s, the pendulum modes the plan was designed for (hook block + load: two)
    modes: tuple[float, ...] = ()
    #: rad, linear predictions for the load of a hook block + load crane (None for single pendulums); the
    #: predicted_* fields above are then the hook's (rope angle)
    predicted_load_max_sway: float | None = None
    predicted_load_residual_sway: float | None = None
    #: rope lengths (m, vectorised) ↦ largest predicted residual (rad) over hook and load at that length
    residual_vs_length: Callable[[np.ndarray], np.ndarray] | None = None
    #: the same predictions on the crane's nonlinear model (crane_sim): max_sway, residual_sway [, load_max_sway,
    #: load_residual_sway] in rad, model, physics_dt; empty when not computed
    nonlinear: dict[str, Any] = field(default_factory=dict)

    @property
    def dt(self) -> float:
        t = next(iter(self.axes.values())).t
        return float(t[1] - t[0]) if len(t) > 1 else 0.0
