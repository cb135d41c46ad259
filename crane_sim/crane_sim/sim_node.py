"""``sim_node`` — the simulated crane plant as a ROS 2 node (a thin adapter over
:class:`crane_sim.simulator.CraneSimulator`).

Publishes (namespace ``/crane``): ``joint_states`` (sensor_msgs/JointState: trolley, bridge, hoist encoders),
``hook/imu`` (sensor_msgs/Imu, frame from the crane's imu.frame_id), ``state_truth`` (crane_msgs/CraneState),
``visualization`` (visualization_msgs/MarkerArray) and ``/clock``. Subscribes ``cmd`` (crane_msgs/AxisCommand).
Services: ``reset`` (crane_msgs/srv/ResetSim), ``sim/stop`` (std_srvs/Trigger: stop stepping, hold the state;
``stop`` is the controller's controlled stop). ``max_steps`` and ``end_time_s`` end stepping the same way;
``end_time_s`` may be set while the sim runs (its ``set_parameters`` service: the run tools set the end of their
window).

Time (docs/architecture.md "Time", the one description of the protocol): ``mode:=lockstep`` (default) publishes
the state of t_k (IMU samples, joint_states, state_truth, /clock) and steps to t_{k+1} when the ``cmd`` stamped t_k
arrives — no sooner than ``real_time_factor`` allows (1.0: as fast as a real crane; 0: as fast as the loop
answers). A cmd stamped otherwise is not applied (counted as stale). Nothing steps until the first answer; after
it, a state not answered within ``cmd_timeout_s`` of wall time is a timeout (counted, warned): the sim steps
holding the last command. ``mode:=realtime`` steps on a wall-clock timer every control_period with the newest
command; /diagnostics warns when it runs slower than ``realtime_warn_factor`` × real time. Invalid commands (NaN/inf, unknown mode) are rejected, counted, logged at
most once per second, and the last valid command is held. An axis that runs into its end stop (rail buffer,
:mod:`crane_sim.end_stops`) is warned about and counted in /diagnostics.

Parameters: one table, :data:`crane_sim.params.PARAMS` (``sim_node --help`` prints it); an unknown name, a wrong
type or an out-of-range value exits with code 2 and a message naming it. Spun by rclpy's EventsExecutor
(:func:`crane_description.ros_params.run_node`); SIGINT and SIGTERM end it cleanly in every mode.
"""
from __future__ import annotations

import math
import sys
import time

from crane_description.cdr import Codec
from crane_description.ros_common import NS, diagnostics, stamp_ns, to_stamp, wall_timer
from crane_description.ros_params import declare_parameters, on_set_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from crane_msgs.msg import AxisCommand, CraneState
from crane_msgs.srv import ResetSim

from .params import PARAMS, config_from_params
from .sim_messages import StateMessages
from .simulator import CraneSimulator

#: every loop topic is reliable and transient-local (docs/architecture.md "Time"): a node that starts late gets
#: the history, so start-up order cannot matter and nothing is lost to DDS matching. Writer depths: a KEEP_LAST
#: writer drops samples no reader has acknowledged once its history is full, so a reader whose receive thread is
#: starved (the recorder under load) would lose them; 500 states and 2000 IMU samples are 10 s of sim time at a
#: 20 ms period and a 200 Hz IMU
STATE_QOS = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
IMU_QOS = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: cmd is read twice: transient-local, so an answer a controller published before this subscription matched is
#: still delivered (the loop cannot stall at start-up), and volatile, so a volatile publisher (a drive test tool,
#: `ros2 topic pub`) is matched too (a transient-local reader refuses it); a command that comes twice is applied once
CMD_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
CMD_VOLATILE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

CMD_CDR = Codec(AxisCommand)
DIAGNOSTICS_PERIOD_S = 1.0
_MODES = {AxisCommand.MODE_VELOCITY: "velocity", AxisCommand.MODE_ACCELERATION: "acceleration",
          AxisCommand.MODE_FORCE: "force"}


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__("sim_node", namespace="crane")
        p = declare_parameters(self, PARAMS)  # typed, ranged, read-only; ValueError names the parameter
        self.mode = p["mode"]
        self.config = config_from_params(p)
        self.sim = CraneSimulator(self.config)  # validates; ValueError names the field
        self.cmd_timeout_s = p["cmd_timeout_s"]
        self.real_time_factor = p["real_time_factor"]
        self.stale = 0  #: lockstep: cmds stamped with another state's time (not applied)
        self._pace: tuple[float, float] | None = None  #: (wall, sim) anchor of the real_time_factor pacing
        self._pace_timer = None  #: one wall timer, re-armed for each paced step (creating one per step costs more)
        self._pacing = False  #: the pace timer is armed: a step is due at its expiry
        self.max_steps = p["max_steps"]
        self.end_time_s = p["end_time_s"]
        on_set_parameters(self, PARAMS, {"end_time_s": self._set_end_time})
        self.publish_markers = p["publish_visualization"]
        self.marker_period_s = p["visualization_period_s"]
        self.world_frame = p["world_frame"]
        self.realtime_warn_factor = p["realtime_warn_factor"]
        self.rejected = 0
        self.timeouts = 0
        self.stop_reason = ""  #: what ended stepping ('' while it goes on): sim/stop, max_steps or end_time_s
        self.answered = False  #: lockstep: a cmd answered a state (timeouts count only from then on)
        self._stepped_for: int | None = None  #: lockstep: the state stamp (ns) whose answer was acted on
        self._waiting_since = time.monotonic()
        self._next_marker_t = 0.0
        self._last_cmd_raw = b""

        self.joint_pub = self.create_publisher(JointState, "joint_states", STATE_QOS)
        self.imu_pub = self.create_publisher(Imu, "hook/imu", IMU_QOS)
        self.truth_pub = self.create_publisher(CraneState, "state_truth", STATE_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, "visualization", LATCHED_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10)
        # a volatile publisher is taken by the volatile twin: the transient-local reader's "incompatible QoS"
        # warning about it would be noise (replaced by a debug line)
        quiet = SubscriptionEventCallbacks(incompatible_qos=lambda _e: self.get_logger().debug(
            "cmd: a volatile publisher, read by the volatile subscription"))
        # taken raw and decoded by crane_description.cdr (no Python message objects: docs/performance.md)
        self.create_subscription(AxisCommand, "cmd", self._on_cmd_raw, CMD_QOS, event_callbacks=quiet, raw=True)
        self.create_subscription(AxisCommand, "cmd", self._on_cmd_raw, CMD_VOLATILE_QOS, raw=True)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        wall_timer(self, DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)  # also while stepping waits
        self._wall_start, self._sim_start = time.monotonic(), 0.0
        self._rate_mark = (self._wall_start, 0.0)  # (wall, sim) at the last diagnostics: recent realtime factor
        self.create_service(ResetSim, "reset", self._on_reset)
        # sim/stop, not stop: `stop` is the controller's controlled stop (docs/architecture.md interfaces)
        self.create_service(Trigger, "sim/stop", self._on_stop)
        self.messages = StateMessages(self.sim, self.world_frame)
        period = self.config.control_period
        if self.mode == "realtime":
            wall_timer(self, period, self._realtime_tick)
        else:
            # polled at an eighth of the timeout (at least 50 ms): a timeout is seen within 1/8 of it late
            wall_timer(self, max(0.05, self.cmd_timeout_s / 8), self._lockstep_watchdog)
        self.get_logger().info(
            f"crane '{self.config.crane}', model '{self.sim.model_name}', axes {', '.join(self.sim.axes)}, "
            f"{self.mode}, control period {period} s, physics {self.config.physics_dt} s")
        if self.mode == "lockstep":
            self.get_logger().info(
                f"lockstep: waiting for the first crane_msgs/AxisCommand on {self.resolve_topic_name('cmd')} "
                f"with header.stamp = the published state's stamp (t = {self.sim.t:.3f} s); "
                "nothing steps until a controller answers")
        self._publish_state(self.sim.take_imu())

    # ---- commands ----------------------------------------------------------------------------------------
    def _reject(self, why: str) -> None:
        self.rejected += 1
        self.get_logger().warning(f"cmd rejected ({self.rejected} so far): {why}; holding the last valid command",
                                  throttle_duration_sec=1.0)

    def _on_cmd_raw(self, raw: bytes) -> None:
        if raw == self._last_cmd_raw:
            return  # the twin (the other reader's copy) of the command just handled
        self._last_cmd_raw = raw
        sec, nanosec, _frame, mode, trolley, bridge, hoist = CMD_CDR.decode(raw)
        self._on_cmd(sec * NS + nanosec, mode, trolley, bridge, hoist)

    def _on_cmd(self, stamp: int, mode_id: int, trolley: float, bridge: float, hoist: float) -> None:
        mode = _MODES.get(mode_id)
        if mode is None:
            self._reject(f"unknown mode {mode_id} (valid: {', '.join(f'{k}={v}' for k, v in _MODES.items())})")
            return
        lockstep = self.mode == "lockstep"
        if lockstep and stamp != self._state_ns():
            if stamp != self._stepped_for and self.answered:  # (not the twin of the answer just acted on, nor
                self.stale += 1                                # an old run's history before the first answer)
            return
        if lockstep and (self.stopped or self._stepped_for == stamp):
            return  # a repeat of the answer already acted on
        try:
            self.sim.command(mode, {"trolley": trolley, "bridge": bridge, "hoist": hoist})
        except ValueError as exc:
            self._reject(str(exc))
            return
        if lockstep:
            if not self.answered:
                self.answered = True
                self.get_logger().info(f"lockstep: first cmd answered t = {self.sim.t:.3f} s; stepping")
            self._stepped_for = stamp
            self._paced_advance()

    def _state_ns(self) -> int:
        return stamp_ns(self.sim.t)

    def _paced_advance(self) -> None:
        """Step now, or when ``real_time_factor`` allows (a one-shot wall timer; nothing busy-waits)."""
        r = self.real_time_factor
        if r <= 0:
            self._advance()
            return
        now = time.monotonic()
        if self._pace is None or now - self._due(r) > 0.5:  # start, or fell behind by more than 0.5 s: re-anchor
            self._pace = (now, self.sim.t)
        delay = self._due(r) - now
        if delay <= 0:
            self._advance()
            return
        if self._pace_timer is None:
            self._pace_timer = wall_timer(self, delay, self._paced_tick)
        else:
            self._pace_timer.timer_period_ns = max(1, int(delay * 1e9))
            self._pace_timer.reset()
        self._pacing = True

    def _due(self, r: float) -> float:
        """Wall time at which the next step is due."""
        wall0, sim0 = self._pace
        return wall0 + (self.sim.t + self.config.control_period - sim0) / r

    def _paced_tick(self) -> None:
        due = self._pacing  # (a tick already queued when a reset cancelled the step is not a step)
        self._cancel_pace_timer()
        if due and not self.stopped and self.context.ok():
            self._advance()

    def _cancel_pace_timer(self) -> None:
        if self._pace_timer is not None:
            self._pace_timer.cancel()
        self._pacing = False

    # ---- stepping ----------------------------------------------------------------------------------------
    @property
    def stopped(self) -> bool:
        """Stepping has ended (sim/stop, max_steps or end_time_s) until a reset."""
        return bool(self.stop_reason)

    def _set_end_time(self, value: float) -> None:
        self.end_time_s = value
        self.get_logger().info(f"end_time_s set to {value:g} s at t = {self.sim.t:.3f} s"
                               + ("" if value <= 0 or self.sim.t < value - 1e-9 else ": holding from the next step"))

    def _end_reached(self) -> str:
        """Why stepping ends here ('' while it goes on): ``max_steps`` or ``end_time_s`` reached."""
        if self.max_steps and self.sim.k >= self.max_steps:
            return f"max_steps {self.max_steps}"
        if self.end_time_s > 0 and self.sim.t >= self.end_time_s - 1e-9:
            return f"end_time_s {self.end_time_s:g} s"
        return ""

    def _advance(self) -> None:
        why = self._end_reached()
        if why:
            if not self.stopped:
                self.stop_reason = f"{why} reached"
                self.get_logger().info(f"{why} reached at t = {self.sim.t:.3f} s; holding until a reset")
            return
        out = self.sim.step()
        for axis in out.end_stop_hits:
            lim = self.sim.crane.axis(axis).limits
            self.get_logger().warning(
                f"{axis} hit its end stop at t = {self.sim.t:.3f} s (travel {lim.position_min:g} .. "
                f"{lim.position_max:g} m, {self.sim.end_stop_hits[axis]} hits so far); the buffer holds it")
        self._publish_state(out.imu)
        self._waiting_since = time.monotonic()

    def _lockstep_watchdog(self) -> None:
        """Before the first answer: wait quietly (the start-up INFO line says for what). After it: a missing
        answer is a timeout — counted, warned (throttled), and the sim steps holding the last command."""
        if (self.stopped or not self.answered or self._pacing
                or time.monotonic() - self._waiting_since < self.cmd_timeout_s):
            return
        self.timeouts += 1
        self.get_logger().warning(f"no cmd for t = {self.sim.t:.3f} s within {self.cmd_timeout_s} s "
                                  f"({self.timeouts} timeouts); holding the last command",
                                  throttle_duration_sec=1.0)
        self._advance()

    def _realtime_tick(self) -> None:
        if not self.stopped and self.context.ok():
            self._advance()

    # ---- services ----------------------------------------------------------------------------------------
    def _on_reset(self, req: ResetSim.Request, res: ResetSim.Response) -> ResetSim.Response:
        state = None
        if not req.to_rest:
            s = req.state
            state = {k: getattr(s, k) for k in ("trolley", "trolley_velocity", "bridge", "bridge_velocity",
                                                 "rope_length", "sway_x", "sway_y", "sway_x_rate", "sway_y_rate",
                                                 "load_sway_x", "load_sway_y", "load_sway_x_rate",
                                                 "load_sway_y_rate")}
            bad = [k for k, v in state.items() if not math.isfinite(v)]
            if bad:
                res.success, res.message = False, f"state.{bad[0]}: must be finite"
                return res
        try:
            self.sim.reset(state)
        except (ValueError, KeyError) as exc:
            res.success, res.message = False, str(exc)
            return res
        self._wall_start, self._sim_start = time.monotonic(), 0.0
        self._rate_mark = (self._wall_start, 0.0)
        self._cancel_pace_timer()
        self._pace, self._stepped_for, self._last_cmd_raw = None, None, b""
        self.stop_reason = ""
        self._next_marker_t = 0.0
        self._publish_state(self.sim.take_imu())
        self._waiting_since = time.monotonic()
        res.success, res.message = True, f"reset to {'rest' if req.to_rest else 'the given state'} at t = 0"
        return res

    def _on_stop(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.stop_reason = "sim/stop called"
        res.success, res.message = True, f"simulation stopped at t = {self.sim.t:.3f} s (reset to restart)"
        return res

    def realtime_factor(self) -> float:
        """Sim seconds per wall second since the last diagnostics message (the recent rate)."""
        now = time.monotonic()
        wall0, sim0 = self._rate_mark
        self._rate_mark = (now, self.sim.t)
        return (self.sim.t - sim0) / (now - wall0) if now > wall0 else 0.0

    def _publish_diagnostics(self) -> None:
        if not self.context.ok():
            return
        factor = self.realtime_factor()
        slow = self.mode == "realtime" and not self.stopped and factor < self.realtime_warn_factor
        hits = sum(self.sim.end_stop_hits.values())
        problems = [m for m, bad in (("rejected commands", self.rejected), ("lockstep timeouts", self.timeouts),
                                     (f"slower than real time ({factor:.2f}x)", slow),
                                     ("end stop hits", hits)) if bad]
        message = f"stopped ({self.stop_reason})" if self.stopped else ("; ".join(problems) if problems else
                                                  "waiting for the first cmd" if self.mode == "lockstep"
                                                  and not self.answered else "running")
        wall = time.monotonic() - self._wall_start
        values = (("sim_time_s", f"{self.sim.t:.3f}"), ("steps", self.sim.k), ("mode", self.mode),
                  ("real_time_factor", self.real_time_factor), ("model", self.sim.model_name),
                  ("rejected_commands", self.rejected), ("cmd_timeouts", self.timeouts),
                  ("stale_commands", self.stale), ("realtime_factor", f"{factor:.2f}"),
                  ("realtime_factor_since_start", f"{(self.sim.t - self._sim_start) / wall:.2f}" if wall > 0 else "0"),
                  ("end_stop_hits", hits),
                  ("end_stop_contact", ",".join(sorted(self.sim.plant.in_contact())) or "none"))
        self.diag_pub.publish(diagnostics(self, "crane_sim: sim_node", self.config.crane,
                                          "warn" if problems else "ok", message, values))

    # ---- publishing --------------------------------------------------------------------------------------
    def _publish_state(self, imu_samples) -> None:
        if not self.context.ok():
            return  # shutting down (SIGINT/SIGTERM): no publishing on a finished context
        t = self.sim.t
        msgs = self.messages  # serialized here (crane_description.cdr): no Python message objects
        # the loop's inputs first, /clock last (docs/architecture.md "One lockstep step": the protocol reads no
        # node clock)
        for sample in imu_samples:
            self.imu_pub.publish(msgs.imu_bytes(sample))
        self.joint_pub.publish(msgs.joints_bytes(t))
        self.truth_pub.publish(msgs.truth_bytes(t))
        self.clock_pub.publish(msgs.clock_bytes(t))
        if self.publish_markers and t + 1e-9 >= self._next_marker_t:
            self.marker_pub.publish(msgs.markers(to_stamp(t)))
            self._next_marker_t = t + self.marker_period_s


def main(argv: list[str] | None = None) -> int:
    """``sim_node``: strict parameters (``--help``, unknown names exit 2), clean SIGINT/SIGTERM.

    EventsExecutor (run_node spins it through ``spin_until_future_complete``: its ``spin()`` in the Jazzy wheels
    fires no timers and does not return after shutdown): a timer callback costs 63-114 µs of CPU against 728 µs
    in the SingleThreadedExecutor (docs/performance.md "Idle stack")."""
    return run_node(PARAMS, SimNode, argv, executor="events")


if __name__ == "__main__":
    sys.exit(main())
