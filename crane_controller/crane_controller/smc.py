"""Sliding-mode trajectory tracking with trolley feedback only — [hoang2014] Sec. 4.2, eqs 29–30.

Tracking error e = x − x_d, sliding surface s = ė + λ e and reference acceleration ẍ_r = ẍ_d − λ ė. The force law
(eq. 29) compensates the rigid-body inertia and the viscous friction of the trolley and adds a linear and a
switching term:

    u = (m_t + m_p) ẍ_r + f11 ẋ − k s − k_s sgn(s)

eq. 30 replaces sgn(s) by the smooth boundary layer tanh(c s), c ≫ 1 (the paper's c is not recoverable from the
print; c = 100 is used, a 10 mm/s boundary layer). m_t, m_p, f11 come from the crane description; λ, k, k_s are
the paper's gains (2, 10, 2). The sway is left to the shaped reference (the planner's job): the law uses no sway.

Velocity-output variant (for cranes whose drives take a speed command): with an ideal velocity drive ẋ = v the
surface s = e is reached by v = ẋ_d − λ e − (k_s/(m_t+m_p)) tanh(c e) — the same first-order error dynamics
ė = −λ e with the same boundary-layer robustness term, scaled to a speed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .types import FORCE, VELOCITY, AxisMeas, AxisRef


@dataclass(frozen=True)
class SmcGains:
    """[hoang2014] eq. 29 gains (Sec. 5: λ = 2, k = 10, k_s = 2) and the eq. 30 boundary-layer slope c."""

    lam: float = 2.0  #: 1/s, λ of the sliding surface
    k: float = 10.0  #: N·s/m, linear reaching gain
    k_s: float = 2.0  #: N, switching gain
    c: float = 100.0  #: s/m, tanh slope of the boundary layer (eq. 30)

    def __post_init__(self) -> None:
        for name in ("lam", "k", "k_s", "c"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"smc_{name}: must be a finite number >= 0, got {v!r}")


@dataclass(frozen=True)
class SmcPlant:
    """What eq. 29 needs from the crane: the moving mass and the viscous friction of the axis."""

    moving_mass: float  #: kg, m_t + m_p (axis structure + payload, + hook)
    viscous: float  #: N·s/m, f11

    @classmethod
    def from_crane(cls, crane, axis: str = "trolley") -> "SmcPlant":
        ax = crane.axis(axis)
        hook = crane.hook.mass if crane.hook is not None else 0.0
        carried = crane.trolley.mass if axis == "bridge" else 0.0  # the bridge carries the trolley
        return cls(ax.mass + carried + crane.payload.mass + hook, ax.friction.viscous)


class SlidingModeLaw:
    """One axis of [hoang2014] eq. 29/30. ``output`` is ``force`` (eq. 29) or ``velocity`` (the variant)."""

    def __init__(self, plant: SmcPlant, gains: SmcGains = SmcGains(), output: str = FORCE) -> None:
        if output not in (FORCE, VELOCITY):
            raise ValueError(f"smc output must be force or velocity, got {output!r}")
        self.plant, self.gains, self.output = plant, gains, output

    def sliding_surface(self, ref: AxisRef, meas: AxisMeas) -> float:
        """s = ė + λ e."""
        return (meas.velocity - ref.velocity) + self.gains.lam * (meas.position - ref.position)

    def command(self, ref: AxisRef, meas: AxisMeas) -> float:
        g, p = self.gains, self.plant
        e = meas.position - ref.position
        if self.output == VELOCITY:
            return ref.velocity - g.lam * e - g.k_s / p.moving_mass * math.tanh(g.c * e)
        e_dot = meas.velocity - ref.velocity
        s = e_dot + g.lam * e
        x_r_dd = ref.acceleration - g.lam * e_dot
        return p.moving_mass * x_r_dd + p.viscous * meas.velocity - g.k * s - g.k_s * math.tanh(g.c * s)
