"""Plan.nonlinear (the planner's prediction on the crane's nonlinear model) against an independent crane_sim run of
the same plan at half the physics step: every method of the table on every crane of crane_description, within
1e-4 rad + 2 %. And the refinement lowers time_optimal's nonlinear residual on a large-sway move."""
import math
from pathlib import Path

import numpy as np
import pytest
from crane_description import double_pendulum_modes, load
from crane_sim.offline import run_acceleration_profile

from crane_planner.api import plan, with_auto_tolerance
from crane_planner.methods import METHOD_TABLE
from crane_planner.nonlinear import sim_model
from crane_planner.plan import PlanningError
from crane_planner.request import PlanRequest

CRANES = sorted(p.stem for p in (Path(__file__).resolve().parents[2] / "crane_description" / "config" / "cranes")
                .glob("*.yaml"))


def _independent(p, crane):
    """The plan on the crane's nominal rope (auto's plan.rope_length is its internal design length)."""
    t = p.axes["trolley"].t
    length = crane.rope.length
    if crane.hook is not None:
        w = double_pendulum_modes(crane.hook.mass, crane.payload.mass, length, crane.hook.sling_length,
                                  crane.gravity)[0]
    else:
        w = math.sqrt(crane.gravity / length)
    res = run_acceleration_profile(crane, t, p.axes["trolley"].acceleration, model=sim_model(p, crane),
                                   rope_length=length, physics_dt=p.dt / 20, interpolation="zoh",
                                   extra_time=3 * 2 * math.pi / w + 0.05)
    out = {"residual_sway": float(res.residual_sway()), "max_sway": float(res.max_sway())}
    if res.has_load_pendulum:
        out["load_residual_sway"] = float(res.residual_sway(load=True))
    return out


@pytest.mark.parametrize("crane_name", CRANES)
def test_nonlinear_prediction_matches_crane_sim(crane_name):
    crane = load(crane_name)
    lim = crane.trolley.limits
    distance = min(4.0, 0.4 * (lim.position_max - lim.position_min))
    checked = 0
    for m in METHOD_TABLE:
        # auto's plan is one of its candidates' (checked here on their own): 3 design lengths per candidate instead
        # of 9 still give it a band-designed plan to predict, for a third of its ~7 s (industrial_overhead_5t)
        options = {"auto_design_points": 3} if m.name == "auto" else {}
        req = PlanRequest.move(distance, start=lim.position_min + 0.05 * (lim.position_max - lim.position_min),
                               method=m.name, dt=0.01, reduce_velocity_if_infeasible=True, options=options)
        try:
            p = plan(with_auto_tolerance(req, crane), crane)
        except PlanningError:
            continue
        sim = _independent(p, crane)
        for key in ("residual_sway", "max_sway", "load_residual_sway"):
            if key in sim:
                assert abs(p.nonlinear[key] - sim[key]) <= 1e-4 + 0.02 * sim[key], (m.name, key, p.nonlinear, sim)
        checked += 1
    assert checked >= len(METHOD_TABLE) - 3


def test_refinement_lowers_the_nonlinear_residual():
    crane = load("yusop_lab")  # 1 m in ~1.5 s on a 0.305 m rope: ~25° peak sway
    req = PlanRequest.move(1.0, method="time_optimal")
    nominal = plan(req, crane)
    refined = plan(req.with_changes(refine_nonlinear=True), crane)
    assert nominal.nonlinear["residual_sway"] > 5e-3  # the linear design is not honoured by the plant
    assert refined.nonlinear["residual_sway"] < 0.3 * nominal.nonlinear["residual_sway"]
    assert _independent(refined, crane)["residual_sway"] == pytest.approx(refined.nonlinear["residual_sway"],
                                                                        rel=0.02, abs=1e-4)
    assert refined.parameters["nonlinear_refinement"]["scale"] < 1.0  # the large-amplitude pendulum is slower


@pytest.mark.parametrize("decel", [0.97, 1.03])
def test_second_timing_knob_keeps_distance_and_limits(decel):
    """The deceleration ramp shaped at another frequency: the mean-delay shift keeps the distance exact, and the
    limits hold (positive impulses summing to 1); the linear residual is that of the detuned ramp only."""
    crane = load("hoang_lab")
    req = PlanRequest.move(3.0, method="zvd", v_max=0.5, a_max=0.5, predict_nonlinear=False)
    p = plan(req.with_changes(options={"decel_frequency_scale": decel}), crane)
    ax = p.axes["trolley"]
    prof = ax.exact
    from crane_planner.profiles import StepProfile
    steps = StepProfile(np.asarray(prof["times"]), np.asarray(prof["increments"]))
    assert steps.distance == pytest.approx(3.0, abs=1e-12) and abs(steps.final_velocity) < 1e-12
    assert steps.max_velocity() <= 0.5 + 1e-12 and steps.max_acceleration <= 0.5 + 1e-12
    assert 1e-5 < p.predicted_residual_sway < 0.05 * plan(req.with_changes(method="trapezoid"), crane).predicted_residual_sway
