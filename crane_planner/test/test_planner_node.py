"""planner_node over DDS: plans, rejects each kind of bad request with a message naming the field, and survives
1000 random malformed requests."""
import math
import random
import re

import pytest

pytest.importorskip("rclpy")

from crane_msgs.msg import Reference  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from crane_msgs.srv import PlanMove  # noqa: E402


@pytest.fixture(scope="module")
def client(harness, ros):
    harness.start("crane_planner", "planner_node", params={"crane": "hoang_lab"})
    return ros.wait_for_service(PlanMove, "/crane/plan_move", timeout_s=30)


def _request(**fields):
    req = PlanMove.Request()
    req.method = "staircase"
    req.use_start = True
    req.goal_trolley = 4.0
    for k, v in fields.items():
        setattr(req, k, v)
    return req


def test_staircase_plan_matches_hoang2014_table1(ros, client):
    res = ros.call(client, _request(stairs=5, constraint="zvd"))
    assert res.success, res.message
    assert res.method == "staircase"
    assert res.duration == pytest.approx(11.296, abs=0.002)  # [hoang2014] Table 1, N = 5 ZVD: T_f
    assert math.degrees(res.predicted_max_sway) == pytest.approx(1.420, abs=0.01)
    assert res.rigid_body_time == pytest.approx(4.0 / 0.5 + 0.5 / 1.0)  # D/v + v/a with the crane's a_max
    assert list(res.trajectory.joint_names) == ["trolley"]
    last = res.trajectory.points[-1]
    assert last.positions[0] == pytest.approx(4.0, abs=1e-6) and abs(last.velocities[0]) < 1e-6


def test_accepted_plan_is_published_on_reference(ros, client):
    box = ros.collect(Reference, "/crane/reference")
    ros.spin_until(lambda: ros.node.count_publishers("/crane/reference") > 0, 10, "the reference publisher")
    res = ros.call(client, _request(method="zvd", goal_trolley=2.0, publish=True))
    assert res.success, res.message
    ros.spin_until(lambda: bool(box), 10, "a Reference")
    assert box[-1].method == "zvd" and box[-1].duration == pytest.approx(res.duration)
    assert len(box[-1].trajectory.points) == len(res.trajectory.points)


def test_hook_and_load_and_nonlinear_predictions_in_the_response(ros, client):
    req = _request(method="zvd", goal_trolley=4.0)
    req.crane = "industrial_overhead_5t"
    res = ros.call(client, req, timeout_s=30)
    assert res.success, res.message
    assert res.predicted_load_max_sway > res.predicted_max_sway > 0.0  # the load swings more than the hook
    assert res.predicted_load_residual_sway < 1e-6
    assert 0.0 < res.nonlinear_residual_sway < math.radians(0.05) and res.nonlinear_max_sway > 0.0
    req.design_modes = "first"
    first = ros.call(client, req, timeout_s=30)
    assert first.success and first.duration < res.duration  # without the second-mode shaper
    assert first.nonlinear_residual_sway > res.nonlinear_residual_sway


def test_reference_is_latched_for_a_late_subscriber(ros, client):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    res = ros.call(client, _request(method="zv", goal_trolley=3.0, publish=True))
    assert res.success, res.message
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    box = ros.collect(Reference, "/crane/reference", latched)  # subscribes after the plan was published
    ros.spin_until(lambda: bool(box), 10, "the latched Reference")
    assert box[-1].method == "zv" and box[-1].duration == pytest.approx(res.duration)


@pytest.mark.parametrize("fields, expected", [
    (dict(goal_trolley=40.0), "goal_trolley: 40.0 m is outside the rail"),
    (dict(max_velocity=-0.5), "max_velocity: must be > 0"),
    (dict(max_acceleration=float("nan")), "max_acceleration: must be finite"),
    (dict(max_velocity=float("inf")), "max_velocity: must be finite"),
    (dict(method="warp_drive"), "method: unknown 'warp_drive'; valid: "),
    (dict(rope_length=7.0), "rope_length: 7.0 m is outside the crane's range"),
    (dict(stairs=-2), "stairs: must be an integer >= 1"),
    (dict(use_start=False), "use_start: false, but no joint_states"),
    (dict(crane="no_such_crane"), "unknown crane 'no_such_crane'"),
    (dict(constraint="zvdddd"), "constraint: unknown 'zvdddd'"),
    # [hoang2014] notes: l = 0.6 m, N = 5 ZVD, 0.5 m needs v_max <= 0.2146 m/s
    (dict(rope_length=0.6, goal_trolley=0.5, stairs=5, constraint="zvd", max_velocity=0.5),
     "max_velocity: 0.5 m/s is infeasible"),
])
def test_bad_requests_name_the_field(ros, client, fields, expected):
    res = ros.call(client, _request(**fields))
    assert not res.success
    assert expected in res.message, res.message
    if fields.get("method") == "warp_drive":
        assert "staircase" in res.message and "zvd" in res.message


def test_options_the_method_ignores_are_reported(ros, client):
    res = ros.call(client, _request(method="zv", goal_trolley=2.0, stairs=5, robust_band=0.2))
    assert res.success, res.message
    assert "stairs is ignored by zv (used by staircase)" in res.message
    assert "robust_band is ignored by zv (used by time_optimal, auto)" in res.message


def test_auto_over_a_frequency_band(ros, client):
    """auto: the shortest method whose residual stays within 5 % of the unshaped move's over ±10 % frequency."""
    res = ros.call(client, _request(method="auto", goal_trolley=2.0, robust_band=0.1), timeout_s=30)
    assert res.success, res.message
    assert res.method != "auto" and "auto chose" in res.message
    res = ros.call(client, _request(method="auto", goal_trolley=2.0), timeout_s=30)  # default band ±20 % rope
    assert res.success and re.search(r"over \[0\.96, 1\.44\] m", res.message), res.message
    res = ros.call(client, _request(method="auto", goal_trolley=2.0, robust_band=0.1, vibration_tolerance=1.5))
    assert not res.success and res.message.startswith("vibration_tolerance:"), res.message


def test_infeasible_staircase_can_reduce_velocity(ros, client):
    res = ros.call(client, _request(rope_length=0.6, goal_trolley=0.5, stairs=5, constraint="zvd",
                                    max_velocity=0.5, reduce_velocity_if_infeasible=True))
    assert res.success, res.message
    assert re.search(r"v_max reduced from 0.5 to 0.214[56]", res.message), res.message
    assert max(abs(p.velocities[0]) for p in res.trajectory.points) <= 0.2147


def test_random_malformed_requests_leave_the_node_alive(harness, ros, client):
    rng = random.Random(7)
    methods = ["staircase", "zv", "zvd", "trapezoid", "", "x" * 300, "ZVD", "time_optimal", "auto", "notch"]
    values = [0.0, -1.0, 1e308, -1e308, float("nan"), float("inf"), -float("inf"), 1e-300, 3.0, 1e9]
    ok = bad = 0
    for _ in range(1000):
        req = PlanMove.Request()
        req.method = rng.choice(methods)
        req.use_start = rng.random() < 0.8
        for name in ("goal_trolley", "start_trolley", "rope_length", "max_velocity", "max_acceleration",
                     "accel_time", "damping_ratio", "vibration_tolerance", "robust_band", "sample_period",
                     "goal_bridge", "goal_rope_length"):
            if rng.random() < 0.4:
                setattr(req, name, rng.choice(values))
        req.stairs = rng.choice([0, -5, 1, 2, 3, 5, 1000, -2**31])
        req.constraint = rng.choice(["", "zv", "zvd", "bogus"])
        req.move_bridge = rng.random() < 0.2
        req.hoist = rng.random() < 0.2
        if req.sample_period != 0.0 and not (req.sample_period >= 1e-3):
            req.sample_period = rng.choice([-1.0, float("nan"), 0.0])  # keep huge sample counts out
        res = ros.call(client, req, timeout_s=20)
        assert res is not None
        if res.success:
            ok += 1
        else:
            bad += 1
            assert res.message and "internal error" not in res.message, res.message
    assert bad > 500
    proc = harness.procs[0]
    assert proc.alive(), proc.tail()
    diag = ros.collect(DiagnosticArray, "/diagnostics")
    ros.spin_until(lambda: diag, 5, "planner diagnostics")
    values = {kv.key: kv.value for kv in diag[-1].status[0].values}
    assert int(values["requests"]) >= 1000 and int(values["rejected"]) >= bad
    assert ros.call(client, _request()).success


def test_invalid_crane_parameter_stops_the_node_with_a_message(harness):
    proc = harness.start("crane_planner", "planner_node", params={"crane": "no_such_crane"}, name="bad_planner")
    assert harness.wait_exit(proc, timeout_s=30) == 2
    assert "planner_node: invalid parameter: crane:" in proc.log(), proc.log()
    assert "unknown crane 'no_such_crane'" in proc.log()
