"""Hook block + load (industrial_overhead_5t, modes 1.737 / 6.488 rad/s at the nominal rope): every
zero-residual method of the table, 4 m, leaves < 0.05° on the hook and on the load in crane_sim's
double-pendulum model; shaping at sqrt(g/l1) instead (the old design) does not."""
import math

import numpy as np
import pytest
from crane_description import double_pendulum_modes, load
from crane_sim.offline import run_acceleration_profile

from crane_planner.api import plan
from crane_planner.methods import METHOD_TABLE
from crane_planner.request import PlanRequest

CRANE = load("industrial_overhead_5t")
ZERO = [m.name for m in METHOD_TABLE if m.zero_residual and m.name != "trapezoid"]
LIMIT = math.radians(0.05)


def _simulate(plans):
    k = max(len(p.axes["trolley"].t) for p in plans)
    acc = np.zeros((len(plans), k))
    for i, p in enumerate(plans):
        acc[i, :len(p.axes["trolley"].acceleration)] = p.axes["trolley"].acceleration
    w1, _ = double_pendulum_modes(CRANE.hook.mass, CRANE.payload.mass, CRANE.rope.length,
                                  CRANE.hook.sling_length, CRANE.gravity)
    res = run_acceleration_profile(CRANE, np.arange(k) * plans[0].dt, acc, model="double_pendulum",
                                   interpolation="zoh", physics_dt=5e-4, extra_time=3 * 2 * math.pi / w1 + 0.1)
    return res.residual_sway(), res.residual_sway(load=True)


@pytest.fixture(scope="module")
def runs():
    plans = [plan(PlanRequest.move(4.0, method=m, predict_nonlinear=False), CRANE) for m in ZERO]
    return plans, _simulate(plans)


def test_modes_are_the_double_pendulum_modes(runs):
    plans, _ = runs
    w = double_pendulum_modes(200.0, 300.0, 2.81, 0.674, 9.81)
    assert w == pytest.approx((1.737, 6.487), abs=2e-3)  # [imu2020] eq. 21's identified modes
    for p in plans:
        assert p.modes == pytest.approx(w, rel=1e-12)


@pytest.mark.parametrize("i", range(len(ZERO)), ids=ZERO)
def test_hook_and_load_residual_below_0_05_deg(runs, i):
    plans, (hook, load_) = runs
    assert hook[i] < LIMIT and load_[i] < LIMIT, (plans[i].method, math.degrees(hook[i]), math.degrees(load_[i]))
    assert plans[i].predicted_load_residual_sway < 0.02 * LIMIT  # notch: its tail is cut at 1e-4


def test_single_pendulum_design_leaves_sway():
    w1 = double_pendulum_modes(200.0, 300.0, 2.81, 0.674, 9.81)[0]
    scale = math.sqrt(9.81 / 2.81) / w1  # shaping at sqrt(g/l1), the first pass's design
    p = plan(PlanRequest.move(4.0, method="zv", design_modes="first", predict_nonlinear=False,
                              options={"frequency_scale": scale}), CRANE)
    hook, load_ = _simulate([p])
    assert hook[0] > 5 * LIMIT and load_[0] > 5 * LIMIT
    assert p.predicted_residual_sway == pytest.approx(float(hook[0]), rel=0.05)
