"""bang_bang ([yusop2006] Sec. 5.4.1 baseline): closed-form residual, limits, and the plan on the nonlinear plant."""
from __future__ import annotations

import math

import numpy as np
import pytest

from crane_description import load
from crane_planner.api import plan
from crane_planner.methods.bang_bang import bang_bang_profile
from crane_planner.pendulum import residual_amplitude
from crane_planner.plan import PlanningError
from crane_planner.request import PlanRequest
from crane_sim.offline import run_acceleration_profile

CRANE = load("yusop_lab")
W = math.sqrt(9.81 / 0.305)
T = 2 * math.pi / W


def test_residual_is_four_a_over_g_sin_squared():
    for ts in (0.3, 0.7, 1.0, 1.6):
        prof = bang_bang_profile(0.5 * ts**2, 0.5)
        expected = 4 * 0.5 / 9.81 * math.sin(W * ts / 2) ** 2
        assert residual_amplitude(prof, W, 9.81)[0] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_switching_after_whole_periods_leaves_no_sway():
    # t_s = k T: each half is a full-period acceleration pulse, which leaves the pendulum at rest
    a = 0.3
    p = plan(PlanRequest.move(a * T**2, method="bang_bang", options={"acceleration": a}, dt=T / 200), CRANE)
    assert p.parameters["switch_time"] == pytest.approx(T, rel=1e-9)
    assert p.predicted_residual_sway < 1e-9


def test_limits_and_duration():
    p = plan(PlanRequest.move(1.0, method="bang_bang", v_max=0.8, a_max=2.0, dt=0.01), CRANE)
    axis = p.axes["trolley"]
    assert np.max(np.abs(axis.velocity)) <= 0.8 + 1e-12 and np.max(np.abs(axis.acceleration)) <= 2.0 + 1e-12
    # v_max binds (v²/D = 0.64 < a_max): t_s = D/v_max rounded up to the grid
    assert p.duration == pytest.approx(2 * math.ceil(1.0 / 0.8 / 0.01 - 1e-9) * 0.01, abs=1e-12)
    assert axis.position[-1] == pytest.approx(1.0, abs=1e-12) and axis.velocity[-1] == pytest.approx(0, abs=1e-12)
    assert p.messages  # says the acceleration was lowered
    with pytest.raises(PlanningError, match="options.acceleration"):
        plan(PlanRequest.move(1.0, method="bang_bang", options={"acceleration": 3.0}), CRANE)


@pytest.mark.parametrize("distance,a_max", [(0.4, 0.5), (-0.4, 0.8)])
def test_plan_on_nonlinear_plant_matches_prediction(distance, a_max):
    p = plan(PlanRequest.move(distance, start=0.7, method="bang_bang", v_max=1.0, a_max=a_max, dt=0.005), CRANE)
    axis = p.axes["trolley"]
    res = run_acceleration_profile(CRANE, axis.t, axis.acceleration, interpolation="zoh", extra_time=3.5 * T,
                                   initial={"trolley": 0.7})
    assert res.trolley[-1] == pytest.approx(0.7 + distance, abs=1e-9) and abs(res.trolley_velocity[-1]) < 1e-9
    measured = float(res.residual_sway("x"))
    assert p.predicted_residual_sway > 0.01  # the baseline really sways
    assert abs(measured - p.predicted_residual_sway) <= max(0.05 * p.predicted_residual_sway, math.radians(0.01))
    # sign convention: accelerating toward +x swings the load toward −x first
    first = res.sway_x[np.argmax(np.abs(res.sway_x) > 1e-4)]
    assert math.copysign(1.0, first) == -math.copysign(1.0, distance)
