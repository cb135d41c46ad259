"""The linear pendulum's sway under a sampled trolley acceleration, exact per sample interval (the one copy: the
planner's predictions and the controller's nominal sway both use it).

    θ'' + 2 ζ ω θ' + ω² θ = −(ω² / g) a(t)        (ω² = g / l: θ'' + (g/l) θ = −a / l, [hoang2014] eq. 4)

``hold="zoh"``: each sample a_k holds over [t_k, t_k+1) (what a drive does with a sampled command; the planner's
convention). ``hold="linear"``: a(t) is interpolated linearly between samples (scipy.signal.lsim's default).
Per interval h the state x = (θ, θ') advances as x_{k+1} = Φ x_k + Γ₀ a_k + Γ₁ (a_{k+1} − a_k)/h, with Φ, Γ₀, Γ₁
read off the matrix exponential of the augmented system [[A, B, 0], [0, 0, 1], [0, 0, 0]] h — the same
discretisation lsim and cont2discrete(…, "zoh") use (a test checks both agree), without importing
scipy.signal (~1 s of a node's CPU). Grids may be non-uniform (one exponential per distinct interval).
"""
from __future__ import annotations

import numpy as np

HOLDS = ("zoh", "linear")


def _factors(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from scipy.linalg import expm  # scipy.linalg: ~0.3 s, loaded by the controller anyway

    M = np.zeros((4, 4))
    M[:2, :2], M[:2, 2] = A, B
    M[2, 3] = 1.0
    E = expm(M * h)
    return E[:2, :2], E[:2, 2], E[:2, 3]


def sway_response(t, accel, omega: float, gravity: float, damping: float = 0.0, hold: str = "zoh",
                  initial: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """(θ [rad], θ' [rad/s]) at the samples ``t`` [s] (increasing) for the acceleration samples ``accel``
    [m/s²]; ``omega`` [rad/s] the undamped frequency, ``damping`` ζ, ``initial`` (θ, θ') at t[0]."""
    if hold not in HOLDS:
        raise ValueError(f"hold: must be one of {', '.join(HOLDS)}, got {hold!r}")
    t = np.asarray(t, dtype=float)
    a = np.asarray(accel, dtype=float)
    if t.ndim != 1 or a.shape != t.shape:
        raise ValueError(f"t and accel: must be 1-D of the same length, got shapes {t.shape} and {a.shape}")
    if not (omega > 0 and gravity > 0):
        raise ValueError(f"omega and gravity: must be > 0, got {omega!r} and {gravity!r}")
    n = t.size
    theta, rate = np.zeros(n), np.zeros(n)
    if n == 0:
        return theta, rate
    x0, x1 = float(initial[0]), float(initial[1])
    theta[0], rate[0] = x0, x1
    if n == 1:
        return theta, rate
    h = np.diff(t)
    if np.any(h <= 0):
        raise ValueError("t: must be strictly increasing")
    A = np.array([[0.0, 1.0], [-omega**2, -2.0 * damping * omega]])
    B = np.array([0.0, -omega**2 / gravity])
    factors: dict[float, tuple] = {}
    linear = hold == "linear"
    for k in range(n - 1):
        hk = float(h[k])
        f = factors.get(hk)
        if f is None:
            Phi, G0, G1 = _factors(A, B, hk)
            f = factors[hk] = (*Phi.ravel().tolist(), *G0.tolist(), *(G1 / hk).tolist())
        p00, p01, p10, p11, g0a, g0b, g1a, g1b = f
        u = float(a[k])
        du = float(a[k + 1]) - u if linear else 0.0
        x0, x1 = (p00 * x0 + p01 * x1 + g0a * u + g1a * du, p10 * x0 + p11 * x1 + g0b * u + g1b * du)
        theta[k + 1], rate[k + 1] = x0, x1
    return theta, rate
