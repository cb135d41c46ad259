"""Two-axis moves (trolley and bridge together) and moves with hoisting during travel.

Two travel axes: the move is planned once along the straight path (distance D = |Δ|, limits
v = min_i v_i/|u_i|, a = min_i a_i/|u_i| for the unit direction u) with the requested method and projected
onto each axis; the linear sway is decoupled per axis, so each axis' sway is u_i times the path sway and every
prediction of the path plan holds for the sway magnitude.

Hoisting during travel (goal contains ``hoist``): the rope length follows a hoist trapezoid l(t) (hoist limits,
starting with the travel unless ``options["hoist_start"]`` s), so the pendulum frequency ω(t) = sqrt(g/l(t))
changes during the move. Shaped methods use *time-varying shaper timing*: each step of the base trapezoid at τ is
split into the shaper's impulses placed where the accumulated pendulum phase Φ(t) = ∫ω dt has advanced by the
shaper's phase offsets (ω t_k of the constant-length shaper, e.g. π for ZV), i.e. t = Φ⁻¹(Φ(τ) + ω t_k). The
deceleration start is then solved so the travel ends exactly at the goal. Predictions integrate the linearised
hoisting pendulum l θ'' + 2 l' θ' + g θ = −a ([yusop2006]) along the planned l(t); the residual is evaluated at the
final rope length, and the residual-vs-ratio curve scales l(t) by 1/r².
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from crane_description import Crane

from .. import pendulum
from ..plan import AxisTrajectory, Plan, PlanningError
from ..profiles import StepProfile, rigid_body_time, sample_grid, step_profile, trapezoid
from ..request import TRAVEL_AXES, PlanRequest, design_rope_length, frequency_scale, moved_axes, start_position
from ..shapers import build_shaper
from .common import held_acceleration



def _path(request: PlanRequest, crane: Crane, travel: list[str]):
    deltas = {a: float(request.goal[a]) - start_position(request, crane, a) for a in travel}
    dist = math.hypot(*deltas.values())
    unit = {a: d / dist for a, d in deltas.items()}
    v = min((request.v_max or crane.axis(a).limits.max_velocity) / abs(u) for a, u in unit.items() if u)
    acc = min((request.a_max or crane.axis(a).limits.max_acceleration) / abs(u) for a, u in unit.items() if u)
    return dist, unit, v, acc


def _project(path_axis: AxisTrajectory, unit: dict[str, float], starts: dict[str, float]) -> dict[str, AxisTrajectory]:
    disp = path_axis.position - path_axis.position[0]
    return {a: AxisTrajectory(t=path_axis.t, position=starts[a] + u * disp, velocity=u * path_axis.velocity,
                              acceleration=u * path_axis.acceleration,
                              exact={"path": path_axis.exact, "direction": u}) for a, u in unit.items()}


def plan_multi(request: PlanRequest, crane: Crane, method_fn) -> Plan:
    """Plan a two-axis and/or hoisting move (see the module docstring)."""
    axes = moved_axes(request, crane)
    travel = [a for a in axes if a in TRAVEL_AXES]
    if "hoist" in axes:
        return plan_hoisting(request, crane, travel)
    dist, unit, v, acc = _path(request, crane, travel)
    path_req = replace(request, goal={"trolley": dist}, start={"trolley": 0.0}, v_max=v, a_max=acc,
                       rope_length=design_rope_length(request, crane))
    p = method_fn(path_req, crane)
    starts = {a: start_position(request, crane, a) for a in travel}
    params = dict(p.parameters, direction=unit, path_distance=dist, path_v_max=v, path_a_max=acc)
    return replace(p, axes=_project(p.axes["trolley"], unit, starts), parameters=params,
                   rigid_body_time=max(rigid_body_time(float(request.goal[a]) - starts[a],
                                                       request.v_max or crane.axis(a).limits.max_velocity,
                                                       request.a_max or crane.axis(a).limits.max_acceleration)
                                       for a in travel))


def _phase_warp(t_fine: np.ndarray, omega: np.ndarray):
    """(Φ(t), Φ⁻¹) with Φ = ∫ω dt on ``t_fine``, extrapolated with the end frequencies."""
    phi = np.concatenate(([0.0], np.cumsum(0.5 * (omega[1:] + omega[:-1]) * np.diff(t_fine))))

    def fwd(t):
        t = np.asarray(t, float)
        inside = np.interp(t, t_fine, phi)
        return np.where(t > t_fine[-1], phi[-1] + (t - t_fine[-1]) * omega[-1], inside)

    def inv(p):
        p = np.asarray(p, float)
        inside = np.interp(p, phi, t_fine)
        return np.where(p > phi[-1], t_fine[-1] + (p - phi[-1]) / omega[-1], inside)

    return fwd, inv


def time_varying_shaped(base: StepProfile, shaper: str, length_fn, gravity: float, horizon: float,
                        damping: float = 0.0, tolerance: float = 0.05) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split every base step at τ into the shaper's impulses at Φ⁻¹(Φ(τ) + ω t_k) (module docstring).
    Returns (times, increments, index of the base step) before merging."""
    seq = build_shaper(shaper, 1.0, damping, tolerance)  # at ω = 1: t_k are the phase offsets (rad)
    tf = np.linspace(0.0, horizon, 20001)
    fwd, inv = _phase_warp(tf, np.sqrt(gravity / length_fn(tf)))
    t_new = inv(fwd(base.times)[:, None] + seq.times[None, :] * math.sqrt(1.0 - damping**2))
    inc = base.increments[:, None] * seq.amplitudes[None, :]
    owner = np.repeat(np.arange(len(base.times)), len(seq.times))
    return t_new.ravel(), inc.ravel(), owner


def correct_increments(times: np.ndarray, inc: np.ndarray, accel_phase: np.ndarray, distance: float,
                       psi_theta, psi_rate) -> np.ndarray:
    """Smallest change of the step increments (fixed times) that makes the move exact for the time-varying
    pendulum: Σa = 0, Σ a t = 0 (at rest), Σ a t²/2 = distance, zero final θ and θ' (Ψ functionals of
    :func:`crane_planner.pendulum.varying_length_step_functionals`) and zero acceleration after the acceleration
    phase — the staircase idea of [hoang2014] (linear constraints, minimum-norm solution) applied with the rope length
    of each phase."""
    rows = [np.ones_like(times), times, times**2 / 2, psi_theta(times), psi_rate(times),
            accel_phase.astype(float)]
    rhs = np.array([0.0, 0.0, distance, 0.0, 0.0, 0.0])
    C = np.vstack(rows)
    norm = np.linalg.norm(C, axis=1, keepdims=True)
    delta, *_ = np.linalg.lstsq(C / norm, (rhs - C @ inc) / norm.ravel(), rcond=1e-12)
    return inc + delta


def _hoisting_travel(request: PlanRequest, dist: float, v: float, acc: float, length, hoist: StepProfile,
                     g: float, shaped: bool, l0: float, l1: float) -> tuple[StepProfile, float]:
    """The travel step profile along the path for a hoisting move (base trapezoid, time-varying shaper,
    increment correction)."""
    tr = trapezoid(dist, v, acc)
    horizon = tr.duration + hoist.duration + 10.0 * 2 * math.pi * math.sqrt(max(l0, l1) / g)

    def raw(t_dec: float):
        base = StepProfile(np.array([0.0, tr.accel_time, t_dec, t_dec + tr.accel_time]),
                           np.array([acc, -acc, -acc, acc]))
        if not shaped:
            return base.times, base.increments, np.arange(4)
        return time_varying_shaped(base, request.method, length, g, horizon, request.damping,
                                   request.vibration_tolerance)

    def build(t_dec: float) -> StepProfile:
        return step_profile(*raw(t_dec)[:2])

    t_nom = tr.accel_time + tr.cruise_time
    f = lambda td: build(td).distance - dist  # noqa: E731
    hi = t_nom + 1.0
    while f(hi) < 0:
        hi *= 2.0
    from scipy.optimize import brentq  # lazy: scipy.optimize costs a node ~0.8 s of start-up CPU

    t_dec = brentq(f, 0.0, hi, xtol=1e-12) if f(0.0) < 0 else 0.0
    profile = build(t_dec)
    if shaped:
        times, inc, owner = raw(t_dec)
        n_grid = max(2001, int(horizon / (2 * math.pi * math.sqrt(min(l0, l1) / g) / 200)))
        tg = np.linspace(0.0, horizon, n_grid)
        psi_th, psi_rate = pendulum.varying_length_step_functionals(tg, length(tg), hoist.velocity(tg), g)
        inc = correct_increments(times, inc, owner < 2, dist, lambda x: np.interp(x, tg, psi_th),
                                 lambda x: np.interp(x, tg, psi_rate))
        profile = step_profile(times, inc)
    return profile, acc


def plan_hoisting(request: PlanRequest, crane: Crane, travel: list[str]) -> Plan:
    from . import HOIST_METHODS  # noqa: PLC0415 (the method table)

    if request.method not in HOIST_METHODS:
        raise PlanningError(f"method: '{request.method}' does not support hoisting during travel; "
                            f"use one of {', '.join(HOIST_METHODS)}")
    if crane.hoist is None:
        raise PlanningError(f"goal.hoist: crane '{crane.name}' has no hoist axis")
    g = crane.gravity
    l0 = start_position(request, crane, "hoist")
    l1 = float(request.goal["hoist"])
    hl = crane.hoist.limits
    hoist = trapezoid(l1 - l0, float(request.options.get("hoist_v_max", hl.max_velocity)),
                      float(request.options.get("hoist_a_max", hl.max_acceleration))).steps()
    hoist = hoist.shifted(float(request.options.get("hoist_start", 0.0)))

    def length(t):
        return l0 + hoist.position(np.asarray(t, float))

    shaped = request.method != "trapezoid"
    scale = frequency_scale(request)
    design_length = (lambda t: length(t) / scale**2) if scale != 1.0 else length  # noqa: E731
    if travel:
        dist, unit, v, a_lim = _path(request, crane, travel)
        profile, acc = _hoisting_travel(request, dist, v, a_lim, design_length, hoist, g, shaped, l0, l1)
        for _ in range(3):  # the correction may lift a level slightly above a_max: lower the base and redo
            peak = profile.max_acceleration
            if peak <= a_lim * (1 + 1e-9):
                break
            profile, acc = _hoisting_travel(request, dist, v, acc * a_lim / peak * (1 - 1e-9), design_length,
                                            hoist, g, shaped, l0, l1)
    else:
        unit, v, acc, dist = {}, 0.0, 0.0, 0.0
        profile = step_profile([0.0], [0.0])
    duration = max(profile.duration, hoist.duration)
    t = sample_grid(duration, request.dt)
    axes: dict[str, AxisTrajectory] = {}
    for a, u in unit.items():
        s0 = start_position(request, crane, a)
        axes[a] = AxisTrajectory(t=t, position=s0 + u * profile.position(t), velocity=u * profile.velocity(t),
                                 acceleration=u * held_acceleration(profile, t),
                                 exact={"path": profile.to_dict(), "direction": u})
    axes["hoist"] = AxisTrajectory(t=t, position=length(t), velocity=hoist.velocity(t),
                                   acceleration=held_acceleration(hoist, t), exact=hoist.to_dict())
    # predictions: linearised hoisting pendulum along the path, fine grid, 3 final periods of rest appended
    w_end = math.sqrt(g / l1)
    dtp = min(request.dt, 2 * math.pi / math.sqrt(g / min(l0, l1)) / 200.0)
    tp = sample_grid(duration + 1e-9, dtp)
    a_p = held_acceleration(profile, tp) if travel else np.zeros_like(tp)
    l_p, ld_p = length(tp), hoist.velocity(tp)

    def residual(ratio):
        r = np.atleast_1d(np.asarray(ratio, float))
        th, thd = pendulum.varying_length_sway(tp, a_p, l_p, ld_p, g, length_scale=1.0 / r**2)
        return pendulum.residual_from_state(th[:, -1], thd[:, -1], r * w_end)

    th, thd = pendulum.varying_length_sway(tp, a_p, l_p, ld_p, g)
    res = float(pendulum.residual_from_state(th[-1], thd[-1], w_end))
    rigid = max([rigid_body_time(float(request.goal[a]) - start_position(request, crane, a),
                                 request.v_max or crane.axis(a).limits.max_velocity,
                                 request.a_max or crane.axis(a).limits.max_acceleration) for a in travel]
                + [rigid_body_time(l1 - l0, hl.max_velocity, hl.max_acceleration)])
    params = {"method": request.method, "direction": unit, "path_distance": dist, "path_v_max": v,
              "path_a_max": acc, "rope_length_start": l0, "rope_length_end": l1, "time_varying_shaper": shaped,
              "hoist_duration": hoist.duration}
    return Plan(method=request.method, axes=axes, duration=duration, rigid_body_time=rigid,
                predicted_max_sway=float(np.max(np.abs(th))), predicted_residual_sway=res,
                design_frequency=math.sqrt(g / l0), rope_length=l0, residual_vs_ratio=residual,
                parameters=params, messages=("hoisting during travel: shaper timing follows the rope length",)
                if shaped else ())
