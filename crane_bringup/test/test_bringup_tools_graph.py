"""The no-ROS-install command-line tools against real nodes (sim_node, planner_node, controller_node in
lockstep at the lab rig's 20 ms period): service_call (std_srvs Trigger, crane_msgs ResetSim), topic_list /
service_list / node_list, topic_hz (the lockstep's 50 Hz), param_get (the GetParameters service), and
execute_move's Ctrl-C: the goal is canceled, the controller stops, the result prints in strict JSON, exit 130."""
import json
import os
import signal
import time

import pytest

pytest.importorskip("rclpy")

pytestmark = pytest.mark.dds  # nodes on the wall clock, but every timing bound is one-sided (load only slows them)
DT = 0.02  # s


@pytest.fixture(scope="module")
def stack(harness, ros):
    harness.start("crane_sim", "sim_node", params={"crane": "hoang_lab", "control_period": DT, "seed": 3})
    harness.start("crane_planner", "planner_node", params={"crane": "hoang_lab"})
    harness.start("crane_controller", "controller_node",
                  params={"crane": "hoang_lab", "control_law": "feedforward", "control_period": DT,
                          "sync_sway": False})  # no estimator in this stack (its documented setting)
    ros.execute_move_client(harness)
    return harness


def _tool(harness, exe, *args, timeout_s=60):
    return _tools(harness, [(exe, *args)], timeout_s)[0]


def _tools(harness, calls, timeout_s=60):
    """Run the tools at once (each listens for discovery for seconds: one after the other they took ~13 s);
    [(exit code, log)] in the order of ``calls``."""
    procs = [harness.start("crane_bringup", exe, *args) for exe, *args in calls]
    return [(harness.wait_exit(p, timeout_s), p.log()) for p in procs]


def _strict_json(line: str):
    def no_constant(name):
        raise ValueError(f"non-strict JSON constant {name}")
    return json.loads(line, parse_constant=no_constant)


def test_graph_listings(stack):
    (rc, out), (rc_s, out_s), (rc_n, out_n) = _tools(stack, [("topic_list", "-t", "--wait-s", "3"),
                                                            ("service_list", "--json", "--wait-s", "3"),
                                                            ("node_list", "--wait-s", "3")])
    assert rc == 0, out
    assert "/crane/joint_states [sensor_msgs/msg/JointState]" in out and "/crane/cmd [crane_msgs/msg/AxisCommand]" in out
    assert rc_s == 0, out_s
    services = _strict_json(out_s.strip().splitlines()[-1])
    assert services["/crane/reset"] == ["crane_msgs/srv/ResetSim"] and "/crane/stop" in services, services
    assert rc_n == 0 and {"/crane/sim_node", "/crane/controller_node"} <= set(out_n.split()), out_n


def test_topic_hz_measures_the_control_period(stack):
    rc, out = _tool(stack, "topic_hz", "/crane/joint_states", "--duration-s", "3", "--json")
    assert rc == 0, out
    stats = _strict_json(out.strip().splitlines()[-1])
    # lockstep at 20 ms paced at real time: 50 Hz on average. The pacing keeps sim time on the wall clock and
    # catches up a lag of up to 0.5 s before it re-anchors (sim_node._paced_advance), so over this 3 s window
    # the rate is at most 50 * (3 + 0.5) / 3 = 58.3 Hz (CI measured 55.3 Hz once after a stall); a loaded
    # machine runs it slower
    assert 10.0 < stats["rate_hz"] < 50.0 * (3.0 + 0.5) / 3.0 + 0.5 and stats["window"] > 20
    rc, out = _tool(stack, "topic_hz", "/crane/nothing", "--timeout-s", "1")
    assert rc == 1 and "does not exist" in out


def test_param_get_through_get_parameters(stack):
    got = _tools(stack, [("param_get", "/crane/sim_node", "control_period"),
                         ("param_get", "/crane/controller_node", "control_law", "control_period", "--json"),
                         ("param_get", "/crane/sim_node", "no_such_param"),
                         ("param_get", "/crane/nobody", "x", "--timeout-s", "3")])
    (rc, out), (rc_j, out_j), (rc_p, out_p), (rc_n, out_n) = got
    assert rc == 0 and "Double value is: 0.02" in out, out
    assert rc_j == 0 and _strict_json(out_j.strip().splitlines()[-1]) == {"control_law": "feedforward",
                                                                          "control_period": DT}, out_j
    assert rc_p == 1 and "has no parameter no_such_param" in out_p, out_p
    # the error names the node and the nodes discovery found in that time (which ones depends on discovery)
    assert rc_n == 1 and "node /crane/nobody not found" in out_n and "(nodes: /crane/" in out_n, out_n


def test_service_call_any_service_by_type(stack):
    rc, out = _tool(stack, "service_call", "/crane/reset", "crane_msgs/srv/ResetSim", "{to_rest: true}", "--json")
    assert rc == 0, out
    assert _strict_json(out.strip().splitlines()[-1])["success"] is True
    rc, out = _tool(stack, "service_call", "/crane/controller/acknowledge", "std_srvs/srv/Trigger")
    assert rc == 0 and "success:" in out and "message:" in out, out
    # (the request checks, exit 2 before any DDS traffic, are cases of crane_bringup.cli_fuzz)
    rc, out = _tool(stack, "service_call", "/crane/nothing", "std_srvs/srv/Trigger", "--timeout-s", "1")
    assert rc == 1 and "not available within 1.0 s" in out and "Traceback" not in out, out


def test_execute_move_ctrl_c_cancels_into_a_controlled_stop(stack):
    mover = stack.start("crane_controller", "execute_move", "--goal", "1.5", "--method", "trapezoid")
    deadline = time.monotonic() + 60
    while '"feedback"' not in mover.log():
        assert mover.alive() and time.monotonic() < deadline, mover.log()
        time.sleep(0.1)
    time.sleep(0.5)
    os.killpg(mover.pid, signal.SIGINT)
    assert stack.wait_exit(mover, 30) == 130, mover.log()
    log = mover.log()
    assert "Traceback" not in log and "canceling the goal" in log
    lines = [_strict_json(ln) for ln in log.splitlines() if ln.startswith("{")]
    feedback = [x["feedback"] for x in lines if "feedback" in x]
    assert any(f.get("controller", {}).get("state") == "TRACKING" for f in feedback)
    result = lines[-1]["result"]
    assert result["status"] == "CANCELED" and result["success"] is False
    assert result["controller"]["state"] in ("STOPPING", "IDLE")
    assert result["controller"]["cause"] in ("CANCELED", "NONE")
