"""Watchdog over DDS: the estimator process is killed mid-move; controller_node stops the trolley under control
within its sway timeout plus the deceleration time and then holds it there, the status says why, the goal is
aborted, nothing crashes."""
import math

import pytest

pytest.importorskip("rclpy")

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

from crane_msgs.action import ExecuteMove  # noqa: E402
from crane_msgs.msg import ControllerStatus, CraneState, SwayEstimate  # noqa: E402

pytestmark = [pytest.mark.dds, pytest.mark.alone]  # the sim's cmd_timeout_s (wall clock) is part of the test: with nothing beside it
SWAY_TIMEOUT = 0.3
A_MAX = 1.0  # hoang_lab trolley max_acceleration
HALF_PERIOD = math.pi / math.sqrt(9.81 / 1.2)  # hoang_lab's 1.2 m rope: the ZV stop's extra time


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_estimator_killed_mid_move_gives_a_controlled_stop(harness, ros):
    # paced at real time: the kill comes within a few ms of sim time of the trolley passing 0.3 m/s (as fast as
    # the loop answers, the test process saw it late by a varying amount — 0.58 m/s once — and the swing left at
    # the stop, which the force loop's settling to < 1 cm/s depends on, varied with it: 0.29 s of settling
    # against 0.135-0.145 s)
    harness.start("crane_sim", "sim_node", params={"real_time_factor": 1.0, "crane": "hoang_lab"})
    est = harness.start("crane_estimator", "estimator_node", params={"crane": "hoang_lab"})
    harness.start("crane_planner", "planner_node", params={"crane": "hoang_lab"})
    ctl = harness.start("crane_controller", "controller_node",
                        params={"crane": "hoang_lab", "sway_timeout_s": SWAY_TIMEOUT})
    status = ros.collect(ControllerStatus, "/crane/controller/status", 200)
    sway = ros.collect(SwayEstimate, "/crane/sway", 200)
    truth = ros.collect(CraneState, "/crane/state_truth",
                        QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                                   durability=DurabilityPolicy.VOLATILE))
    client = ros.execute_move_client(harness)  # and the controller ready: a valid estimate is in
    fut = client.send_goal_async(ExecuteMove.Goal(method="trapezoid", goal_trolley=4.0))
    ros.spin_until(fut.done, 20, "goal response")
    gh = fut.result()
    assert gh.accepted
    ros.spin_until(lambda: truth and abs(truth[-1].trolley_velocity) > 0.3, 60, "the trolley at speed")
    harness.stop(est)
    result = gh.get_result_async()
    ros.spin_until(result.done, 60, "the aborted result")
    res = result.result()
    assert res.status == 6  # action_msgs/GoalStatus.STATUS_ABORTED
    assert "sway estimate older than 0.3 s" in res.result.message
    ros.spin_until(lambda: status[-1].state == ControllerStatus.STATE_FAULT, 20, "FAULT")
    stopping = [s for s in status if s.state == ControllerStatus.STATE_STOPPING]
    assert stopping and "sway estimate older than 0.3 s" in stopping[0].message
    assert not status[-1].watchdog_ok
    ros.spin_for(1.0)
    last_sway = max(_t(s) for s in sway)
    # the watchdog trips once the newest estimate is older than the timeout: at the first control step past it
    t_trip = _t(stopping[0])
    assert last_sway + SWAY_TIMEOUT <= t_trip + 1e-6 <= last_sway + SWAY_TIMEOUT + 0.03, (last_sway, t_trip)
    # the speed when the watchdog trips (the move keeps accelerating until then; the force loop's lag a little
    # after)
    v_at_trip = max(abs(m.trolley_velocity) for m in truth if last_sway <= _t(m) <= t_trip + 0.03)
    still = [m for m in truth if _t(m) > t_trip and abs(m.trolley_velocity) < 0.01]
    assert still, "the trolley did not stop"
    t_stopped = _t(still[0]) - t_trip
    # the ZV-shaped deceleration (the ramp + half a pendulum period, from the rope alone) + the force loop's
    # settling to < 1 cm/s: 0.135-0.14 s in three quiet runs, ~0.145 s in a CI run under load (its trip came at
    # 0.31 s, one step past the timeout, and the old bound, counted from the last estimate, missed by 5 ms)
    print(f"trip {t_trip - last_sway:.3f} s after the last estimate, stopped {t_stopped:.3f} s after the trip, "
          f"v {v_at_trip:.3f} m/s, bound {v_at_trip / A_MAX + HALF_PERIOD:.3f} s + settling")
    assert t_stopped <= v_at_trip / A_MAX + HALF_PERIOD + 0.25, (t_stopped, v_at_trip)
    # then the FAULT brake holds it there: the payload still swings (~0.19 rad after a stop at 1 m/s², and no
    # estimate to damp it with), and its reaction m_p g θ moves the held trolley by about a centimetre (1.6 cm
    # measured) about the hold point, not away
    after = [m for m in truth if _t(m) > _t(still[0])]
    assert after and max(abs(m.trolley - still[0].trolley) for m in after) < 0.03
    assert max(abs(m.trolley_velocity) for m in after) < 0.1
    assert ctl.alive() and all(p.alive() for p in harness.procs if p is not est)
