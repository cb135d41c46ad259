"""Reproduction rows of [yusop2006]: ``rows() -> list[Row]`` (crane_description.reproduce) for
:mod:`crane_planner.reproduce`.

- Table 3.1: peaks of the normalised velocity and acceleration of the third-order exponential (1.18, 2.15).
- Table 5.2: overshoot of [yusop2006]'s spring-mass-damper (M = 1 kg, K = 800 N/m, C = 9 N s/m; ω_n 28.28 rad/s,
  ζ 0.159) driven by the exact shaped input of eq 3.15 at β = 2 *designed* with a ζ that is off by ±20/40 %
  (the plant keeps ζ = 0.159) — the reading that reproduces the table's ordering (reconstructed).
- Table 5.3: 2 % settling time with α = 2.15 1/s, the input designed for an ω_n off by ±20/40 % (reconstructed).
- Sec. 5.4 / Fig. 5.16: residual peak-to-peak sway on the nonlinear force-driven crane (M 1 kg, m 0.8 kg,
  l 0.305 m): bang-bang ±1.8 N for 1 s each vs the eq 4.30 force f = (M+m) α² X_E (6u − 9u⁴) e^{−u³} for a
  1 m move; α is not printed — α = 0.6 1/s reproduces (reconstructed) (the plant is crane_sim's, not a copy).
The spring-mass-damper is a tiny LTI system simulated with scipy.signal.lsim (not the crane plant).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import signal

from crane_description.reproduce import PRINTED, Row, reproduce_main

from .methods.inverse_dynamics import PEAK_ACCELERATION, PEAK_VELOCITY, normalized_motion, shaped_input

SMD_MASS, SMD_STIFFNESS, SMD_DAMPING = 1.0, 800.0, 9.0  #: [yusop2006] Sec. 5.3 (kg, N/m, N s/m)
#: α used for the crane comparison of Sec. 5.4 (not printed; reconstructed)
CRANE_ALPHA = 0.6
BANG_BANG_FORCE, BANG_BANG_TIME = 1.8, 1.0  #: N, s per half ([yusop2006] Sec. 5.4.4)


def _smd() -> tuple[float, float]:
    wn = math.sqrt(SMD_STIFFNESS / SMD_MASS)
    return wn, SMD_DAMPING / (2.0 * math.sqrt(SMD_STIFFNESS * SMD_MASS))


def smd_response(alpha: float, design_omega: float, design_zeta: float, *, duration: float = 3.0,
                 samples: int = 30_001) -> tuple[np.ndarray, np.ndarray]:
    """(t, x/X_E) of [yusop2006]'s spring-mass-damper for the exact shaped input (eq 3.15) designed for
    (``design_omega``, ``design_zeta``) with speed ``alpha``."""
    wn, zeta = _smd()
    t = np.linspace(0.0, duration, samples)
    f = shaped_input(alpha * t, design_omega / alpha, design_zeta, exact=True)
    _, y, _ = signal.lsim(([wn**2], [1.0, 2.0 * zeta * wn, wn**2]), f, t)
    return t, y


def overshoot_percent(y: np.ndarray) -> float:
    return float(max(0.0, y.max() - 1.0) * 100.0)


def settling_time(t: np.ndarray, y: np.ndarray, band: float = 0.02) -> float:
    """s: first time after which |y − 1| stays within ``band``."""
    out = np.nonzero(np.abs(y - 1.0) > band)[0]
    return float(t[out[-1] + 1]) if len(out) else 0.0


def crane_residual_p2p(force: np.ndarray, t: np.ndarray, after: float) -> float:
    """rad: peak-to-peak sway after ``after`` s on crane_sim's nonlinear planar yusop_lab crane, force input."""
    from crane_description import load  # noqa: PLC0415 (only the crane rows need the plant)
    from crane_sim.offline import run_commands  # noqa: PLC0415

    res = run_commands(load("yusop_lab"), t, {"trolley": ("force", force)})
    sel = res.t >= after
    return float(res.sway_x[sel].max() - res.sway_x[sel].min())


def crane_forces(t: np.ndarray, alpha: float = CRANE_ALPHA, distance: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(bang-bang force, eq 4.30 force) in N on ``t`` for [yusop2006]'s crane (M + m = 1.8 kg)."""
    total_mass = 1.0 + 0.8
    bang = np.where(t < BANG_BANG_TIME, BANG_BANG_FORCE, np.where(t < 2 * BANG_BANG_TIME, -BANG_BANG_FORCE, 0.0))
    u = alpha * t
    inverse = total_mass * alpha**2 * distance * normalized_motion(u, 2)
    return bang, inverse


def rows(include_plant: bool = True) -> list[Row]:
    out: list[Row] = []
    src = "[yusop2006] Table 3.1"
    out.append(Row(src, "peak normalised velocity max X'(u)", PEAK_VELOCITY, "-", 0.005, PRINTED, paper=1.18,
                   why="printed to 2 decimals"))
    out.append(Row(src, "peak normalised acceleration max X''(u)", PEAK_ACCELERATION, "-", 0.005, PRINTED,
                   paper=2.15, why="printed to 2 decimals"))
    wn, zeta = _smd()
    for err, paper_os in ((-0.2, 2.34), (0.2, 3.31), (-0.4, 4.67), (0.4, 7.0)):
        t, y = smd_response(wn / 2.0, wn, zeta * (1 + err))
        out.append(Row("[yusop2006] Table 5.2", f"overshoot, beta=2, design zeta {err:+.0%}", overshoot_percent(y),
                       "%", 0.6, PRINTED, paper=paper_os,
                       why="the table's reading (design ζ off, plant ζ kept) is reconstructed; the values grow "
                           "2.3 → 7 %, so ±0.6 % separates every row from its neighbours"))
    t, y = smd_response(wn / 2.0, wn, zeta)
    out.append(Row("[yusop2006] Table 5.2", "settling time (2 %), beta=2, exact zeta", settling_time(t, y), "s",
                   0.015, PRINTED, paper=0.12, why="printed to 2 decimals; 2 % band crossing on a 0.1 ms grid"))
    for err, paper_ts in ((-0.2, 0.74), (0.0, 0.744), (0.2, 0.72), (-0.4, 0.74), (0.4, 0.72)):
        t, y = smd_response(2.15, wn * (1 + err), zeta)
        out.append(Row("[yusop2006] Table 5.3", f"settling time (2 %), alpha=2.15, design wn {err:+.0%}",
                       settling_time(t, y), "s", 0.03, PRINTED, paper=paper_ts, discriminating=False,
                       why="the paper's values span only 0.024 s (0.72–0.744 s) over ±40 % ω_n error and ours "
                           "0.029 s: ±0.03 s cannot tell a design error from none (a constant would pass); the "
                           "table shows the settling time is insensitive to ω_n"))
    if include_plant:
        t = np.arange(0.0, 8.0, 1e-3)
        bang, inverse = crane_forces(t)
        p2p_bang = crane_residual_p2p(bang, t, 2.0 * BANG_BANG_TIME)
        p2p_inv = crane_residual_p2p(inverse, t, 3.0)
        src = "[yusop2006] Sec. 5.4, Fig. 5.16"
        out.append(Row(src, "bang-bang residual sway peak-to-peak (+-1.8 N, 1 s each)", p2p_bang, "rad", 0.028,
                       PRINTED, paper=0.28, why="10 % of a value read from a plot"))
        out.append(Row(src, f"inverse dynamics residual sway peak-to-peak (eq 4.30, alpha {CRANE_ALPHA} "
                       f"reconstructed)", p2p_inv, "rad", 0.0057, PRINTED, paper=0.038,
                       why="15 %: α is not printed, 0.6 1/s is reconstructed"))
        out.append(Row(src, "sway reduction inverse dynamics vs bang-bang", 100.0 * (1.0 - p2p_inv / p2p_bang), "%",
                       3.0, PRINTED, paper=86.4, why="follows from the two rows above"))
    return out


if __name__ == "__main__":
    raise SystemExit(reproduce_main(rows, "crane_planner repro_yusop2006"))
