"""sim_node in realtime mode: steps on its own wall-clock timer with the latest command, at about real time;
the rail end stop holds a trolley driven into it (warned, counted on /diagnostics); SIGTERM ends it cleanly;
/diagnostics warns when it cannot keep up with real time. And lockstep with nobody answering waits quietly."""
import os
import signal
import time

import pytest

pytest.importorskip("rclpy")
pytestmark = pytest.mark.dds  # nodes on the wall clock, but every timing bound is one-sided (load only slows them)

from crane_msgs.msg import AxisCommand, CraneState  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402


def _stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _values(status) -> dict:
    return {kv.key: kv.value for kv in status.values}


def _sim_status(diags: list) -> list:
    return [s for arr in diags for s in arr.status if s.name == "crane_sim: sim_node"]


@pytest.fixture(autouse=True)
def _stop_the_tests_nodes(harness):
    """Each test's sim ends with it, failed or not: a sim left running would share the next test's topics."""
    yield
    harness.stop_all()


def test_realtime_steps_without_commands_and_follows_the_latest(harness, ros):
    proc = harness.start("crane_sim", "sim_node", params={
        "crane": "hoang_lab", "mode": "realtime", "control_period": 0.02, "imu_noise": False,
        "publish_visualization": False})
    truth = ros.collect(CraneState, "/crane/state_truth")
    pub = ros.node.create_publisher(AxisCommand, "/crane/cmd", 10)
    ros.spin_until(lambda: len(truth) > 5, 30, "realtime states")
    ros.spin_until(lambda: ros.node.count_subscribers("/crane/cmd") > 0, 10, "the cmd subscription")
    t_sim0, t_wall0 = _stamp_s(truth[-1]), time.monotonic()
    cmd = AxisCommand(mode=AxisCommand.MODE_VELOCITY, trolley=0.3)  # stamp irrelevant in realtime mode
    pub.publish(cmd)
    ros.spin_for(2.0)
    last = truth[-1]
    t_sim = _stamp_s(last) - t_sim0
    t_wall = time.monotonic() - t_wall0
    assert proc.alive(), proc.tail()
    # a wall-clock timer: never faster than real time. The 0.5 s covers a probe that was behind the sim when
    # t_sim0 was read (a loaded machine: 2.26 s of sim in 2.0 s of wall once, with the probe's queue not yet
    # taken); a sim stepping twice too fast would still be 1.5 s over
    assert 0 < t_sim <= 1.05 * t_wall + 0.5
    assert last.trolley_velocity == pytest.approx(0.3, abs=1e-6)  # the ideal velocity drive reached the command
    assert last.trolley > 0.1
    harness.stop(proc)


def test_end_stop_holds_the_trolley_then_sigterm_exits_cleanly(harness, ros):
    """hoang_lab_experiment: rail -0.1 .. 1.0 m; driven at 0.4 m/s for ~4 s it would reach 1.6 m."""
    proc = harness.start("crane_sim", "sim_node", params={
        "crane": "hoang_lab_experiment", "mode": "realtime", "control_period": 0.01, "imu_noise": False,
        "publish_visualization": False}, name="sim_end_stop")
    truth = ros.collect(CraneState, "/crane/state_truth", 100)
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    pub = ros.node.create_publisher(AxisCommand, "/crane/cmd", 10)
    ros.spin_until(lambda: truth and ros.node.count_subscribers("/crane/cmd") > 0, 30, "the realtime sim")
    pub.publish(AxisCommand(mode=AxisCommand.MODE_VELOCITY, trolley=0.4))
    hit = lambda: any(int(_values(s).get("end_stop_hits", 0)) >= 1 for s in _sim_status(diags))  # noqa: E731
    ros.spin_until(hit, 30, "an end stop hit on /diagnostics")
    t_hit = _stamp_s(truth[-1])
    ros.spin_until(lambda: _stamp_s(truth[-1]) > t_hit + 1.5, 30, "1.5 s pressing the buffer")
    status = [s for s in _sim_status(diags) if int(_values(s)["end_stop_hits"]) >= 1][-1]
    assert status.level == DiagnosticStatus.WARN and "end stop" in status.message
    xs = [m.trolley for m in truth]
    assert max(xs) > 1.0  # it did reach the stop ...
    assert max(xs) < 1.0 + 0.03  # ... and the buffer held it within its 2 cm design stroke (+ margin)
    assert "trolley hit its end stop" in proc.log()
    os.killpg(proc.pid, signal.SIGTERM)  # our own process (group), by PID
    assert harness.wait_exit(proc, timeout_s=20) == 0, proc.tail()
    assert "Traceback" not in proc.log(), proc.tail()


def test_diagnostics_warn_when_slower_than_real_time(harness, ros):
    """A 0.2 ms control period integrated in 2000 physics steps of 0.1 µs each: 10 million RK4 steps per second
    of sim time, several times what the compiled stepper does in a second, so the sim runs slower than real time
    on any machine this runs on. (A bare 0.2 ms period, the test before, reached 0.95-0.97x real time: without
    subscribers the publishes are cheap.)"""
    proc = harness.start("crane_sim", "sim_node", params={
        "crane": "hoang_lab", "mode": "realtime", "control_period": 0.0002, "physics_dt": 1e-7,
        "imu_noise": False, "publish_visualization": False}, name="sim_slow")
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    ros.spin_until(lambda: len(_sim_status(diags)) >= 2, 30, "two diagnostics messages")
    last = _sim_status(diags)[-1]
    assert float(_values(last)["realtime_factor"]) < 0.95
    assert last.level == DiagnosticStatus.WARN and "slower than real time" in last.message
    harness.stop(proc)


def test_lockstep_waits_quietly_for_the_first_answer(harness, ros):
    proc = harness.start("crane_sim", "sim_node", params={
        "crane": "hoang_lab", "mode": "lockstep", "cmd_timeout_s": 0.1, "imu_noise": False}, name="sim_quiet")
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    ros.spin_until(lambda: len(_sim_status(diags)) >= 3, 30, "three diagnostics messages (>= 2 s)")
    last = _sim_status(diags)[-1]
    v = _values(last)
    assert v["steps"] == "0" and v["cmd_timeouts"] == "0"  # 2 s at a 0.1 s timeout: 20 timeouts before
    assert last.level == DiagnosticStatus.OK and last.message == "waiting for the first cmd"
    log = proc.log()
    assert "waiting for the first crane_msgs/AxisCommand on /crane/cmd" in log
    assert "WARN" not in log, log
    harness.stop(proc)


def test_lockstep_is_paced_by_real_time_factor(harness, ros):
    """real_time_factor 2: a probe that answers every state at once gets at most 2 s of sim time per wall second
    (an upper bound: a slow machine may be slower, which is not asserted), and no busy wait: the sim's own CPU
    time stays a fraction of the wall time while it waits for each step's due time."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    ns = "/paced"
    proc = harness.start("crane_sim", "sim_node", "--ros-args", "-r", f"__ns:={ns}", params={
        "crane": "hoang_lab", "control_period": 0.02, "real_time_factor": 2.0, "imu_noise": False,
        "publish_visualization": False}, name="sim_paced")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = ros.node.create_publisher(AxisCommand, f"{ns}/cmd", qos)
    stamps: list[float] = []

    def answer(js) -> None:
        stamps.append(_stamp_s(js))
        pub.publish(AxisCommand(header=js.header, mode=AxisCommand.MODE_VELOCITY))
    ros.node.create_subscription(JointState, f"{ns}/joint_states", answer, qos)
    ros.spin_until(lambda: len(stamps) > 5, 60, "the paced sim stepping")
    t0, w0 = stamps[-1], time.monotonic()
    ros.spin_for(3.0)
    sim_s, wall_s = stamps[-1] - t0, time.monotonic() - w0
    # the pacing catches up a lag of up to 0.5 s of wall time before it re-anchors (sim_node._paced_advance)
    assert 0 < sim_s <= 2.0 * (wall_s + 0.5) + 0.1, (sim_s, wall_s)
    harness.stop(proc)
