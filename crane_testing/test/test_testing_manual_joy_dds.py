"""controller_node driven by Joy messages over DDS (a real-time sim, as with teleop_keyboard or joy_node): the
deadman held with a deflection enters MANUAL and moves the trolley; the Joy falling silent releases the stick
after joy_timeout_s (a WARN in the log) and the controller comes to rest and returns to IDLE by itself; a Joy
with too few axes for the mapping is an ERROR in /diagnostics naming the parameter, and the node lives on."""
import pytest

pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Joy  # noqa: E402

from crane_msgs.msg import ControllerStatus, CraneState  # noqa: E402

pytestmark = [pytest.mark.dds, pytest.mark.alone]  # nodes on the wall clock: with nothing beside them
QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_joy_drives_then_times_out(harness, ros):
    truth = ros.collect(CraneState, "/crane/state_truth", QOS)
    status = ros.collect(ControllerStatus, "/crane/controller/status", QOS)
    diags = ros.collect(DiagnosticArray, "/diagnostics", 50)
    pub = ros.node.create_publisher(Joy, "/crane/joy", 10)
    harness.start("crane_sim", "sim_node", params={"real_time_factor": 1.0, "crane": "hoang_lab"})
    ctl = harness.start("crane_controller", "controller_node",
                        params={"crane": "hoang_lab", "control_law": "feedforward", "sync_sway": False,
                                "joy_timeout_s": 0.5, "diagnostics_period_s": 0.2})
    ros.spin_until(lambda: status and status[-1].ready, 60, "controller ready")

    def send(axes, buttons, seconds=60.0, until=None):
        """Publish at 20 Hz for ``seconds`` of wall time, or until ``until()`` (a timeout then)."""
        for _ in range(int(seconds * 20)):
            pub.publish(Joy(axes=axes, buttons=buttons))
            ros.spin_for(0.05)
            if until is not None and until():
                return
        assert until is None, "timed out"

    send([0.0, 0.0], [0, 0, 0], 0.3)  # at rest, deadman not held: nothing happens
    assert status[-1].state == ControllerStatus.STATE_IDLE
    # deadman + 60 % trolley, until the trolley runs at over half of that (bounded by the truth, not the clock)
    send([0.6, 0.0], [1, 0, 0], until=lambda: truth and truth[-1].trolley_velocity > 0.16)
    assert status[-1].state == ControllerStatus.STATE_MANUAL and "manual operation (joy)" in status[-1].message
    t_silent = _t(truth[-1])
    # the Joy stops (the teleop died): released after joy_timeout_s, the shaped stop, then IDLE by itself
    ros.spin_until(lambda: status[-1].state == ControllerStatus.STATE_IDLE, 30, "IDLE after the joy timeout")
    ros.spin_for(0.5)
    assert abs(truth[-1].trolley_velocity) < 0.02
    assert truth[-1].trolley > 0.1
    idle_at = next(_t(s) for s in status if _t(s) > t_silent and s.state == ControllerStatus.STATE_IDLE)
    assert idle_at - t_silent > 0.5  # the timeout, then a shaped stop (ramp + one period): seconds of sim time
    ros.spin_until(lambda: "no Joy for" in ctl.log(), 10, "the joy-timeout WARN in the log")
    # a Joy that does not fit the mapping: released, and named in /diagnostics
    n = len(diags)
    send([0.6], [1, 0, 0], 1.0)

    def joy_error():
        for d in diags[n:]:
            for s in d.status:
                if s.name.endswith("controller_node") and s.level == DiagnosticStatus.ERROR and \
                        "joy_axes_bridge = 1, but the Joy has 1 axes" in s.message:
                    return True
        return False
    ros.spin_until(joy_error, 10, "the diagnostics ERROR naming joy_axes_bridge")
    assert status[-1].state == ControllerStatus.STATE_IDLE  # the garbled stick did not drive
    assert ctl.alive()
