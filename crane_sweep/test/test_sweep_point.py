"""One closed-loop point in the library: deterministic from its inputs, physically right (a ZVD plan on the
design rope leaves almost nothing, the unshaped trapezoid leaves degrees, the residual grows with the rope
error), failures become rows; the disturbance suite builds the cases of issue 15 item 3."""
import math
from dataclasses import replace

import pytest
from crane_description import load

from crane_sweep import suite
from crane_sweep.point import PointSpec, derived_seed, dropout_windows, run_point, run_points

#: physics at 5 ms (RK4, ω·dt = 0.014 on the 2.2 s pendulum; the 200 Hz IMU samples stay on physics steps) keeps
#: the tests fast; the benchmarks run the 1 ms default
HOANG = PointSpec(crane="hoang_lab", distance=0.5, method="zvd", law="feedforward", estimator="truth",
                  physics_dt=0.005)


def test_zvd_on_the_design_rope_leaves_a_tiny_residual_and_the_trapezoid_degrees():
    zvd = run_point(HOANG)
    trap = run_point(replace(HOANG, method="trapezoid"))
    assert zvd.ok and trap.ok
    assert zvd.residual_sway_deg < 0.005  # ZVD: zero residual vibration at the design frequency
    assert trap.residual_sway_deg > 2.0  # the unshaped move rings at about twice the 5.8° acceleration tilt
    assert abs(zvd.final_position_error_m) < 0.001 and zvd.settle_time_s == 0.0
    assert math.isnan(trap.settle_time_s)  # 14° of swing: the load never stays within ±10 mm
    # the window is the one definition's: 3 periods at the actual rope after the plan
    assert zvd.plan_duration_s == pytest.approx(3.70, abs=0.05)


def test_residual_grows_with_the_rope_error():
    res = [run_point(replace(HOANG, rope_length_factor=f)).residual_sway_deg for f in (1.0, 1.1, 1.2)]
    assert res[0] < 0.01 < res[1] < res[2]
    assert res[2] < 1.0  # ZVD's robustness: a few % of the unshaped residual at 20 % rope error


def test_a_point_is_deterministic_and_seeded_from_its_inputs_not_its_batch():
    p = replace(HOANG, law="partial_state", estimator="pendulum", rope_length_factor=1.2)
    other_seed = replace(p, seed=12345)
    a = run_point(p).row()
    rows = run_points([other_seed, p])
    assert repr(rows[1]) == repr(a)  # same inputs, other batch position: bit-identical row
    assert a["seed"] == derived_seed(p) and derived_seed(p) != derived_seed(replace(p, rope_length_factor=1.1))
    # an explicit noise seed changes the IMU noise, hence the estimate the feedback acts on
    assert rows[0]["seed"] == 12345 and rows[0]["residual_sway_deg"] != a["residual_sway_deg"]


BAD = [
    (dict(law="no_such_law"), "law: unknown 'no_such_law'"),
    (dict(estimator="kalman"), "estimator: unknown 'kalman'"),
    (dict(rope_length_factor=5.0), "rope_length"),
    (dict(distance=50.0), "PlanningError: goal.trolley: 50.0 m is outside the rail"),
    (dict(crane="no_such_crane"), "crane"),
    (dict(drive_time_constant=0.1), "drive_time_constant: crane hoang_lab's trolley has a 'force' drive"),
]


def test_a_point_that_raises_is_a_row_with_its_error():
    rows = run_points([replace(HOANG, **change) for change, _ in BAD] + [HOANG])
    for (change, message), row in zip(BAD, rows):
        assert message in row["error"], change
        assert math.isnan(row["residual_sway_deg"])
    assert rows[-1]["error"] == "" and rows[-1]["residual_sway_deg"] < 0.005  # the batch goes on


def test_dropouts_remove_the_given_fraction_in_one_window_per_second():
    w = dropout_windows(0.05, 10.0, seed=3)
    assert len(w) == 10 and sum(b - a for a, b in w) == pytest.approx(0.5)
    assert all(k <= a and b <= k + 1 for k, (a, b) in enumerate(w))
    assert w == dropout_windows(0.05, 10.0, seed=3) != dropout_windows(0.05, 10.0, seed=4)


def test_the_suite_has_every_case_for_every_law_and_crane_at_its_cycle():
    from crane_controller.controller import LAWS

    cases, notes = suite.build()
    built = {(c.spec.crane, c.spec.law) for c in cases}
    for crane, (period, _) in suite.CRANES.items():
        for law in LAWS:
            assert (crane, law) in built or any(n.startswith(f"{crane} × {law}") for n in notes)
        assert {c.spec.control_period for c in cases if c.spec.crane == crane} == {period}
    names = {c.case for c in cases}
    assert names == set(suite.CASES)
    by = {(c.spec.crane, c.spec.law, c.case): c.spec for c in cases}
    g = by[("hoang_lab", "feedforward", "gust_move")]
    assert g.gust_force == pytest.approx(0.4, rel=0.01)  # issue 15's 0.4 N on the 0.85 kg payload
    m5 = load("industrial_overhead_5t").payload.mass
    assert by[("industrial_overhead_5t", "feedforward", "gust_stop")].gust_force == pytest.approx(
        0.048 * m5 * 9.81)
    assert by[("hoang_lab", "feedforward", "imu_faults")].imu_dropout_fraction == 0.05
    assert by[("hoang_lab", "feedforward", "latency_2")].estimator_latency_periods == 2
    assert math.degrees(by[("hoang_lab", "feedforward", "swing_3deg")].initial_sway_x) == pytest.approx(3.0)
    with pytest.raises(ValueError, match="case: unknown 'windy'"):
        suite.build(cases=["windy"])


#: lqr with sway feedback on the pendulum EKF, a 2 m ZVD move, the rope 20 % longer than described (1.44 of 1.2 m)
ROPE_LONG = PointSpec(crane="hoang_lab", distance=2.0, method="zvd", law="lqr", estimator="pendulum",
                      rope_length_factor=1.2, physics_dt=0.005)


def test_rope_identified_during_a_planned_move_redesigns_the_lqr_at_the_plans_end():
    """crane_testing.estimated.RopeIdSway (the nodes' identify_rope + use_identified_rope) in a planned move: the
    EKF takes the identified rope at once, the lqr's redesign waits for the plan's end (DiscreteLawStep.retune_rope:
    redesigned mid-move the nominal carries the plan's own error on the true rope and the feedback follows it —
    this point: 0.095° without identification, 0.221° redesigned mid-move, 0.080° at the plan's end), and the
    residual by the truth is below the same move's without identification."""
    from crane_controller.controller import Controller, ControllerConfig
    from crane_controller.reference import from_plan
    from crane_planner.api import plan
    from crane_planner.request import PlanRequest
    from crane_sim.simulator import CraneSimulator, SimConfig
    from crane_testing import closed_loop
    from crane_testing.estimated import RopeIdSway

    with_id, without = run_point(replace(ROPE_LONG, rope_id=True)), run_point(ROPE_LONG)
    assert with_id.ok and without.ok, (with_id.error, without.error)
    assert with_id.residual_sway_deg < 0.9 * without.residual_sway_deg, (with_id.residual_sway_deg,
                                                                         without.residual_sway_deg)
    # the timeline of the lqr's design rope in the same loop
    crane = load("hoang_lab")
    sim = CraneSimulator(SimConfig(crane="hoang_lab", control_period=0.02, physics_dt=0.005, rope_length=1.44,
                                   seed=1), crane)
    p = plan(PlanRequest(method="zvd", goal={"trolley": sim.truth()["trolley"] + 2.0}, rope_length=1.2), crane)
    ctl = Controller(crane, ControllerConfig(law="lqr", control_period=0.02))
    source = RopeIdSway(crane, ctl)
    design: list[tuple[float, float]] = []
    closed_loop.run(sim, ctl, p.duration + 1.0, from_plan(p, crane), sway_source=source,
                    on_step=lambda s, c, out: design.append((s.t, c.lqg["trolley"].d.rope_length)))
    assert source.ropes and source.ropes[0][0] < p.duration - 1.0  # identified well before the plan's end
    assert all(abs(r - 1.44) < 0.03 * 1.44 for _, r in source.ropes), source.ropes
    first = design[0][1]  # the lqr's model length on the described 1.2 m rope
    assert all(L == first for t, L in design if t < p.duration - 0.02)  # no redesign while the plan runs
    # redesigned on the identified rope at the plan's end (the model length scales with the rope)
    assert design[-1][1] / first == pytest.approx(source.ropes[-1][1] / 1.2, rel=0.01)


def test_rope_id_points_keep_the_ids_of_earlier_points_and_refuse_what_cannot_identify():
    assert "rope_id" not in HOANG.canonical() and "rope_id" in replace(HOANG, rope_id=True).canonical()
    assert replace(HOANG, rope_id=True).point_id != HOANG.point_id
    bad = run_points([replace(ROPE_LONG, rope_id=True, estimator="quaternion"),
                      replace(ROPE_LONG, rope_id=True, crane="industrial_overhead_5t", distance=1.0),
                      replace(ROPE_LONG, rope_id="yes")])
    assert "rope_id: needs the pendulum estimator" in bad[0]["error"]
    assert "single-pendulum crane whose rope no hoist joint measures (crane 'industrial_overhead_5t': a hook block" \
        in bad[1]["error"]
    assert "rope_id: true or false" in bad[2]["error"]
