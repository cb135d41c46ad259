"""Operator mode through the real nodes (issue 17): sim_node + estimator_node + controller_node in lockstep, the
controller playing an operator script (full speed, release) by sim time. Judged by /crane/state_truth: the
trolley travels at the rated speed and stops; the sway left after the shaped release (ZVD + sway feedback) is a
small fraction of an unshaped session's (antisway: false in the script, the same stick); a goal sent while the
operator drives is rejected naming MANUAL; the Joy the script plays is on /crane/joy stamped in sim time."""
import math

import pytest

pytest.importorskip("rclpy")

from rclpy.action import ActionClient  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Joy  # noqa: E402

from crane_msgs.action import ExecuteMove  # noqa: E402
from crane_msgs.msg import ControllerStatus, CraneState  # noqa: E402

pytestmark = pytest.mark.dds
V_MAX = 0.5  # hoang_lab trolley rated speed (m/s)
PERIOD = 2 * math.pi / math.sqrt(9.81 / 1.2)  # 2.20 s, hoang_lab's 1.2 m rope
# session A: shaped (manual_shaper zvd, sway feedback); session B: the same stick, anti-sway off (unshaped ramp,
# no feedback). The deadman stays held over each residual window so the IDLE hold never damps it.
SCRIPT = """
- {t: 0.5}
- {t: 1.0, trolley: 1.0}
- {t: 3.5, trolley: 0.0}
- {t: 10.5, deadman: false}
- {t: 11.0, trolley: -1.0, antisway: false}
- {t: 13.5, trolley: 0.0, antisway: false}
- {t: 20.5, deadman: false, antisway: false}
"""
RELEASE_A, RELEASE_B = 3.5, 13.5
WINDOW = (2.5, 2.5 + 2 * PERIOD)  # s after a release: past ZVD's one period of shaped stop, two periods long
T_END = 21.0
CONTROL_PERIOD = 0.02  # s, the sim's and the controller's (a drive's 20-40 ms; half the steps of the 10 ms default)
QOS = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _residual(truth, t_release):
    w = [m for m in truth if t_release + WINDOW[0] <= _t(m) <= t_release + WINDOW[1]]
    assert len(w) > 100, (t_release, len(w))
    return max(abs(m.sway_x) for m in w)


def test_scripted_operator_session_through_the_nodes(harness, ros, tmp_path):
    script = tmp_path / "session.yaml"
    script.write_text(SCRIPT)
    truth = ros.collect(CraneState, "/crane/state_truth", QOS)
    status = ros.collect(ControllerStatus, "/crane/controller/status", QOS)
    joy = ros.collect(Joy, "/crane/joy", QOS)
    client = ActionClient(ros.node, ExecuteMove, "/crane/execute_move")
    harness.start("crane_sim", "sim_node", params={"real_time_factor": 0.0, "crane": "hoang_lab", "cmd_timeout_s": 30.0,
                                                   "control_period": CONTROL_PERIOD})
    # the probe holds the t = 0 state before anything can step (the sim waits for the controller): the sim's
    # history keeps 500 states (5 s), and a fast stack once ran past that before a loaded probe matched
    ros.spin_until(lambda: bool(truth), 60, "the sim's t = 0 state")
    harness.start("crane_estimator", "estimator_node", params={"crane": "hoang_lab"})
    ctl = harness.start("crane_controller", "controller_node",
                        params={"crane": "hoang_lab", "manual_shaper": "zvd", "operator_script": str(script),
                                "control_period": CONTROL_PERIOD})
    ros.spin_until(lambda: status and status[-1].state == ControllerStatus.STATE_MANUAL, 90, "MANUAL")
    assert client.wait_for_server(timeout_sec=10.0)
    fut = client.send_goal_async(ExecuteMove.Goal(method="trapezoid", goal_trolley=3.0))
    ros.spin_until(fut.done, 20, "goal response")
    result = fut.result().get_result_async()
    ros.spin_until(result.done, 20, "the rejected result")
    t_goal = _t(status[-1])
    res = result.result()
    assert res.status == 6 and "rejected: manual operation active (MANUAL)" in res.result.message, \
        res.result.message
    assert t_goal < 10.5, t_goal  # it was answered during session A (the test is meaningful)
    ros.spin_until(lambda: truth and _t(truth[-1]) >= T_END, 120, f"sim time {T_END} s")
    assert ctl.alive()

    # the status: MANUAL in both sessions, its message names the shaper; IDLE between them and after
    def state_at(t):
        return next(s for s in status if _t(s) >= t - 1e-6)
    assert state_at(2.0).state == ControllerStatus.STATE_MANUAL and "shaper zvd" in state_at(2.0).message
    assert state_at(10.9).state == ControllerStatus.STATE_IDLE
    b = state_at(12.0)
    assert b.state == ControllerStatus.STATE_MANUAL and "anti-sway off" in b.message
    assert state_at(20.9).state == ControllerStatus.STATE_IDLE
    # the trolley travels at the rated speed and stops (x_u of the stick: 2.5 s at 0.5 m/s, ramps of 0.5 s)
    v_a = max(m.trolley_velocity for m in truth if _t(m) < RELEASE_A + 2 * PERIOD)
    v_b = min(m.trolley_velocity for m in truth if _t(m) > 11.0)
    x_a = [m.trolley for m in truth if 9.0 <= _t(m) <= 10.5]
    x_b = [m.trolley for m in truth if 19.0 <= _t(m) <= 20.5]
    print(f"peak speeds {v_a:.3f} / {v_b:.3f} m/s; A stop {x_a[0]:.4f}..{x_a[-1]:.4f}, B stop {x_b[0]:.4f}..{x_b[-1]:.4f}")
    # the shaped speed stays under the rated one (ZVD takes one period more than the 2.5 s the stick is held);
    # the unshaped ramp's force loop overshoots it a little
    assert 0.35 < v_a <= V_MAX + 0.02 and abs(v_b + V_MAX) < 0.1, (v_a, v_b)
    # the shaped motion ends where the unshaped ramp does: 2.5 s of stick at 0.5 m/s = 1.25 m, there and back
    assert abs(x_a[-1] - 1.25) < 0.03 and max(x_a) - min(x_a) < 0.01, (x_a[0], x_a[-1])
    assert abs(x_b[-1] - x_a[-1] + 1.25) < 0.03 and max(x_b) - min(x_b) < 0.03, (x_b[0], x_b[-1])
    # residual sway after the release: shaped + feedback vs the unshaped ramp
    res_a, res_b = _residual(truth, RELEASE_A), _residual(truth, RELEASE_B)
    print(f"residual sway after release: shaped {math.degrees(res_a):.3f} deg, unshaped {math.degrees(res_b):.3f} "
          f"deg; trolley stopped at {x_a[-1]:.3f} m / {x_b[-1]:.3f} m; goal answered at t = {t_goal:.2f} s")
    assert res_b > math.radians(2.0), res_b  # the unshaped release throws the load
    assert res_a < 0.1 * res_b and res_a < math.radians(0.3), (res_a, res_b)
    # the played Joy: stamped on the control steps, the rows' deflection and deadman
    stamps = [_t(m) for m in joy]
    assert stamps == sorted(stamps) and min(stamps) == pytest.approx(0.5, abs=0.011)
    at2 = [m for m in joy if 1.0 <= _t(m) < 3.5]
    assert at2 and all(m.axes[0] == 1.0 and m.buttons[0] == 1 for m in at2)
    assert all(m.header.frame_id == "operator_script" for m in joy)
    press = [round(_t(m), 2) for m in joy if m.buttons[2] == 1]
    assert press == [11.0], press  # anti-sway off: one press of the toggle, when session B begins
