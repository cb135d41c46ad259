"""Impulse-shaped trapezoids: ``zv``, ``zvd``, ``zvdd``, ``mzv``, ``ei``, ``ei2``, ``ei3``.

The rigid-body time-optimal trapezoid under v_max, a_max (:func:`crane_planner.profiles.trapezoid`) is
convolved with the shaper's impulses (:mod:`crane_planner.shapers`), designed at the pendulum frequency of the
design rope length ω = sqrt(g/l) ([hoang2014] eq. 4) with damping ratio ``damping`` and EI tolerance
``vibration_tolerance``. Because the amplitudes are positive and sum to 1, the shaped move keeps the limits and
the distance; it lasts the rigid-body time plus the shaper duration. The residual at a frequency ratio r is the
trapezoid's residual times the shaper's V(r ω, ζ) (exact for the step profile).
"""
from __future__ import annotations

import math

import numpy as np

from crane_description import Crane

from ..plan import Plan, PlanningError
from ..profiles import StepProfile, concatenate, convolve, trapezoid
from ..request import Move1D, PlanRequest, resolve_move
from ..shapers import ImpulseSequence, build_shaper
from .common import plan_from_steps


def shaped_profile(move: Move1D, shaper_name: str, damping: float = 0.0, tolerance: float = 0.05,
                   omega: float | None = None, decel_scale: float = 1.0) -> tuple[StepProfile, ImpulseSequence]:
    """(shaped step profile, impulses) for ``move``, shaper designed at ``omega`` (default the move's).

    ``decel_scale`` ≠ 1 shapes the deceleration ramp at ``decel_scale`` × ω (the nonlinear refinement's second
    knob): the ramp is shifted by the difference of the two shapers' mean delays Σ A_k t_k, which keeps the
    distance exact (each ramp changes the velocity by ±v; its delay by μ moves the position by v μ)."""
    w = move.omega if omega is None else omega
    try:
        seq = build_shaper(shaper_name, w, damping, tolerance)
        seq_dec = seq if decel_scale == 1.0 else build_shaper(shaper_name, w * decel_scale, damping, tolerance)
    except ValueError as e:
        raise PlanningError(f"damping: {e}") from None
    tr = trapezoid(move.distance, move.v_max, move.a_max)
    if decel_scale == 1.0:
        return convolve(tr.steps(), seq.amplitudes, seq.times), seq
    a = math.copysign(tr.acceleration, move.distance)
    ta, t_dec = tr.accel_time, tr.accel_time + tr.cruise_time
    shift = float(seq.amplitudes @ seq.times - seq_dec.amplitudes @ seq_dec.times)
    acc = convolve(StepProfile(np.array([0.0, ta]), np.array([a, -a])), seq.amplitudes, seq.times)
    dec = convolve(StepProfile(np.array([t_dec, t_dec + ta]) + shift, np.array([-a, a])), seq_dec.amplitudes,
                   seq_dec.times)
    return concatenate(acc, dec), seq


def plan_shaped(request: PlanRequest, crane: Crane, shaper_name: str) -> Plan:
    """Options: damping (ζ), vibration_tolerance (V, EI family), options["design_frequency"] (rad/s, default
    the pendulum frequency at the design rope length)."""
    move = resolve_move(request, crane)
    w = float(request.options.get("design_frequency", move.omega))
    decel = float(request.options.get("decel_frequency_scale", 1.0))
    if not 0.5 <= decel <= 2.0:
        raise PlanningError(f"options.decel_frequency_scale: must be in [0.5, 2], got {decel}")
    profile, seq = shaped_profile(move, shaper_name, request.damping, request.vibration_tolerance, w, decel)
    params = {"shaper": shaper_name, "damping": request.damping, "v_max": move.v_max, "a_max": move.a_max,
              "shaper_frequency": w, "shaper_duration": seq.duration}
    if decel != 1.0:
        params["decel_frequency_scale"] = decel
    if shaper_name.startswith("ei"):
        params["vibration_tolerance"] = request.vibration_tolerance
    return plan_from_steps(shaper_name, move, profile, request.dt, damping=request.damping, parameters=params,
                           exact={"shaper": seq.to_dict()}, extra_mode_shaper=shaper_name,
                           vibration_tolerance=request.vibration_tolerance)

