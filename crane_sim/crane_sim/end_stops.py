"""Rail end stops (buffers): a one-sided spring–damper contact force beyond an axis's travel limits.

Real crane rails end in buffers (polyurethane or hydraulic) that stop a trolley or bridge which overruns its
travel; the hoist has upper/lower limit stops. Each axis with limits (crane_description ``limits.position_min``
/ ``position_max``: the trolley rail, the gantry/bridge rail, the rope range of the hoist) gets one
:class:`EndStop`. With penetration d > 0 beyond a limit and the axis velocity v,

    F = max(0, k d + c v_in)       pushing the axis back (v_in: velocity into the buffer)

is added to the axis's generalized force (a Kelvin–Voigt contact, unilateral: it never pulls). Stiffness and
damping [assumed, no paper gives buffer data]: the buffer stroke s = 2 % of the travel range, clipped to
[0.02, 0.25] m; k stops the whole moving mass m from full speed within the stroke (½ m v_max² = ½ k s²) and
holds twice the drive force at half the stroke, k = max(m v_max²/s², 4 F_max/s); c gives a damping ratio of
0.7 on m, c = 1.4 sqrt(k m).

A prescribed (acceleration or velocity-drive) axis in contact cannot keep its prescription: the drive is
force-limited. While in contact the axis is force-driven by the drive force that would realise the
prescription, clipped to ±max_force, plus the buffer force (see :func:`crane_sim.stepper.accelerations`;
the compiled backend does the same). So a velocity drive pushing into a buffer stalls at its force limit with
a static penetration of at most F_max/k ≤ s/4.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: buffer stroke as a fraction of the travel range, and its bounds (m)
STROKE_FRACTION, STROKE_MIN, STROKE_MAX = 0.02, 0.02, 0.25
DAMPING_RATIO = 0.7


@dataclass(frozen=True)
class EndStop:
    """The buffers at both ends of one axis (``index``: the model coordinate the axis drives)."""

    axis: str
    index: int
    position_min: float  #: m
    position_max: float  #: m
    stiffness: float  #: N/m
    damping: float  #: N·s/m
    max_force: float  #: N, drive force limit (a prescribed axis in contact is clipped to it)

    def __post_init__(self) -> None:
        if not self.position_min < self.position_max:
            raise ValueError(f"end stop '{self.axis}': position_min must be < position_max")
        if not (self.stiffness > 0 and self.damping >= 0 and self.max_force > 0):
            raise ValueError(f"end stop '{self.axis}': stiffness > 0, damping >= 0 and max_force > 0 required")

    def force(self, position, velocity) -> np.ndarray:
        """N along the axis (positive pushes toward +), 0 inside the travel range; scalar or batched."""
        x, v = np.asarray(position, float), np.asarray(velocity, float)
        below = self.position_min - x
        above = x - self.position_max
        push_up = np.maximum(0.0, self.stiffness * below - self.damping * v)
        push_down = np.maximum(0.0, self.stiffness * above + self.damping * v)
        return np.where(below > 0.0, push_up, 0.0) - np.where(above > 0.0, push_down, 0.0)

    def in_contact(self, position) -> np.ndarray:
        x = np.asarray(position, float)
        return (x < self.position_min) | (x > self.position_max)

    @property
    def stroke(self) -> float:
        """m: the design stroke the stiffness was chosen for (documentation, tests)."""
        return buffer_stroke(self.position_max - self.position_min)


def buffer_stroke(travel: float) -> float:
    return min(STROKE_MAX, max(STROKE_MIN, STROKE_FRACTION * travel))


def buffer(axis: str, index: int, position_min: float, position_max: float, moving_mass: float,
           max_velocity: float, max_force: float) -> EndStop:
    """An :class:`EndStop` with the stiffness and damping of the module docstring."""
    s = buffer_stroke(position_max - position_min)
    m = max(float(moving_mass), 1e-3)
    k = max(m * max_velocity ** 2 / s ** 2, 4.0 * max_force / s)
    return EndStop(axis, index, float(position_min), float(position_max), k, 2.0 * DAMPING_RATIO * math.sqrt(k * m),
                   float(max_force))


def end_stops_for(crane, model) -> tuple[EndStop, ...]:
    """Buffers for every axis of ``model`` (a CraneModel) that the crane describes with limits. Moving mass:
    trolley = trolley + hook + payload; bridge = bridge + trolley + hook + payload; hoist = hook + payload."""
    load = float(crane.payload.mass) + (float(crane.hook.mass) if crane.hook is not None else 0.0)
    masses = {"trolley": float(crane.trolley.mass) + load, "hoist": load,
              "bridge": (float(crane.bridge.mass) if crane.bridge is not None else 0.0)
              + float(crane.trolley.mass) + load}
    out = []
    for ax in crane.axes:
        if ax.name not in model.axes or ax.name in model.locked_axes:
            continue
        lim = ax.limits
        out.append(buffer(ax.name, model.axis_index(ax.name), lim.position_min, lim.position_max,
                          masses[ax.name], lim.max_velocity, lim.max_force))
    return tuple(out)
