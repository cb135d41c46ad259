"""The planner's one entry point: ``plan(request, crane) -> Plan`` (used by the service node and the CLI).

Validates the request (:func:`crane_planner.request.validate`), then dispatches: a single travel-axis move goes
to the method of the method table (:data:`crane_planner.methods.METHODS`); two travel axes together or hoisting
during travel go through :mod:`crane_planner.methods.multi_axis`. Every plan then gets its predictions on the
crane's nonlinear model (:mod:`crane_planner.nonlinear`, ``Plan.nonlinear``), and with ``refine_nonlinear`` its
timing is refined there.
"""
from __future__ import annotations

import math
from dataclasses import replace

from crane_description import Crane

from .methods import METHODS
from .plan import Plan, PlanningError
from .request import TRAVEL_AXES, PlanRequest, design_rope_length, moved_axes, validate


def available_methods() -> list[str]:
    return sorted(METHODS)


#: default residual tolerance of `auto` when none is given: this fraction of the unshaped (trapezoid) residual
AUTO_TOLERANCE_FRACTION = 0.05


def with_auto_tolerance(request: PlanRequest, crane: Crane, fraction: float | None = None) -> PlanRequest:
    """For ``auto`` without ``sway_tolerance``: tolerance = ``fraction`` (default 0.05) × the residual the
    unshaped trapezoid would leave at the design length (how PlanMove's vibration_tolerance is read)."""
    if request.method != "auto" or request.sway_tolerance is not None:
        return request
    fraction = AUTO_TOLERANCE_FRACTION if fraction is None else fraction
    if not (math.isfinite(fraction) and 0.0 < fraction < 1.0):
        raise PlanningError(f"vibration_tolerance: must be in (0, 1) for auto, got {fraction!r}")
    base = plan_linear(request.with_changes(method="trapezoid", rope_length_band=None, robust_band=None), crane)
    worst = max(base.predicted_residual_sway, base.predicted_load_residual_sway or 0.0)
    return request.with_changes(sway_tolerance=fraction * max(worst, 1e-12))


def plan_linear(request: PlanRequest, crane: Crane) -> Plan:
    """Plan ``request`` with linear predictions only."""
    validate(request, crane, METHODS)
    axes = moved_axes(request, crane)
    travel = [a for a in axes if a in TRAVEL_AXES]
    if len(travel) == 1 and "hoist" not in axes:
        return METHODS[request.method](request, crane)
    from .methods import multi_axis  # noqa: PLC0415 (kept out of the single-axis path)

    return multi_axis.plan_multi(request, crane, METHODS[request.method])


def plan(request: PlanRequest, crane: Crane) -> Plan:
    """Plan ``request`` on ``crane``; raises :class:`~crane_planner.plan.PlanningError` naming the bad field.

    ``predict_nonlinear`` (default) adds ``Plan.nonlinear``; ``refine_nonlinear`` re-designs the plan for the
    frequency scale that minimises the nonlinear residual (:func:`crane_planner.nonlinear.refine`)."""
    from . import nonlinear  # noqa: PLC0415

    p = plan_linear(request, crane)
    if request.refine_nonlinear:
        if p.method in ("trapezoid", "bang_bang", "inverse_dynamics", "auto"):
            raise PlanningError(f"refine_nonlinear: not available for {p.method}; use a shaper, staircase, notch "
                                f"or time_optimal")
        opts = dict(request.options)

        def replan(s: float) -> Plan:
            return plan_linear(request.with_changes(options={**opts, "frequency_scale": s}), crane)

        skip = nonlinear.cannot_simulate(p)
        if skip:
            raise PlanningError(f"refine_nonlinear: {skip}")
        replan2 = None
        if "shaper" in p.parameters and "hoist" not in p.axes and len(p.axes) == 1:
            def replan2(s: float, d: float) -> Plan:
                return plan_linear(request.with_changes(
                    options={**opts, "frequency_scale": s, "decel_frequency_scale": d}), crane)

        refined, report = nonlinear.refine(replan, crane, p, request.sway_tolerance,
                                           rope_length=design_rope_length(request, crane), replan2=replan2)
        note = (f"refined on the nonlinear model: frequency scale {report['scale']:.5f} (deceleration × "
                f"{report.get('decel_scale', 1.0):.5f}), residual amplitude "
                f"{math.degrees(report.get('nominal_amplitude', 0.0)):.4g}° -> "
                f"{math.degrees(report.get('refined_amplitude', 0.0)):.4g}°"
                + ("" if request.sway_tolerance is None or report["refined_residual"] <= request.sway_tolerance
                   else f"; the tolerance {math.degrees(request.sway_tolerance):.4g}° is NOT met on the nonlinear "
                        f"model ({math.degrees(report['refined_residual']):.4g}°)")
                if "skipped" not in report else "nonlinear residual already within the tolerance")
        return replace(refined, parameters=dict(refined.parameters, nonlinear_refinement=report),
                       messages=refined.messages + (note,))
    if request.predict_nonlinear:
        skip = nonlinear.cannot_simulate(p)
        if skip:
            return replace(p, messages=p.messages + (f"no nonlinear prediction: {skip}",))
        return nonlinear.with_nonlinear(p, crane, design_rope_length(request, crane))
    return p
