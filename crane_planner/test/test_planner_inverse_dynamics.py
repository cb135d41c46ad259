"""inverse_dynamics ([yusop2006] eqs 3.7–3.15, 4.21–4.30): profile numbers, α rules, the shaped input, and the plan on the
nonlinear plant."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from crane_description import load
from crane_planner.api import plan
from crane_planner.methods import inverse_dynamics as idm
from crane_planner.plan import PlanningError
from crane_planner.request import PlanRequest
from crane_sim.offline import run_acceleration_profile

CRANE = load("yusop_lab")
W = math.sqrt(9.81 / 0.305)


def test_profile_extrema_are_yusop2006_table_3_1():
    u = np.linspace(0.0, 3.0, 300_001)
    v = idm.normalized_motion(u, 1)
    a = idm.normalized_motion(u, 2)
    assert v.max() == pytest.approx(idm.PEAK_VELOCITY, abs=1e-9)
    assert a.max() == pytest.approx(idm.PEAK_ACCELERATION, abs=1e-9)
    assert round(idm.PEAK_VELOCITY, 2) == 1.18 and round(idm.PEAK_ACCELERATION, 2) == 2.15
    assert u[v.argmax()] == pytest.approx(0.874, abs=1e-3) and u[a.argmax()] == pytest.approx(0.491, abs=1e-3)


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_derivatives_are_consistent(order):
    u = np.linspace(0.0, 3.0, 30_001)
    num = np.gradient(idm.normalized_motion(u, order - 1), u[1] - u[0])
    assert np.max(np.abs(num - idm.normalized_motion(u, order))[2:-2]) < 1e-5


def test_alpha_rules_are_dimensionally_consistent():
    # acceleration-bound: the peak trolley acceleration of the simplified profile equals a_max exactly
    alpha, binding = idm.alpha_max(2.0, 10.0, 0.5)
    assert binding == "acceleration"
    assert 2.0 * alpha**2 * idm.PEAK_ACCELERATION == pytest.approx(0.5, rel=1e-12)
    assert idm.alpha_max(2.0, 10.0, 2.0)[0] == pytest.approx(2.0 * alpha)  # α ∝ sqrt(a_max)
    assert idm.alpha_max_misprinted(2.0, 0.5) != pytest.approx(alpha, rel=0.05)  # eq 3.13 as printed differs
    alpha, binding = idm.alpha_max(2.0, 0.3, 100.0)
    assert binding == "velocity" and 2.0 * alpha * idm.PEAK_VELOCITY == pytest.approx(0.3, rel=1e-12)


def test_exact_input_cancels_second_order_dynamics_and_simplified_needs_large_beta():
    # [yusop2006] eq 3.15 on its spring-mass-damper (M=1, K=800, C=9): the output follows X(u) exactly; the simplified
    # input (eq 5.1) overshoots unless β is large (Sec. 5.3: "did not cause any problem for β > 8")
    wn, z = math.sqrt(800.0), 9.0 / (2.0 * math.sqrt(800.0))
    sys2 = ([wn**2], [1.0, 2 * z * wn, wn**2])
    t = np.linspace(0.0, 3.0, 30_001)

    def response(beta, exact):
        u = wn / beta * t
        _, y, _ = signal.lsim(sys2, idm.shaped_input(u, beta, z, exact), t)
        return y, idm.normalized_motion(u)

    for beta in (1.0, 2.0, 5.0):
        y, x = response(beta, True)
        assert np.max(np.abs(y - x)) < 1e-4
        y, _ = response(beta, False)
        assert y.max() - 1.0 > 0.10  # > 10 % overshoot
    for beta in (8.0, 10.0):
        y, _ = response(beta, False)
        assert y.max() - 1.0 < 0.005


def test_beta_rule_selects_the_input():
    fast = idm.design(1.0, 1.0, 2.5, W)  # α ≈ 0.85, β ≈ 6.7
    slow = idm.design(1.0, 0.3, 2.5, W)  # α ≈ 0.26, β ≈ 22
    assert fast.beta <= idm.BETA_SIMPLIFIED and fast.exact
    assert slow.beta > idm.BETA_SIMPLIFIED and not slow.exact


def _run(p, periods=3.5):
    axis = p.axes["trolley"]
    res = run_acceleration_profile(CRANE, axis.t, axis.acceleration, interpolation="zoh",
                                   rope_length=p.rope_length, extra_time=periods * 2 * math.pi / W)
    return res


@pytest.mark.parametrize("kind,distance,v_max,a_max", [("exact", 0.5, 0.5, 1.0), ("simplified", 0.5, 0.5, 1.0),
                                                       ("simplified", 0.8, 0.4, 0.6)])
def test_plan_on_nonlinear_plant_matches_prediction(kind, distance, v_max, a_max):
    req = PlanRequest.move(distance, method="inverse_dynamics", v_max=v_max, a_max=a_max, dt=0.005,
                           options={"input": kind})
    p = plan(req, CRANE)
    axis = p.axes["trolley"]
    assert np.max(np.abs(axis.acceleration)) <= a_max * (1 + 1e-9)
    assert np.max(np.abs(axis.velocity)) <= v_max * (1 + 1e-9)
    res = _run(p)
    assert res.trolley[-1] == pytest.approx(distance, abs=1e-4) and abs(res.trolley_velocity[-1]) < 1e-4
    measured = float(res.residual_sway("x"))
    assert abs(measured - p.predicted_residual_sway) <= max(0.05 * p.predicted_residual_sway, math.radians(0.01))
    assert float(res.max_sway("x")) == pytest.approx(p.predicted_max_sway, rel=0.05)


def test_exact_input_leaves_much_less_sway_than_simplified_at_low_beta():
    p = {k: plan(PlanRequest.move(0.5, method="inverse_dynamics", v_max=0.5, a_max=1.0, options={"input": k}),
                 CRANE) for k in ("exact", "simplified")}
    assert p["exact"].parameters["beta"] < idm.BETA_SIMPLIFIED
    assert p["exact"].predicted_residual_sway < 0.1 * p["simplified"].predicted_residual_sway


def test_user_alpha_beyond_limits_is_rejected():
    with pytest.raises(PlanningError, match="alpha"):
        plan(PlanRequest.move(1.0, method="inverse_dynamics", options={"alpha": 5.0, "input": "simplified"}),
             CRANE)


def test_yusop2006_reproduction_rows_are_within_tolerance():
    from crane_planner.repro_yusop2006 import rows

    out = rows()
    assert {r.source for r in out} >= {"[yusop2006] Table 3.1", "[yusop2006] Table 5.2", "[yusop2006] Table 5.3",
                                       "[yusop2006] Sec. 5.4, Fig. 5.16"}
    for r in out:
        assert r.ok, r