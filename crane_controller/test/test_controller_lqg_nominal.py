"""The lqr nominal's nonlinear pendulum step (LqgAxis._nonlinear_nominal, [hoang2014] eq. 2 with the trolley
acceleration as input) against a plain fine-step RK4 of the same ODE: the velocity drive's lag solved exactly on
each constant-command piece (ornl_overhead, ideal drive τ = 1 ms, with a command latency that splits the period),
the force drive unchanged (hoang_lab); from a 20° swing under full-rate speed steps and reversals. Measured over
20 s of such driving: 1e-5–4e-5° from a 20 µs RK4, at 0.16–0.2 ms of CPU per 20 ms step (0.6 ms before)."""
import math

import numpy as np
import pytest
from crane_description import load

from crane_controller import lqg


def _reference(x, u_pieces, g, l, tau, h):
    """[p, v, θ, θ̇] after the (duration, command) pieces; RK4 with steps ≤ h on all four states."""
    p, v, th, w = (float(c) for c in x)
    for dur, u in u_pieces:
        m = max(1, int(math.ceil(dur / h)))
        hs = dur / m
        for _ in range(m):
            ks = []
            for c in (0.0, 0.5, 0.5, 1.0):
                _, dv_, dth, dw = ks[-1] if ks else (0.0, 0.0, 0.0, 0.0)
                vs, ths = v + c * hs * dv_, th + c * hs * dth
                ws = w + c * hs * dw
                a = u if tau is None else (u - vs) / tau
                ks.append((vs, a, ws, -(g / l) * math.sin(ths) - (a / l) * math.cos(ths)))
            p += hs / 6 * (ks[0][0] + 2 * ks[1][0] + 2 * ks[2][0] + ks[3][0])
            v += hs / 6 * (ks[0][1] + 2 * ks[1][1] + 2 * ks[2][1] + ks[3][1])
            th += hs / 6 * (ks[0][2] + 2 * ks[1][2] + 2 * ks[2][2] + ks[3][2])
            w += hs / 6 * (ks[0][3] + 2 * ks[1][3] + 2 * ks[2][3] + ks[3][3])
    return np.array([p, v, th, w])


@pytest.mark.parametrize("name,kind,latency", [("ornl_overhead", "velocity", 0.013), ("ornl_overhead", "velocity", 0.0),
                                               ("hoang_lab", "force", 0.0)])
def test_nonlinear_nominal_matches_a_fine_rk4(name, kind, latency):
    crane = load(name)
    dt = 0.02
    ax = lqg.LqgAxis(crane, "trolley", kind, dt, latency)
    ax.reset(1.0, 0.0)
    ax.z_nom[2] = math.radians(20.0)  # a large swing, where sin θ ≠ θ
    lim = crane.trolley.limits
    rng = np.random.default_rng(3)
    tau = None if kind == "force" else max(crane.trolley.drive.time_constant, lqg.IDEAL_DRIVE_LAG)
    x = ax.z_nom[:4].copy()
    hist = [0.0, 0.0]  # the commands the latency delays (u_{k-1}, u_{k-2})
    v, worst, swing = 0.0, 0.0, 0.0
    for k in range(int(1.5 / dt)):  # full-rate speed steps and reversals
        if k % 20 == 0:
            target = rng.choice([-1.0, 1.0]) * lim.max_velocity
        dv = max(-lim.max_acceleration * dt, min(lim.max_acceleration * dt, target - v))
        u = (v + dv) if kind == "velocity" else dv / dt
        v += dv
        r = latency - math.floor(latency / dt + 1e-9) * dt
        pieces = [(r, hist[0]), (dt - r, u)] if r > 1e-9 else [(dt, u)]
        x = _reference(x, pieces, crane.gravity, ax.d.rope_length, tau, 1e-4)
        ax.advance(u, 0.0)
        hist = [u, hist[0]]
        worst = max(worst, abs(ax.z_nom[2] - x[2]), abs(ax.z_nom[3] - x[3]) * dt)
        swing = max(swing, abs(x[2]))
        assert ax.z_nom[0] == pytest.approx(x[0], abs=1e-9) and ax.z_nom[1] == pytest.approx(x[1], abs=1e-9)
    assert swing > math.radians(15.0)
    assert worst <= math.radians(2e-4), math.degrees(worst)
