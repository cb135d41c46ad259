"""Reproduction of Kress & Noakes [kress]: Table 2 (stiction/Coulomb friction), the length-factor residual
curve (Fig. 3) and the steady-state angle, on this project's planar plant (crane_sim.registry "planar", the
trolley–pendulum of [hoang2014]/[kress] eq. 13 without the small-angle simplification) with crane_description "ornl_overhead"
(M = 1000 kg, m = 10 kg, L = 10 m, g = 10 m/s²).

Set-up [reconstructed]: the command is a force step F0 = (M+m)·g·0.1 (the force that gives the
printed ≈ 0.1 rad steady-state angle) through the notch prefilter of [kress] eq. (17),
N(s) = (s² + ωn²)/(s² + 2ζωn s + ωn²), ζ = 0.5, tuned to ωn² = (g/L)(1 + m/M) (eq. 20), discretized exactly (ZOH)
at the physics step with scipy.signal (the plant-side force command; crane_planner's notch filters the velocity
reference with a prewarped bilinear biquad instead; the analytic R(LF) is shared, crane_description.physics);
between samples the
continuous command is interpolated linearly (a staircase would delay its smooth part by dt/2 against the
initial jump and leave an O(ωn dt) residual), a quantized one is held. The trolley is
force-driven, stick–slip friction (crane_sim.friction) reduces the driving force; residual vibration =
peak-to-peak sway at steady state (``window`` s). Expected: ≈ 2 F_C/((M+m) g) = 1.98e-4 rad/N, because the
filtered command leaves no residual while the Coulomb force acts as an unfiltered step from the instant the
trolley breaks away (at t = 0: N's high-frequency gain is 1, so F0 > F_s breaks it away at once) — stiction only
decides *when* it breaks away.

Length factor / speed discretization ([kress] Sec. 3.2–3.3): the same force command on a rope LF·L (notch still
tuned to L), or with the notch output quantized N:1 (:class:`crane_sim.drives.SpeedQuantizer`, full scale F0);
normalized residual = residual amplitude (half peak-to-peak) / θ_ss.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy import signal

from crane_description.physics import force_input_frequency, length_factor_residual
from crane_description.reproduce import PRINTED, RECONSTRUCTED, Row

from .drives import SpeedQuantizer
from .friction import FrictionParams, StickSlipFriction
from .numeric_model import FORCE, AxisInput
from .registry import make_model
from .stepper import physics_step

CRANE = "ornl_overhead"
ZETA = 0.5  #: [kress] eq. (18) damping ratio
#: [kress] Table 2: (stiction/Coulomb ratio, stiction N, Coulomb N, residual rad)
TABLE2: tuple[tuple[str, float, float, float], ...] = (
    ("2/1", 50, 25, .005), ("2/1", 100, 50, .010), ("2/1", 200, 100, .020), ("2/1", 300, 150, .031),
    ("2/1", 400, 200, .042),
    ("1.5/1", 37.5, 25, .006), ("1.5/1", 50, 33.3, .007), ("1.5/1", 75, 50, .010), ("1.5/1", 100, 66.6, .013),
    ("1.5/1", 150, 100, .020), ("1.5/1", 200, 133.3, .024), ("1.5/1", 225, 150, .030), ("1.5/1", 300, 200, .040),
    ("1.5/1", 400, 266.6, .054),
    ("1/1", 25, 25, .005), ("1/1", 50, 50, .010), ("1/1", 100, 100, .020), ("1/1", 150, 150, .030),
    ("1/1", 200, 200, .040), ("1/1", 300, 300, .060), ("1/1", 400, 400, .080))
LENGTH_FACTORS = (0.5, 0.8, 0.9, 1.1, 1.2, 1.5, 2.0, 3.5)
STEP_ANGLE = 0.1  #: rad, θ_ss of Table 2 and of the steady-state row (the printed ≈ 0.1 rad)
SMALL_STEP_ANGLE = 0.01  #: rad, θ_ss of the normalized studies (Figs. 2-3, the linear model's regime)


def notch_filter(wn: float, zeta: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of [kress] eq. (17) discretized by ZOH at ``dt`` (exact for piecewise-constant commands)."""
    b, a, _ = signal.cont2discrete(([1.0, 0.0, wn * wn], [1.0, 2.0 * zeta * wn, wn * wn]), dt, method="zoh")
    return np.ravel(b), np.ravel(a)


def simulate(coulomb: Sequence[float] | float = 0.0, stiction: Sequence[float] | float = 0.0, *,
             length_factor: Sequence[float] | float = 1.0, speed_steps: Sequence[int] | int = 0,
             quantizer_mode: str = "round", step_angle: Sequence[float] | float = STEP_ANGLE,
             prefilter: Sequence[bool] | bool = True, t_end: float = 45.0, dt: float = 1e-2,
             crane: str = CRANE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Batched [kress] run (broadcast over coulomb, stiction, length_factor, speed_steps, step_angle,
    prefilter): returns (t (K,), sway (K, B), θ_ss (B,)). The force step is F0 = (M+m) g ``step_angle``
    (θ_ss = step_angle); speed_steps N > 0 quantizes the notch output N:1 of full scale F0 (0 = continuous);
    ``prefilter`` False applies the raw step (no notch). One batch costs about as much as one column: the
    per-step cost is Python's, so callers put every column they need into one run.

    Each step: the friction decides stick/slip from the plant's holding force (a prescribed zero acceleration);
    a stuck scenario gets its holding force (acceleration 0, velocity reset to 0), a sliding one the command plus
    the friction force. Sway is the model's sway_x (negative for a +x force).
    """
    model0 = make_model(crane, "planar")
    M, m, L, g = (float(model0.params[k]) for k in ("m_t", "m_p", "l", "g"))
    co, st, lf, ns, sa, pf = np.broadcast_arrays(*(np.atleast_1d(np.asarray(x, float)) for x in (
        coulomb, stiction, length_factor, speed_steps, step_angle, prefilter)))
    model = model0.with_params(l=L * lf) if np.any(lf != 1.0) else model0
    if not np.all(sa > 0.0):
        raise ValueError(f"step_angle must be > 0 rad, got {step_angle}")
    f0 = (M + m) * g * sa
    n = int(round(t_end / dt))
    b, a = notch_filter(force_input_frequency(M, m, L, g), ZETA, dt)
    unit = signal.lfilter(b, a, np.ones(n + 1))
    cmd = np.empty((n + 1,) + co.shape)
    for idx in np.ndindex(co.shape):
        shaped = f0[idx] * (unit if pf[idx] else np.ones(n + 1))
        steps = int(ns[idx])
        cmd[(slice(None),) + idx] = SpeedQuantizer(steps, f0[idx], quantizer_mode)(shaped) if steps else shaped
    # continuous commands: linear between samples; a quantized one is a staircase: held (ZOH)
    linear = ns == 0
    fric = StickSlipFriction(FrictionParams(0.0, co, st), shape=co.shape)
    q, qd = np.zeros(co.shape + (model.n,)), np.zeros(co.shape + (model.n,))
    sway = np.empty((n + 1,) + co.shape)
    sway[0] = q[..., model.index("sway_x")]
    friction = {"trolley": fric}
    for k in range(n):  # stuck scenarios hold their holding force
        end = None if not linear.any() else {
            "trolley": AxisInput(FORCE, cmd[k + 1] if linear.all() else np.where(linear, cmd[k + 1], cmd[k]))}
        q, qd, _ = physics_step(model, k * dt, q, qd, dt, {"trolley": AxisInput(FORCE, cmd[k])}, inputs_end=end,
                                friction=friction)
        sway[k + 1] = q[..., model.index("sway_x")]
    return np.arange(n + 1) * dt, sway, f0 / ((M + m) * g)


def peak_to_peak(t: np.ndarray, sway: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """rad: max − min of sway (K, B) over t in [window[0], window[1]]."""
    sel = (t >= window[0]) & (t <= window[1])
    return sway[sel].max(axis=0) - sway[sel].min(axis=0)


def table2(window: tuple[float, float] = (25.0, 45.0), **kwargs) -> list[dict]:
    """Residual p2p (rad) for every row of [kress] Table 2, one batched run."""
    st = [r[1] for r in TABLE2]
    co = [r[2] for r in TABLE2]
    t, sway, _ = simulate(co, st, t_end=window[1], **kwargs)
    return _table2_dicts(peak_to_peak(t, sway, window))


def _table2_dicts(residual: np.ndarray) -> list[dict]:
    return [dict(ratio=r[0], stiction=r[1], coulomb=r[2], paper=r[3], ours=float(x))
            for r, x in zip(TABLE2, residual)]


def normalized_residual(window: tuple[float, float] = (25.0, 45.0), step_angle: float = SMALL_STEP_ANGLE,
                        **kwargs) -> np.ndarray:
    """Half peak-to-peak sway over ``window`` divided by θ_ss ([kress] Figs. 2–3 normalization). [kress] runs these
    studies on its linear normalized model (eq. 19), so the default step is small (θ_ss = 0.01 rad): at 0.1 rad
    the pendulum's amplitude-dependent frequency detunes the notch by ~0.3 % (normalized residual 0.006)."""
    t, sway, theta_ss = simulate(t_end=window[1], step_angle=step_angle, **kwargs)
    return _normalized(peak_to_peak(t, sway, window), theta_ss)


def _normalized(p2p: np.ndarray, theta_ss: np.ndarray) -> np.ndarray:
    """Half peak-to-peak over θ_ss."""
    return p2p / 2.0 / theta_ss


def steady_state_angle(window: tuple[float, float] = (25.0, 45.0)) -> float:
    """rad: |mean sway| at steady state without friction ([kress]: "approximately 0.1 rad")."""
    t, sway, _ = simulate(t_end=window[1])
    return _steady_state(t, sway[:, 0], window)


def _steady_state(t: np.ndarray, sway: np.ndarray, window: tuple[float, float]) -> float:
    sel = (t >= window[0]) & (t <= window[1])
    return float(abs(sway[sel].mean()))


#: [kress] Sec. 3.2's speed discretizations N:1 and the notch on/off pair, studied beside the rows
SPEED_STEPS = (2, 3, 4, 5, 10, 20, 50)
PREFILTER = (True, False)


@dataclass(frozen=True)
class Studies:
    """Every [kress] study of this module, from one batched run (:func:`studies`)."""

    table2: np.ndarray  #: rad, residual p2p of each TABLE2 row
    length_factor: np.ndarray  #: normalized residual at each LENGTH_FACTORS
    steady_state: float  #: rad, |mean sway| of the force step without friction
    prefilter: np.ndarray  #: normalized residual with and without the notch (PREFILTER)
    speed_steps: np.ndarray  #: normalized residual at each SPEED_STEPS (notch output quantized N:1)


def studies(window: tuple[float, float] = (25.0, 45.0)) -> Studies:
    """Table 2, the length-factor curve, the steady state, the notch on/off and the speed discretizations as
    columns of one batched run: the same numbers as :func:`table2`, :func:`normalized_residual` and
    :func:`steady_state_angle` (a column does not depend on its neighbours: the tests check it), for the cost of
    one run — the per-step cost is Python's."""
    lfs = np.array(LENGTH_FACTORS)
    n2, nl, npf, nq = len(TABLE2), len(lfs), len(PREFILTER), len(SPEED_STEPS)
    rest = nl + 1 + npf + nq
    co = np.concatenate([[r[2] for r in TABLE2], np.zeros(rest)])
    st = np.concatenate([[r[1] for r in TABLE2], np.zeros(rest)])
    lf = np.concatenate([np.ones(n2), lfs, np.ones(1 + npf + nq)])
    step = np.concatenate([np.full(n2, STEP_ANGLE), np.full(nl, SMALL_STEP_ANGLE), [STEP_ANGLE],
                           np.full(npf + nq, SMALL_STEP_ANGLE)])
    pf = np.concatenate([np.ones(n2 + nl + 1, bool), PREFILTER, np.ones(nq, bool)])
    quant = np.concatenate([np.zeros(n2 + nl + 1 + npf, int), SPEED_STEPS])
    t, sway, theta_ss = simulate(co, st, length_factor=lf, step_angle=step, prefilter=pf, speed_steps=quant,
                                 t_end=window[1])
    p2p = peak_to_peak(t, sway, window)
    norm = _normalized(p2p, theta_ss)
    k = n2 + nl + 1
    return Studies(table2=p2p[:n2], length_factor=norm[n2:n2 + nl],
                   steady_state=_steady_state(t, sway[:, n2 + nl], window),
                   prefilter=norm[k:k + npf], speed_steps=norm[k + npf:])


def reproduce_rows(window: tuple[float, float] = (25.0, 45.0), found: Studies | None = None) -> list[Row]:
    """[kress] rows: Table 2 (21 printed residuals), the length-factor curve (8 points of the reconstructed
    analytic curve, crane_description.physics.length_factor_residual) and the steady-state angle, from
    :func:`studies` (``found``: its result, when the caller has it already)."""
    found = found if found is not None else studies(window)
    rows = []
    for r in _table2_dicts(found.table2):
        tol = max(0.15 * r["paper"], 0.002)
        rows.append(Row(source="[kress] Table 2", quantity=f"residual p2p, stiction/Coulomb {r['ratio']}, "
                        f"Fs {r['stiction']:g} N, Fc {r['coulomb']:g} N", ours=round(r["ours"], 6), unit="rad",
                        tolerance=round(tol, 6), provenance=PRINTED, paper=r["paper"],
                        why="paper prints 1-2 significant digits and not its friction law (ours: Karnopp "
                            "stick-slip); 15 % (at least 0.002 rad) still separates rows whose Coulomb force "
                            "differs by 25 N"))
    for x_lf, x in zip(LENGTH_FACTORS, found.length_factor):
        ref = float(length_factor_residual(x_lf, ZETA))
        rows.append(Row(source="[kress] Fig. 3", quantity=f"normalized residual at length factor {x_lf:g}",
                        ours=round(float(x), 6), unit="1", tolerance=round(0.05 * ref, 6), provenance=RECONSTRUCTED,
                        expected=round(ref, 6),
                        why="Fig. 3 is not printed as numbers: the reference is the notch's analytic residual "
                            "|N(j w/sqrt(LF))|; 5 % = the nonlinear plant's amplitude-dependent detuning"))
    rows.append(Row(source="[kress] Sec. 3", quantity="steady-state angle of the force step, no friction",
                    ours=round(found.steady_state, 6), unit="rad", tolerance=0.005,
                    provenance=PRINTED, paper=0.1,
                    why="paper: 'approximately 0.1 rad'; the step F0 = (M+m) g 0.1 is chosen for it, so the row "
                        "checks only the plant's statics", discriminating=False))
    return rows


rows = reproduce_rows  #: the name crane_sim.reproduce.ROW_PRODUCERS plugs in
