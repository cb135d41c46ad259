"""Impulse-shaped trapezoids: ``zv``, ``zvd``, ``zvdd``, ``mzv``, ``ei``, ``ei2``, ``ei3``.

The rigid-body time-optimal trapezoid under v_max, a_max (:func:`crane_planner.profiles.trapezoid`) is
convolved with the shaper's impulses (:mod:`crane_planner.shapers`), designed at the pendulum frequency of the
design rope length ω = sqrt(g/l) ([hoang2014] eq. 4) with damping ratio ``damping`` and EI tolerance
``vibration_tolerance``. Because the amplitudes are positive and sum to 1, the shaped move keeps the limits and
the distance; it lasts the rigid-body time plus the shaper duration. The residual at a frequency ratio r is the
trapezoid's residual times the shaper's V(r ω, ζ) (exact for the step profile).
"""
from __future__ import annotations

from crane_description import Crane

from ..plan import Plan, PlanningError
from ..profiles import StepProfile, convolve, trapezoid
from ..request import Move1D, PlanRequest, resolve_move
from ..shapers import ImpulseSequence, build_shaper
from .common import plan_from_steps


def shaped_profile(move: Move1D, shaper_name: str, damping: float = 0.0, tolerance: float = 0.05,
                   omega: float | None = None) -> tuple[StepProfile, ImpulseSequence]:
    """(shaped step profile, impulses) for ``move``, shaper designed at ``omega`` (default the move's)."""
    w = move.omega if omega is None else omega
    try:
        seq = build_shaper(shaper_name, w, damping, tolerance)
    except ValueError as e:
        raise PlanningError(f"damping: {e}") from None
    base = trapezoid(move.distance, move.v_max, move.a_max).steps()
    return convolve(base, seq.amplitudes, seq.times), seq


def plan_shaped(request: PlanRequest, crane: Crane, shaper_name: str) -> Plan:
    """Options: damping (ζ), vibration_tolerance (V, EI family), options["design_frequency"] (rad/s, default
    the pendulum frequency at the design rope length)."""
    move = resolve_move(request, crane)
    w = float(request.options.get("design_frequency", move.omega))
    profile, seq = shaped_profile(move, shaper_name, request.damping, request.vibration_tolerance, w)
    params = {"shaper": shaper_name, "damping": request.damping, "v_max": move.v_max, "a_max": move.a_max,
              "shaper_frequency": w, "shaper_duration": seq.duration}
    if shaper_name.startswith("ei"):
        params["vibration_tolerance"] = request.vibration_tolerance
    return plan_from_steps(shaper_name, move, profile, request.dt, damping=request.damping, parameters=params,
                           exact={"shaper": seq.to_dict()}, extra_mode_shaper=shaper_name,
                           vibration_tolerance=request.vibration_tolerance)

