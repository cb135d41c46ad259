"""``bang_bang`` — [yusop2006]'s baseline (Yusop 2006, Sec. 2.5 and 5.4.1): full acceleration, then full deceleration.

    x''(t) = +a for 0 <= t < t_s,   −a for t_s <= t < 2 t_s,   0 afterwards,    D = a t_s².

[yusop2006] drives its 1 kg trolley (0.8 kg load) with ±1.8 N for 1 s each (Fig. 5.15), a 1 m move for the rigid
body, (M+m) a = 1.8 N.  Here the plan is the trolley acceleration: a = min(a_max, v_max²/|D|) unless
``options["acceleration"]`` is given (then it must respect both limits), and t_s is rounded *up* to a whole
number of sample periods with a lowered to keep D exact, so the zero-order-hold plan is exact.
There is no sway cancellation: the residual amplitude is (a/g)|1 − 2e^{jωt_s} + e^{2jωt_s}| = 4(a/g) sin²(ωt_s/2)
([hoang2014] eq. 18), evaluated by :func:`crane_planner.pendulum.residual_amplitude`.
"""
from __future__ import annotations

import math

import numpy as np
from crane_description import Crane

from ..plan import Plan, PlanningError
from ..profiles import StepProfile
from ..request import PlanRequest, resolve_move
from .common import plan_from_steps


def bang_bang_profile(distance: float, acceleration: float, dt: float | None = None) -> StepProfile:
    """Steps +a at 0, −2a at t_s, +a at 2t_s (signed by ``distance``). With ``dt`` the switch time is rounded up
    to k·dt and the acceleration lowered to D/t_s²."""
    if distance == 0.0 or not acceleration > 0.0:
        raise PlanningError(f"acceleration: must be > 0 and distance non-zero (got {acceleration}, {distance})")
    d = abs(distance)
    ts = math.sqrt(d / acceleration)
    if dt is not None:
        k = max(1, math.ceil(ts / dt - 1e-9))
        times = [0.0, k * dt, (2 * k) * dt]
        ts = k * dt
    else:
        times = [0.0, ts, 2.0 * ts]
    a = math.copysign(d / ts**2, distance)
    return StepProfile(times=np.array(times), increments=np.array([a, -2.0 * a, a]))


def plan_bang_bang(request: PlanRequest, crane: Crane) -> Plan:
    """Bang-bang move. ``request.options``: ``acceleration`` (m/s², default min(a_max, v_max²/|D|))."""
    move = resolve_move(request, crane)
    d = abs(move.distance)
    limit = min(move.a_max, move.v_max**2 / d)
    msgs = []
    if "acceleration" in request.options:
        try:
            acc = float(request.options["acceleration"])
        except (TypeError, ValueError):
            raise PlanningError(f"options.acceleration: must be a number, got {request.options['acceleration']!r}") \
                from None
        if not 0.0 < acc <= limit * (1 + 1e-12):
            raise PlanningError(f"options.acceleration: {acc} m/s² must be in (0, {limit:.6g}] "
                                f"(a_max {move.a_max}, v_max²/D {move.v_max**2 / d:.6g})")
    else:
        acc = limit
        if limit < move.a_max:
            msgs.append(f"acceleration lowered from a_max {move.a_max:g} to v_max²/D = {limit:.4g} m/s² "
                        f"(bang-bang has no cruise)")
    prof = bang_bang_profile(move.distance, acc, request.dt)
    a_used = abs(float(prof.increments[0]))
    ts = float(prof.times[1])
    params = {"acceleration": a_used, "switch_time": ts, "peak_velocity": a_used * ts,
              "v_max": move.v_max, "a_max": move.a_max,
              "equivalent_force": (crane.trolley.mass + crane.payload.mass) * a_used}
    return plan_from_steps("bang_bang", move, prof, request.dt, damping=request.damping, parameters=params,
                           messages=msgs, extra_mode_shaper=None)

