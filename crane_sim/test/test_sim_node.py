"""sim_node over DDS: lockstep advances exactly one control step per answering cmd, stamps match, bad commands
are rejected without stopping the node, invalid parameters stop it with a message naming them."""
import math

import pytest

pytest.importorskip("rclpy")
pytestmark = pytest.mark.dds

from crane_msgs.msg import AxisCommand, CraneState  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from crane_msgs.srv import ResetSim  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

PERIOD = 0.02


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


@pytest.fixture(scope="module")
def sim(harness, ros):
    proc = harness.start("crane_sim", "sim_node", params={
        "crane": "hoang_lab", "control_period": PERIOD, "imu_noise": False, "imu_rate": 100,  # an int: accepted
        "real_time_factor": 0.0,
        "imu_latency_samples": 0, "cmd_timeout_s": 30.0, "publish_visualization": True})
    topics = {"truth": ros.collect(CraneState, "/crane/state_truth"),
              "joints": ros.collect(JointState, "/crane/joint_states"),
              "imu": ros.collect(Imu, "/crane/hook/imu", 100),
              "clock": ros.collect(Clock, "/clock"),
              "markers": ros.collect(MarkerArray, "/crane/visualization")}
    pub = ros.node.create_publisher(AxisCommand, "/crane/cmd", 10)
    reset = ros.wait_for_service(ResetSim, "/crane/reset", timeout_s=30)
    ros.spin_until(lambda: ros.node.count_subscribers("/crane/cmd") > 0, 20, "sim_node subscribing to cmd")
    # the first state (t = 0) may have gone out before we subscribed: reset republishes it
    res = ros.call(reset, ResetSim.Request(to_rest=True))
    assert res.success, res.message
    ros.spin_until(lambda: topics["truth"], 20, "the t = 0 state")
    # one step holding still: had we matched before the node's own first publish, a second t = 0 state is on its
    # way; from one writer it comes before the t = 0.02 one, so once that is in, every test starts on one state
    hold = AxisCommand(mode=AxisCommand.MODE_ACCELERATION, trolley=0.0)
    hold.header.stamp = topics["truth"][-1].header.stamp
    pub.publish(hold)
    ros.spin_until(lambda: _ns(topics["truth"][-1].header.stamp) > 0, 20, "the first step")
    return proc, topics, pub, reset


def _answer(ros, pub, topics, mode, trolley, n):
    """Answer the newest state n times with the given command; returns the truth messages received."""
    for _ in range(n):
        last = topics["truth"][-1]
        cmd = AxisCommand(mode=mode, trolley=trolley)
        cmd.header.stamp = last.header.stamp
        count = len(topics["truth"])
        pub.publish(cmd)
        ros.spin_until(lambda: len(topics["truth"]) > count, 20, "the next state")
    return topics["truth"]


def test_lockstep_one_step_per_command(ros, sim):
    proc, topics, pub, _ = sim
    start = len(topics["truth"])
    t0 = _ns(topics["truth"][-1].header.stamp)
    _answer(ros, pub, topics, AxisCommand.MODE_ACCELERATION, 0.5, 25)
    new = topics["truth"][start:]
    assert len(new) == 25
    stamps = [_ns(m.header.stamp) for m in new]
    assert stamps == [t0 + (i + 1) * int(PERIOD * 1e9) for i in range(25)]  # exactly one step each
    ros.spin_for(0.3)
    assert len(topics["truth"]) == start + 25  # without a command, lockstep does not step
    # joint_states and /clock carry the same stamps; IMU samples (100 Hz, no latency) arrive up to t_k
    assert _ns(topics["joints"][-1].header.stamp) == stamps[-1]
    assert _ns(topics["clock"][-1].clock) == stamps[-1]
    imu_stamps = [_ns(m.header.stamp) for m in topics["imu"]]
    assert imu_stamps[-1] == stamps[-1]
    assert all(b - a == 10_000_000 for a, b in zip(imu_stamps[-40:], imu_stamps[-39:]))
    # physics: constant 0.5 m/s^2 for 0.5 s -> v = 0.25 m/s, x = 0.0625 m; sway negative (sign convention)
    last = topics["truth"][-1]
    assert last.trolley_velocity == pytest.approx(0.25, abs=1e-9)
    assert last.trolley == pytest.approx(0.0625, abs=1e-6)
    assert last.sway_x < -0.01
    js = topics["joints"][-1]
    assert js.name == ["trolley"] and js.position[0] == pytest.approx(0.0625, abs=1e-4)
    imu = topics["imu"][-1]
    assert imu.header.frame_id == "hook_imu" and imu.orientation_covariance[0] == -1.0
    # the markers show the same state: the rope runs from the trolley to the hook, 1.2 m long, behind it
    markers = {m.ns: m for m in topics["markers"][-1].markers}
    assert {"girder", "trolley", "rope", "hook", "load"} <= set(markers)
    shown = {_ns(m.header.stamp): m for m in topics["truth"]}[_ns(markers["rope"].header.stamp)]  # every 0.1 s
    top, hook = markers["rope"].points
    assert top.x == pytest.approx(shown.trolley, abs=1e-9) and shown.trolley > 0.05
    assert math.dist((top.x, top.y, top.z), (hook.x, hook.y, hook.z)) == pytest.approx(1.2, abs=1e-9)
    assert hook.x - top.x == pytest.approx(1.2 * math.sin(shown.sway_x), abs=1e-9) and hook.x < top.x
    assert 9.0 < imu.linear_acceleration.z < 10.5


def test_nan_and_unknown_mode_are_rejected_node_keeps_running(harness, ros, sim):
    proc, topics, pub, _ = sim
    count = len(topics["truth"])
    v_before = topics["truth"][-1].trolley_velocity
    for bad in (AxisCommand(mode=AxisCommand.MODE_VELOCITY, trolley=float("nan")),
                AxisCommand(mode=AxisCommand.MODE_FORCE, trolley=float("inf")),
                AxisCommand(mode=7, trolley=1.0)):
        bad.header.stamp = topics["truth"][-1].header.stamp
        pub.publish(bad)
    ros.spin_for(0.5)
    assert proc.alive(), proc.tail()
    assert len(topics["truth"]) == count  # a rejected command does not answer the state
    assert "cmd rejected" in proc.log()
    diag = ros.collect(DiagnosticArray, "/diagnostics")
    ros.spin_until(lambda: any(kv.key == "rejected_commands" and kv.value == "3"
                               for d in diag for st in d.status for kv in st.values), 5, "diagnostics with 3 rejects")
    assert diag[-1].status[0].level == DiagnosticStatus.WARN
    # the last valid command (acceleration 0.5) is still held
    _answer(ros, pub, topics, AxisCommand.MODE_VELOCITY, v_before, 1)  # velocity mode: hold speed
    assert topics["truth"][-1].trolley_velocity == pytest.approx(v_before, abs=0.02)


def test_reset_to_a_given_state(ros, sim):
    _, topics, pub, reset = sim
    req = ResetSim.Request(to_rest=False)
    req.state.trolley = 1.0
    req.state.sway_x = 0.05
    res = ros.call(reset, req)
    assert res.success, res.message
    ros.spin_until(lambda: topics["truth"][-1].header.stamp.sec == 0 and
                   abs(topics["truth"][-1].sway_x - 0.05) < 1e-9, 10, "the reset state")
    assert topics["truth"][-1].trolley == pytest.approx(1.0)
    bad = ResetSim.Request(to_rest=False)
    bad.state.rope_length = 99.0
    res = ros.call(reset, bad)
    assert not res.success and "rope_length" in res.message


def test_free_swing_through_dds_has_the_pendulum_period(ros, sim):
    """Released from 0.05 rad with the trolley held (velocity 0), the sway period is 2π sqrt(l/g) (l = 1.2 m)."""
    _, topics, pub, reset = sim
    req = ResetSim.Request(to_rest=False)
    req.state.sway_x = 0.05
    assert ros.call(reset, req).success
    ros.spin_until(lambda: topics["truth"][-1].header.stamp.sec == 0 and
                   abs(topics["truth"][-1].sway_x - 0.05) < 1e-9, 10, "the reset state")
    start = len(topics["truth"])
    _answer(ros, pub, topics, AxisCommand.MODE_ACCELERATION, 0.0, 150)
    sway = [m.sway_x for m in topics["truth"][start - 1:]]
    t = [_ns(m.header.stamp) * 1e-9 for m in topics["truth"][start - 1:]]
    ups = [t[i] - (t[i + 1] - t[i]) * sway[i] / (sway[i + 1] - sway[i])
           for i in range(len(sway) - 1) if sway[i] < 0 <= sway[i + 1]]
    assert len(ups) >= 1
    half = [t[i] - (t[i + 1] - t[i]) * sway[i] / (sway[i + 1] - sway[i])
            for i in range(len(sway) - 1) if (sway[i] > 0) != (sway[i + 1] > 0)]
    period = 2 * (half[1] - half[0])
    assert period == pytest.approx(2 * math.pi * math.sqrt(1.2 / 9.81), rel=0.003)


def _set(ros, name, value):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    client = ros.wait_for_service(SetParameters, "/crane/sim_node/set_parameters", timeout_s=20)
    return ros.call(client, SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()]))\
        .results[0]


def test_end_time_s_set_while_running_holds_the_loop_there_until_a_reset(ros, sim):
    """The run tools' end of window: set at run time, the sim steps up to the first t ≥ end_time_s and then
    holds — an answering cmd steps nothing — until a reset; bad values are refused with the reason."""
    _, topics, pub, reset = sim
    assert ros.call(reset, ResetSim.Request(to_rest=True)).success
    ros.spin_until(lambda: _ns(topics["truth"][-1].header.stamp) == 0, 10, "the reset state")
    for name, value, reason in (("end_time_s", -1.0, "end_time_s out of range Min: 0.0"),
                                ("end_time_s", "soon", "Wrong parameter type"),
                                ("crane", "yusop_lab", "read-only")):
        r = _set(ros, name, value)
        assert not r.successful and reason in r.reason, (name, r.reason)
    assert _set(ros, "end_time_s", 0.1).successful
    _answer(ros, pub, topics, AxisCommand.MODE_ACCELERATION, 0.5, 5)  # t = 0.02 .. 0.1
    assert _ns(topics["truth"][-1].header.stamp) == 100_000_000
    count = len(topics["truth"])
    cmd = AxisCommand(mode=AxisCommand.MODE_ACCELERATION, trolley=0.5)
    cmd.header.stamp = topics["truth"][-1].header.stamp
    pub.publish(cmd)
    ros.spin_for(0.5)
    assert len(topics["truth"]) == count  # answered, and held: t = 0.1 is the end
    diag = ros.collect(DiagnosticArray, "/diagnostics")
    ros.spin_until(lambda: any(st.message == "stopped (end_time_s 0.1 s reached)" for d in diag for st in d.status),
                   5, "diagnostics saying why the sim holds")
    assert _set(ros, "end_time_s", 0.0).successful
    assert ros.call(reset, ResetSim.Request(to_rest=True)).success  # a reset clears the hold
    ros.spin_until(lambda: _ns(topics["truth"][-1].header.stamp) == 0, 10, "the reset state")
    _answer(ros, pub, topics, AxisCommand.MODE_ACCELERATION, 0.0, 7)
    assert _ns(topics["truth"][-1].header.stamp) == 140_000_000


@pytest.mark.parametrize("params, expected", [
    ({"crane": "no_such_crane"}, "crane: unknown crane 'no_such_crane'"),
    ({"control_period": 0.0015}, "control_period: 0.0015 s must be a multiple of physics_dt"),
    ({"mode": "warp"}, "'mode': must be one of lockstep, realtime"),
    ({"model": "quantum"}, "'model': must be one of auto, planar"),
    ({"imu_dropout": [1.0, 2.0, 3.0]}, "imu_dropout: needs an even number"),
    ({"initial_sway_x": 2.0}, "'initial_sway_x': must be ≤ 1.5 rad"),
    ({"rope_length": 20.0}, "rope_length: 20.0 m is outside the crane's range"),
    ({"crane_name": "container_gantry_45t"}, "unknown parameter 'crane_name' (did you mean crane?)"),
    ({"imu_latency_samples": 0.5}, "imu_latency_samples: expected int, got float"),
])
def test_invalid_parameter_stops_with_message(harness, params, expected):
    proc = harness.start("crane_sim", "sim_node", params=params, name="bad_sim")
    assert harness.wait_exit(proc, timeout_s=30) == 2
    assert expected in proc.log(), proc.tail()


@pytest.mark.parametrize("args, expected", [
    (("--crane", "container_gantry_45t"), "unknown argument '--crane' (parameters are set as --ros-args -p crane:="),
    (("--ros-args", "--crane", "x"), "unknown ROS argument '--crane'"),
])
def test_unknown_flags_exit_2(harness, args, expected):
    proc = harness.start("crane_sim", "sim_node", *args, name="bad_flag")
    assert harness.wait_exit(proc, timeout_s=30) == 2
    assert expected in proc.log(), proc.tail()


def test_help_prints_the_parameter_table_and_exits_0(harness):
    from crane_sim.params import PARAMS

    proc = harness.start("crane_sim", "sim_node", "--help", name="help")
    assert harness.wait_exit(proc, timeout_s=30) == 0
    log = proc.log()
    assert "sim_node" in log and "starting" not in log.lower()
    lines = {ln.split()[0] for ln in log.splitlines() if ln.startswith("  ") and ln.split()}
    assert set(PARAMS.names) <= lines, sorted(set(PARAMS.names) - lines)
