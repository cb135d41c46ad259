"""controller_node over DDS with sim_node, estimator_node and planner_node, each its own process (lockstep):
execute_move plans through plan_move and completes, the result's residual sway matches the sim's truth; cancel
stops under control; a goal while another is planned or moving is rejected; the stop service and a preempting
goal reach the running move; invalid trajectories are rejected naming the problem."""
import math

import pytest

pytest.importorskip("rclpy")

from builtin_interfaces.msg import Duration  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from crane_msgs.action import ExecuteMove  # noqa: E402
from crane_msgs.msg import ControllerStatus, CraneState  # noqa: E402

pytestmark = pytest.mark.dds
CRANE = "hoang_lab"
PERIOD = 2 * math.pi / math.sqrt(9.81 / 1.2)
#: The sim paced at real time, not as fast as it can: a cancel, a preempting goal and the stop service travel on
#: the wall clock and must reach a move that is still running, and this probe (not in the loop) must take every
#: state and status it judges. At 0 (~1000 steps/s) or 2.0 the probe fell behind for good on a loaded machine
#: (a clean-clone CI run: 4 failures; 24 busy processes beside it: 1-5 failures) and judged stale data.
REAL_TIME_FACTOR = 1.0
#: rclpy's EventsExecutor for this module's probe: ~6x less CPU per message than the SingleThreadedExecutor
#: (docs/performance.md); with the latter, 24 busy processes beside it still made it late (2 failures of 9).
PROBE_EXECUTOR = "events"
#: s, the sim's and the controller's: a drive's period (20-40 ms), half the steps of the nodes' 10 ms default at
#: real time (the module's nodes spent ~38 s of CPU in its ~64 s at 10 ms)
CONTROL_PERIOD = 0.02


@pytest.fixture(scope="module")
def stack(harness, ros):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    harness.start("crane_sim", "sim_node", params={"real_time_factor": REAL_TIME_FACTOR, "crane": CRANE,
                                                   "control_period": CONTROL_PERIOD, "seed": 1, "cmd_timeout_s": 30.0})
    harness.start("crane_estimator", "estimator_node", params={"crane": CRANE, "method": "pendulum"})
    harness.start("crane_planner", "planner_node", params={"crane": CRANE})
    harness.start("crane_controller", "controller_node", params={"crane": CRANE, "control_period": CONTROL_PERIOD})
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
    status = ros.collect(ControllerStatus, "/crane/controller/status", 1000)
    truth = ros.collect(CraneState, "/crane/state_truth", qos)
    client = ros.execute_move_client(harness)
    ros.spin_until(lambda: len(status) > 5, 60, "controller/status")
    return client, status, truth


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _send(ros, client, goal, timeout_s=20.0):
    fut = client.send_goal_async(goal)
    ros.spin_until(fut.done, timeout_s, "goal response")
    return fut.result()


def _result(ros, gh, timeout_s=120.0):
    fut = gh.get_result_async()
    ros.spin_until(fut.done, timeout_s, "the execute_move result")
    return fut.result()


def _trajectory(times, positions):
    tr = JointTrajectory(joint_names=["trolley"])
    for t, p in zip(times, positions):
        ns = int(round(t * 1e9))
        tr.points.append(JointTrajectoryPoint(positions=[p], velocities=[0.0], accelerations=[0.0],
                                              time_from_start=Duration(sec=ns // 10**9, nanosec=ns % 10**9)))
    return tr


@pytest.mark.parametrize("times, positions, message", [
    ([0.0, 1.0], [0.0, float("nan")], "trajectory.trolley.position: not finite at point 1"),
    ([0.0, 2.0, 1.0], [0.0, 0.1, 0.2], "trajectory.time_from_start: not strictly increasing at point 2"),
    ([0.0, 1.0], [0.0, 9.0], "trajectory.trolley.position: 9 m is outside the rails"),
])
def test_invalid_trajectory_is_rejected_naming_it(ros, stack, times, positions, message):
    client, _, _ = stack
    gh = _send(ros, client, ExecuteMove.Goal(trajectory=_trajectory(times, positions)))
    assert gh.accepted
    res = _result(ros, gh, 20)
    assert not res.result.success
    assert message in res.result.message, res.result.message


def _run_move(ros, stack, method, goal_trolley):
    client, status, truth = stack
    n0 = len(status)
    t_sent = _stamp(truth[-1]) if truth else 0.0  # sim time when the goal left (this process may lag the sim)
    fb = []
    fut = client.send_goal_async(ExecuteMove.Goal(method=method, goal_trolley=goal_trolley),
                                 feedback_callback=fb.append)
    ros.spin_until(fut.done, 20, "goal response")
    gh = fut.result()
    assert gh.accepted
    res = _result(ros, gh).result
    ros.wait_move_taken(status, truth, n0)
    tracking = [s for s in status[n0:] if s.state == ControllerStatus.STATE_TRACKING]
    assert tracking, f"no TRACKING status among {len(status) - n0} received during the move"
    t_end = _stamp(tracking[-1])
    window = [abs(m.sway_x) for m in truth if t_end - 3 * PERIOD - 0.02 <= _stamp(m) <= t_end]
    assert len(window) > 100
    return res, fb, max(window), t_sent, t_end


@pytest.mark.parametrize("method, goal, tol_deg", [("zvd", 2.0, 0.05), ("trapezoid", 0.5, 0.03)])
def test_execute_move_plans_completes_and_reports_the_true_residual(ros, stack, method, goal, tol_deg):
    """The zvd move leaves almost nothing (the estimator's noise dominates the max); the unshaped trapezoid
    leaves a swing the feedback then damps: the reported residual is the sim's within the estimator accuracy."""
    _, _, truth = stack
    res, fb, true_residual, t_sent, t_end = _run_move(ros, stack, method, goal)
    assert res.success, res.message
    assert res.final_position_error < 0.005
    assert fb and max(f.feedback.progress for f in fb) == pytest.approx(1.0)
    assert res.residual_sway == pytest.approx(true_residual, abs=math.radians(tol_deg), rel=0.05)
    # move_time counts from the goal's arrival; planning takes sim time (the loop steps on while the planner
    # answers: 0.9 s on a loaded machine once), so the bound is the time since the goal was sent
    assert 0 < res.move_time < t_end - t_sent + 0.02
    assert abs(truth[-1].trolley - goal) < 0.005
    if method == "trapezoid":
        assert math.degrees(true_residual) > 0.3  # a residual worth comparing


def test_goal_while_moving_is_rejected_and_cancel_stops_under_control(ros, stack):
    client, status, truth = stack
    start = truth[-1].trolley if truth else 0.0
    gh = _send(ros, client, ExecuteMove.Goal(method="zvd", goal_trolley=start + 2.0 if start < 2.0 else start - 2.0))
    assert gh.accepted
    second = _send(ros, client, ExecuteMove.Goal(method="zvd", goal_trolley=1.0))
    refused = _result(ros, second, 20)  # no preempt asked: refused, and the client is told why
    assert refused.status == 6 and refused.result.message.startswith("rejected: a move is active")
    ros.spin_until(lambda: abs(truth[-1].trolley_velocity) > 0.2, 30, "the trolley moving")
    n0 = len(status)
    cancel = gh.cancel_goal_async()
    ros.spin_until(cancel.done, 10, "cancel response")
    res = _result(ros, gh, 60)
    assert res.status == 5, res.result.message  # action_msgs/GoalStatus.STATUS_CANCELED
    assert "canceled" in res.result.message
    stopping = ControllerStatus.STATE_STOPPING
    _wait_stop_statuses(ros, status, n0)
    stops = [s for s in status[n0:] if s.state == stopping]
    assert "goal canceled" in stops[0].message
    ros.spin_until(lambda: status[-1].state == ControllerStatus.STATE_IDLE, 20, "idle after the stop")
    t0, t1 = _stamp(stops[0]), _stamp(stops[-1])
    ros.spin_until(lambda: _stamp(truth[-1]) >= t1 + 0.02, 20, "state_truth up to the stop's end")
    v = [(_stamp(m), m.trolley_velocity) for m in truth if t0 - 0.02 <= _stamp(m) <= t1 + 0.02]
    acc = [abs(b[1] - a[1]) / (b[0] - a[0]) for a, b in zip(v, v[1:]) if b[0] > a[0]]
    assert max(acc) <= 1.0 * 1.3  # decelerated at about hoang_lab's 1 m/s² limit (force drive tracking lag)
    assert abs(v[0][1]) > 0.1 and abs(v[-1][1]) < 0.05  # it was moving; at rest when the stop ends


def _wait_stop_statuses(ros, status, since: int) -> None:
    """The result travels on its own topic and can come before this probe has taken the stop's statuses (a
    clean-clone CI run with 3 workers had none of them yet): wait for STOPPING, then a status after it."""
    stopping = ControllerStatus.STATE_STOPPING
    ros.spin_until(lambda: any(s.state == stopping for s in status[since:]) and status[-1].state != stopping, 30,
                   "the stop's statuses")


def test_preempting_goal_replaces_the_running_one(ros, stack):
    client, status, truth = stack
    first = _send(ros, client, ExecuteMove.Goal(method="zvd", goal_trolley=3.0))
    ros.spin_until(lambda: abs(truth[-1].trolley_velocity) > 0.2, 30, "moving")
    g = ExecuteMove.Goal(method="zvd", goal_trolley=3.5)
    g.preempt = True
    second = _send(ros, client, g)
    assert second.accepted
    assert "preempted" in _result(ros, first).result.message
    assert _result(ros, second).result.success


def test_stop_service_stops_a_move_and_aborts_the_goal(ros, stack):
    from std_srvs.srv import Trigger

    client, status, truth = stack
    stop = ros.wait_for_service(Trigger, "/crane/stop", timeout_s=20)
    gh = _send(ros, client, ExecuteMove.Goal(method="zvd", goal_trolley=3.0))
    assert gh.accepted
    ros.spin_until(lambda: abs(truth[-1].trolley_velocity) > 0.2, 30, "the trolley moving")
    n0 = len(status)
    r = ros.call(stop, Trigger.Request())
    assert r.success, r.message
    res = _result(ros, gh, 60)
    assert res.status == 6 and "stopped by the stop service" in res.result.message
    _wait_stop_statuses(ros, status, n0)
    msgs = [s.message for s in status[n0:] if s.state == ControllerStatus.STATE_STOPPING]
    assert msgs[0] == "stopped by the stop service"
    ros.spin_until(lambda: status[-1].state == ControllerStatus.STATE_IDLE, 20, "idle after the stop")


def test_a_published_plan_does_not_move_the_crane(ros, stack):
    """plan_move with publish=true puts the plan on `reference`; planning never moves the crane (the controller
    follows a published reference only with follow_reference:=true; moves go through execute_move)."""
    from crane_msgs.srv import PlanMove

    _, status, truth = stack

    def at_rest() -> bool:  # IDLE damps the sway a previous test left by moving the trolley: wait until it is done
        s = truth[-1]
        return (status[-1].state == ControllerStatus.STATE_IDLE and abs(s.trolley_velocity) < 5e-4
                and abs(s.sway_x) < 1e-3 and abs(s.sway_x_rate) < 3e-3)

    ros.spin_until(at_rest, 60, "idle and at rest")
    x0 = truth[-1].trolley
    plan = ros.wait_for_service(PlanMove, "/crane/plan_move", timeout_s=20)
    req = PlanMove.Request(method="zvd", goal_trolley=x0 + 1.0, use_start=True, start_trolley=x0, publish=True)
    res = ros.call(plan, req)
    assert res.success, res.message
    t0 = _stamp(truth[-1])
    ros.spin_until(lambda: _stamp(truth[-1]) > t0 + 2.0, 60, "2 s of sim time")
    assert all(s.state == ControllerStatus.STATE_IDLE for s in status if _stamp(s) > t0)
    assert abs(truth[-1].trolley - x0) < 0.005
