"""The lqr nominal's nonlinear pendulum step (ROS-free; :class:`crane_controller.lqg.LqgAxis`): [hoang2014]
eq. 2 over one control period with the trolley acceleration as input, the delayed commands as
:func:`crane_controller.lqg.discretise` models them."""
from __future__ import annotations

import math

import numpy as np

IDEAL_DRIVE_LAG = 1e-3  #: s, τ used for an ideal velocity drive (the simulator's physics step)
#: the nominal's lagged pieces (:func:`_lagged_piece`): (up to span × τ, steps of step × τ) while the lag's
#: acceleration decays (e^−16 = 1e−7 of it is left after 16 τ)
FAST_GRID = ((8.0, 0.25), (16.0, 1.0))


def nonlinear_step(crane, axis: str, d, dt: float, latency: float, z_nom: np.ndarray, u_now: float,
                   substeps: int = 8) -> np.ndarray:
    """[p, v, θ, θ̇] after one period of θ̈ = −(g/l) sin θ − (a/l) cos θ ([hoang2014] eq. 2 with the trolley
    acceleration a as input), the delayed commands applied as :func:`discretise` models them (the first r s of
    the period u_{k−D−1}, then u_{k−D}). Force drives: a = u, RK4 on the four states, ``substeps`` per period.
    Velocity drives: the lag v̇ = (u − v)/τ is solved exactly on each constant-command piece,
    v = u + (v0 − u) e^{−s/τ}, p likewise, so only the pendulum is integrated (RK4 with a(s) at its stage
    times): a grid of steps ≤ τ over the first 8 τ, where a(s) decays, then ``substeps`` per period. (RK4 on
    the stiff lag itself needed steps < 2.8 τ over the whole period: 40 substeps at 20 ms on an ideal drive,
    τ = 1 ms — 43 % of an operator feedback session's CPU.)"""
    h = dt
    D = int(math.floor(latency / h + 1e-9))
    r = latency - D * h
    r = 0.0 if r < 1e-9 * h else r
    past = z_nom[4:]
    u_at = lambda lag: u_now if lag == 0 else float(past[lag - 1])  # noqa: E731
    g, l = crane.gravity, d.rope_length
    x = z_nom[:4].copy()
    for dur, u in ((r, u_at(D + 1) if r else 0.0), (h - r, u_at(D))):
        if dur <= 0:
            continue
        if d.input == "acceleration":
            x = _rk4_force(x, u, dur, max(1, int(math.ceil(substeps * dur / h))), g, l)
        else:
            tau = max(crane.axis(axis).drive.time_constant, IDEAL_DRIVE_LAG)
            x = _lagged_piece(x, u, dur, tau, h / substeps, g, l)
    return x


def _rk4_force(x: np.ndarray, a: float, dur: float, m: int, g: float, l: float) -> np.ndarray:
    """[p, v, θ, θ̇] after ``dur`` s of trolley acceleration ``a``: RK4, ``m`` steps."""
    p, v, th, w = (float(c) for c in x)
    hs = dur / m
    gl, al = g / l, a / l
    f = lambda t_: -gl * math.sin(t_) - al * math.cos(t_)  # noqa: E731
    for _ in range(m):
        k1t, k1w = w, f(th)
        k2t, k2w = w + 0.5 * hs * k1w, f(th + 0.5 * hs * k1t)
        k3t, k3w = w + 0.5 * hs * k2w, f(th + 0.5 * hs * k2t)
        k4t, k4w = w + hs * k3w, f(th + hs * k3t)
        th += hs / 6 * (k1t + 2 * k2t + 2 * k3t + k4t)
        w += hs / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
    p += v * dur + 0.5 * a * dur * dur
    v += a * dur
    return np.array([p, v, th, w])


def _lagged_piece(x: np.ndarray, u: float, dur: float, tau: float, h_slow: float, g: float, l: float) -> np.ndarray:
    """[p, v, θ, θ̇] after ``dur`` s of the speed command ``u`` through the lag τ (see _nonlinear_nominal)."""
    p0, v0, th, w = (float(c) for c in x)
    dv = v0 - u
    grid, s0 = [], 0.0
    for span, step in FAST_GRID:  # (up to span·τ, steps of step·τ)
        end = min(dur, span * tau)
        if end > s0:
            m = max(1, int(math.ceil((end - s0) / (step * tau))))
            grid += [s0 + (end - s0) * (i + 1) / m for i in range(m)]
            s0 = end
    fast = s0
    if dur > fast:
        n = max(1, int(math.ceil((dur - fast) / h_slow)))
        grid += [fast + (dur - fast) * (i + 1) / n for i in range(n)]
    gl = g / l
    f = lambda s_, t_: -gl * math.sin(t_) + (dv / tau) * math.exp(-s_ / tau) / l * math.cos(t_)  # noqa: E731
    s0 = 0.0
    for s1 in grid:
        hs = s1 - s0
        k1t, k1w = w, f(s0, th)
        k2t, k2w = w + 0.5 * hs * k1w, f(s0 + 0.5 * hs, th + 0.5 * hs * k1t)
        k3t, k3w = w + 0.5 * hs * k2w, f(s0 + 0.5 * hs, th + 0.5 * hs * k2t)
        k4t, k4w = w + hs * k3w, f(s1, th + hs * k3t)
        th += hs / 6 * (k1t + 2 * k2t + 2 * k3t + k4t)
        w += hs / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
        s0 = s1
    e = math.exp(-dur / tau)
    return np.array([p0 + u * dur + dv * tau * (1.0 - e), u + dv * e, th, w])
