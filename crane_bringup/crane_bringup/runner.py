"""One run through the real nodes: sim_node, planner_node, estimator_node and controller_node as their own
processes (``./crane run``, exactly what ``ros2 run`` starts) on one ROS_DOMAIN_ID, ``plan_move``, the
``record`` process, ``execute_move``, and a clean stop by PID. Used by ``run_scenario`` (one call per run,
possibly in parallel worker processes, each on its own domain). A ``plant: modbus`` run starts vfd_sim and
drive_bridge (on a free 127.0.0.1 port) in place of sim_node, and estimator and controller in realtime mode
(:func:`crane_bringup.stack.plant_processes`). A run with ``operator`` rows (a scripted operator session) sends
no goal: :func:`crane_bringup.operator_run.execute`."""
from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sys
import threading
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

from crane_testing.harness import Harness
from .scenario import RunSpec
from . import stack


class GoalRefused(RuntimeError):
    """The planner refused the move or the controller rejected the goal: nothing moved."""


class NodeFailure(RuntimeError):
    """A node died or did not become ready: names it and carries its log tail."""

    def __init__(self, node: str, why: str, tail: str = ""):
        super().__init__(f"{node}: {why}")
        self.node, self.why, self.tail = node, why, tail


@dataclass
class RunResult:
    """One run's record. ``ok``: the run machinery finished (no node failed); whether the run passes is
    :func:`crane_bringup.run_scenario.judge`'s verdict on ``action`` and ``truth``."""

    name: str
    ok: bool
    bag: str
    message: str = ""
    wall_s: float = 0.0
    sim_s: float = 0.0
    loop_wall_s: float = 0.0  # wall time from goal acceptance to the end of the residual window
    failed_node: str = ""
    log_tail: str = ""
    action: dict = field(default_factory=dict)  # status (completed/refused/aborted), the controller's result
    plan: dict = field(default_factory=dict)
    truth: dict = field(default_factory=dict)  # the bag's ground truth at the end (run_metrics.truth_outcome)
    expect: str = "report"

    def as_dict(self) -> dict:
        return asdict(self)


def _check(harness: Harness) -> None:
    if _INTERRUPTED.is_set():
        raise RunInterrupted("interrupted (SIGINT)")
    for p in harness.procs:
        if not p.alive() and not p.stopped_by_us:
            raise NodeFailure(p.name, f"exited with code {p.popen.returncode}", p.tail(30))


def recording(ros, topics) -> bool:
    """The recorder has subscribed to every one of ``topics``."""
    return all(any(i.node_name == "recorder" for i in ros.node.get_subscriptions_info_by_topic(t)) for t in topics)


def wait_recorder(ros, harness, spec: RunSpec, startup_timeout_s: float):
    """Wait until the recorder (started with the plant, see :func:`run_one`) reads the plant's and the
    estimator's topics. It joins before anything steps (the sim holds t = 0 until the controller answers), so
    the bag has every IMU sample and state from the start: replaying it re-estimates the run exactly."""
    first = ["/crane/state_truth", "/crane/joint_states", "/crane/hook/imu"] + \
        (["/crane/sway"] if spec.estimator != "none" else [])
    _wait(ros, harness, lambda: recording(ros, first), startup_timeout_s, "its subscriptions", "record")
    return next(p for p in harness.procs if p.name == "record")


#: s between the runner's looks at a move in progress (:func:`_look`): a lockstep loop steps ~400 times per
#: second of wall time, and a runner that took every state and status as it came spent about as much CPU as a node
LOOK_PERIOD_S = 0.05


def _look(ros, taken: list[int]) -> None:
    """Sleep :data:`LOOK_PERIOD_S`, then take what came meanwhile. ``taken`` counts the callbacks of the runner's
    subscriptions: spinning stops once two spins in a row took nothing of theirs (rclpy's SingleThreadedExecutor
    takes a queued message at every other ``spin_once(0)``, the one between ends its last wait: stopping at the
    first empty spin took one message per look, 20 per second, and a 500-deep status history fell behind the
    loop by 25 s). The subscriptions that only need the newest message (joint_states, the status after the move's
    start) keep one, so a look takes a few messages."""
    time.sleep(LOOK_PERIOD_S)
    empty = 0
    for _ in range(100_000):
        before = taken[0]
        ros.executor.spin_once(timeout_sec=0.0)
        empty = empty + 1 if taken[0] == before else 0
        if empty == 2:
            return


def _wait(ros, harness: Harness, pred, timeout_s: float, what: str, node: str,
          taken: list[int] | None = None) -> None:
    """Spin until ``pred()``; with ``taken`` (see :func:`_look`) by looks, not at every message."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        _check(harness)
        if pred():
            return
        if taken is None:
            ros.executor.spin_once(timeout_sec=0.05)
        else:
            _look(ros, taken)
    if pred():
        return
    raise _timed_out(harness, node, f"timed out after {timeout_s:.0f} s waiting for {what}")


def _timed_out(harness: Harness, node: str, why: str) -> NodeFailure:
    """The failure of a wait on ``node``, with its log tail."""
    proc = next((p for p in harness.procs if p.name == node), None)
    return NodeFailure(node, why, proc.tail(30) if proc else "")


#: s without a service's answer before the request is sent again: Fast DDS drops a response whose reader the
#: server has not matched yet ("failed to send response (timeout): client will not receive response", seen once
#: in a clean-clone CI run: planner_node answered a plan_move that never arrived), and service_is_ready only says
#: the request path is matched. A plan takes well under this; a repeated request is planned again (idempotent)
SERVICE_RETRY_S = 15.0


def _call(ros, harness: Harness, client, req, timeout_s: float, what: str, node: str):
    """The answer of ``client`` to ``req`` within ``timeout_s``, asking again every :data:`SERVICE_RETRY_S`
    without one (the first of the calls' answers is taken; ``crane_description.ros_common.call_with_retry``)."""
    from crane_description.ros_common import call_with_retry

    def say_again() -> None:
        print(f"run_scenario: no answer from {node} within {SERVICE_RETRY_S:g} s ({what}): asking again",
              file=sys.stderr, flush=True)
    answer, sent = call_with_retry(client, req, timeout_s, SERVICE_RETRY_S,
                                   lambda: ros.executor.spin_once(timeout_sec=0.05),
                                   each_look=lambda: _check(harness), on_retry=say_again)
    if answer is not None:
        return answer
    raise _timed_out(harness, node, f"timed out after {timeout_s:.0f} s waiting for {what} ({sent} requests sent)")


def _set_parameter(ros, harness: Harness, node_name: str, name: str, value, timeout_s: float, node: str) -> None:
    """Set one parameter of a running node through its ``set_parameters`` service (``node_name``: its full
    name); a refusal is the node's failure, with its reason."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    client = ros.node.create_client(SetParameters, f"{node_name}/set_parameters")
    _wait(ros, harness, client.service_is_ready, timeout_s, "its set_parameters service", node)
    req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    result = _call(ros, harness, client, req, timeout_s, f"{name} to be accepted", node)
    ros.node.destroy_client(client)
    if not result.results[0].successful:
        raise NodeFailure(node, f"refused {name}: {result.results[0].reason}")


def _set_run_info(ros, harness: Harness, info: dict, timeout_s: float) -> None:
    """Give the recorder the run information once the plan is known (its ``run_info`` parameter)."""
    _set_parameter(ros, harness, "/recorder", "run_info", json.dumps(info), timeout_s, "record")


#: s: the sim holds at its first step with t ≥ end_time_s − 1 ns, stamped to the ns; a wait for that step's state
#: allows this much
END_TOLERANCE_S = 1e-6


def set_sim_end(ros, harness: Harness, spec: RunSpec, t_end: float, timeout_s: float) -> None:
    """End the lockstep sim's stepping at sim time ``t_end`` (its ``end_time_s``): the loop then holds there, so a
    runner that looks late (a loaded machine) costs no further steps and the bag ends at the window's end. Once
    under load, runners that took their messages late let the loops run 5-15 times the steps they needed. A
    plant on the wall clock (vfd_sim behind drive_bridge) has no such parameter: nothing is set."""
    if not stack.realtime(spec):
        _set_parameter(ros, harness, "/crane/sim_node", "end_time_s", float(t_end), timeout_s, "sim_node")


#: how the controller's result messages begin (crane_controller.move.MoveMonitor and controller_node)
_COMPLETED = ("at the goal", "final position error", "goal response lost; controller idle")
_REFUSED = ("invalid goal", "rejected")


def retryable(message: str) -> bool:
    """A refusal that goes away by itself (the controller has no joint_states or no valid estimate *yet*)."""
    return message.startswith("rejected") and " yet" in message


def action_status(success: bool, message: str) -> str:
    """``completed`` (the move ran to its end: the truth decides whether it reached), ``refused`` (the goal was
    invalid or rejected: nothing moved) or ``aborted`` (stopped early: fault, timeout, cancel, preemption, anything
    unknown)."""
    if success or message.startswith(_COMPLETED):
        return "completed"
    if message.startswith(_REFUSED):
        return "refused"
    return "aborted"


def truth_of(bag: str) -> dict:
    """The ground truth's outcome of a run bag (:func:`crane_bringup.run_metrics.truth_outcome`), or
    ``{"error": why}`` when the bag has none (missing, empty, no state_truth)."""
    try:
        from .operator_metrics import is_operator_run, run_outcome
        from .run_metrics import truth_outcome
        from .runs import load_run

        run = load_run(bag)
        return run_outcome(run) if is_operator_run(run.info) else truth_outcome(run)
    except Exception as exc:  # noqa: BLE001 - a missing truth is reported, never a crash
        return {"error": f"{type(exc).__name__}: {exc}"}


def _stamp_s(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class RunInterrupted(BaseException):
    """Ctrl-C (SIGINT) during :func:`run_one`. Raised from the runner's own wait loops (:func:`_check`), never
    inside an rclpy callback, where pybind11 turns a KeyboardInterrupt into a TypeError (a Ctrl-C once showed as
    "FAILED: TypeError: Unable to convert function return value"); not an Exception, so no handler of a run's
    failures takes it for one."""


_INTERRUPTED = threading.Event()


@contextlib.contextmanager
def _sigint_sets_a_flag():
    """Inside, SIGINT only sets :data:`_INTERRUPTED` (main thread only: Python delivers signals there alone); a
    second Ctrl-C while the nodes are being stopped cannot cut that short and leave them running."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _INTERRUPTED.clear()
    previous = signal.signal(signal.SIGINT, lambda signum, frame: _INTERRUPTED.set())
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_one(spec: RunSpec, bag_dir: str, domain: int, log_dir: str, startup_timeout_s: float = 90.0,
            kill_after_s: float | None = None, kill_node: str = "") -> dict:
    """Run ``spec``; returns :meth:`RunResult.as_dict` (a failure is in the result, not raised; Ctrl-C raises
    :class:`RunInterrupted` once the run's nodes are stopped and its bag closed). ``kill_after_s``/``kill_node``:
    a fault injection for tests (SIGKILL that node this long after the move started)."""
    with _sigint_sets_a_flag():
        out = _run_one(spec, bag_dir, domain, log_dir, startup_timeout_s, kill_after_s, kill_node)
    if _INTERRUPTED.is_set():
        raise RunInterrupted(f"interrupted (SIGINT) during run {spec.name}")
    return out


def _run_one(spec: RunSpec, bag_dir: str, domain: int, log_dir: str, startup_timeout_s: float,
             kill_after_s: float | None, kill_node: str) -> dict:
    t_start = time.monotonic()
    res = RunResult(spec.name, False, bag_dir, expect=spec.expect)
    harness = Harness(domain_id=domain, log_dir=Path(log_dir))
    ros = None
    recorder = None
    try:
        from crane_testing.harness import RosProbe

        port = 0
        if spec.plant == "modbus":
            from crane_drive_sim.stack import free_port

            port = free_port()
        for package, executable, params, name in stack.plant_processes(spec, port):
            harness.start(package, executable, params=params, name=name)
        harness.start("crane_planner", "planner_node", params=stack.planner_params(spec), name="planner_node")
        if spec.estimator != "none":
            harness.start("crane_estimator", "estimator_node", params=stack.estimator_params(spec),
                          name="estimator_node")
        # the recorder starts with them (its start-up overlaps theirs); nothing steps before the controller
        session = None
        if spec.operator:
            from .operator_run import prepare

            session = prepare(spec, res.bag)
        harness.start("crane_bringup", "record", name="record",
                      params=session.recorder if session else stack.recorder_params(spec, res.bag))
        ros = RosProbe(domain, name="run_scenario", executor=os.environ.get("CRANE_RUNNER_EXECUTOR", "single"))
        if session is not None:
            from .operator_run import execute

            execute(spec, harness, ros, res, startup_timeout_s, session)
        else:
            _execute(spec, harness, ros, res, startup_timeout_s, kill_after_s, kill_node)
        recorder = next((p for p in harness.procs if p.name == "record"), None)
    except GoalRefused as exc:
        res.ok, res.message = True, str(exc)
        res.action = {"status": "refused", "success": False, "message": str(exc)}
        recorder = next((p for p in harness.procs if p.name == "record"), None)
    except NodeFailure as exc:
        res.ok, res.message, res.failed_node, res.log_tail = False, str(exc), exc.node, exc.tail
        recorder = next((p for p in harness.procs if p.name == "record"), None)
    except Exception as exc:  # noqa: BLE001 - report, never leave processes behind
        res.ok, res.message = False, f"{type(exc).__name__}: {exc}"
        res.log_tail = traceback.format_exc(limit=5)
        recorder = next((p for p in harness.procs if p.name == "record"), None)
    finally:
        # the controller first (a lockstep sim then waits: nothing more happens; a plant on the wall clock - vfd_sim
        # and drive_bridge - stops with it, or its samples would keep the recorder's drain busy for its whole
        # limit), then the recorder while the estimator is still alive (it drains what its readers still hold: a
        # starved recorder's sway reader was once 92 steps behind its joint_states reader when the estimator was
        # stopped beside it), then the rest at once
        first = {"controller_node"} | (set(stack.MODBUS_PLANT) if stack.realtime(spec) else set())
        harness.stop_together([p for p in harness.procs if p.name in first], timeout_s=10.0)
        harness.stop_together([p for p in harness.procs if p.name == "record"], timeout_s=10.0)
        harness.stop_together([p for p in harness.procs if p.alive()], timeout_s=10.0)
        if ros is not None:
            try:
                ros.close()
            except Exception:  # noqa: BLE001
                pass
        if recorder is not None and recorder.popen.returncode not in (0, None) and res.ok:
            res.ok, res.message = False, f"record exited with {recorder.popen.returncode}"
            res.failed_node, res.log_tail = "record", recorder.tail(30)
    if Path(bag_dir).exists():
        res.truth = truth_of(bag_dir)
    else:
        res.truth = {"error": "no bag was written"}
    res.wall_s = time.monotonic() - t_start
    return res.as_dict()


def newest_joint_states(ros, taken: list[int]) -> list:
    """Subscribe to the newest ``joint_states`` only (its stamp is the run's sim time; one kept, so a look takes
    one) and return the list that holds it; each message counts in ``taken`` (:func:`_look`)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    newest = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    joints: list = []  # [the newest JointState]

    def on_joints(msg) -> None:
        joints[:] = [msg]
        taken[0] += 1
    ros.node.create_subscription(JointState, "/crane/joint_states", on_joints, newest)
    return joints


def _execute(spec: RunSpec, harness: Harness, ros, res: RunResult, startup_timeout_s: float,
             kill_after_s: float | None, kill_node: str) -> None:
    from rclpy.action import ActionClient

    from crane_msgs.action import ExecuteMove
    from crane_msgs.msg import ControllerStatus, SwayEstimate
    from crane_msgs.srv import PlanMove

    plant = "drive_bridge" if spec.plant == "modbus" else "sim_node"  # the node that publishes joint_states
    taken = [0]  # callbacks of these subscriptions (_look)
    joints = newest_joint_states(ros, taken)
    first_tracking: list[float] = []  # sim time of the controller's first TRACKING step (the plan's t = 0)
    last_status: list = []  # the newest ControllerStatus

    def on_status(msg) -> None:
        if not first_tracking and msg.state == ControllerStatus.STATE_TRACKING:
            first_tracking.append(_stamp_s(msg))
        last_status[:] = [msg]
        taken[0] += 1
    # every status until the first TRACKING one (its stamp is the plan's t = 0), then only the newest (below)
    status_sub = ros.node.create_subscription(ControllerStatus, "/crane/controller/status", on_status, 50)
    estimate_valid: list[bool] = []

    def on_sway(msg) -> None:
        if msg.valid and not estimate_valid:
            estimate_valid.append(True)
    sway_sub = ros.node.create_subscription(SwayEstimate, "/crane/sway", on_sway, 50)
    plan_client = ros.node.create_client(PlanMove, "/crane/plan_move")
    action = ActionClient(ros.node, ExecuteMove, "/crane/execute_move")
    _wait(ros, harness, lambda: bool(joints), startup_timeout_s, "joint_states", plant)
    if spec.estimator != "none":
        _wait(ros, harness, lambda: ros.node.count_publishers("/crane/sway") > 0, startup_timeout_s,
              "its sway publisher", "estimator_node")
    rec = wait_recorder(ros, harness, spec, startup_timeout_s)
    # plan while the sim still holds t = 0 (nothing steps before the controller answers): the plan starts at
    # the resting state, and the move starts a short, load-independent time after t = 0 (the controller's
    # start-up), so disturbances given in sim time (a gust "during the move") meet the move where intended
    _wait(ros, harness, plan_client.service_is_ready, startup_timeout_s, "the plan_move service", "planner_node")
    start = float(joints[-1].position[list(joints[-1].name).index("trolley")])
    m = spec.move
    goal = m.goal if m.goal is not None else start + m.distance
    design, _ = stack.rope_length(spec)
    req = PlanMove.Request(method=spec.method, goal_trolley=goal, use_start=True, start_trolley=start,
                           rope_length=design, sample_period=spec.control_period,
                           max_velocity=m.max_velocity, max_acceleration=m.max_acceleration)
    if m.bridge_distance is not None:
        bstart = float(joints[-1].position[list(joints[-1].name).index("bridge")])
        req.move_bridge, req.goal_bridge, req.start_bridge = True, bstart + m.bridge_distance, bstart
    if m.hoist_to is not None:
        req.hoist, req.goal_rope_length = True, m.hoist_to
    for k, v in spec.options.items():
        setattr(req, k, v)
    plan = _call(ros, harness, plan_client, req, 120.0, "a plan_move answer", "planner_node")
    if not plan.success:
        raise GoalRefused(f"plan_move refused {spec.method}: {plan.message}")
    res.plan = {"method": plan.method, "duration": plan.duration, "rigid_body_time": plan.rigid_body_time,
                "predicted_max_sway": plan.predicted_max_sway,
                "predicted_residual_sway": plan.predicted_residual_sway, "design_frequency": plan.design_frequency,
                "message": plan.message}
    info = stack.run_info(spec)
    if m.bridge_distance is not None:
        info["goal_bridge"] = req.goal_bridge
    info.update({"start": start, "goal": goal, "plan_duration": plan.duration,
                 "rigid_body_time": plan.rigid_body_time, "design_frequency": plan.design_frequency,
                 "predicted_residual_sway": plan.predicted_residual_sway,
                 "predicted_max_sway": plan.predicted_max_sway})
    _set_run_info(ros, harness, info, startup_timeout_s)

    harness.start("crane_controller", "controller_node", params=stack.controller_params(spec),
                  name="controller_node")
    _wait(ros, harness, action.server_is_ready, startup_timeout_s, "the execute_move action", "controller_node")
    _wait(ros, harness, lambda: recording(ros, ["/crane/cmd", "/crane/controller/status"]), startup_timeout_s,
          "its cmd subscription", "record")
    if spec.estimator != "none":
        # every run with an estimator starts its move once the estimate is valid (feedback laws refuse a goal
        # before; open-loop runs wait too), so the move starts at the same sim time whatever the law and a
        # disturbance given in sim time meets every run's move at the same phase
        _wait(ros, harness, lambda: bool(estimate_valid), startup_timeout_s, "a valid sway estimate",
              "estimator_node")
    goal_msg = ExecuteMove.Goal(trajectory=plan.trajectory, position_tolerance=m.position_tolerance)
    goal_msg.reference.method = plan.method
    goal_msg.reference.trajectory = plan.trajectory
    goal_msg.reference.duration = plan.duration
    goal_msg.reference.rope_length = design
    goal_msg.reference.design_frequency = plan.design_frequency
    goal_msg.reference.predicted_max_sway = plan.predicted_max_sway
    goal_msg.reference.predicted_residual_sway = plan.predicted_residual_sway
    period = 2 * math.pi / plan.design_frequency if plan.design_frequency > 0 else 3.0
    extra = spec.duration or (3 * period * math.sqrt(max(spec.rope_factor, 1.0)) + 1.0)
    goal_msg.timeout_s = plan.duration + extra + 5.0
    handle, rf, last = None, None, ""
    for _ in range(40):
        gf = action.send_goal_async(goal_msg)
        # Fast DDS may drop the goal *response* ("failed to send response (timeout)") while the server accepted
        # and runs the goal: then the controller's status shows the move, and its outcome is taken from there
        _wait(ros, harness, lambda: gf.done() or bool(first_tracking), 60.0, "execute_move to accept the goal",
              "controller_node")
        if not gf.done():
            break
        handle = gf.result()
        if not handle.accepted:
            last = "rejected without a reason"
            ros.spin_for(0.3)
            continue
        rf = handle.get_result_async()
        # the controller refuses a goal by aborting it at once with "rejected: <why>"; one that is not ready
        # yet (no joint_states, no valid sway estimate yet) is sent again
        _wait(ros, harness, lambda: rf.done() or bool(first_tracking), 60.0, "the move to start",
              "controller_node")
        if rf.done() and not first_tracking and retryable(rf.result().result.message):
            last = rf.result().result.message
            handle, rf = None, None
            ros.spin_for(0.3)
            continue
        break
    else:
        res.log_tail = next(p for p in harness.procs if p.name == "controller_node").tail(30)
        raise GoalRefused(f"controller_node refused execute_move 40 times, last: {last}")
    t_move = time.monotonic()
    t_accept_sim = _stamp_s(joints[-1])
    # the plan's t = 0 is the controller's first TRACKING step: the probe's newest joint_states at acceptance
    # can lag it (the lockstep loop keeps holding while the action handshake runs), which would start the
    # residual window before the plan ends
    deadline = time.monotonic() + 30.0
    while not first_tracking and time.monotonic() < deadline:
        _check(harness)
        ros.executor.spin_once(timeout_sec=0.05)
    info["move_start"] = first_tracking[0] if first_tracking else t_accept_sim
    if first_tracking:  # from here on the newest status is all the runner reads (the outcome of a lost response)
        ros.node.destroy_subscription(status_sub)
        ros.node.create_subscription(ControllerStatus, "/crane/controller/status", on_status, 1)
    ros.node.destroy_subscription(sway_sub)  # read for a valid estimate before the goal only
    _set_run_info(ros, harness, info, startup_timeout_s)
    # the latest the move can end (its goal's timeout); cut to the residual window's end once the result is in
    _, actual = stack.rope_length(spec)
    from crane_description.physics import pendulum_period
    move_start = max(t_accept_sim, info["move_start"])
    set_sim_end(ros, harness, spec, move_start + goal_msg.timeout_s + 1.0, startup_timeout_s)
    wall_budget = 60.0 + 10.0 * (plan.duration + extra)
    if rf is None:  # the goal response was lost; the move runs (see above)
        print(f"run_scenario: {spec.name}: execute_move's goal response was lost (DDS); the outcome is taken "
              f"from controller/status", file=sys.stderr, flush=True)
        rf = _StatusOutcome(last_status, ControllerStatus)
    while not rf.done():
        if kill_after_s is not None and time.monotonic() - t_move > kill_after_s:
            victim = next(p for p in harness.procs if p.name == kill_node)
            import os
            os.killpg(victim.pid, signal.SIGKILL)
            kill_after_s = None
        _check(harness)
        _look(ros, taken)
        if time.monotonic() - t_move > wall_budget:
            raise NodeFailure("controller_node", f"no execute_move result within {wall_budget:.0f} s",
                              next(p for p in harness.procs if p.name == "controller_node").tail(30))
    r = rf.result().result
    status = action_status(r.success, r.message)
    res.action = {"status": status, "success": r.success, "message": r.message,
                  "final_position_error": r.final_position_error, "residual_sway": r.residual_sway,
                  "move_time": r.move_time}
    if status != "refused":
        # keep the lockstep loop running (the controller holds) until the residual window at the actual rope is
        # in, and no further: the truth of an aborted move shows where it ended too
        t_needed = move_start + plan.duration + 3.0 * pendulum_period(actual) * 1.1 + 0.5
        set_sim_end(ros, harness, spec, max(t_needed, _stamp_s(joints[-1])), startup_timeout_s)
        _wait(ros, harness, lambda: _stamp_s(joints[-1]) >= t_needed - END_TOLERANCE_S, wall_budget,
              f"sim time {t_needed:.1f} s (the residual window)", plant, taken)
    res.loop_wall_s = time.monotonic() - t_move
    res.sim_s = _stamp_s(joints[-1]) - t_accept_sim
    res.ok = True
    res.message = r.message
    _check(harness)  # (the last messages reach the recorder in its drain when it is stopped: run_one)
    if not rec.alive():
        raise NodeFailure("record", f"exited with code {rec.popen.returncode}", rec.tail(30))


class _StatusOutcome:
    """A stand-in for an action result future when the goal response was lost: done once the controller's
    status leaves TRACKING/STOPPING; the result fields it cannot know are NaN and the message says so."""

    def __init__(self, last_status: list, status_type):
        self._last, self._t = last_status, status_type

    def done(self) -> bool:
        return bool(self._last) and self._last[0].state not in (self._t.STATE_TRACKING, self._t.STATE_STOPPING)

    def result(self):
        from types import SimpleNamespace

        st = self._last[0]
        ok = st.state == self._t.STATE_IDLE
        nan = float("nan")
        return SimpleNamespace(result=SimpleNamespace(
            success=ok, message=f"goal response lost; controller {'idle' if ok else 'in FAULT'} after the move"
                                f"{': ' + st.message if st.message else ''}",
            final_position_error=abs(st.position_error), residual_sway=nan, move_time=nan))
