"""``trapezoid`` — the unshaped rigid-body time-optimal profile (the baseline every method is compared to)."""
from __future__ import annotations

from crane_description import Crane

from ..plan import Plan
from ..profiles import trapezoid
from ..request import PlanRequest, resolve_move
from .common import plan_from_steps


def plan_trapezoid(request: PlanRequest, crane: Crane) -> Plan:
    """Trapezoidal (or triangular) velocity under v_max, a_max; no sway cancellation."""
    move = resolve_move(request, crane)
    tr = trapezoid(move.distance, move.v_max, move.a_max)
    params = {"v_max": move.v_max, "a_max": move.a_max, "accel_time": tr.accel_time,
              "cruise_time": tr.cruise_time, "peak_velocity": tr.peak_velocity}
    return plan_from_steps("trapezoid", move, tr.steps(), request.dt, damping=request.damping, parameters=params,
                           extra_mode_shaper=None)

