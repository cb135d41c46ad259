"""[imu2020]'s identified crane model (eq. 21) and its control model (eq. 22), for checking the paper's claims
about design 2 and the notch on the paper's own model (transfer-function form, identified units).

eq. 21: s Θ1(s) / V(s) = (b4 s⁴ + b3 s³ + b2 s² + b1 s + b0) / (s⁴ + a3 s³ + a2 s² + a1 s + a0) with the printed
θ = [b4 … b0, a3 … a0]. Its poles are the two modes (ω1 = 1.7372, ω2 = 6.4870 rad/s); the zeros a lightly damped
low pair (0.2898 rad/s) and a right-half-plane pair (8.37 rad/s). The control model (eq. 22) replaces the low
zero pair by s² and mirrors the RHP pair into the left half plane.

With the law a = −k1 θ1 − k2 θ̇1 − k3 v, v̇ = a, and the notch N = nN/dN on the sway part, the closed loop is
χ(s) = (s² + k3 s) dN den + (k1 + k2 s) nN num (divided by the s that the integrator/zero pair shares) —
affine in k, so three poles are placed exactly by three real linear equations.
"""
from __future__ import annotations

import numpy as np

from .partial_state import NOTCH_DAMPING, Notch, butterworth_poles

#: [imu2020] eq. 21, the identified parameter vector θ (printed)
THETA = (-5.88e-5, 1.08e-4, -4.12e-3, -1.75e-4, -3.46e-4, 0.0921, 45.1, 0.51, 127.0)


def identified() -> tuple[np.ndarray, np.ndarray]:
    return np.array(THETA[:5]), np.r_[1.0, THETA[5:]]


def control_model() -> tuple[np.ndarray, np.ndarray]:
    """eq. 22: low zero pair → s², RHP zero pair mirrored; same leading coefficient."""
    num, den = identified()
    z = np.roots(num)
    high = [complex(-abs(q.real), q.imag) for q in z if abs(q) > 1.0]
    return num[0] * np.real(np.poly(high + [0.0, 0.0])), den


def modes() -> tuple[np.ndarray, np.ndarray]:
    """(ω_i, ζ_i) of the identified denominator, ascending."""
    p = np.roots(identified()[1])
    p = p[p.imag > 0]
    p = p[np.argsort(np.abs(p))]
    return np.abs(p), -p.real / np.abs(p)


def mode2_notch(zeta_pole: float = NOTCH_DAMPING) -> Notch:
    w, z = modes()
    return Notch(float(w[1]), float(z[1]), zeta_pole)


def _closed_loop(k: np.ndarray, num, den, notch: Notch | None) -> np.ndarray:
    nN, dN = notch.tf() if notch is not None else (np.array([1.0]), np.array([1.0]))
    chi = np.polyadd(np.polymul(np.polymul([1.0, k[2], 0.0], dN), den), np.polymul(np.polymul([k[1], k[0]], nN), num))
    chi = np.polydiv(chi, [1.0, 0.0])[0]  # the common factor s (eq. 22's s² zero pair against the integrator)
    return np.sort_complex(np.roots(chi))


def design2(omega_d: float, notch: Notch | None) -> tuple[np.ndarray, np.ndarray]:
    """(k, closed-loop poles) of design 2 on the control model."""
    num, den = control_model()
    nN, dN = notch.tf() if notch is not None else (np.array([1.0]), np.array([1.0]))
    a, d = np.polymul(nN, num), np.polymul(dN, den)
    rows, rhs = [], []
    P = butterworth_poles(omega_d)
    for q in P[P.imag >= 0]:
        r = np.array([np.polyval(a, q), q * np.polyval(a, q), q * np.polyval(d, q)])
        b = -q * q * np.polyval(d, q)
        rows.append(r.real)
        rhs.append(b.real)
        if abs(q.imag) > 1e-12:
            rows.append(r.imag)
            rhs.append(b.imag)
    k = np.linalg.solve(np.array(rows), np.array(rhs))
    return k, _closed_loop(k, num, den, notch)
