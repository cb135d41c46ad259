"""End to end through real nodes over DDS: planner_node plans a move from the sim's measured state, the test
process replays the plan's acceleration as lockstep commands to sim_node, and the recorded ground truth reaches
the goal with the residual sway the planner predicted."""
import math

import numpy as np
import pytest

pytest.importorskip("rclpy")

from crane_msgs.msg import AxisCommand, CraneState  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from crane_msgs.srv import PlanMove  # noqa: E402
from crane_sim.metrics import max_in_window, residual_window, sway_series  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

pytestmark = pytest.mark.dds
PERIOD = 0.02


def _t(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


@pytest.fixture(scope="module")
def stack(harness, ros):
    harness.start("crane_sim", "sim_node", params={"real_time_factor": 0.0, "crane": "hoang_lab", "control_period": PERIOD,
                                                  "imu_noise": False, "cmd_timeout_s": 30.0,
                                                  "publish_visualization": False})
    harness.start("crane_planner", "planner_node", params={"crane": "hoang_lab"})
    latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    truth = ros.collect(CraneState, "/crane/state_truth", latched)
    joints = ros.collect(JointState, "/crane/joint_states", latched)
    pub = ros.node.create_publisher(AxisCommand, "/crane/cmd", 100)
    client = ros.wait_for_service(PlanMove, "/crane/plan_move", timeout_s=30)
    ros.spin_until(lambda: ros.node.count_subscribers("/crane/cmd") > 0, 20, "sim_node's cmd subscription")
    # the planner takes the start from the sim's latched joint_states: wait until its diagnostics say it has them
    diag = ros.collect(DiagnosticArray, "/diagnostics")
    ros.spin_until(lambda: any(st.name.startswith("crane_planner") and
                               any(kv.key == "have_joint_states" and kv.value == "True" for kv in st.values)
                               for d in diag for st in d.status), 20, "the planner to see joint_states")
    return truth, joints, pub, client


def _execute(ros, truth, pub, accel, extra_s):
    """Answer each lockstep state with the plan's acceleration sample for that instant (0 after the plan)."""
    ros.spin_until(lambda: truth, 20, "the latched current state")
    t0 = _t(truth[-1].header.stamp)
    start = len(truth)
    n = len(accel) + int(extra_s / PERIOD)
    for k in range(n):
        state = truth[-1]
        cmd = AxisCommand(mode=AxisCommand.MODE_ACCELERATION, trolley=accel[k] if k < len(accel) else 0.0)
        cmd.header.stamp = state.header.stamp
        count = len(truth)
        pub.publish(cmd)
        ros.spin_until(lambda: len(truth) > count, 20, f"state {k + 1} of {n}")
    assert _t(truth[-1].header.stamp) == pytest.approx(t0 + n * PERIOD, abs=1e-9)
    return truth[start:]


@pytest.mark.parametrize("method", ["zv", "trapezoid"])
def test_planned_move_through_the_sim_matches_the_prediction(ros, stack, method):
    truth, joints, pub, client = stack
    ros.spin_until(lambda: joints, 20, "joint_states (latched)")
    start = joints[-1].position[0]
    req = PlanMove.Request(method=method, goal_trolley=start + 1.5, use_start=False, sample_period=PERIOD,
                           max_acceleration=0.5)
    res = ros.call(client, req)
    assert res.success, res.message
    assert res.trajectory.points[0].positions[0] == pytest.approx(start, abs=1e-3)  # started from the sim's state
    accel = [p.accelerations[0] for p in res.trajectory.points]
    period = 2 * math.pi / res.design_frequency
    states = _execute(ros, truth, pub, accel, extra_s=3 * period + 0.1)
    t = np.array([_t(s.header.stamp) for s in states])
    sway = sway_series(np.array([s.sway_x for s in states]), np.array([s.sway_y for s in states]), "x")
    end_of_move = t[0] + res.duration
    assert states[-1].trolley == pytest.approx(start + 1.5, abs=2e-3)
    assert abs(states[-1].trolley_velocity) < 1e-3
    # the project's one metric definition (crane_sim.metrics): max |sway| over 3 periods after the move
    residual = float(max_in_window(t, sway, *residual_window(end_of_move, period, 3.0, float(t[-1]))))
    # residual within 5 % or 0.02 deg of the prediction (20 ms lockstep sampling of the sway peak)
    assert abs(residual - res.predicted_residual_sway) <= max(0.05 * res.predicted_residual_sway,
                                                              math.radians(0.02))
    assert float(max_in_window(t, sway, t[0], end_of_move)) == pytest.approx(res.predicted_max_sway, rel=0.05,
                                                                           abs=1e-3)
