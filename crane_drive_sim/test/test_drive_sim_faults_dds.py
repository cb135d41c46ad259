"""drive_bridge and vfd_sim as processes over DDS + Modbus TCP on 127.0.0.1: the bridge drives the simulated
crane from `cmd`; bad commands are refused and counted; vfd_sim killed mid-move gives ERROR diagnostics within
3 bridge cycles, joint_states stop, and the bridge reconnects when it is back; the bridge killed mid-move makes
the drives ramp to zero by their comm-loss action (0.2 s + ramp) and trip, and drive/reset_fault clears it."""
import math
import os
import signal
import socket
import time

import pytest

pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from crane_msgs.msg import AxisCommand, CraneState  # noqa: E402

pytestmark = [pytest.mark.dds, pytest.mark.alone]  # nodes on the wall clock: with nothing beside them
CRANE = "industrial_overhead_5t"  # trolley: rated 0.5 m/s, 0.5 m/s²
CYCLE = 0.04
BRIDGE = "crane_drive: drive_bridge"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def bridge_status(diags, since=0.0):
    """(stamp, level, message, values) of the bridge's diagnostics stamped after ``since``."""
    out = []
    for arr in diags:
        for st in arr.status:
            if st.name == BRIDGE and _t(arr) >= since:
                out.append((_t(arr), st.level[0] if isinstance(st.level, bytes) else st.level, st.message,
                            {kv.key: kv.value for kv in st.values}))
    return out


def test_bridge_and_vfd_sim_faults(harness, ros):
    port = free_port()
    vfd_params = {"crane": CRANE, "port": port, "imu_noise": False}
    # modbus_timeout_s 0.5 s, not the default 0.1 s: no fault here is a slow answer, and on a quiet machine (0 %
    # host steal) one answer of the Python PLC came later than 0.1 s twice in 150 ms (link down, the reset refused)
    bridge_params = {"crane": CRANE, "port": port, "modbus_timeout_s": 0.5}
    vfd = harness.start("crane_drive_sim", "vfd_sim", params=vfd_params)
    bridge = harness.start("crane_drive", "drive_bridge", params=bridge_params)
    diags = ros.collect(DiagnosticArray, "/diagnostics", 200)
    joints = ros.collect(JointState, "/crane/joint_states", 1000)
    imus = ros.collect(Imu, "/crane/hook/imu", 2000)
    truth = ros.collect(CraneState, "/crane/state_truth", 1000)
    pub = ros.node.create_publisher(AxisCommand, "/crane/cmd", 10)

    def send(trolley, mode=AxisCommand.MODE_VELOCITY):
        m = AxisCommand(mode=mode, trolley=trolley)
        m.header.stamp = ros.node.get_clock().now().to_msg()
        pub.publish(m)

    def drive(seconds, trolley, until=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not (until and until()):
            send(trolley)
            ros.spin_for(0.02)

    def active(since=0.0):
        return any(v["state"] == "active" and v["link"] == "up" for _, _, _, v in bridge_status(diags, since))

    ros.spin_until(active, 60, "the bridge active (configured and enabled)")
    # --- the bridge drives the crane; bad commands are refused and counted ---------------------------------
    drive(10, 0.2, until=lambda: truth and abs(truth[-1].trolley_velocity - 0.2) < 2e-3 and len(joints) > 20)
    drive(0.5, 0.2)
    assert truth[-1].trolley_velocity == pytest.approx(0.2, abs=2e-3)
    assert joints[-1].name == ["trolley", "bridge"] and joints[-1].velocity[0] == pytest.approx(0.2, abs=2e-3)
    assert abs(joints[-1].position[0] - truth[-1].trolley) < 0.03  # 0.2 m/s x up to ~0.1 s between the two
    assert imus and imus[-1].header.frame_id == "hook_imu" and imus[-1].orientation_covariance[0] == -1.0
    assert imus[-1].linear_acceleration_covariance[0] > 0
    t_bad = time.time()
    counted = lambda: any(int(v["refused_nonfinite"]) >= 1 and int(v["refused_mode"]) >= 1  # noqa: E731
                          and int(v["clamped"]) >= 1 for _, _, _, v in bridge_status(diags, t_bad))
    deadline = time.monotonic() + 10.0
    while not counted() and time.monotonic() < deadline:
        # sent again until counted: one that reaches the bridge over cmd_timeout_s (0.3 s) after its stamp is
        # dropped as stale, not clamped (a local run timed out so once)
        send(math.nan)
        send(0.1, mode=AxisCommand.MODE_FORCE)
        send(5.0)  # above rated 0.5 m/s: clamped
        ros.spin_for(1.2)  # the diagnostics come once a second
    assert counted(), "the refused and clamped commands were not counted in /diagnostics within 10 s"

    # --- vfd_sim killed mid-move: ERROR within 3 cycles, joint_states stop ---------------------------------
    drive(0.3, 0.2)
    t_kill = time.time()
    os.killpg(vfd.pid, signal.SIGKILL)
    harness.stop(vfd)
    drive(2.0, 0.2, until=lambda: any(lvl == 2 for _, lvl, _, _ in bridge_status(diags, t_kill)))
    errors = [(t, msg) for t, lvl, msg, _ in bridge_status(diags, t_kill) if lvl == 2]
    assert errors and errors[0][1].startswith("link down:")
    assert errors[0][0] - t_kill <= 3 * CYCLE + 0.02, f"ERROR {errors[0][0] - t_kill:.3f} s after the kill"
    n = len(joints)
    drive(1.0, 0.2)
    assert len(joints) == n, "joint_states went on without a PLC"
    assert max(_t(j) for j in joints) <= errors[0][0]

    # --- vfd_sim back: the bridge reconnects (back-off <= 2 s) and runs again -----------------------------
    t_back = time.time()
    vfd = harness.start("crane_drive_sim", "vfd_sim", params=vfd_params)
    drive(60, 0.0, until=lambda: active(t_back) and len(joints) > n)
    assert active(t_back) and len(joints) > n
    back = [v for _, _, _, v in bridge_status(diags, t_back)][-1]
    assert int(back["reconnects"]) >= 1

    # --- the bridge killed mid-move: the drive's comm-loss action ramps to zero and trips ------------------
    drive(10, 0.3, until=lambda: truth and abs(truth[-1].trolley_velocity - 0.3) < 2e-3)
    t_dead = time.time()
    os.killpg(bridge.pid, signal.SIGKILL)
    harness.stop(bridge)
    ros.spin_until(lambda: truth and _t(truth[-1]) > t_dead + 1.5, 20, "1.5 s of plant after the bridge died")
    still = [m for m in truth if _t(m) > t_dead and abs(m.trolley_velocity) < 1e-3]
    assert still, "the trolley did not stop"
    assert _t(still[0]) - t_dead <= 0.2 + 0.3 / 0.5 + 0.15  # comm-loss timeout + ramp at 0.5 m/s² (+ lag)

    # --- a new bridge finds the drives tripped; drive/reset_fault clears the trip --------------------------
    t_new = time.time()
    harness.start("crane_drive", "drive_bridge", params=bridge_params)
    ros.spin_until(lambda: any("tripped: fault 1 comm loss" in msg for _, _, msg, _ in bridge_status(diags, t_new)),
                   60, "the new bridge reporting the comm-loss trip")
    client = ros.wait_for_service(Trigger, "/crane/drive/reset_fault", timeout_s=30)
    res = ros.call(client, Trigger.Request())
    assert res.success and "trolley (tripped: fault 1 comm loss)" in res.message
    t_reset = time.time()
    ros.spin_until(lambda: active(t_reset), 20, "active again after the reset")
    drive(3.0, 0.1, until=lambda: truth and abs(truth[-1].trolley_velocity - 0.1) < 2e-3)
    assert truth[-1].trolley_velocity == pytest.approx(0.1, abs=2e-3)
