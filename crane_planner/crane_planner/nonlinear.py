"""Predictions on the crane's nonlinear model, and refinement of a plan's timing on it.

The plan's sampled axis accelerations (zero-order hold, as a drive applies them) run through crane_sim's
compiled plant (:func:`crane_sim.offline.run_acceleration_profile`): ``planar`` for one travel axis,
``gantry_3d`` when the bridge moves, ``planar_hoist`` when the rope length changes, ``double_pendulum`` for a
hook block + load. The residual is crane_sim's metric: the largest |sway| over three periods (first mode, final
rope length) after the move; sway is the magnitude over x and y.

Refinement (``refine_nonlinear``): the large-amplitude pendulum swings slower than sqrt(g/l) (ω(θ0) ≈
ω(1 − θ0²/16)), so a plan designed on the linear model leaves a residual that grows with the peak sway. The
plan is re-designed for the frequencies s·ω_i with one scale s, chosen on the nonlinear model: batches of
candidate s are simulated at once to the end of the move (residual amplitude from the final state), the
V-shaped minimum is located by a line fit on each side, and the best candidate (s = 1 included) is kept and
simulated in full.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any, Callable

import numpy as np
from crane_description import Crane

from .plan import Plan

#: physics step of the predictions (crane_sim's default RK4 step)
PHYSICS_DT = 1e-3


#: the longest plan (s) and the coarsest sampling (s) the nonlinear prediction simulates
MAX_DURATION_S, MAX_SAMPLE_PERIOD_S = 600.0, 0.1


def cannot_simulate(plan: Plan) -> str:
    """Why ``plan`` is not simulated ("" when it is): very long plans or very coarse samples."""
    if plan.duration > MAX_DURATION_S:
        return f"the plan lasts {plan.duration:.4g} s (> {MAX_DURATION_S:g} s)"
    if plan.dt > MAX_SAMPLE_PERIOD_S or plan.dt <= 0.0:
        return f"sample period {plan.dt:.4g} s is not in (0, {MAX_SAMPLE_PERIOD_S:g}] s"
    return ""


def sim_model(plan: Plan, crane: Crane) -> str:
    if crane.hook is not None:
        return "double_pendulum"
    if "bridge" in plan.axes:
        return "gantry_3d"
    if "hoist" in plan.axes:
        return "planar_hoist"
    return "planar"


def _inputs(plans: list[Plan]) -> tuple[np.ndarray, dict[str, np.ndarray], float]:
    dt = plans[0].dt
    k = max(2, max(len(next(iter(p.axes.values())).t) for p in plans))
    names = sorted({a for p in plans for a in p.axes})
    acc = {a: np.zeros((len(plans), k)) for a in names}
    for i, p in enumerate(plans):
        for a, ax in p.axes.items():
            acc[a][i, :len(ax.acceleration)] = ax.acceleration
    return np.arange(k) * dt, acc, dt


def simulate_plans(plans: list[Plan], crane: Crane, physics_dt: float = PHYSICS_DT,
                   rope_length: float | None = None) -> list[dict[str, Any]]:
    """Nonlinear max and residual sway of plans that share the sampling period, model and start rope length
    ``rope_length`` (default the first plan's design length; one batched integration). One dict per plan."""
    from crane_sim.offline import run_acceleration_profile  # noqa: PLC0415 (crane_sim only when predicting)

    t0 = time.perf_counter()
    length = plans[0].rope_length if rope_length is None else rope_length
    model = sim_model(plans[0], crane)
    t, acc, dt = _inputs(plans)
    if "hoist" in acc:
        l_end = min(float(p.axes["hoist"].position[-1]) if "hoist" in p.axes else p.rope_length for p in plans)
    else:
        l_end = length
    if crane.hook is not None and "hoist" not in acc:
        from crane_description import double_pendulum_modes  # noqa: PLC0415

        w_end = double_pendulum_modes(crane.hook.mass, crane.payload.mass, l_end, crane.hook.sling_length,
                                      crane.gravity)[0]
    else:
        w_end = math.sqrt(crane.gravity / l_end)
    extra = 3.0 * 2.0 * math.pi / w_end + 2.0 * dt
    step = physics_dt if dt >= physics_dt else dt
    if dt > step:
        step = dt / max(1, round(dt / step))
    single = len(plans) == 1
    spec = {a: (v[0] if single else v) for a, v in acc.items()}
    res = run_acceleration_profile(crane, t, spec, model=model, rope_length=length,
                                   physics_dt=step, interpolation="zoh", extra_time=extra)
    out = []
    for i in range(len(plans)):
        sel = (lambda a: float(np.atleast_1d(a)[0])) if single else (lambda a, i=i: float(a[i]))
        row = {"model": model, "physics_dt": step, "max_sway": sel(res.max_sway(during_move=True)),
               "residual_sway": sel(res.residual_sway())}
        if res.has_load_pendulum:
            row["load_max_sway"] = sel(res.max_sway(load=True, during_move=True))
            row["load_residual_sway"] = sel(res.residual_sway(load=True))
        out.append(row)
    ms = 1e3 * (time.perf_counter() - t0)
    for row in out:
        row["compute_ms"] = ms
    return out


def worst(row: dict[str, Any]) -> float:
    return max(row["residual_sway"], row.get("load_residual_sway", 0.0))


def with_nonlinear(plan: Plan, crane: Crane, rope_length: float | None = None) -> Plan:
    """``plan`` with its nonlinear predictions, simulated at ``rope_length`` (default its design length)."""
    return replace(plan, nonlinear=simulate_plans([plan], crane, rope_length=rope_length)[0])


#: physics step of the refinement's candidate runs (at most; a divisor of the plan's sample period)
REFINE_PHYSICS_DT = 0.01


def final_amplitudes(plans: list[Plan], crane: Crane, rope_length: float | None = None) -> np.ndarray:
    """rad: residual amplitude of each plan from the state at the end of the move only (cheap: no rest
    simulated). Fixed-length pendulum after the move: cos θ0 = cos θ − θ'² l/(2g) (energy, exact for the planar
    pendulum; per x and y for the spherical one); hook block + load: the linear modal envelope of the final
    state (:mod:`crane_planner.modal`). The refinement's criterion; the reported prediction is
    :func:`simulate_plans`."""
    from crane_sim.offline import run_acceleration_profile  # noqa: PLC0415

    length = plans[0].rope_length if rope_length is None else rope_length
    t, acc, dt = _inputs(plans)
    step = dt / max(1, math.ceil(dt / REFINE_PHYSICS_DT - 1e-9))
    res = run_acceleration_profile(crane, t, {a: (v[0] if len(plans) == 1 else v) for a, v in acc.items()},
                                   model=sim_model(plans[0], crane), rope_length=length, physics_dt=step,
                                   interpolation="zoh", extra_time=0.0)
    end = lambda a: np.atleast_1d(np.asarray(a)[..., -1])  # noqa: E731
    g = crane.gravity
    if res.has_load_pendulum:
        from .modal import model_for  # noqa: PLC0415

        m = model_for(float(np.mean(end(res.rope_length))), g, (crane.hook.mass, crane.payload.mass,
                                                                  crane.hook.sling_length))
        vinv = np.linalg.inv(m.shapes)
        out = np.zeros(len(plans))
        for ax in ("x", "y"):
            th = np.stack([end(getattr(res, f"sway_{ax}")), end(getattr(res, f"load_sway_{ax}"))])
            rate = np.stack([end(getattr(res, f"sway_{ax}_rate")), end(getattr(res, f"load_sway_{ax}_rate"))])
            q, qd = vinv @ th, vinv @ rate
            amp = np.sqrt(q**2 + (qd / m.omegas[:, None]) ** 2)
            out = np.maximum(out, np.max(np.abs(m.shapes) @ amp, axis=0))
        return out
    l_end = end(res.rope_length)
    out = np.zeros(len(plans))
    for ax in ("x", "y"):
        th, rate = end(getattr(res, f"sway_{ax}")), end(getattr(res, f"sway_{ax}_rate"))
        out = np.hypot(out, np.arccos(np.clip(np.cos(th) - rate**2 * l_end / (2.0 * g), -1.0, 1.0)))
    return out


def _evaluate(replan: Callable[[float], Plan], crane: Crane, scales: np.ndarray, rope_length: float | None):
    cands = [replan(float(x)) for x in scales]
    if len({(c.dt, len(next(iter(c.axes.values())).t)) for c in cands}) == 1 or \
            len({c.dt for c in cands}) == 1:
        return cands, final_amplitudes(cands, crane, rope_length)
    return cands, np.array([final_amplitudes([c], crane, rope_length)[0] for c in cands])


def refine(replan: Callable[[float], Plan], crane: Crane, base: Plan, tolerance: float | None = None,
           span: float = 0.04, points: int = 7, rope_length: float | None = None,
           replan2: Callable[[float, float], Plan] | None = None) -> tuple[Plan, dict[str, Any]]:
    """Re-design with frequency scale s (``replan(s)``) so the nonlinear residual is smallest: a coarse batch
    over [1 − span, 1 + span/4], a fine batch around its best, and the V-shaped minimum fitted through the
    best fine point's neighbours, each candidate judged by :func:`final_amplitudes` (one batched run to the end
    of the move). The winner is then simulated in full (:func:`simulate_plans`). Returns (plan with its
    ``nonlinear`` predictions, refinement report). With ``replan2(s, d)`` (shapers: the deceleration ramp
    shaped at d × the acceleration's frequency) and a ``tolerance`` the scale alone does not meet, a local
    3 × 7 search over (s, d), narrowed three times, follows.
    """
    t0 = time.perf_counter()
    nominal_amp = float(final_amplitudes([base], crane, rope_length)[0])
    if tolerance is not None and nominal_amp <= tolerance:
        row = simulate_plans([base], crane, rope_length=rope_length)[0]
        if worst(row) <= tolerance:
            return replace(base, nonlinear=row), {"scale": 1.0, "evaluations": 1, "skipped": "within tolerance"}
    best = (nominal_amp, 1.0, base)
    coarse = np.linspace(1.0 - span, 1.0 + span / 4.0, points)
    step = float(coarse[1] - coarse[0])
    evaluations = 1
    for scales in (coarse, None):
        if scales is None:
            scales = best[1] + step * np.linspace(-1.0, 1.0, 5)
        cands, r = _evaluate(replan, crane, scales, rope_length)
        evaluations += len(scales)
        i = int(np.argmin(r))
        if r[i] < best[0]:
            best = (float(r[i]), float(scales[i]), cands[i])
        step = float(scales[1] - scales[0])
    if 0 < i < len(scales) - 1:  # V-shaped minimum: intersect the lines through the neighbours on each side
        (s0, s1, s2), (r0, r1, r2) = scales[i - 1:i + 2], r[i - 1:i + 2]
        left, right = (r1 - r0) / (s1 - s0), (r2 - r1) / (s2 - s1)
        if left < 0 < right:
            s_star = (r2 - r0 + left * s0 - right * s2) / (left - right)
            if s0 < s_star < s2:
                p = replan(float(s_star))
                evaluations += 1
                amp = float(final_amplitudes([p], crane, rope_length)[0])
                if amp < best[0]:
                    best = (amp, float(s_star), p)
    decel = 1.0
    if replan2 is not None and tolerance is not None and best[0] > tolerance:
        # second knob: the deceleration ramp's shaper frequency relative to the acceleration's (two timings
        # can cancel a 2-D residual vector that one scale cannot)
        s_best, d_best, width = best[1], 1.0, span / 2.0
        for _ in range(3):
            grid = [(float(a), float(b)) for a in s_best + step * np.linspace(-1.0, 1.0, 3)
                    for b in d_best + width * np.linspace(-1.0, 1.0, 7)]
            cands = [replan2(a, b) for a, b in grid]
            r = final_amplitudes(cands, crane, rope_length)
            evaluations += len(grid)
            i = int(np.argmin(r))
            if r[i] < best[0]:
                best = (float(r[i]), grid[i][0], cands[i])
                s_best, d_best = grid[i]
            width, step = width / 3.0, step / 2.0
        decel = d_best
    row = simulate_plans([best[2]], crane, rope_length=rope_length)[0]
    report = {"scale": best[1], "decel_scale": decel, "evaluations": evaluations, "nominal_amplitude": nominal_amp,
              "refined_amplitude": best[0], "refined_residual": worst(row),
              "compute_ms": 1e3 * (time.perf_counter() - t0)}
    return replace(best[2], nonlinear=row), report
