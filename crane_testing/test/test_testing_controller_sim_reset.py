"""A sim reset in the middle of a lockstep run (sim_node, estimator_node, controller_node over DDS): time goes
back to 0; the estimator and the controller notice it and restart, so the loop steps on at once — no cmd
timeout in the sim (before, every state until the old time was ignored and the plant crept on 1 s per step),
valid estimates on the new timeline, and the controller idle and healthy."""
import pytest

pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from crane_msgs.msg import ControllerStatus, CraneState, SwayEstimate  # noqa: E402
from crane_msgs.srv import ResetSim  # noqa: E402

pytestmark = pytest.mark.dds


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_a_sim_reset_restarts_estimator_and_controller_and_the_loop_steps_on(harness, ros):
    harness.start("crane_sim", "sim_node", params={"real_time_factor": 0.0, "crane": "hoang_lab", "control_period": 0.02,
                                                   "cmd_timeout_s": 10.0})
    # (10 s, not the default 1 s: a node starved of CPU beside other tests is waited for, while the bug this
    # test guards — one step per timeout after a reset — would still miss the 60 s wait below by far)
    est_proc = harness.start("crane_estimator", "estimator_node", params={"crane": "hoang_lab"})
    ros.spin_until(lambda: ros.node.count_publishers("/crane/sway") > 0, 60, "the estimator")
    harness.start("crane_controller", "controller_node", params={"crane": "hoang_lab", "control_period": 0.02})
    truth = ros.collect(CraneState, "/crane/state_truth", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    sway = ros.collect(SwayEstimate, "/crane/sway", 1000)
    status = ros.collect(ControllerStatus, "/crane/controller/status", 1000)
    diags: dict[str, dict[str, str]] = {}

    def on_diag(msg) -> None:
        for st in msg.status:
            diags[st.name] = {kv.key: kv.value for kv in st.values}
    ros.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 50)
    ros.spin_until(lambda: truth and _t(truth[-1]) > 1.5, 90, "the loop at t > 1.5 s")
    # the loop can pass 1.5 s within 0.3 s of the controller's start, before this process has matched the
    # controller's status writer (a stop-24 CI run: no status at all by the end); wait for that match here
    ros.spin_until(lambda: bool(status), 30, "a ControllerStatus from the controller")
    ros.spin_until(lambda: any(k.startswith("crane_sim") for k in diags), 10, "the sim's diagnostics")
    timeouts_before = int(next(v for k, v in diags.items() if k.startswith("crane_sim"))["cmd_timeouts"])
    reset = ros.wait_for_service(ResetSim, "/crane/reset", timeout_s=30)
    # counted before the call: while it waits for the response this process may already take in the new
    # timeline's first second (the loop runs ~10-20x real time), and counting after would skip those
    n_before, n_sway, n_status = len(truth), len(sway), len(status)
    res = ros.call(reset, ResetSim.Request(to_rest=True), timeout_s=30)
    assert res.success, res.message

    def restarted() -> list[float]:  # the states of the new timeline (from about 0: states of the old one that
        after = [_t(m) for m in truth[n_before:]]  # were still on their way when the reset returned come first)
        first = next((i for i, t in enumerate(after) if t < 0.1), None)
        return [] if first is None else after[first:]
    ros.spin_until(lambda: restarted() and 1.3 < restarted()[-1] < 2.0, 60,
                   "the loop past t = 1.3 s again after the reset")
    new = restarted()
    assert min(new) < 0.1  # the new timeline, from (about) 0
    steps = [b - a for a, b in zip(new, new[1:]) if a >= 0.0]
    assert max(steps) == pytest.approx(0.02, abs=1e-6)  # every step answered: no state skipped or repeated
    ros.spin_for(1.5)  # a diagnostics period
    sim = next(v for k, v in diags.items() if k.startswith("crane_sim"))
    est = next(v for k, v in diags.items() if k.startswith("crane_estimator"))
    ctl = next((v for k, v in diags.items() if k.startswith("crane_controller")), None)
    # every new state answered within cmd_timeout_s
    assert int(sim["cmd_timeouts"]) == timeouts_before, (sim, est, ctl)
    assert timeouts_before == 0  # nor did the start-up time out: the sim waits quietly for its first answer
    assert int(est["restarts"]) >= 1, (est, est_proc.tail())
    fresh = [s for s in sway[n_sway:] if _t(s) < 1.3]  # estimates on the new timeline
    assert len(fresh) > 50  # one per 20 ms step
    assert all(s.valid for s in fresh if _t(s) > 1.05)  # valid again after converge_time_s (1 s) of good data
    ros.spin_until(lambda: len(status) > n_status, 30, "a ControllerStatus after the reset")
    st = status[-1]
    assert st.state == ControllerStatus.STATE_IDLE and st.watchdog_ok, (st.state, st.message)
    assert all(p.alive() for p in harness.procs)
