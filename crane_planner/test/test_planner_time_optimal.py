"""time_optimal: the LP reference for the shortest swing-free move — feasibility, bounds, optimality against the
other zero-residual methods, the robust band, and the plan on the nonlinear plant."""
from __future__ import annotations

import math

import numpy as np
import pytest

from crane_description import load
from crane_planner.api import plan
from crane_planner.methods import METHODS
from crane_planner.methods.time_optimal import solve
from crane_planner.pendulum import residual_amplitude
from crane_planner.plan import PlanningError
from crane_planner.profiles import rigid_body_time
from crane_planner.request import PlanRequest
from crane_sim.offline import run_acceleration_profile

CRANE = load("yusop_lab")
W = math.sqrt(9.81 / 0.305)
T = 2 * math.pi / W

MOVES = [(1.0, 1.0, 2.5), (0.3, 1.0, 2.5), (1.2, 0.3, 0.5), (0.8, 0.4, 0.5)]


@pytest.mark.parametrize("distance,v_max,a_max", MOVES)
def test_solution_is_feasible_swing_free_and_within_bounds(distance, v_max, a_max):
    sol = solve(distance, v_max, a_max, W, sample_period=0.005)
    prof = sol.profile()
    assert prof.distance == pytest.approx(distance, abs=1e-9) and abs(prof.final_velocity) < 1e-9
    assert prof.max_velocity() <= v_max * (1 + 1e-7) and prof.max_acceleration <= a_max * (1 + 1e-9)
    assert residual_amplitude(prof, W, 9.81)[0] < 1e-8
    t_rigid = rigid_body_time(distance, v_max, a_max)
    assert t_rigid < sol.duration <= t_rigid + T / 2 + 1e-9


def test_one_step_shorter_is_infeasible():
    from crane_planner.methods.time_optimal import _feasible
    sol = solve(0.8, 0.4, 0.5, W, sample_period=0.005)
    n = len(sol.accelerations)
    args = (0.8, 0.4, 0.5, np.array([W]), None)
    assert _feasible(n, sol.step, *args) is not None
    assert _feasible(n - 1, sol.step, *args) is None


@pytest.mark.parametrize("distance,v_max,a_max", MOVES)
def test_never_longer_than_other_zero_residual_methods(distance, v_max, a_max):
    req = PlanRequest.move(distance, v_max=v_max, a_max=a_max, dt=0.005)
    best = plan(req.with_changes(method="time_optimal"), CRANE)
    compared = []
    for name in METHODS:
        if name == "time_optimal":
            continue
        try:
            other = plan(req.with_changes(method=name), CRANE)
        except PlanningError:
            continue  # e.g. a staircase that cannot reach v_max over this distance
        if other.predicted_residual_sway < 1e-6:
            compared.append(name)
            assert best.duration <= other.duration + 1e-9, name
    assert "zv" in compared  # the comparison really ran against the ZV-shaped trapezoid (rigid + T/2)


def test_robust_band_holds_on_a_dense_grid_and_beats_zvd_and_ei():
    """ornl_overhead, 7.3 m rope, 11.5 m: with ±25 % rope the worst residual over 401 rope lengths (denser than
    the planner's own 201-point check) is ≤ 1 % of the unshaped residual; ZVD and EI over the same band leave
    more, and the robust move time is reported against theirs."""
    crane = load("ornl_overhead")
    req = PlanRequest.move(11.5, rope_length=7.3, predict_nonlinear=False)
    band = (7.3 * 0.75, 7.3 * 1.25)
    lengths = np.geomspace(*band, 401)
    unshaped = plan(req.with_changes(method="trapezoid"), crane).predicted_residual_sway
    robust = plan(req.with_changes(method="time_optimal", robust_band=0.25), crane)
    worst = np.max(robust.residual_vs_ratio(np.sqrt(7.3 / lengths)))
    assert worst <= 0.01 * unshaped * (1 + 1e-6)
    assert robust.parameters["band_worst_residual"] == pytest.approx(worst, rel=0.05)
    nominal = plan(req.with_changes(method="time_optimal"), crane)
    assert np.max(nominal.residual_vs_ratio(np.sqrt(7.3 / lengths))) > 0.5 * unshaped  # the band matters
    for name in ("zvd", "ei"):
        other = plan(req.with_changes(method=name), crane)
        other_worst = np.max(other.residual_vs_ratio(np.sqrt(7.3 / lengths)))
        print(f"{name}: {other.duration:.3f} s, worst {math.degrees(other_worst):.4f} deg; time_optimal robust "
              f"{robust.duration:.3f} s, worst {math.degrees(worst):.4f} deg")
        assert other_worst > 5 * worst


@pytest.mark.parametrize("distance,v_max,a_max", [(0.6, 0.4, 0.5), (-0.5, 0.5, 0.3)])
def test_plan_on_nonlinear_plant_matches_prediction(distance, v_max, a_max):
    p = plan(PlanRequest.move(distance, start=0.8, method="time_optimal", v_max=v_max, a_max=a_max, dt=0.005),
             CRANE)
    axis = p.axes["trolley"]
    res = run_acceleration_profile(CRANE, axis.t, axis.acceleration, interpolation="zoh", extra_time=3.5 * T,
                                   initial={"trolley": 0.8})
    assert res.trolley[-1] == pytest.approx(0.8 + distance, abs=1e-7) and abs(res.trolley_velocity[-1]) < 1e-7
    measured = float(res.residual_sway("x"))
    assert abs(measured - p.predicted_residual_sway) <= max(0.05 * p.predicted_residual_sway, math.radians(0.01))
    assert float(res.max_sway("x")) == pytest.approx(p.predicted_max_sway, rel=0.05)
