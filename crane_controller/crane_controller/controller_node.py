"""``controller_node`` — the controller as a ROS 2 node: a thin adapter over :class:`~.controller.Controller`
(the laws and supervision), :class:`~.lockstep.LockstepSync` (when a lockstep state is answered, with which
estimate) and :class:`~.goals.GoalRunner` (the ``execute_move`` goals).

Subscribes (namespace ``/crane``) ``joint_states`` (sensor_msgs/JointState), ``sway`` (crane_msgs/SwayEstimate),
``reference`` (crane_msgs/Reference: followed only with ``follow_reference:=true``; planning never moves
the crane) and ``joy`` (sensor_msgs/Joy, the operator's master switch: :mod:`~.manual_input`; ``joy_node``
publishes ``/joy``, so run it with ``--ros-args -r /joy:=/crane/joy``; with ``operator_script`` set the node plays
the script instead and publishes the Joy it plays on ``joy``, stamped t_k). Publishes ``cmd`` (crane_msgs/AxisCommand in the mode the crane's drives take) and
``controller/status`` (crane_msgs/ControllerStatus: state, cause, ready) every step, and ``/diagnostics``.
Serves ``execute_move`` (crane_msgs/action/ExecuteMove), ``stop`` (std_srvs/Trigger: controlled stop) and
``controller/acknowledge`` (std_srvs/Trigger: clear a FAULT); calls ``plan_move`` for goals without a trajectory.

Time: docs/architecture.md "Time" (the one description). ``mode:=lockstep`` answers each joint_states stamp once,
with the cmd stamped the same, once the estimator's estimate of that step is in (``sync_sway``); the sway age of
the watchdog is sim time (t_k − estimate stamp). ``mode:=realtime`` steps on a wall-clock timer with the newest
estimate; both ages are wall time. A joint_states stamp older than the newest seen is a sim reset: the
controller restarts (a running goal is aborted with cause TIME_JUMP).

Nothing is imported inside the loop: scipy.linalg (the reference's sway prediction at every goal, the manual
mode's discrete model, the LQR design) is loaded with this module. Imported lazily at the first goal it held
the move's first step ~250 ms (a bag's receive times: that step's cmd came 248 ms after its estimate).
"""
from __future__ import annotations

import math
import time

import scipy.linalg  # noqa: F401 - loaded before the loop runs, not inside it (module docstring)
from crane_description import load
from crane_description.cdr import Codec
from crane_description.ros_common import NS, Timeline, diagnostics, stamp_ns, to_stamp, wall_timer
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.action import ActionServer, CancelResponse
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from sensor_msgs.msg import JointState, Joy
from std_srvs.srv import Trigger

from crane_msgs.action import ExecuteMove
from crane_msgs.msg import AxisCommand, ControllerStatus, Reference as ReferenceMsg, SwayEstimate
from crane_msgs.srv import PlanMove

from .controller import FAULT, MANUAL, STATE_NAMES, STOPPING, TRACKING, Controller, ControllerConfig
from .goals import GoalRunner
from .lockstep import LateEstimates, LockstepSync
from .manual_input import SCRIPT_FRAME, ManualInput
from .params import PARAMS
from .reference import ReferenceError
from .ros_convert import trajectory_to_reference
from .smc import SmcGains
from .types import AxisMeas, StopCause, Sway

#: loop topics are reliable + transient-local with 10 s of history (docs/architecture.md "Time"): a late joiner
#: (the sim, a recorder) gets what was published before it matched
OUT_QOS = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
SWAY_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: the loop topics are taken raw and published serialized by crane_description.cdr: no Python message objects per
#: message (docs/performance.md "Idle stack")
JOINTS_CDR, SWAY_CDR = Codec(JointState), Codec(SwayEstimate)
CMD_CDR, STATUS_CDR = Codec(AxisCommand), Codec(ControllerStatus)
_MODE = {"velocity": AxisCommand.MODE_VELOCITY, "force": AxisCommand.MODE_FORCE,
         "acceleration": AxisCommand.MODE_ACCELERATION}


class ControllerNode(Node):
    def __init__(self) -> None:
        super().__init__("controller_node", namespace="crane")
        p = self.p = declare_parameters(self, PARAMS)
        try:
            self.crane = load(p["crane"])
        except ValueError as exc:
            raise ValueError(f"crane: {exc}") from None
        self.cfg = ControllerConfig(law=p["control_law"], control_period=p["control_period"],
                                    rope_length=p["rope_length"], omega_d=p["omega_d"], design=p["design"],
                                    notch=p["notch"], position_gain=p["position_gain"],
                                    smc=SmcGains(p["smc_lambda"], p["smc_k"], p["smc_ks"], p["smc_c"]),
                                    soft_limit_margin=p["soft_limit_margin"], command_latency=p["command_latency"],
                                    stop_shaper=p["stop_shaper"])
        self.core = Controller(self.crane, self.cfg)
        try:
            self.manual = ManualInput(p)
        except ValueError as exc:
            raise ValueError(f"{'operator_script' if p['operator_script'] else 'operator mode'}: {exc}") from None
        self.lockstep = p["mode"] == "lockstep"
        self.sync = LockstepSync(sync_sway=p["sync_sway"], lag=not self.core.needs_sway)
        self.timeline = Timeline()
        # after a reset, the old timeline's estimates still on their way: lockstep, an estimate leads the state
        # by at most one step; realtime, the two topics' queues may drift apart (0.25 s allowed)
        lead_s = 2 * p["control_period"] if self.lockstep else max(2 * p["control_period"], 0.25)
        self.late = LateEstimates(lead_s)
        # the estimator's identified rope (its identify_rope); a hoist joint measures the rope itself
        self.use_identified_rope = p["use_identified_rope"] and self.crane.hoist is None
        self.rope_applied = self.crane.rope.length
        if p["use_identified_rope"] and not self.use_identified_rope:
            self.get_logger().warning(f"use_identified_rope: '{self.crane.name}' measures its rope with the hoist "
                                      "joint; the identified rope is not used")
        self.meas: dict[str, AxisMeas] | None = None
        self.meas_t = -math.inf
        self.meas_wall = time.monotonic()
        self.sway: dict[str, Sway] | None = None  #: the newest estimate (None: invalid)
        self.sway_t = -math.inf
        self.sway_wall = -math.inf
        self.last_step_wall = 0.0
        self.goals = GoalRunner(self)
        self.followed_until: float | None = None  #: end of a followed reference (follow_reference)
        self.cmd_pub = self.create_publisher(AxisCommand, "cmd", OUT_QOS)
        self.status_pub = self.create_publisher(ControllerStatus, "controller/status", OUT_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        wall_timer(self, p["diagnostics_period_s"], self._publish_diagnostics)
        self.create_subscription(JointState, "joint_states", self._on_joints, STATE_QOS, raw=True)
        self.create_subscription(SwayEstimate, "sway", self._on_sway, SWAY_QOS, raw=True)
        self.create_subscription(ReferenceMsg, "reference", self._on_reference, 10)
        self.joy_pub = None
        if self.manual.rows is None:
            self.create_subscription(Joy, "joy", self._on_joy, 10)
        else:
            self.joy_pub = self.create_publisher(Joy, "joy", OUT_QOS)
        self.create_service(Trigger, "stop", self._on_stop)
        self.create_service(Trigger, "controller/acknowledge", self._on_acknowledge)
        self.plan_client = self.create_client(PlanMove, "plan_move")
        self.action = ActionServer(self, ExecuteMove, "execute_move", execute_callback=self.goals.execute,
                                   goal_callback=self.goals.on_goal,
                                   cancel_callback=lambda _: CancelResponse.ACCEPT)
        if not self.lockstep:
            wall_timer(self, p["control_period"], self._on_timer)
        self.get_logger().info(f"crane '{self.crane.name}', law {self.cfg.law}, {p['mode']}, command mode "
                               f"{self.core.mode}, axes {', '.join(self.core.axes)}; manual input from "
                               f"{self.manual.source}")

    # ---- inputs ------------------------------------------------------------------------------------------
    def _on_joints(self, raw: bytes) -> None:
        sec, nanosec, _frame, names, position, velocity, _effort = JOINTS_CDR.decode(raw)
        t = sec + nanosec * 1e-9
        if self.timeline.jumped_back(t):
            self._restart(t)
        elif t <= self.meas_t:
            return  # the same state again
        vel = velocity + [0.0] * (len(names) - len(velocity))
        m = {n: AxisMeas(x, v) for n, x, v in zip(names, position, vel)}
        if not all(a in m for a in self.core.axes) or not all(math.isfinite(m[a].position) for a in self.core.axes):
            self.get_logger().warning(f"joint_states without finite {', '.join(self.core.axes)}: ignored",
                                      throttle_duration_sec=1.0)
            return
        self.meas, self.meas_t, self.meas_wall = m, t, time.monotonic()
        if self.lockstep:
            self.sync.on_state(t)
            self._answer()

    def _on_sway(self, raw: bytes) -> None:
        v = SWAY_CDR.decode(raw)
        t = v[0] + v[1] * 1e-9
        sway_x, sway_y, sway_x_rate, sway_y_rate = v[3:7]
        external_x, external_y, rope, _freq, valid, _status = v[23:29]
        ok = valid and all(math.isfinite(x) for x in (sway_x, sway_y, sway_x_rate, sway_y_rate))
        # the estimated external force per unit load mass: a non-finite one is no knowledge (0), not a bad sway
        ux, uy = (x if math.isfinite(x) else 0.0 for x in (external_x, external_y))
        sway = ({"x": Sway(sway_x, sway_x_rate, ux), "y": Sway(sway_y, sway_y_rate, uy)} if ok else None)
        if not self.late.accept(t, self.meas_t):
            return  # an estimate of the timeline before a reset, arriving late
        self.sway = sway
        if ok:  # the watchdog's age is that of the newest valid estimate
            self.sway_t, self.sway_wall = t, time.monotonic()
            if self.use_identified_rope and rope != self.rope_applied and math.isfinite(rope):
                # (retune_rope ignores a change within its gain schedule's step; mid-motion in MANUAL it may
                # wait for the rest, in a planned move it waits for the plan's end)
                now = self.core.retune_rope(rope)
                if abs(rope / self.rope_applied - 1.0) > 0.01:  # logged when it moved by more than 1 %
                    what = ("redesigned on it" if now else
                            "takes it at the next rest or plan end (or not: within its schedule step)")
                    self.get_logger().info(f"identified rope {rope:.3f} m at t = {t:.3f} s: {self.cfg.law} {what}")
                self.rope_applied = rope
        if self.lockstep:
            self.sync.on_estimate(t, sway)
            self._answer()

    def _clock_s(self) -> float:
        """The node's ROS clock (sim time with use_sim_time): the joy timeout's clock."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_joy(self, msg: Joy) -> None:
        why = self.manual.on_joy(msg.axes, msg.buttons, self._clock_s())
        if why:
            self.get_logger().warning(f"joy rejected: {why} (the stick counts as released)",
                                      throttle_duration_sec=2.0)

    def _restart(self, t: float) -> None:
        """Time went back (the sim was reset, a bag played again): a running goal ends, the law starts afresh."""
        self.get_logger().warning(f"joint_states time jumped back to t = {t:.3f} s (a sim reset?): the controller "
                                  "restarts" + (", the running goal is aborted" if self.goals.handle else ""))
        self.goals.finish(False, f"aborted: time jumped back to t = {t:.3f} s (sim reset)")
        self.core = Controller(self.crane, self.cfg)
        self.manual.reset()
        self.sync.reset()
        self.late.restart(t)
        self.rope_applied = self.crane.rope.length  # the new law is on the description's rope again
        self.meas, self.meas_t = None, -math.inf
        if self.sway_t > t + 1e-6:  # an estimate of the new timeline may have come before its state: kept
            self.sway, self.sway_t = None, -math.inf

    def _on_reference(self, msg: ReferenceMsg) -> None:
        if not self.p["follow_reference"]:
            return  # planning never moves the crane: execution goes through execute_move
        why = self.goals.refusal(ExecuteMove.Goal())
        if why:
            self.get_logger().warning(f"reference ignored: {why}")
            return
        try:
            ref = trajectory_to_reference(msg.trajectory, self.crane, msg.rope_length, msg.method,
                                          self.p["soft_limit_margin"])
        except ReferenceError as exc:
            self.get_logger().error(f"reference rejected: {exc}")
            return
        self.get_logger().info(f"following the published reference ({msg.method}, {ref.duration:.2f} s)")
        self.core.start(ref)  # from the next step: the plan's first interval is applied
        # it ends like a goal does: holding the plan's end 3 pendulum periods after it (then IDLE)
        self.followed_until = self.meas_t + ref.duration + 3 * 2 * math.pi / self.core.model_frequency

    def _on_stop(self, req, res):
        if self.meas is None:
            res.success, res.message = False, "no joint_states yet"
            return res
        why = "stopped by the stop service"
        if not self.core.stop(self.meas_t, self.meas, why, cause=StopCause.STOP_REQUESTED):
            # the crane is held (FAULT) or already stopping into FAULT: that stop stands, with its cause
            state = "in FAULT" if self.core.state == FAULT else "already stopping into FAULT"
            res.success, res.message = True, f"{state} ({self.core.message}): the crane is held once at rest"
            return res
        self.goals.stop_requested(why)
        res.success, res.message = True, f"controlled stop at t = {self.meas_t:.3f} s"
        return res

    def _joints_stale(self) -> bool:
        return not self.lockstep and time.monotonic() - self.meas_wall > self.p["state_timeout_s"]

    def _on_acknowledge(self, req, res):
        ok, message = self.core.acknowledge("joint_states are stale" if self._joints_stale() else "")
        res.success, res.message = bool(ok), message
        (self.get_logger().info if ok else self.get_logger().warning)(f"acknowledge: {message}")
        return res

    # ---- stepping ----------------------------------------------------------------------------------------
    def _answer(self) -> None:
        ans = self.sync.ready()
        if ans is None:
            return
        self.sync.done(ans)
        self._step(ans.stamp, ans.sway)

    def _on_timer(self) -> None:
        """realtime: one step per period with the newest estimate; joint_states silence is a FAULT."""
        if self.meas is None:
            return
        if self._joints_stale() and self.core.state != FAULT and not self.core.fault_pending:
            why = f"joint_states older than {self.p['state_timeout_s']} s"
            self.get_logger().error(f"watchdog: {why}; controlled stop, then FAULT")
            self.core.stop(self.meas_t, self.meas, why, fault=True, cause=StopCause.JOINT_STATES_LOST)
        self._step(self.meas_t, self.sway)

    def sway_age(self, t: float) -> float:
        return (t - self.sway_t) if self.lockstep else (time.monotonic() - self.sway_wall)

    def sway_ready(self) -> bool:
        """A valid estimate that is not older than sway_timeout_s."""
        return self.sway is not None and self.sway_age(self.meas_t) <= self.p["sway_timeout_s"]

    def estimated_sway(self) -> dict[str, float] | None:
        """The newest valid estimate's angles (for results after a stop), None if there is none."""
        if not self.sway_ready():
            return None
        return {k: v.angle for k, v in self.sway.items()}

    def _sway_verdict(self, t: float) -> tuple[bool, str]:
        if not self.core.needs_sway:
            return True, ""
        if not math.isfinite(self.sway_t) and self.core.state not in (TRACKING, STOPPING, MANUAL):
            return True, ""  # no estimate yet while holding: no feedback until one, not a fault (goals wait)
        if self.sway_age(t) > self.p["sway_timeout_s"]:
            last = "none received" if not math.isfinite(self.sway_t) else f"last at t = {self.sway_t:.3f} s"
            return False, f"sway estimate older than {self.p['sway_timeout_s']} s ({last})"
        return True, ""

    def _step(self, t: float, sway: dict[str, Sway] | None) -> None:
        self.last_step_wall = time.monotonic()
        ok, why = self._sway_verdict(t)
        before = self.core.state
        self._operator(t)
        hoist = self.meas.get("hoist")
        out = self.core.update(t, self.meas, sway, ok, why,
                               rope_length=hoist.position if hoist is not None and hoist.position > 0 else None)
        if out.state == STOPPING and before != STOPPING and not ok:
            self.get_logger().error(f"watchdog: {why}; controlled stop")
        self.cmd_pub.publish(CMD_CDR.encode([*divmod(stamp_ns(t), NS), "", _MODE[out.mode],
                                             *(float(out.values.get(a, 0.0)) for a in ("trolley", "bridge", "hoist"))]))
        self._publish_status(t, out)
        self.goals.step(t, out)
        if self.followed_until is not None and self.goals.handle is None and (
                self.core.state != TRACKING or t >= self.followed_until):
            if self.core.state == TRACKING:
                self.core.finish()
                self.get_logger().info("the followed reference ended: holding its end")
            self.followed_until = None

    def _operator(self, t: float) -> None:
        """The operator's stick for this step (before the core's update); a script's Joy published stamped t."""
        not_ready = "" if not self.core.needs_sway or self.sway_ready() else "no valid sway estimate yet"
        for w in self.manual.step(self.core, t, self._clock_s(), self.goals.describe(), not_ready):
            self.get_logger().warning(w)
        played = self.manual.joy_out(t)
        if played is not None:
            msg = Joy(axes=played.axes, buttons=played.buttons)
            msg.header.stamp, msg.header.frame_id = to_stamp(t), SCRIPT_FRAME
            self.joy_pub.publish(msg)

    def _publish_status(self, t: float, out) -> None:
        message = self.core.message
        if self.core.state == MANUAL:
            m = self.manual
            message = (f"manual operation ({m.source}): shaper {m.config.shaper if m.antisway else 'none'}, "
                       f"anti-sway {'on' if m.antisway else 'off'}")
        watchdog_ok = self.core.state != FAULT and self._sway_verdict(t)[0]
        ready = self.core.state != FAULT and (not self.core.needs_sway or self.sway_ready())
        self.status_pub.publish(STATUS_CDR.encode([  # crane_msgs/ControllerStatus, field by field
            *divmod(stamp_ns(t), NS), "", self.core.state, self.cfg.law, bool(out.saturated), bool(watchdog_ok),
            float(out.position_error), float(out.sway.get("x", 0.0)), float(out.sway.get("y", 0.0)),
            float(out.values.get("trolley", 0.0)), float(out.values.get("bridge", 0.0)), int(out.cause),
            bool(ready), message]))

    def _publish_diagnostics(self) -> None:
        c = self.core
        state = STATE_NAMES.get(c.state, str(c.state))
        level = "error" if c.state == FAULT else ("warn" if self.sync.unsynced else "ok")
        message = (c.message if c.state == FAULT else "waiting for joint_states" if self.meas is None else state)
        if self.sync.unsynced and c.state != FAULT:
            message += "; lockstep: answering without the step's sway estimate"
        ready = self.meas is not None and c.state != FAULT and (not c.needs_sway or self.sway_ready())
        values = [("state", state), ("ready", ready), ("control_law", c.cfg.law), ("mode", self.p["mode"]),
                  ("command_mode", c.mode), ("newest_state_t", f"{self.meas_t:.3f}"),
                  ("late_sway_answers", self.sync.late_answers),
                  ("old_timeline_estimates_dropped", self.late.dropped), ("sync_sway", self.sync.sync_sway)]
        op_level, op_message, op_values = self.manual.diagnostics(c, self._clock_s())
        values += op_values
        if op_message and level != "error":
            level, message = ("error" if op_level == "error" else "warn"), f"{message}; {op_message}"
        self.diag_pub.publish(diagnostics(self, "crane_controller: controller_node", self.crane.name, level,
                                          message, values))

    # ---- for the goal runner -----------------------------------------------------------------------------
    def wait_until(self, condition, timeout_s: float) -> Future:
        """A future that becomes True once ``condition()`` holds, False after ``timeout_s`` (polled at 10 Hz on
        the wall clock)."""
        fut, deadline = Future(), time.monotonic() + timeout_s
        timer = None

        def poll() -> None:
            met = condition()
            if met or time.monotonic() > deadline:
                timer.cancel()
                self.destroy_timer(timer)
                if not fut.done():
                    fut.set_result(bool(met))

        timer = wall_timer(self, 0.1, poll)
        return fut


def main(argv: list[str] | None = None) -> int:
    return run_node(PARAMS, ControllerNode, argv, executor="events")  # docs/performance.md: ~2x less CPU


if __name__ == "__main__":
    import sys

    sys.exit(main())
