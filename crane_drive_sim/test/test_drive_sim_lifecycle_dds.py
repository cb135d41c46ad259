"""drive_bridge's lifecycle over its change_state service (autostart off): unconfigured publishes nothing;
configure connects and reads (joint_states flow, commands refused while inactive); activate enables the drives;
deactivate ramps the trolley down at its max_acceleration and only then clears RUN."""
import socket
import time

import pytest

pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from lifecycle_msgs.msg import Transition  # noqa: E402
from lifecycle_msgs.srv import ChangeState, GetState  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from crane_msgs.msg import AxisCommand, CraneState  # noqa: E402

pytestmark = [pytest.mark.dds, pytest.mark.alone]  # nodes on the wall clock: with nothing beside them
CRANE = "industrial_overhead_5t"  # trolley max_acceleration 0.5 m/s²


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_lifecycle_transitions(harness, ros):
    port = free_port()
    harness.start("crane_drive_sim", "vfd_sim", params={"crane": CRANE, "port": port, "imu_noise": False})
    harness.start("crane_drive", "drive_bridge", params={"crane": CRANE, "port": port, "autostart": False})
    joints = ros.collect(JointState, "/crane/joint_states", 500)
    truth = ros.collect(CraneState, "/crane/state_truth", 2000)
    diags = ros.collect(DiagnosticArray, "/diagnostics", 200)
    get = ros.wait_for_service(GetState, "/crane/drive_bridge/get_state", timeout_s=60)
    change = ros.wait_for_service(ChangeState, "/crane/drive_bridge/change_state", timeout_s=10)
    pub = ros.node.create_publisher(AxisCommand, "/crane/cmd", 10)

    def transition(tid):
        return ros.call(change, ChangeState.Request(transition=Transition(id=tid))).success

    def drive(seconds, v, until=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not (until and until()):
            m = AxisCommand(mode=AxisCommand.MODE_VELOCITY, trolley=v)
            m.header.stamp = ros.node.get_clock().now().to_msg()
            pub.publish(m)
            ros.spin_for(0.02)

    assert ros.call(get, GetState.Request()).current_state.label == "unconfigured"
    ros.spin_until(lambda: truth, 60, "vfd_sim running")
    ros.spin_for(0.5)
    assert not joints  # nothing read, nothing published
    ok = False
    for _ in range(30):  # vfd_sim's server may still be starting
        ok = transition(Transition.TRANSITION_CONFIGURE)
        if ok:
            break
        ros.spin_for(0.5)
    assert ok and ros.call(get, GetState.Request()).current_state.label == "inactive"
    drive(1.0, 0.3)
    assert joints and abs(truth[-1].trolley_velocity) < 1e-3  # inactive: the drives are not enabled
    assert transition(Transition.TRANSITION_ACTIVATE)
    drive(10, 0.3, until=lambda: abs(truth[-1].trolley_velocity - 0.3) < 2e-3)
    assert truth[-1].trolley_velocity == pytest.approx(0.3, abs=2e-3)
    t_off = time.time()
    assert transition(Transition.TRANSITION_DEACTIVATE)
    ros.spin_until(lambda: _t(truth[-1]) > t_off + 1.5, 20, "1.5 s after deactivate")
    ramp = [m for m in truth if _t(m) > t_off]
    stopped = [m for m in ramp if abs(m.trolley_velocity) < 2e-3]
    assert stopped, "deactivate did not stop the trolley"
    # 0.3 m/s at 0.5 m/s² is 0.6 s (+ the 50 ms drive lag, a cycle, the cmd that was still fresh)
    assert 0.45 <= _t(stopped[0]) - t_off <= 0.6 + 0.35
    # and not by a trip: the bridge ramped the reference down, then cleared RUN
    def running(values):
        return values.get("trolley_running")

    ros.spin_for(1.2)
    vfd = [{kv.key: kv.value for kv in st.values} for a in diags for st in a.status
           if st.name == "crane_drive_sim: vfd_sim" and _t(a) > t_off + 1.0]
    assert vfd and running(vfd[-1]) == "False" and vfd[-1]["trolley_fault_code"] == "0"
    assert ros.call(get, GetState.Request()).current_state.label == "inactive"
