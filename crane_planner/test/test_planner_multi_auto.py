"""Two-axis moves, hoisting during travel (container_gantry_45t: 10 m -> 5 m during 20 m), auto selection,
request validation."""
import math

import numpy as np
import pytest
from crane_description import load
from crane_sim.offline import run_acceleration_profile

from crane_planner.api import available_methods, plan
from crane_planner.methods.auto import worst_residual
from crane_planner.plan import PlanningError
from crane_planner.request import PlanRequest

TOL = math.radians(0.01)


@pytest.fixture(scope="module")
def gantry():
    return load("container_gantry_45t")


def test_two_axis_straight_line(gantry):
    req = PlanRequest(method="zvd", goal={"trolley": 12.0, "bridge": 30.0}, start={"trolley": 2.0, "bridge": 5.0})
    p = plan(req, gantry)
    tr, br = p.axes["trolley"], p.axes["bridge"]
    assert tr.position[-1] == pytest.approx(12.0, abs=1e-9) and br.position[-1] == pytest.approx(30.0, abs=1e-9)
    ratio = (br.position - 5.0)[1:] / (tr.position - 2.0)[1:]
    np.testing.assert_allclose(ratio, 2.5, rtol=1e-9)  # straight line
    for name, ax in (("trolley", tr), ("bridge", br)):
        lim = gantry.axis(name).limits
        assert np.max(np.abs(ax.velocity)) <= lim.max_velocity + 1e-9
        assert np.max(np.abs(ax.acceleration)) <= lim.max_acceleration + 1e-9
    assert p.predicted_residual_sway < 1e-12


@pytest.fixture(scope="module")
def hoisting(gantry):
    req = dict(goal={"trolley": 20.0, "hoist": 5.0}, start={"trolley": 0.0, "hoist": 10.0}, dt=0.01)
    plans = {m: plan(PlanRequest(method=m, **req), gantry) for m in ("trapezoid", "zv", "zvd", "ei")}
    naive = plan(PlanRequest.move(20.0, method="zv", rope_length=10.0, dt=0.01), gantry)  # fixed-length shaper
    k = max(len(p.axes["trolley"].t) for p in plans.values())
    names = list(plans)
    acc = np.zeros((len(names) + 1, k))
    hacc = np.zeros((len(names) + 1, k))
    for i, m in enumerate(names):
        a, h = plans[m].axes["trolley"].acceleration, plans[m].axes["hoist"].acceleration
        acc[i, :len(a)], hacc[i, :len(h)] = a, h
    a = naive.axes["trolley"].acceleration
    acc[-1, :len(a)] = a
    hacc[-1] = hacc[0]  # same hoist profile
    res = run_acceleration_profile(gantry, np.arange(k) * 0.01, {"trolley": acc, "hoist": hacc},
                                   model="planar_hoist", rope_length=10.0, interpolation="zoh", physics_dt=0.01,
                                   extra_time=3 * 2 * math.pi * math.sqrt(5.0 / 9.81) + 0.1)
    return plans, names, res


def test_hoisting_reaches_goal_and_matches_plant(hoisting, gantry):
    plans, names, res = hoisting
    resid = res.residual_sway("x")
    for i, m in enumerate(names):
        p = plans[m]
        assert res.trolley[i, -1] == pytest.approx(20.0, abs=1e-3), m
        assert res.rope_length[i, -1] == pytest.approx(5.0, abs=1e-3), m
        assert abs(res.trolley_velocity[i, -1]) < 1e-3
        assert abs(resid[i] - p.predicted_residual_sway) <= max(0.05 * p.predicted_residual_sway, TOL), m
        assert np.max(np.abs(p.axes["trolley"].acceleration)) <= 0.3 + 1e-9
        assert np.max(np.abs(p.axes["trolley"].velocity)) <= 1.6 + 1e-9


def test_hoisting_shaping_accounts_for_length(hoisting):
    plans, names, res = hoisting
    resid = dict(zip(names + ["naive"], res.residual_sway("x")))
    assert resid["zv"] < TOL and resid["zvd"] < TOL
    assert resid["naive"] > 20 * resid["zv"]  # a shaper fixed at 10 m leaves ~0.28°
    assert resid["trapezoid"] > math.radians(1.0)


def test_hoisting_residual_vs_ratio(hoisting):
    plans, *_ = hoisting
    r = np.array([0.9, 1.0, 1.1])
    zv, zvd = plans["zv"].residual_vs_ratio(r), plans["zvd"].residual_vs_ratio(r)
    assert zv[1] < TOL and zvd[1] < TOL
    assert zvd[0] < zv[0] and zvd[2] < zv[2]  # ZVD stays more robust with hoisting


def test_hoisting_unsupported_method(gantry):
    with pytest.raises(PlanningError, match="^method.*hoisting"):
        plan(PlanRequest(method="notch", goal={"trolley": 20.0, "hoist": 5.0}, start={"hoist": 10.0}), gantry)


def test_auto_meets_tolerance_over_band():
    crane = load("hoang_lab")
    band, tol = (1.0, 1.44), math.radians(0.02)
    req = PlanRequest.move(4.0, method="auto", v_max=0.5, a_max=0.5, rope_length_band=band, sway_tolerance=tol)
    p = plan(req, crane)
    assert worst_residual(p, band, 201) <= tol * 1.001
    chosen = p.parameters["auto"]["chosen"]
    for row in p.parameters["auto"]["candidates"]:  # nothing shorter meets the tolerance
        if row["worst_residual"] <= tol:
            assert row["duration"] >= chosen["duration"] - 1e-12
    tiny = math.radians(1e-3)  # 1000× below the unshaped residual: only the robust LP meets it
    q = plan(req.with_changes(sway_tolerance=tiny), crane)
    assert q.method == "time_optimal" and q.parameters["auto"]["chosen"].get("robust")
    assert worst_residual(q, band, 401) <= tiny * 1.001
    assert q.duration > p.duration


@pytest.mark.parametrize("kw,field", [
    (dict(method="nope"), "method"), (dict(goal={"trolley": 7.0}), "goal.trolley"),
    (dict(v_max=-1.0), "v_max"), (dict(a_max=float("nan")), "a_max"), (dict(v_max=float("inf")), "v_max"),
    (dict(rope_length=9.0), "rope_length"), (dict(stairs=-2), "stairs"), (dict(dt=0.0), "dt"),
    (dict(constraint="zvx"), "constraint"), (dict(goal={"gripper": 1.0}), "goal.gripper"),
    (dict(damping=1.2), "damping"), (dict(goal={"trolley": 0.0}), "goal"),
])
def test_validation_names_the_field(kw, field):
    crane = load("hoang_lab")
    base = dict(method="staircase", goal={"trolley": 4.0})
    base.update(kw)
    with pytest.raises(PlanningError, match=f"^{field}"):
        plan(PlanRequest(**base), crane)


def test_unknown_method_lists_valid():
    with pytest.raises(PlanningError) as e:
        plan(PlanRequest(method="nope", goal={"trolley": 1.0}), load("hoang_lab"))
    for m in ("staircase", "zv", "notch", "auto", "trapezoid"):
        assert m in str(e.value)
    assert set(available_methods()) >= {"trapezoid", "staircase", "zv", "zvd", "zvdd", "mzv", "ei", "ei2", "ei3",
                                        "notch", "auto"}
