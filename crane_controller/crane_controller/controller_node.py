"""``controller_node`` — the controller as a ROS 2 node (a thin adapter over :class:`~.controller.Controller`).

Subscribes (namespace ``/crane``) ``joint_states`` (sensor_msgs/JointState, reliable + transient-local),
``sway`` (crane_msgs/SwayEstimate), ``reference`` (crane_msgs/Reference: tracked when idle). Publishes ``cmd``
(crane_msgs/AxisCommand in the mode the crane's drives take) and ``controller/status``
(crane_msgs/ControllerStatus) every step. Serves the ``execute_move`` action (crane_msgs/action/ExecuteMove)
and ``stop`` (std_srvs/Trigger: controlled stop); calls ``plan_move`` for goals without a trajectory.

Lockstep protocol (``mode:=lockstep``, :class:`~.lockstep.LockstepGate`): each joint_states stamp t_k is answered
once, by a cmd with header.stamp = t_k. While an estimator publishes ``sway`` (or the law needs it) the answer
waits for the estimate of step k (of step k−1, and answers with exactly that one, for a law that does not feed
the sway back) — the sim publishes the step's IMU samples before joint_states, so the
estimate with the newest IMU stamp ≤ t_k (the IMU grid point floor(t_k·rate)/rate) — at most
``lockstep_sway_wait_s`` of wall clock (5 s while the sway subscription is not matched yet); then the step is answered with the latest estimate (counted, and later
steps do not wait until estimates are current again). So the estimator is never more than a step behind the
plant, and a run is the same however loaded the machine is. Old stamps (the transient-local history) are not
answered. The last answer is repeated (same stamp; backing off from 0.25 s to 2 s) while no newer state comes:
an answer sent while the sim's cmd subscription was not yet matched is otherwise lost and the plant holds for
ever. Watchdog: in lockstep the sway age is measured in sim time (t_k − estimate stamp) and joint_states
silence is not a fault (the plant waits for the answer); in realtime both ages are wall-clock time. Health
(``/diagnostics``, once per second): state, law, late answers, repeated answers.
``mode:=realtime``: a step runs on each sway estimate (at most one per half control
period) and on a timer when estimates stop; the cmd stamp is the estimate's IMU stamp.
"""
from __future__ import annotations

import math
import time
from collections import deque

from crane_description import load
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from crane_msgs.action import ExecuteMove
from crane_msgs.msg import AxisCommand, ControllerStatus, Reference as ReferenceMsg, SwayEstimate
from crane_msgs.srv import PlanMove

from .lockstep import LockstepGate
from .controller import FAULT, IDLE, STOPPING, TRACKING, Controller, ControllerConfig
from .move import MoveMonitor
from .params import PARAMS
from .reference import ReferenceError
from .ros_convert import stamp_s, to_stamp, trajectory_to_reference
from .smc import SmcGains
from .types import AxisMeas, Sway

#: writer history of cmd and status: 10 s of 50 Hz steps, so a subscriber outside the lockstep loop (the
#: recorder) whose receive thread is starved for a while under load loses nothing (a KEEP_LAST writer drops
#: unacknowledged samples once its history is full)
OUT_DEPTH = 500
#: an estimate this much older than the newest one comes from a restarted estimator (a sim reset), not late
TIME_JUMP_S = 0.5
STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
_MODE = {"velocity": AxisCommand.MODE_VELOCITY, "force": AxisCommand.MODE_FORCE,
         "acceleration": AxisCommand.MODE_ACCELERATION}


class ControllerNode(Node):
    def __init__(self) -> None:
        super().__init__("controller_node", namespace="crane")
        p = declare_parameters(self, PARAMS)
        self.p = p
        try:
            self.crane = load(p["crane"])
        except ValueError as exc:
            raise ValueError(f"crane: {exc}") from None
        cfg = ControllerConfig(law=p["control_law"], control_period=p["control_period"],
                               rope_length=p["rope_length"], omega_d=p["omega_d"], design=p["design"],
                               notch=p["notch"], position_gain=p["position_gain"],
                               smc=SmcGains(p["smc_lambda"], p["smc_k"], p["smc_ks"], p["smc_c"]),
                               soft_limit_margin=p["soft_limit_margin"])
        self.core = Controller(self.crane, cfg)
        self.lockstep = p["mode"] == "lockstep"
        self.imu_rate = self.crane.imu.rate
        self.meas: dict[str, AxisMeas] | None = None
        self.meas_t = -math.inf
        self.meas_wall = time.monotonic()
        self.gate = LockstepGate(self.imu_rate, p["lockstep_sway_wait_s"])
        self.sway_source = False  #: an estimator publishes sway (refreshed by the timer): lockstep waits for it
        self._sway_topic = self.resolve_topic_name("sway")
        self._sway_matched = False  #: the sway subscription has been matched to a publisher (at least once)
        self.sway: dict[str, Sway] | None = None
        self.sway_valid = False
        #: recent estimates (stamp, sway or None if invalid), oldest first: a lagging answer takes the one it waited
        #: for, a step back — so two control periods of IMU samples, whatever the rate and period
        self.sway_history: deque[tuple[float, dict[str, Sway] | None]] = deque(
            maxlen=int(2 * self.imu_rate * p["control_period"]) + 8)
        self.sway_t = -math.inf
        self.sway_wall = -math.inf
        self.last_step_wall = 0.0
        self.last_cmd: AxisCommand | None = None
        self.goal = None
        self.monitor: MoveMonitor | None = None
        self.done: Future | None = None
        self.stop_reason = ""
        self.cmd_pub = self.create_publisher(AxisCommand, "cmd", OUT_DEPTH)
        self.status_pub = self.create_publisher(ControllerStatus, "controller/status", OUT_DEPTH)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_timer(p["diagnostics_period_s"], self._publish_diagnostics)
        self.create_subscription(JointState, "joint_states", self._on_joints, STATE_QOS)
        self._sway_sub = self.create_subscription(SwayEstimate, "sway", self._on_sway, 100)
        self.create_subscription(ReferenceMsg, "reference", self._on_reference, 10)
        self.create_service(Trigger, "stop", self._on_stop)
        self.plan_client = self.create_client(PlanMove, "plan_move")
        self.action = ActionServer(self, ExecuteMove, "execute_move", execute_callback=self._execute,
                                   goal_callback=self._on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT)
        self.create_timer(0.02 if self.lockstep else p["control_period"], self._on_timer)
        self.get_logger().info(f"crane '{self.crane.name}', law {cfg.law}, {p['mode']}, command mode "
                               f"{self.core.mode}, axes {', '.join(self.core.axes)}")

    # ---- inputs ------------------------------------------------------------------------------------------
    def _on_joints(self, msg: JointState) -> None:
        t = stamp_s(msg.header.stamp)
        if t < self.meas_t - 1e-9:
            self._restart(t)  # (a transient-local history arrives oldest first: older means time went back)
        if t <= self.meas_t:
            return  # the same state again: answered once
        vel = list(msg.velocity) + [0.0] * (len(msg.name) - len(msg.velocity))
        m = {n: AxisMeas(float(x), float(v)) for n, x, v in zip(msg.name, msg.position, vel)}
        if not all(a in m for a in self.core.axes) or not all(math.isfinite(m[a].position) for a in self.core.axes):
            self.get_logger().warning(f"joint_states without finite {', '.join(self.core.axes)}: ignored",
                                      throttle_duration_sec=1.0)
            return
        self.meas, self.meas_t, self.meas_wall = m, t, time.monotonic()
        if self.core.state == FAULT and self.core.message.startswith("joint_states"):
            self.core.state, self.core.message = IDLE, "recovered: " + self.core.message
        if self.lockstep and self.gate.on_state(t, time.monotonic()):
            self._try_answer()

    def _restart(self, t: float) -> None:
        """Time went back (the sim was reset, a bag restarted): a running goal ends, the law starts afresh."""
        self.get_logger().warning(f"joint_states time jumped back from t = {self.meas_t:.3f} s to {t:.3f} s (a sim "
                                  "reset?): the controller restarts" + (", the running goal is aborted"
                                                                          if self.goal is not None else ""))
        self._finish_goal(False, f"aborted: time jumped back to t = {t:.3f} s (sim reset)")
        self.core = Controller(self.crane, self.core.cfg)
        self.gate = LockstepGate(self.imu_rate, self.p["lockstep_sway_wait_s"])
        self.meas, self.meas_t = None, -math.inf
        self.sway, self.sway_valid, self.sway_t = None, False, -math.inf
        self.sway_history.clear()
        self.last_cmd, self.monitor = None, None

    def _on_sway(self, msg: SwayEstimate) -> None:
        t = stamp_s(msg.header.stamp)
        ok = msg.valid and all(math.isfinite(v) for v in (msg.sway_x, msg.sway_y, msg.sway_x_rate, msg.sway_y_rate))
        self.sway = {"x": Sway(msg.sway_x, msg.sway_x_rate), "y": Sway(msg.sway_y, msg.sway_y_rate)} if ok else None
        # the newest stamp, unless the estimator's time went back (it restarted with a reset sim)
        newest = t if t < self.sway_t - TIME_JUMP_S else max(self.sway_t, t)
        if newest < self.sway_t:
            self.sway_history.clear()
        self.sway_valid, self.sway_t, self.sway_wall = ok, newest, time.monotonic()
        self.sway_history.append((t, self.sway))
        if self.lockstep:
            self.gate.on_sway(self.sway_t)
            self._try_answer()
        elif self.meas is not None and time.monotonic() - self.last_step_wall > 0.5 * self.p["control_period"]:
            self._step(self.meas_t, stamp=t)

    def _on_reference(self, msg: ReferenceMsg) -> None:
        if self.core.moving or self.goal is not None:
            self.get_logger().warning("reference ignored: a move is active")
            return
        if self.meas is None:
            self.get_logger().warning("reference ignored: no joint_states yet")
            return
        try:
            ref = trajectory_to_reference(msg.trajectory, self.crane, msg.rope_length, msg.method,
                                          self.p["soft_limit_margin"])
        except ReferenceError as exc:
            self.get_logger().error(f"reference rejected: {exc}")
            self.core.message = f"reference rejected: {exc}"
            return
        self.core.start(ref)  # from the next step: the plan's first interval is applied

    def _on_stop(self, req, res):
        if self.meas is None:
            res.success, res.message = False, "no joint_states yet"
            return res
        self.stop_reason = "stopped by the stop service"
        self.core.stop(self.meas_t, self.meas, self.stop_reason)
        res.success, res.message = True, f"controlled stop at t = {self.meas_t:.3f} s"
        return res

    # ---- stepping ----------------------------------------------------------------------------------------
    def _try_answer(self) -> None:
        if self.gate.pending is None:
            return
        if self.cmd_pub.get_subscription_count() == 0:
            return  # nobody takes cmd yet (DDS matching): an answer now would be lost; the timer retries
        if not self.sway_source:  # asked now, not only by the timer: the first steps are paced as well
            self.sway_source = self.count_publishers(self._sway_topic) > 0
        # "not matched yet" only before the first match: an estimator that went away can stay in the graph
        self._sway_matched = self._sway_matched or self._sway_sub.get_publisher_count() > 0
        lag = not self.core.needs_sway
        t = self.gate.ready(self.sway_t, self.core.needs_sway or self.sway_source, time.monotonic(),
                            matched=self._sway_matched, lag=lag)
        if t is not None:
            self._step(t, stamp=t, sway_stamp=self.gate.sway_stamp_for(t, lag) if lag else None)

    def _on_timer(self) -> None:
        now = time.monotonic()
        if self.lockstep:
            self.sway_source = self.count_publishers(self._sway_topic) > 0
            self._try_answer()  # a sway wait that ran out, or a cmd subscriber that matched since
            if self.last_cmd is not None and self.gate.resend_due(now):
                self.cmd_pub.publish(self.last_cmd)  # the same answer again: the first may have been lost
        # realtime only: in lockstep the plant cannot move without our answer, so a silent (or CPU-starved) sim
        # is waited for, not a fault
        if not self.lockstep and self.meas is not None and now - self.meas_wall > self.p["state_timeout_s"]:
            if self.core.state != FAULT or not self.core.message.startswith("joint_states"):
                why = f"joint_states older than {self.p['state_timeout_s']} s"
                self.get_logger().error(f"watchdog: {why}; commanding zero velocity")
                self.core.state, self.core.message = FAULT, why
                self._finish_goal(False, why)
            self._publish_status(self.meas_t, None)
        if not self.lockstep and self.meas is not None and now - self.last_step_wall > 1.5 * self.p["control_period"]:
            self._step(self.meas_t, stamp=self.meas_t)

    def _sway_ok(self, t: float) -> tuple[bool, str]:
        if not math.isfinite(self.sway_t) and self.core.state != TRACKING:
            return True, ""  # start-up: no estimate yet is not a fault while holding (no feedback until one)
        age = (t - self.sway_t) if self.lockstep else (time.monotonic() - self.sway_wall)
        if age > self.p["sway_timeout_s"]:
            return False, f"sway estimate older than {self.p['sway_timeout_s']} s" + \
                (" (none received)" if not math.isfinite(self.sway_t) else f" (last at t = {self.sway_t:.3f} s)")
        return True, ""

    def _sway_at(self, stamp: float) -> dict[str, Sway] | None:
        """The newest estimate stamped at or before ``stamp`` + 2 µs (None if there is none, or it is invalid)."""
        for s_t, sway in reversed(self.sway_history):
            if s_t <= stamp + 2e-6:
                return sway
        return None

    def _step(self, t: float, stamp: float, sway_stamp: float | None = None) -> None:
        self.last_step_wall = time.monotonic()
        ok, why = self._sway_ok(t) if self.core.needs_sway else (True, "")
        before = self.core.state
        sway = (self.sway if self.sway_valid else None) if sway_stamp is None else self._sway_at(sway_stamp)
        out = self.core.update(t, self.meas, sway, ok, why)
        if out.state == STOPPING and before != STOPPING and not ok:
            self.get_logger().error(f"watchdog: {why}; controlled stop at the deceleration limit")
        cmd = AxisCommand()
        cmd.header.stamp = to_stamp(stamp)
        cmd.mode = _MODE[out.mode]
        cmd.trolley = float(out.values.get("trolley", 0.0))
        cmd.bridge = float(out.values.get("bridge", 0.0))
        self.cmd_pub.publish(cmd)
        self.last_cmd = cmd
        self._publish_status(t, out)
        self._supervise_goal(t, out)

    def _publish_status(self, t: float, out) -> None:
        s = ControllerStatus()
        s.header.stamp = to_stamp(t)
        s.state = self.core.state
        s.control_law = self.core.cfg.law
        s.watchdog_ok = self.core.state != FAULT and (not self.core.needs_sway or self._sway_ok(t)[0])
        s.message = self.core.message
        if out is not None:
            s.saturated = bool(out.saturated)
            s.position_error = float(out.position_error)
            s.sway_x, s.sway_y = float(out.sway.get("x", 0.0)), float(out.sway.get("y", 0.0))
            s.command_trolley = float(out.values.get("trolley", 0.0))
            s.command_bridge = float(out.values.get("bridge", 0.0))
        self.status_pub.publish(s)

    def _publish_diagnostics(self) -> None:
        c = self.core
        st = DiagnosticStatus(name="crane_controller: controller_node", hardware_id=self.crane.name)
        names = {IDLE: "idle", TRACKING: "tracking", STOPPING: "stopping", FAULT: "fault"}
        st.level = DiagnosticStatus.ERROR if c.state == FAULT else (
            DiagnosticStatus.WARN if self.gate.stalled else DiagnosticStatus.OK)
        st.message = c.message if c.state == FAULT else (
            "waiting for joint_states" if self.meas is None else names.get(c.state, str(c.state)))
        if self.gate.stalled and c.state != FAULT:
            st.message += "; lockstep: answering without the step's sway estimate"
        values = [("state", names.get(c.state, str(c.state))), ("control_law", c.cfg.law),
                  ("mode", self.p["mode"]), ("command_mode", c.mode), ("newest_state_t", f"{self.meas_t:.3f}"),
                  ("late_sway_answers", self.gate.late_answers), ("repeated_answers", self.gate.resends),
                  ("waiting_for_sway", self.lockstep and (c.needs_sway or self.sway_source))]
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)

    # ---- execute_move ------------------------------------------------------------------------------------
    def _on_goal(self, goal) -> GoalResponse:
        busy = self.goal is not None or self.core.state in (TRACKING, STOPPING)
        if busy and not goal.preempt:
            self.get_logger().warning("execute_move rejected: a move is active (send it with preempt to replace it)")
            return GoalResponse.REJECT
        if self.meas is None:
            self.get_logger().warning("execute_move rejected: no joint_states yet")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def _execute(self, gh):
        goal = gh.request
        result = ExecuteMove.Result()
        if self.goal is not None:  # preempting: the running goal ends now
            self._finish_goal(False, "preempted by a new goal")
        try:
            if goal.trajectory.points:
                ref = trajectory_to_reference(goal.trajectory, self.crane, goal.reference.rope_length,
                                              goal.reference.method, self.p["soft_limit_margin"])
            else:
                ref = await self._plan(goal)
        except (ReferenceError, ValueError) as exc:
            gh.abort()
            result.message = f"invalid goal: {exc}"
            self.get_logger().error(result.message)
            return result
        tol = goal.position_tolerance or self.p["position_tolerance"]
        period = 2 * math.pi / self.core.model_frequency
        timeout = goal.timeout_s or (ref.duration + 3 * period + 1.0)
        self.done = Future()
        self.goal = gh
        self.stop_reason = ""
        self.monitor = MoveMonitor(ref.goal, tol, ref.duration, period, timeout, self.meas_t)
        self.core.start(ref)  # from the next step: the plan's first interval is applied
        result = await self.done
        return result

    async def _plan(self, goal):
        for name in ("goal_trolley", "goal_bridge", "max_velocity", "max_acceleration", "position_tolerance",
                     "timeout_s"):
            v = getattr(goal, name)
            if not math.isfinite(v) or (name != "goal_trolley" and name != "goal_bridge" and v < 0):
                raise ValueError(f"{name}: must be finite{'' if name.startswith('goal') else ' and >= 0'}, got {v}")
        if not self.plan_client.service_is_ready() and not await self._service_ready(self.p["plan_timeout_s"]):
            raise ValueError(f"plan_move: the planner service is not available (waited {self.p['plan_timeout_s']} s)")
        req = PlanMove.Request()
        req.method = goal.method or self.p["plan_method"]
        req.goal_trolley, req.move_bridge, req.goal_bridge = goal.goal_trolley, goal.move_bridge, goal.goal_bridge
        req.use_start = True
        req.start_trolley = self.meas["trolley"].position
        if "bridge" in self.meas:
            req.start_bridge = self.meas["bridge"].position
        req.max_velocity, req.max_acceleration = goal.max_velocity, goal.max_acceleration
        req.rope_length = self.core.rope_length
        req.sample_period = self.p["control_period"]  # one plan sample per control step (held per period)
        future = self.plan_client.call_async(req)
        timer = None

        def give_up() -> None:
            if not future.done():
                future.set_result(None)
            timer.cancel()

        timer = self.create_timer(self.p["plan_timeout_s"], give_up)
        res = await future
        timer.cancel()
        self.destroy_timer(timer)
        if res is None:
            raise ValueError(f"plan_move: no answer within {self.p['plan_timeout_s']} s")
        if not res.success:
            raise ValueError(f"plan_move: {res.message}")
        return trajectory_to_reference(res.trajectory, self.crane, req.rope_length, res.method,
                                       self.p["soft_limit_margin"])

    def _service_ready(self, timeout_s: float) -> Future:
        """A future that becomes True when plan_move is ready, False after ``timeout_s`` (polled at 10 Hz)."""
        fut, deadline = Future(), time.monotonic() + timeout_s
        timer = None

        def poll() -> None:
            ready = self.plan_client.service_is_ready()
            if ready or time.monotonic() > deadline:
                timer.cancel()
                self.destroy_timer(timer)
                if not fut.done():
                    fut.set_result(ready)

        timer = self.create_timer(0.1, poll)
        return fut

    def _supervise_goal(self, t: float, out) -> None:
        gh, mon = self.goal, self.monitor
        if gh is None or mon is None:
            return
        mon.record(t, self.meas, out.sway)
        if gh.is_cancel_requested and not mon.cancel_started:
            mon.cancel_started = True
            self.core.stop(t, self.meas, "goal canceled")
        if mon.cancel_started:
            if self.core.state in (IDLE, FAULT):
                self._finish_goal(False, f"canceled: stopped under control at t = {t:.3f} s", canceled=True)
            return
        if self.core.state == FAULT:
            self._finish_goal(False, f"aborted: {self.core.message}")
            return
        if self.stop_reason and self.core.state == IDLE:
            self._finish_goal(False, f"aborted: {self.stop_reason}")
            return
        if mon.k % 10 == 0:
            fb = ExecuteMove.Feedback()
            fb.progress = float(min(1.0, max(0.0, (t - mon.t0) / max(mon.duration, 1e-9))))
            fb.position_error, fb.sway_x, fb.sway_y = float(out.position_error), out.sway.get("x", 0.0), \
                out.sway.get("y", 0.0)
            gh.publish_feedback(fb)
        if mon.finished(t):
            self.core.finish()
            r = mon.result()
            self._finish_goal(r.success, r.message, result=r)
        elif mon.timed_out(t):
            self.core.stop(t, self.meas, f"timeout after {mon.timeout:.1f} s")
            self.stop_reason = f"timeout after {mon.timeout:.1f} s"

    def _finish_goal(self, success: bool, message: str, canceled: bool = False, result=None) -> None:
        gh, done = self.goal, self.done
        if gh is None:
            return
        self.goal, self.done = None, None
        r = ExecuteMove.Result()
        if result is not None:
            r.final_position_error, r.residual_sway, r.move_time = result.final_position_error, \
                result.residual_sway, result.move_time
        elif self.monitor is not None:
            part = self.monitor.result()
            r.final_position_error, r.residual_sway, r.move_time = part.final_position_error, part.residual_sway, \
                part.move_time
        r.success, r.message = bool(success), message
        if canceled:
            gh.canceled()
        elif success:
            gh.succeed()
        else:
            gh.abort()
        self.get_logger().info(f"execute_move: {'succeeded' if success else 'ended'}: {message}")
        self.stop_reason = ""
        if done is not None and not done.done():
            done.set_result(r)


def main(argv: list[str] | None = None) -> int:
    return run_node(PARAMS, ControllerNode, argv, executor="single")


if __name__ == "__main__":
    import sys

    sys.exit(main())
