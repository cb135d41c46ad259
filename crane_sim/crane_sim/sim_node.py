"""``sim_node`` — the simulated crane plant as a ROS 2 node (a thin adapter over
:class:`crane_sim.simulator.CraneSimulator`).

Publishes (namespace ``/crane``): ``joint_states`` (sensor_msgs/JointState: trolley, bridge, hoist encoders),
``hook/imu`` (sensor_msgs/Imu, frame from the crane's imu.frame_id), ``state_truth`` (crane_msgs/CraneState),
``visualization`` (visualization_msgs/MarkerArray) and ``/clock``. Subscribes ``cmd`` (crane_msgs/AxisCommand).
Services: ``reset`` (crane_msgs/srv/ResetSim), ``sim/stop`` (std_srvs/Trigger: stop stepping, hold the state;
``stop`` is the controller's controlled stop).

Time: ``mode:=lockstep`` (default) publishes the state of t_k, waits for the ``cmd`` whose stamp is t_k, then
integrates to t_{k+1}. Until the first answer arrives it waits quietly (one INFO line names the topic and the
stamp it waits for); after that, a state not answered within ``cmd_timeout_s`` is a timeout: the last command is
held, the timeout counted and warned (throttled) and the sim steps. ``mode:=realtime`` steps on a wall-clock timer
every control_period with the latest command; /diagnostics warns when it runs slower than
``realtime_warn_factor`` × real time. Invalid commands (NaN/inf, unknown mode) are rejected, counted, logged at
most once per second, and the last valid command is held. An axis that runs into its end stop (rail buffer,
:mod:`crane_sim.end_stops`) is warned about and counted in /diagnostics.

Parameters: one table, :data:`crane_sim.params.PARAMS` (``sim_node --help`` prints it); an unknown name, a wrong
type or an out-of-range value exits with code 2 and a message naming it. Spun by rclpy's SingleThreadedExecutor; SIGINT
and SIGTERM end it cleanly in every mode.
"""
from __future__ import annotations

import math
import sys
import time

from builtin_interfaces.msg import Time
from crane_description.ros_params import declare_parameters, run_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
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

#: joint_states and state_truth: reliable and transient-local, so a node that starts late (a controller, the
#: planner) still gets the current lockstep state, which is only published once (a late joiner gets as many older
#: states as its own reader depth; the controller answers only the newest stamp). Writer depths: a KEEP_LAST writer
#: drops samples no reader has acknowledged once its history is full, so a reader outside the lockstep loop (the
#: recorder) whose receive thread is starved under load loses messages after depth samples; 500 states and 2000
#: IMU samples are 10 s of sim time at a 20 ms period and a 200 Hz IMU
STATE_QOS = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
IMU_DEPTH = 2000
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

_MODES = {AxisCommand.MODE_VELOCITY: "velocity", AxisCommand.MODE_ACCELERATION: "acceleration",
          AxisCommand.MODE_FORCE: "force"}

def _stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__("sim_node", namespace="crane")
        p = declare_parameters(self, PARAMS)  # typed, ranged, read-only; ValueError names the parameter
        self.mode = p["mode"]
        self.config = config_from_params(p)
        self.sim = CraneSimulator(self.config)  # validates; ValueError names the field
        self.cmd_timeout_s = p["cmd_timeout_s"]
        self.max_steps = p["max_steps"]
        self.publish_markers = p["publish_visualization"]
        self.marker_period_s = p["visualization_period_s"]
        self.world_frame = p["world_frame"]
        self.realtime_warn_factor = p["realtime_warn_factor"]
        self.rejected = 0
        self.timeouts = 0
        self.stopped = False
        self.answered = False  #: lockstep: a cmd answered a state (timeouts count only from then on)
        self._waiting_since = time.monotonic()
        self._next_marker_t = 0.0

        self.joint_pub = self.create_publisher(JointState, "joint_states", STATE_QOS)
        self.imu_pub = self.create_publisher(Imu, "hook/imu", IMU_DEPTH)
        self.truth_pub = self.create_publisher(CraneState, "state_truth", STATE_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, "visualization", LATCHED_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10)
        self.create_subscription(AxisCommand, "cmd", self._on_cmd, 10)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_timer(1.0, self._publish_diagnostics)  # wall clock: health is reported even when stepping waits
        self._wall_start, self._sim_start = time.monotonic(), 0.0
        self._rate_mark = (self._wall_start, 0.0)  # (wall, sim) at the last diagnostics: recent realtime factor
        self.create_service(ResetSim, "reset", self._on_reset)
        # sim/stop, not stop: `stop` is the controller's controlled stop (docs/architecture.md interfaces)
        self.create_service(Trigger, "sim/stop", self._on_stop)
        self.messages = StateMessages(self.sim, self.world_frame)
        period = self.config.control_period
        if self.mode == "realtime":
            self.create_timer(period, self._realtime_tick)
        else:
            self.create_timer(min(0.05, self.cmd_timeout_s / 4), self._lockstep_watchdog)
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

    def _on_cmd(self, msg: AxisCommand) -> None:
        mode = _MODES.get(msg.mode)
        if mode is None:
            self._reject(f"unknown mode {msg.mode} (valid: {', '.join(f'{k}={v}' for k, v in _MODES.items())})")
            return
        try:
            self.sim.command(mode, {"trolley": msg.trolley, "bridge": msg.bridge, "hoist": msg.hoist})
        except ValueError as exc:
            self._reject(str(exc))
            return
        if self.mode == "lockstep" and not self.stopped:
            if _ns(msg.header.stamp) == self._state_ns():
                if not self.answered:
                    self.answered = True
                    self.get_logger().info(f"lockstep: first cmd answered t = {self.sim.t:.3f} s; stepping")
                self._advance()
            # a cmd answering another stamp is taken as the held command but does not step the sim

    def _state_ns(self) -> int:
        return int(round(self.sim.t * 1e9))

    # ---- stepping ----------------------------------------------------------------------------------------
    def _advance(self) -> None:
        if self.max_steps and self.sim.k >= self.max_steps:
            if not self.stopped:
                self.stopped = True
                self.get_logger().info(f"max_steps {self.max_steps} reached at t = {self.sim.t:.3f} s; holding")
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
        if self.stopped or not self.answered or time.monotonic() - self._waiting_since < self.cmd_timeout_s:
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
        self.stopped = False
        self._next_marker_t = 0.0
        self._publish_state(self.sim.take_imu())
        self._waiting_since = time.monotonic()
        res.success, res.message = True, f"reset to {'rest' if req.to_rest else 'the given state'} at t = 0"
        return res

    def _on_stop(self, req: Trigger.Request, res: Trigger.Response) -> Trigger.Response:
        self.stopped = True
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
        st = DiagnosticStatus(name="crane_sim: sim_node", hardware_id=self.config.crane)
        problems = [m for m, bad in (("rejected commands", self.rejected), ("lockstep timeouts", self.timeouts),
                                     (f"slower than real time ({factor:.2f}x)", slow),
                                     ("end stop hits", hits)) if bad]
        st.level = DiagnosticStatus.WARN if problems else DiagnosticStatus.OK
        st.message = "stopped" if self.stopped else ("; ".join(problems) if problems else
                                                      "waiting for the first cmd" if self.mode == "lockstep"
                                                      and not self.answered else "running")
        wall = time.monotonic() - self._wall_start
        st.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ("sim_time_s", f"{self.sim.t:.3f}"), ("steps", self.sim.k), ("mode", self.mode),
            ("model", self.sim.model_name), ("rejected_commands", self.rejected), ("cmd_timeouts", self.timeouts),
            ("realtime_factor", f"{factor:.2f}"),
            ("realtime_factor_since_start", f"{(self.sim.t - self._sim_start) / wall:.2f}" if wall > 0 else "0"),
            ("end_stop_hits", hits),
            ("end_stop_contact", ",".join(sorted(self.sim.plant.in_contact())) or "none"))]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(arr)

    # ---- publishing --------------------------------------------------------------------------------------
    def _publish_state(self, imu_samples) -> None:
        if not self.context.ok():
            return  # shutting down (SIGINT/SIGTERM): no publishing on a finished context
        t = self.sim.t
        msgs = self.messages
        stamp = _stamp(t)
        self.clock_pub.publish(Clock(clock=stamp))
        for sample in imu_samples:
            self.imu_pub.publish(msgs.imu(sample, _stamp(sample.stamp)))
        self.joint_pub.publish(msgs.joints(stamp))
        self.truth_pub.publish(msgs.truth(stamp))
        if self.publish_markers and t + 1e-9 >= self._next_marker_t:
            self.marker_pub.publish(msgs.markers(stamp))
            self._next_marker_t = t + self.marker_period_s


def main(argv: list[str] | None = None) -> int:
    """``sim_node``: strict parameters (``--help``, unknown names exit 2), clean SIGINT/SIGTERM.

    SingleThreadedExecutor: rclpy.experimental.EventsExecutor's ``spin()`` (Jazzy wheels) fires no timers
    (0 calls of a 50 Hz timer in 2 s; ``spin_once`` does fire them) and does not return after shutdown, so a
    realtime sim_node never stepped and ignored SIGTERM."""
    return run_node(PARAMS, SimNode, argv, executor="single")


if __name__ == "__main__":
    sys.exit(main())
