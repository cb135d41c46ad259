"""``plan --compare`` and benchmarks/bench_planner.py: every method of the table on one move.

Per method: move time, ratio to the rigid-body minimum and the penalty in first-mode periods T, predicted max
and residual sway (linear and nonlinear; hook block + load: the larger of hook and load), and the robustness:
the worst linear residual over rope lengths l(1 ± B) (201 lengths). ``time_optimal`` also runs robust over the
band (``time_optimal robust``).
"""
from __future__ import annotations

import math
import time
from typing import Any

from crane_description import Crane

from .api import plan, with_auto_tolerance
from .methods import METHOD_TABLE
from .methods.auto import worst_residual
from .plan import Plan, PlanningError
from .request import PlanRequest, rope_band


def _worst_linear(p: Plan) -> float:
    return max(p.predicted_residual_sway, p.predicted_load_residual_sway or 0.0)


def _worst_nonlinear(p: Plan) -> float | None:
    if not p.nonlinear:
        return None
    return max(p.nonlinear["residual_sway"], p.nonlinear.get("load_residual_sway", 0.0))


def _max(p: Plan) -> float:
    return max(p.predicted_max_sway, p.predicted_load_max_sway or 0.0)


def compare(request: PlanRequest, crane: Crane, band: float = 0.25) -> list[dict[str, Any]]:
    """One row per method (and ``time_optimal robust``) for ``request``'s move; failures carry ``error``."""
    base_req = request.with_changes(robust_band=None, rope_length_band=None, refine_nonlinear=False)
    rope, _ = rope_band(request.with_changes(robust_band=band, rope_length_band=None), crane)
    variants = [(m.name, base_req.with_changes(method=m.name)) for m in METHOD_TABLE]
    variants.append(("time_optimal robust", base_req.with_changes(method="time_optimal", robust_band=band)))
    rows = []
    for label, req in variants:
        t0 = time.perf_counter()
        try:
            if label == "auto":
                req = with_auto_tolerance(req.with_changes(robust_band=band), crane)
            p = plan(req, crane)
        except PlanningError as exc:
            rows.append({"method": label, "error": str(exc)})
            continue
        period = 2.0 * math.pi / p.design_frequency
        rows.append({"method": label, "duration": p.duration, "rigid_body_time": p.rigid_body_time,
                     "ratio": p.duration / p.rigid_body_time, "penalty_periods": (p.duration - p.rigid_body_time)
                     / period, "max_sway": _max(p), "residual_sway": _worst_linear(p),
                     "nonlinear_residual_sway": _worst_nonlinear(p),
                     "band": list(rope) if rope else None,
                     "band_worst_residual": worst_residual(p, rope, 201) if rope and "hoist" not in p.axes else None,
                     "compute_ms": 1e3 * (time.perf_counter() - t0)})
    return rows


def format_rows(rows: list[dict[str, Any]]) -> str:
    def deg(x):
        return "-" if x is None else f"{math.degrees(x):.4f}"

    band = next((r["band"] for r in rows if r.get("band")), None)
    head = (f"{'method':20s} {'move s':>8s} {'/rigid':>7s} {'+T':>6s} {'max°':>8s} {'resid°':>8s} {'nl resid°':>9s} "
            f"{'band worst°':>11s} {'ms':>7s}")
    lines = [head] if band is None else [f"band: rope lengths [{band[0]:.4g}, {band[1]:.4g}] m", head]
    for r in rows:
        if "error" in r:
            lines.append(f"{r['method']:20s} infeasible: {r['error'][:90]}")
            continue
        lines.append(f"{r['method']:20s} {r['duration']:8.3f} {r['ratio']:7.3f} {r['penalty_periods']:6.3f} "
                     f"{deg(r['max_sway']):>8s} {deg(r['residual_sway']):>8s} {deg(r['nonlinear_residual_sway']):>9s} "
                     f"{deg(r['band_worst_residual']):>11s} {r['compute_ms']:7.1f}")
    return "\n".join(lines)


def simulated_vs_predicted(p: Plan) -> str:
    """``plan --simulate``: the nonlinear simulation next to the linear prediction."""
    nl = p.nonlinear
    lines = [f"simulated on crane_sim '{nl['model']}' (physics dt {nl['physics_dt']:g} s, {nl['compute_ms']:.1f} ms):",
             f"  {'':6s} {'predicted max°':>15s} {'simulated max°':>15s} {'predicted resid°':>17s} "
             f"{'simulated resid°':>17s}",
             f"  {'hook' if 'load_residual_sway' in nl else 'sway':6s} {math.degrees(p.predicted_max_sway):15.5f} "
             f"{math.degrees(nl['max_sway']):15.5f} {math.degrees(p.predicted_residual_sway):17.6f} "
             f"{math.degrees(nl['residual_sway']):17.6f}"]
    if "load_residual_sway" in nl:
        lines.append(f"  {'load':6s} {math.degrees(p.predicted_load_max_sway):15.5f} "
                     f"{math.degrees(nl['load_max_sway']):15.5f} {math.degrees(p.predicted_load_residual_sway):17.6f} "
                     f"{math.degrees(nl['load_residual_sway']):17.6f}")
    return "\n".join(lines)

