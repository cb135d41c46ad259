"""``auto`` — the shortest method that keeps the residual sway within a tolerance over a rope-length band.

Like Klipper's shaper calibration (pick the shaper with the least smoothing whose vibration stays acceptable
over the measured response), but against an *uncertainty band* of the rope length: ±``robust_band`` relative
rope length (default ±20 %, :data:`crane_planner.options.DEFAULT_AUTO_BAND`), or ``rope_length_band`` in m,
clipped to the crane's rope range with a note. Every candidate (method, options) of the method table
(:func:`crane_planner.methods.auto_candidates`) is planned for design lengths spread over the band, its
predicted residual is maximised over the band (both modes of a hook block + load), and the shortest plan whose
worst case is <= ``sway_tolerance`` wins (ties: the smaller worst case).

Request fields: robust_band or rope_length_band, sway_tolerance (rad; :func:`crane_planner.api.plan` sets 5 %
of the unshaped residual when it is not given), options["auto_design_points"] (design lengths tried per
candidate, default 9), options["auto_band_points"] (evaluation points, default 81).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from crane_description import Crane

from ..plan import Plan, PlanningError
from ..options import DEFAULT_AUTO_BAND
from ..request import PlanRequest, design_rope_length, rope_band

def worst_residual(plan: Plan, band: tuple[float, float], points: int = 81) -> float:
    """rad: max predicted residual of ``plan`` for rope lengths over ``band``."""
    lengths = np.geomspace(band[0], band[1], points) if band[1] > band[0] else np.array([band[0]])
    if plan.residual_vs_length is not None:
        return float(np.max(plan.residual_vs_length(lengths)))
    return float(np.max(plan.residual_vs_ratio(np.sqrt(plan.rope_length / lengths))))


def plan_auto(request: PlanRequest, crane: Crane) -> Plan:
    from . import BY_NAME, auto_candidates  # noqa: PLC0415 (the table imports this module)

    band, notes = rope_band(request, crane, DEFAULT_AUTO_BAND)
    if request.sway_tolerance is None:
        raise PlanningError("sway_tolerance: auto needs the residual-sway tolerance in rad")
    lo, hi = band
    n_design = int(request.options.get("auto_design_points", 9))
    n_band = int(request.options.get("auto_band_points", 81))
    designs = np.geomspace(lo, hi, n_design) if hi > lo else np.array([lo])
    tried: list[dict] = []
    best: tuple[float, float, Plan, dict] | None = None
    nominal = design_rope_length(request, crane)
    for method, overrides in auto_candidates():
        robust = overrides.pop("robust", False)
        for ld in ([nominal] if robust else designs):
            # a robust candidate (time_optimal over the band) is designed once, at the nominal length, for the
            # band and tolerance itself; the others are designed for single lengths spread over the band
            band_kw = dict(rope_length_band=(lo, hi), sway_tolerance=0.99 * request.sway_tolerance) if robust \
                else dict(rope_length_band=None)
            req = replace(request, **{"method": method, "rope_length": float(ld), "robust_band": None, **band_kw,
                                      **overrides})
            try:
                p = BY_NAME[method].fn(req, crane)
            except PlanningError:
                continue
            worst = worst_residual(p, (lo, hi), n_band)
            row = {"method": method, **overrides, "design_rope_length": float(ld), "duration": p.duration,
                   "worst_residual": worst, **({"robust": True} if robust else {})}
            tried.append(row)
            if worst <= request.sway_tolerance and (best is None or (p.duration, worst) < best[:2]):
                best = (p.duration, worst, p, row)
    if best is None:
        least = min(tried, key=lambda r: r["worst_residual"]) if tried else None
        hint = (f"; the best candidate ({least['method']} at l = {least['design_rope_length']:.3g} m) reaches "
                f"{math.degrees(least['worst_residual']):.4g}°") if least else ""
        raise PlanningError(f"sway_tolerance: no method keeps the residual within "
                            f"{math.degrees(request.sway_tolerance):.4g}° over [{lo}, {hi}] m{hint}")
    duration, worst, p, row = best
    msg = (f"auto chose {row['method']} designed for l = {row['design_rope_length']:.4g} m: worst residual "
           f"{math.degrees(worst):.4g}° over [{lo:g}, {hi:g}] m, {duration:.3f} s")
    params = dict(p.parameters, auto={"chosen": row, "band": [lo, hi], "tolerance": request.sway_tolerance,
                                      "candidates": tried})
    return replace(p, parameters=params, messages=p.messages + tuple(notes) + (msg,))

