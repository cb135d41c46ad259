"""Rank-1 sway state feedback for the 3-D gantry — [alfares] eqs 35–44.

Reduced linear model of the two sway planes under the axis forces (eq. 35–36): per plane the force-driven
trolley pendulum θ̈ = −ω_F² θ − F/(M l), ω_F² = (g/l)(1 + m/M) ([kress] eq. 20,
:func:`crane_description.physics.force_input_frequency`), M the mass the axis drive moves (the bridge carries the
trolley), m the payload. State X = [δθx, δθy, δθ̇x, δθ̇y] (deviation from the nominal sway of the plan,
eq. 24: θ_nom = −a_ref/g per plane in this project's sign convention).

The two axis forces are tied by a fixed ratio, E = Z χ (eq. 37), which makes the two-input system single-input
(eq. 38); A is cyclic because the planes' force-input frequencies differ (their masses differ), so almost any Z
keeps it controllable (Lemma, eq. 41). χ = −Kᵀ X (eq. 39) places the four poles where the paper places them:
−0.25 ± 0.75j and −4 ± 8j. K comes from scipy.signal.place_poles on (A, B Z) (eq. 44 gives the same K; the
Bass–Gura formula itself is not hand-coded).

Z: the paper does not print it; here Z = (M_x d_x, M_y d_y) for the plan's travel direction d (unit vector of
the planned acceleration), i.e. the feedback asks both axes for the same acceleration along the travel.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from crane_description.physics import force_input_frequency

#: [alfares] Sec. 5.1: the closed-loop poles
PAPER_POLES = (-0.25 + 0.75j, -0.25 - 0.75j, -4.0 + 8.0j, -4.0 - 8.0j)


def _driven_mass(axis) -> float:
    """kg: the axis structure plus, for induction-motor drives, the rotor inertia seen at the wheel (the I/r²
    terms of [alfares]'s M_u, M_v)."""
    motor = axis.drive.motor if axis.drive.kind == "induction_motor" else None
    return axis.mass + (motor.reflected_mass if motor is not None else 0.0)


def axis_masses(crane) -> tuple[float, float]:
    """kg moved by the trolley and the bridge drives (structure + reflected motor inertia, without payload)."""
    mx = _driven_mass(crane.trolley)
    my = (_driven_mass(crane.bridge) + crane.trolley.mass) if crane.bridge is not None else math.inf
    return mx, my


@dataclass(frozen=True)
class RankOneGains:
    Z: np.ndarray  #: (2,) force ratio trolley : bridge [N per unit χ]
    K: np.ndarray  #: (4,) χ = −K·X
    A: np.ndarray  #: (4, 4) reduced model
    B: np.ndarray  #: (4, 2)
    poles: tuple[complex, ...]

    def forces(self, X: np.ndarray) -> np.ndarray:
        """(F_trolley, F_bridge) [N] for X = [δθx, δθy, δθ̇x, δθ̇y]."""
        return self.Z * (-float(self.K @ X))

    def closed_loop_poles(self) -> np.ndarray:
        return np.sort_complex(np.linalg.eigvals(self.A - (self.B @ self.Z)[:, None] @ self.K[None, :]))


def reduced_model(crane, rope_length: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """[alfares] eq. 36: Ẋ = A X + B E with E = (F_trolley, F_bridge)."""
    l = crane.rope.length if rope_length is None else float(rope_length)
    m = crane.payload.mass + (crane.hook.mass if crane.hook is not None else 0.0)
    mx, my = axis_masses(crane)
    g = crane.gravity
    wx2 = force_input_frequency(mx, m, l, g) ** 2
    wy2 = force_input_frequency(my, m, l, g) ** 2 if math.isfinite(my) else g / l
    A = np.zeros((4, 4))
    A[0:2, 2:4] = np.eye(2)
    A[2, 0], A[3, 1] = -wx2, -wy2
    B = np.zeros((4, 2))
    B[2, 0] = -1.0 / (mx * l)
    B[3, 1] = -1.0 / (my * l) if math.isfinite(my) else 0.0
    return A, B


def design(crane, direction: tuple[float, float], rope_length: float | None = None,
           poles=PAPER_POLES) -> RankOneGains:
    """Gains for travel along ``direction`` (trolley, bridge components; normalised here)."""
    from scipy import signal  # lazy: importing scipy.signal costs a node ~1 s of start-up CPU
    d = np.asarray(direction, float)
    if not (d.shape == (2,) and np.all(np.isfinite(d)) and np.linalg.norm(d) > 0):
        raise ValueError(f"direction: needs a non-zero (trolley, bridge) vector, got {direction!r}")
    d = d / np.linalg.norm(d)
    A, B = reduced_model(crane, rope_length)
    mx, my = axis_masses(crane)
    Z = np.array([mx * d[0], (my if math.isfinite(my) else 0.0) * d[1]])
    bz = (B @ Z)[:, None]
    ctrb = np.hstack([np.linalg.matrix_power(A, i) @ bz for i in range(4)])
    if np.linalg.matrix_rank(ctrb, tol=1e-9 * np.abs(ctrb).max()) < 4:
        raise ValueError("direction: the reduced single-input system (eq. 38) is not controllable for this Z "
                         "(travel along one axis only, or equal force-input frequencies in both planes)")
    K = np.asarray(signal.place_poles(A, bz, np.asarray(poles)).gain_matrix).ravel()
    return RankOneGains(Z, K, A, B, tuple(poles))
