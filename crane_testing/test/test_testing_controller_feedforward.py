"""The feedforward law over DDS without a usable sway estimate (lockstep, sim_node + planner_node +
controller_node, each its own process): the law does not use the sway, so neither a missing estimator nor
invalid (valid = false, NaN) estimates may stop the move or put the controller in FAULT; during execute_move the
status says TRACKING. The time-optimal plan on the 20 ms control period leaves almost no residual sway in the
sim's truth because the feedforward force accounts for the payload's reaction on the trolley."""
import math

import pytest

pytest.importorskip("rclpy")

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

from crane_msgs.action import ExecuteMove  # noqa: E402
from crane_msgs.msg import ControllerStatus, CraneState, SwayEstimate  # noqa: E402

pytestmark = [pytest.mark.dds, pytest.mark.alone]  # the sim's cmd_timeout_s (wall clock) is part of the test: with nothing beside it
CRANE = "hoang_lab"
DT = 0.02  # s, the lab rig's control period (the demo scenario's)
PERIOD = 2 * math.pi / math.sqrt(9.81 / 1.2)


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


@pytest.fixture(scope="module")
def stack(harness, ros):
    harness.start("crane_sim", "sim_node", params={"real_time_factor": 0.0, "crane": CRANE, "control_period": DT, "seed": 2})
    harness.start("crane_planner", "planner_node", params={"crane": CRANE})
    harness.start("crane_controller", "controller_node",
                  params={"crane": CRANE, "control_law": "feedforward", "control_period": DT,
                          "sway_timeout_s": 0.1})
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
    status = ros.collect(ControllerStatus, "/crane/controller/status", 1000)
    truth = ros.collect(CraneState, "/crane/state_truth", qos)
    client = ros.execute_move_client(harness)
    ros.spin_until(lambda: len(status) > 5, 60, "controller/status")
    return client, status, truth


def _move(ros, client, status, truth, goal: float):
    n0 = len(status)
    fut = client.send_goal_async(ExecuteMove.Goal(method="time_optimal", goal_trolley=goal))
    ros.spin_until(fut.done, 20, "goal response")
    gh = fut.result()
    assert gh.accepted
    res_fut = gh.get_result_async()
    ros.spin_until(res_fut.done, 180, "the execute_move result")
    ros.wait_move_taken(status, truth, n0)
    during = status[n0:]
    tracking = [s for s in during if s.state == ControllerStatus.STATE_TRACKING]
    return res_fut.result().result, during, tracking


def _true_residual(truth, t_from: float, t_to: float) -> float:
    window = [abs(m.sway_x) for m in truth if t_from <= _stamp(m) <= t_to]
    assert len(window) > 100
    return max(window)


@pytest.mark.parametrize("sway_source", ["absent", "invalid"])
def test_feedforward_move_tracks_without_a_valid_sway_estimate(ros, stack, sway_source):
    client, status, truth = stack
    if sway_source == "invalid":
        pub = ros.node.create_publisher(SwayEstimate, "/crane/sway", 10)

        def publish_invalid() -> None:  # stamped like the newest state: fresh, but not valid (and NaN)
            msg = SwayEstimate(valid=False, sway_x=math.nan, sway_y=math.nan)
            if truth:
                msg.header.stamp = truth[-1].header.stamp
            pub.publish(msg)

        timer = ros.node.create_timer(0.01, publish_invalid)
    start = truth[-1].trolley if truth else 0.0
    goal = 2.0 if start < 1.0 else 0.5
    try:
        res, during, tracking = _move(ros, client, status, truth, goal)
    finally:
        if sway_source == "invalid":
            ros.node.destroy_timer(timer)
    assert res.success, res.message
    assert not [s for s in during if s.state == ControllerStatus.STATE_FAULT], \
        [s.message for s in during if s.state == ControllerStatus.STATE_FAULT][:3]
    assert tracking, "no TRACKING status during the move"
    assert all(s.watchdog_ok for s in during)
    # TRACKING from the start of the move to the end of the plan (then the settle window, then IDLE)
    t0, t_end = _stamp(tracking[0]), _stamp(tracking[-1])
    assert t_end - t0 > 4.0  # the 1.5-2 m time-optimal move lasts 4.1-4.7 s
    between = [s for s in during if t0 <= _stamp(s) <= t_end]
    assert all(s.state == ControllerStatus.STATE_TRACKING for s in between)
    assert abs(truth[-1].trolley - goal) < 0.01
    # open loop at the design rope: the time-optimal plan's zero residual survives the force drive
    residual = _true_residual(truth, t_end - 3 * PERIOD, t_end)
    assert math.degrees(residual) < 0.15
