"""The ``execute_move`` goals of controller_node: accept or refuse (with the reason in the result), plan through
``plan_move`` when the goal has no trajectory, follow the move with :class:`~.move.MoveMonitor`, publish
feedback, and end it — succeeded at the goal, aborted (fault, stop, timeout, time jump) or canceled (a controlled
stop first). The node calls :meth:`GoalRunner.step` once per control step; the core does the control.

A refused goal is accepted and aborted at once with ``message = "rejected: <why>"``: ROS 2 actions carry no
reason for a rejection, and a client must learn why (a move is active, no joint_states yet, the operator drives
the crane (MANUAL) — goals and manual operation exclude each other, ``preempt`` does not override the operator).
"""
from __future__ import annotations

import math

from rclpy.action import GoalResponse
from rclpy.task import Future

from crane_msgs.action import ExecuteMove
from crane_msgs.srv import PlanMove

from .controller import FAULT, MANUAL, STOPPING, TRACKING
from .move import MoveMonitor
from .reference import ReferenceError
from .ros_convert import trajectory_to_reference
from .types import StopCause

FEEDBACK_EVERY = 10  #: control steps between two feedback messages


class GoalRunner:
    def __init__(self, node) -> None:
        self.node = node
        self.handle = None  #: the running goal
        #: the goals being planned (accepted, waiting for plan_move): id -> why it must not start once planned
        #: ('' while it may). A second goal, the stop service and a cancel can come while the planner answers.
        self.planning: dict[bytes, str] = {}
        self.monitor: MoveMonitor | None = None
        self.done: Future | None = None
        self.abort_reason = ""  #: a stop that ends the goal (stop service, timeout) once the crane is at rest
        self.stop_residual: float | None = None  #: rad, estimated after a stop that ended the goal (nan: none)

    # ---- acceptance --------------------------------------------------------------------------------------
    def on_goal(self, goal) -> GoalResponse:
        return GoalResponse.ACCEPT  # refusals are aborted in execute() with their reason

    def refusal(self, goal) -> str:
        """Why ``goal`` cannot run now ('' if it can)."""
        n, core = self.node, self.node.core
        if n.meas is None:
            return "no joint_states yet (is the sim or the drive bridge running?)"
        if core.state == FAULT:
            return f"the controller is in FAULT ({core.message}); acknowledge it first (controller/acknowledge)"
        if core.state == MANUAL:
            return ("manual operation active (MANUAL): the operator drives the crane; release the deadman and send "
                    "the goal once the controller is IDLE")
        if core.state == STOPPING and (self.handle is None or core.fault_pending):
            # no goal of ours (the stop service's, the watchdog's after a goal ended), or a stop into FAULT (the
            # watchdog's during a goal): preempt replaces a goal, never a stop - a goal taken during the watchdog's
            # stop would skip the FAULT's acknowledgement
            return (f"a controlled stop is running (STOPPING: {core.message or 'stop requested'}); send the goal once "
                    "the controller is IDLE (preempt replaces a running goal, not a stop)")
        busy = self.handle is not None or any(not why for why in self.planning.values())
        if (busy or core.state in (TRACKING, STOPPING)) and not goal.preempt:
            return "a move is active (send the goal with preempt: true to replace it)"
        if core.needs_sway and not n.sway_ready():
            return "no valid sway estimate yet (the law feeds the sway back: start the estimator and wait for it)"
        return ""

    async def execute(self, gh):
        goal, n = gh.request, self.node
        result = ExecuteMove.Result()
        why = self.refusal(goal)
        if why:
            return self._abort_now(gh, result, f"rejected: {why}")
        if self.handle is not None:  # preempting: the running goal ends now
            self.finish(False, "preempted by a new goal")
        self._end_planning("preempted by a new goal (while it was being planned)")
        key = bytes(gh.goal_id.uuid)
        self.planning[key] = ""
        try:
            if goal.trajectory.points:
                ref = trajectory_to_reference(goal.trajectory, n.crane, goal.reference.rope_length,
                                              goal.reference.method, n.p["soft_limit_margin"])
            else:
                ref = await self._plan(goal)
        except (ReferenceError, ValueError) as exc:
            return self._abort_now(gh, result, f"invalid goal: {exc}")
        finally:
            ended = self.planning.pop(key)
        if gh.is_cancel_requested:  # canceled while the planner answered: the crane has not moved for it
            gh.canceled()
            result.message = "canceled: while it was being planned (the crane did not move for it)"
            n.get_logger().info(f"execute_move: ended: {result.message}")
            return result
        if ended:
            return self._abort_now(gh, result, ended)
        if n.meas is None:
            return self._abort_now(gh, result, "rejected: joint_states were lost while planning")
        if n.core.state == MANUAL:
            return self._abort_now(gh, result, "rejected: manual operation began while planning (MANUAL)")
        if n.core.state == FAULT or n.core.fault_pending:  # the watchdog fired while the planner answered
            return self._abort_now(gh, result, f"rejected: {self.refusal(goal)} (since planning began)")
        tol = goal.position_tolerance or n.p["position_tolerance"]
        if max(abs(ref.goal[a] - n.meas[a].position) for a in ref.goal if a in n.meas) < tol and \
                not goal.trajectory.points:
            return self._abort_now(gh, result, f"rejected: already at the goal (within {tol} m)")
        period = 2 * math.pi / n.core.model_frequency
        timeout = goal.timeout_s or (ref.duration + 3 * period + 1.0)
        self.done, self.handle, self.abort_reason, self.stop_residual = Future(), gh, "", None
        self.monitor = MoveMonitor(ref.goal, tol, ref.duration, period, timeout, n.meas_t)
        n.core.start(ref)  # from the next step: the plan's first interval is applied
        return await self.done

    def _abort_now(self, gh, result, message: str):
        gh.abort()
        result.message = message
        self.node.get_logger().warning(f"execute_move: {message}")
        return result

    async def _plan(self, goal):
        n = self.node
        for name in ("goal_trolley", "goal_bridge", "max_velocity", "max_acceleration", "position_tolerance",
                     "timeout_s"):
            v = getattr(goal, name)
            if not math.isfinite(v) or (not name.startswith("goal") and v < 0):
                raise ValueError(f"{name}: must be finite{'' if name.startswith('goal') else ' and >= 0'}, got {v}")
        timeout = n.p["plan_timeout_s"]
        if not n.plan_client.service_is_ready() and not await n.wait_until(n.plan_client.service_is_ready, timeout):
            raise ValueError(f"plan_move: the planner service is not available (waited {timeout} s)")
        req = PlanMove.Request()
        req.method = goal.method or n.p["plan_method"]
        req.goal_trolley, req.move_bridge, req.goal_bridge = goal.goal_trolley, goal.move_bridge, goal.goal_bridge
        req.use_start = True
        req.start_trolley = n.meas["trolley"].position
        if "bridge" in n.meas:
            req.start_bridge = n.meas["bridge"].position
        req.max_velocity, req.max_acceleration = goal.max_velocity, goal.max_acceleration
        req.rope_length = n.core.rope_length
        req.sample_period = n.p["control_period"]  # one plan sample per control step (held per period)
        # a service response can be lost (Fast DDS "failed to send response"): planning is idempotent, so a request
        # without an answer is sent once more, and the first answer of either is taken
        futures = [n.plan_client.call_async(req)]
        if not await n.wait_until(lambda: any(f.done() for f in futures), timeout):
            n.get_logger().warning(f"plan_move: no answer within {timeout} s; asking once more")
            futures.append(n.plan_client.call_async(req))
            if not await n.wait_until(lambda: any(f.done() for f in futures), timeout):
                raise ValueError(f"plan_move: no answer within 2 x {timeout} s")
        res = next(f for f in futures if f.done()).result()
        if not res.success:
            raise ValueError(f"plan_move: {res.message}")
        return trajectory_to_reference(res.trajectory, n.crane, req.rope_length, res.method, n.p["soft_limit_margin"])

    def describe(self) -> str:
        """The running goal, for messages ('' if none): "the execute_move goal 1a2b3c4d (trolley to 2.000 m)"."""
        gh = self.handle
        if gh is None:
            return "the followed reference" if self.node.followed_until is not None else ""
        goal = self.monitor.goal if self.monitor is not None else {}
        where = ", ".join(f"{a} to {x:.3f} m" for a, x in goal.items())
        return f"the execute_move goal {bytes(gh.goal_id.uuid).hex()[:8]}" + (f" ({where})" if where else "")

    # ---- following ---------------------------------------------------------------------------------------
    def step(self, t: float, out) -> None:
        gh, mon, n = self.handle, self.monitor, self.node
        if gh is None or mon is None:
            return
        mon.record(t, n.meas, out.sway)
        if gh.is_cancel_requested and not mon.cancel_started:
            mon.cancel_started = True
            n.core.stop(t, n.meas, "goal canceled", cause=StopCause.CANCELED)
        ending = mon.cancel_started or self.abort_reason or n.core.state == FAULT
        if ending and n.core.state != STOPPING:
            residual, complete = n.core.stop_residual  # estimated over the 3 periods after the stop ended
            if not complete:
                return
            self.stop_residual = math.nan if residual is None else residual
            text = ("; residual sway not estimated (no valid sway estimate after the stop)" if residual is None else
                    f"; residual sway {math.degrees(residual):.3f} deg (estimated, 3 periods after the stop)")
            if mon.cancel_started:
                self.finish(False, f"canceled: stopped under control at t = {t:.3f} s{text}", canceled=True)
            else:
                self.finish(False, f"aborted: {self.abort_reason or n.core.message}{text}")
            return
        if ending:
            return
        if mon.k % FEEDBACK_EVERY == 0:
            fb = ExecuteMove.Feedback()
            fb.progress = float(min(1.0, max(0.0, (t - mon.t0) / max(mon.duration, 1e-9))))
            fb.position_error = float(out.position_error)
            fb.sway_x, fb.sway_y = float(out.sway.get("x", 0.0)), float(out.sway.get("y", 0.0))
            gh.publish_feedback(fb)
        if mon.finished(t):
            n.core.finish()
            r = mon.result()
            self.finish(r.success, r.message, result=r)
        elif mon.timed_out(t) and not self.abort_reason:
            self.abort_reason = f"timeout after {mon.timeout:.1f} s"
            n.core.stop(t, n.meas, self.abort_reason, cause=StopCause.MOVE_TIMEOUT)

    def stop_requested(self, why: str) -> None:
        """The stop service: the goal ends (aborted) once the controlled stop is over; a goal being planned ends
        when its plan comes, without moving the crane."""
        if self.handle is not None:
            self.abort_reason = why
        self._end_planning(f"{why} (while the goal was being planned)")

    def _end_planning(self, why: str) -> None:
        """The goals being planned end with ``why`` once their plan comes (a reason already given stays)."""
        for key, given in self.planning.items():
            if not given:
                self.planning[key] = why

    def finish(self, success: bool, message: str, canceled: bool = False, result=None) -> None:
        gh, done = self.handle, self.done
        if gh is None:
            return
        self.handle, self.done = None, None
        r = ExecuteMove.Result()
        part = result if result is not None else (self.monitor.result() if self.monitor is not None else None)
        if part is not None:
            r.final_position_error, r.residual_sway, r.move_time = (
                _finite(part.final_position_error), _finite(part.residual_sway), _finite(part.move_time))
        if result is None and self.stop_residual is not None:
            r.residual_sway = _finite(self.stop_residual)  # estimated after the stop, not during the plan
        self.stop_residual = None
        r.success, r.message = bool(success), message
        if canceled:
            gh.canceled()
        elif success:
            gh.succeed()
        else:
            gh.abort()
        self.node.get_logger().info(f"execute_move: {'succeeded' if success else 'ended'}: {message}")
        self.abort_reason = ""
        if done is not None and not done.done():
            done.set_result(r)


def _finite(v: float) -> float:
    """Result numbers are finite (a NaN in a result breaks strict-JSON clients): a value not measured is -1."""
    v = float(v)
    return v if math.isfinite(v) else -1.0
