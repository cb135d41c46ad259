"""controller_node's lockstep answers over DDS, with the test probe standing in for the sim (it publishes the
held state and subscribes to cmd itself):

- an answer published while only another subscriber (the recorder) was matched is repeated, so a sim whose cmd
  subscription matches later still gets it (CI once held the plant for 209 s when the single repeat was lost);
- while a sway publisher exists, the answer waits for the step's estimate (a law feeding the sway back) or the
  previous step's (feedforward), so the estimator never falls behind the plant."""
import pytest

pytest.importorskip("rclpy")

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from crane_msgs.msg import AxisCommand, SwayEstimate  # noqa: E402

pytestmark = pytest.mark.dds
STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _state(t: float) -> JointState:
    m = JointState(name=["trolley", "bridge", "hoist"], position=[1.0, 0.0, 0.5], velocity=[0.0, 0.0, 0.0])
    ns = int(round(t * 1e9))
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    return m


def _stamp(m) -> float:
    return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9


@pytest.fixture
def controller(harness):
    def start(**params):
        return harness.start("crane_controller", "controller_node", params={
            "crane": "hoang_lab", "control_law": "feedforward", "mode": "lockstep", "control_period": 0.02,
            **params})
    procs = []
    yield lambda **p: procs.append(start(**p)) or procs[-1]
    for p in procs:
        harness.stop(p)


def test_an_answer_lost_while_the_sims_subscription_was_not_matched_is_repeated(ros, controller):
    joints = ros.node.create_publisher(JointState, "/crane/joint_states", STATE_QOS)
    recorder = ros.collect(AxisCommand, "/crane/cmd", 100)  # matched first, like the recorder
    joints.publish(_state(0.0))
    controller()
    ros.spin_until(lambda: bool(recorder), 60, "the first answer (t = 0)")
    assert _stamp(recorder[0]) == 0.0
    ros.spin_for(1.5)  # past the first repeat (0.25 s) and the second (0.75 s)
    late_sim = ros.collect(AxisCommand, "/crane/cmd", 100)  # the sim's subscription matches only now
    ros.spin_until(lambda: bool(late_sim), 10, "a repeated answer on the late subscription")
    assert _stamp(late_sim[0]) == 0.0  # the same answer, the same stamp: the sim would step now
    assert len({_stamp(m) for m in recorder}) == 1  # repeats only: nothing else was answered
    ros.node.destroy_publisher(joints)


def _probe_as_sim(ros, controller, law: str):
    """The probe publishes joint_states and sway and takes cmd; the controller (``law``) is matched to both."""
    joints = ros.node.create_publisher(JointState, "/crane/joint_states", STATE_QOS)
    sway = ros.node.create_publisher(SwayEstimate, "/crane/sway", 10)
    cmds = ros.collect(AxisCommand, "/crane/cmd", 100)
    controller(control_law=law, lockstep_sway_wait_s=30.0)
    ros.spin_until(lambda: ros.node.count_subscribers("/crane/sway") > 0 and
                   ros.node.count_subscribers("/crane/joint_states") > 0, 60, "the controller's subscriptions")
    return joints, sway, cmds


def test_with_a_sway_publisher_the_answer_waits_for_the_steps_estimate(ros, controller):
    """partial_state feeds the sway back: step k waits for step k's estimate. feedforward does not: step k waits
    for step k−1's (the estimator runs in parallel with the plant, at most a step behind)."""
    joints, sway, cmds = _probe_as_sim(ros, controller, "partial_state")
    est = SwayEstimate(valid=True, rope_length=0.5, natural_frequency=4.4)
    sway.publish(est)  # an estimator that runs
    ros.spin_for(0.5)  # the controller's timer has seen the sway publisher
    joints.publish(_state(0.5))
    ros.spin_for(2.0)
    assert not [m for m in cmds if _stamp(m) == 0.5], "answered before the step's estimate arrived"
    est.header.stamp.sec, est.header.stamp.nanosec = 0, 495_000_000  # the IMU grid point before 0.5 s: too old
    sway.publish(est)
    ros.spin_for(1.0)
    assert not [m for m in cmds if _stamp(m) == 0.5], "answered with the previous IMU sample's estimate"
    est.header.stamp.nanosec = 500_000_000
    sway.publish(est)
    ros.spin_until(lambda: any(_stamp(m) == 0.5 for m in cmds), 10, "the answer once the estimate is in")
    ros.node.destroy_publisher(joints)
    ros.node.destroy_publisher(sway)


def test_feedforward_waits_for_the_previous_steps_estimate(ros, controller):
    joints, sway, cmds = _probe_as_sim(ros, controller, "feedforward")
    est = SwayEstimate(valid=True, rope_length=0.5, natural_frequency=4.4)
    est.header.stamp.sec, est.header.stamp.nanosec = 1, 0
    sway.publish(est)
    ros.spin_for(0.5)
    joints.publish(_state(1.0))  # the first state: no previous step to wait for
    ros.spin_until(lambda: any(_stamp(m) == 1.0 for m in cmds), 10, "the first answer")
    joints.publish(_state(1.02))  # needs the estimate of step 1.00 (here), not of 1.02
    ros.spin_until(lambda: any(_stamp(m) == 1.02 for m in cmds), 10, "the answer with the previous estimate")
    joints.publish(_state(1.04))  # needs 1.02's, which has not come
    ros.spin_for(2.0)
    assert not [m for m in cmds if _stamp(m) == 1.04], "answered before the previous step's estimate arrived"
    est.header.stamp.nanosec = 20_000_000
    sway.publish(est)
    ros.spin_until(lambda: any(_stamp(m) == 1.04 for m in cmds), 10, "the answer once it is in")
    ros.node.destroy_publisher(joints)
    ros.node.destroy_publisher(sway)
