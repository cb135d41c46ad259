"""Small physics helpers shared by every package (one place for the pendulum formulas)."""
from __future__ import annotations

import math

import numpy as np


def pendulum_frequency(rope_length: float, gravity: float = 9.81) -> float:
    """rad/s: ω_n = sqrt(g/l) of a point mass on a rope whose pivot is driven kinematically ([hoang2014] eq. 4)."""
    if not rope_length > 0.0:
        raise ValueError(f"rope_length must be > 0 m, got {rope_length}")
    return math.sqrt(gravity / rope_length)


def pendulum_period(rope_length: float, gravity: float = 9.81) -> float:
    """s: T = 2π/ω_n."""
    return 2.0 * math.pi / pendulum_frequency(rope_length, gravity)


def double_pendulum_modes(hook_mass: float, load_mass: float, rope_length: float, sling_length: float,
                          gravity: float = 9.81) -> tuple[float, float]:
    """rad/s: the two linear modes (ω1 < ω2) of a point-mass hook on a rope with a point-mass load on a sling,
    pivot driven kinematically ([imu2020] eqs 10–13 with a1 = a2 = 1, J1 = J2 = 0, no damping).

    Linearised: M θ'' + K θ = 0 with
    M = [[(m1+m2) l1², m2 l1 l2], [m2 l1 l2, m2 l2²]], K = diag((m1+m2) g l1, m2 g l2).
    """
    m1, m2, l1, l2 = hook_mass, load_mass, rope_length, sling_length
    mass = np.array([[(m1 + m2) * l1**2, m2 * l1 * l2], [m2 * l1 * l2, m2 * l2**2]])
    stiffness = np.diag([(m1 + m2) * gravity * l1, m2 * gravity * l2])
    eig = np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real
    w = np.sort(np.sqrt(eig))
    return float(w[0]), float(w[1])


def force_input_frequency(trolley_mass: float, payload_mass: float, rope_length: float,
                          gravity: float = 9.81) -> float:
    """rad/s: sway frequency of the trolley–pendulum driven by a force (trolley free): ω² = (g/l)(1 + m/M)
    ([kress] eq. 20, θ/F = −1/(M l s² + (M+m) g))."""
    if not (trolley_mass > 0.0 and payload_mass >= 0.0):
        raise ValueError(f"masses must be trolley > 0 and payload >= 0 kg, got {trolley_mass}, {payload_mass}")
    return math.sqrt(gravity / rope_length * (1.0 + payload_mass / trolley_mass))


def notch_magnitude(frequency_ratio, zeta: float = 0.5):
    """|N(jω)| of [kress]'s notch N(s) = (s²/ωn² + 1)/(s²/ωn² + 2ζ s/ωn + 1) at r = ω/ωn (eq. 17), vectorised:
    |1 − r²| / sqrt((1 − r²)² + (2ζr)²). DC gain 1, zero at r = 1."""
    r = np.asarray(frequency_ratio, dtype=float)
    return np.abs(1.0 - r**2) / np.sqrt((1.0 - r**2) ** 2 + (2.0 * zeta * r) ** 2)


def length_factor_residual(length_factor, zeta: float = 0.5):
    """[kress] Study 2 [R]: normalised residual when the rope is LF times the notch's design length, the residual
    sway being the notch's gain at the detuned frequency: R(LF) = |N(j ω_n/sqrt(LF))|."""
    return notch_magnitude(1.0 / np.sqrt(np.asarray(length_factor, dtype=float)), zeta)
