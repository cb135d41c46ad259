"""The drive bridge, ROS-free: lifecycle transitions, command handling, one Modbus cycle, link supervision.

One :meth:`BridgeCore.cycle` writes every axis's control word, speed reference and heartbeat and the IMU FIFO's
acknowledge, and reads each axis's status, actual speed, encoder, fault code and sample time and the IMU FIFO: with
``layout`` "image" (default) in one function-23 request to the PLC image unit, with "units" in one per device
(:mod:`crane_drive.registers`); a FIFO holding more than one window takes more requests. Time is always passed in (``now``, wall seconds), so tests drive it with an
injected clock. The joint readings are stamped with the PLC's LATCH_TIME of the values, mapped to the wall
clock by the earliest arrival (:class:`~crane_drive.imu_clock.ImuClock` at 1000 counts/s), not with the time of
the read: the PLC latches its encoders on its own scan, so at a read they are 0 to one scan old, and a read-time
stamp turns that age into position jitter (v × age) that the estimator's encoder tracker differentiates into a
false suspension acceleration.

Commands (crane_msgs/AxisCommand, velocity mode only): a value that is NaN/inf refuses the whole command (counted);
a value beyond the axis's rated speed is clamped to it (counted); a command whose stamp is more than
``cmd_timeout_s`` older than ``now`` is dropped (counted); when no accepted command is younger than
``cmd_timeout_s`` the references ramp to zero at the axis's max_acceleration.

Link: any failed request (connect, timeout, Modbus exception, garbage) takes the link down — no readings, so the
node stops publishing joint_states and the controller's state watchdog trips — and the next attempt waits a
back-off doubling from ``reconnect_min_s`` to ``reconnect_max_s``. Reconnecting re-reads the drives before the
cycle resumes; a drive that tripped meanwhile stays tripped until :meth:`request_reset`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

from . import registers as R
from .imu_clock import ImuClock
from .link import Link, LinkError


@dataclass(frozen=True)
class AxisSpec:
    name: str  #: trolley | bridge | hoist
    rated_speed: float  #: m/s, = SPEED_SCALE counts (the crane's limits.max_velocity)
    max_acceleration: float  #: m/s², the bridge's own ramp to zero


def axis_specs(crane_name: str) -> tuple[AxisSpec, ...]:
    """The crane's axes as the bridge drives them; ValueError naming them for force-controlled drives (the bridge
    writes speed references: drive.kind velocity or induction_motor only)."""
    from crane_description import load

    crane = load(crane_name)
    forced = [a.name for a in crane.axes if a.drive.kind == "force"]
    if forced:
        raise ValueError(f"crane: '{crane_name}' has force-controlled drives ({', '.join(forced)}); drive_bridge "
                         "drives velocity drives (drive.kind velocity or induction_motor) only")
    return tuple(AxisSpec(a.name, a.limits.max_velocity, a.limits.max_acceleration) for a in crane.axes)


@dataclass(frozen=True)
class BridgeConfig:
    axes: tuple[AxisSpec, ...]
    cycle_period_s: float = 0.04
    cmd_timeout_s: float = 0.3
    reconnect_min_s: float = 0.1
    reconnect_max_s: float = 2.0
    require_safe_comm_loss: bool = True  #: refuse drives whose comm-loss action does not stop them
    rated_speed_tolerance: float = 0.0015  #: m/s, RATED_SPEED (1 mm/s counts) vs the crane's max_velocity
    stopped_speed: float = 0.005  #: m/s, below which a ramped-down axis counts as stopped
    layout: str = "image"  #: "image": one request per cycle (unit 255); "units": one per device (units 1-4)

    def __post_init__(self) -> None:
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout: {self.layout!r} is not one of {', '.join(LAYOUTS)}")


#: layout -> the IMU drain request after the cycle's first: (unit, FIFO_ACK address, read address, read count, window)
LAYOUTS = {
    "image": (R.IMAGE_UNIT, R.IMAGE_FIFO_ACK, R.IMAGE_IMU_READ_START, R.IMU_HEAD_COUNT
              + R.IMAGE_FIFO_WINDOW * R.IMU_SAMPLE_WORDS, R.IMAGE_FIFO_WINDOW),
    "units": (R.IMU_UNIT, R.IMU_WRITE_START, R.IMU_READ_START, R.IMU_READ_COUNT, R.FIFO_WINDOW),
}


@dataclass
class AxisReading:
    position: float  #: m
    velocity: float  #: m/s (the drive's actual speed)
    status: int
    fault: int
    reference: float  #: m/s written this cycle

    @property
    def tripped(self) -> bool:
        return bool(self.status & R.StatusWord.TRIPPED)

    def status_text(self) -> str:
        if self.tripped:
            return f"tripped: fault {self.fault} {_fault_name(self.fault)}"
        if self.status & R.StatusWord.RUNNING:
            return "running"
        return "ready" if self.status & R.StatusWord.READY else "not ready"


def _fault_name(code: int) -> str:
    try:
        return R.FaultCode(code).name.lower().replace("_", " ")
    except ValueError:
        return "unknown"


@dataclass
class ImuReading:
    stamp: float  #: s, wall clock
    accel: tuple[float, float, float]
    gyro: tuple[float, float, float]


@dataclass
class CycleResult:
    ok: bool
    axes: dict[str, AxisReading] = field(default_factory=dict)
    imu: list[ImuReading] = field(default_factory=list)
    rtt_s: float = 0.0  #: s, wall time of the cycle's requests
    read_time: float = 0.0  #: s, wall time the axis readings belong to (their LATCH_TIME; the joint_states stamp)
    error: str = ""


@dataclass
class Counters:
    refused_mode: int = 0
    refused_nonfinite: int = 0
    refused_inactive: int = 0
    clamped: int = 0
    stale_dropped: int = 0
    link_errors: int = 0
    reconnects: int = 0
    trips: int = 0
    imu_overflows: int = 0


class BridgeCore:
    def __init__(self, config: BridgeConfig, link: Link, clock: Callable[[], float]) -> None:
        """``clock``: wall seconds (time.time in the node; a fake in tests), read around the requests for the
        round-trip time and the read stamp."""
        self.cfg, self.link, self.clock = config, link, clock
        self.axes = {a.name: a for a in config.axes}
        self.state = "unconfigured"  #: unconfigured | inactive | active
        self.link_up = False
        self.stopping = False  #: deactivated: ramping down, RUN still set until stopped
        self.counters = Counters()
        self.last_error = ""
        self.readings: dict[str, AxisReading] = {}
        self.imu_rate = 0.0
        self.imu_variances = (0.0, 0.0)
        self.imu_clock: ImuClock | None = None
        self.sample_clock: ImuClock | None = None  #: LATCH_TIME (ms counter) -> wall clock
        self._ack = 0
        self._heartbeat = 0
        self._refs = {a: 0.0 for a in self.axes}
        self._cmd: dict[str, float] | None = None
        self._cmd_at = -math.inf
        self._reset_pending = False
        self._backoff = config.reconnect_min_s
        self._next_attempt = -math.inf
        self._last_cycle: float | None = None

    # ---- lifecycle ---------------------------------------------------------------------------------------------
    def configure(self, now: float) -> tuple[bool, str]:
        """Connect and read every device; check rated speeds and comm-loss actions. (ok, message)."""
        try:
            self._connect_and_read(now)
        except (LinkError, ValueError) as exc:
            self._link_down(now, str(exc))
            return False, str(exc)
        self.state = "inactive"
        return True, f"connected; drives {', '.join(f'{a}: {r.status_text()}' for a, r in self.readings.items())}"

    def _connect_and_read(self, now: float) -> None:
        self.link.connect()
        problems = []
        blocks, regs, _ = self._exchange(False)  # regs: the IMU's
        for name, spec in self.axes.items():
            block = blocks[name]
            self.readings[name] = self._parse_axis(name, block)
            rated = block[8] * 1e-3
            if abs(rated - spec.rated_speed) > self.cfg.rated_speed_tolerance:
                problems.append(f"{name}: the drive's RATED_SPEED is {rated:g} m/s, the crane's max_velocity "
                                f"{spec.rated_speed:g} m/s (the speed scaling would be wrong)")
            action = block[6]
            if self.cfg.require_safe_comm_loss and action not in R.SAFE_COMM_LOSS_ACTIONS:
                label = R.CommLossAction(action).name if action in iter(R.CommLossAction) else str(action)
                problems.append(f"{name}: the drive's COMM_LOSS_ACTION is {label}: configure the drive to ramp "
                                "to zero and trip (or trip) on communication loss")
        rate = regs[4] * 0.1
        if not rate > 0:
            problems.append("hook IMU: SAMPLE_RATE is 0")
        if problems:
            raise ValueError("; ".join(problems))
        self.imu_rate = rate
        self.imu_variances = (R.words_to_float(regs[5], regs[6]), R.words_to_float(regs[7], regs[8]))
        if self.imu_clock is None or self.imu_clock.rate != rate:
            self.imu_clock = ImuClock(rate, 2 * self.cfg.cycle_period_s + 2.0 / rate)
        if self.sample_clock is None:
            self.sample_clock = ImuClock(1.0 / R.LATCH_TIME_LSB, 2 * self.cfg.cycle_period_s + R.LATCH_TIME_LSB)
        self._ack = regs[1]  # start from the newest sample
        self.link_up = True
        self._backoff = self.cfg.reconnect_min_s

    def activate(self, now: float) -> tuple[bool, str]:
        if self.state != "inactive" or not self.link_up:
            return False, "not configured or the link is down"
        tripped = [f"{a} ({r.status_text()})" for a, r in self.readings.items() if r.tripped]
        if tripped:
            return False, f"drives tripped: {', '.join(tripped)}; call drive/reset_fault first"
        self._refs = {a: 0.0 for a in self.axes}
        self._cmd, self._cmd_at = None, -math.inf
        self.state, self.stopping = "active", False
        return True, "drives enabled"

    def deactivate(self, now: float) -> tuple[bool, str]:
        """Ramp down (RUN stays set until every axis is below stopped_speed), then disable."""
        if self.state != "active":
            return False, "not active"
        self.state, self.stopping = "inactive", True
        self._cmd = None
        return True, "ramping down, then disabling"

    def cleanup(self) -> None:
        self.link.close()
        self.link_up, self.state, self.stopping = False, "unconfigured", False

    def request_reset(self) -> tuple[bool, str]:
        if not self.link_up:
            return False, f"link down ({self.last_error}): cannot reset"
        tripped = {a: r for a, r in self.readings.items() if r.tripped}
        if not tripped:
            return True, "no drive is tripped"
        self._reset_pending = True
        return True, "reset sent to " + ", ".join(f"{a} ({r.status_text()})" for a, r in tripped.items())

    # ---- commands ------------------------------------------------------------------------------------------
    def on_cmd(self, velocity_mode: bool, values: dict[str, float], stamp: float, now: float) -> str:
        """Take a command; '' when accepted (maybe clamped), else why it was refused (counted)."""
        if not velocity_mode:
            self.counters.refused_mode += 1
            return "only velocity mode (AxisCommand.MODE_VELOCITY) drives a velocity drive"
        if self.state != "active":
            self.counters.refused_inactive += 1
            return f"bridge {self.state}: commands are taken only when active"
        bad = [f"{a} = {v}" for a, v in values.items() if a in self.axes and not math.isfinite(v)]
        if bad:
            self.counters.refused_nonfinite += 1
            return f"non-finite value {', '.join(bad)}"
        if now - stamp > self.cfg.cmd_timeout_s:
            self.counters.stale_dropped += 1
            return f"stamp {now - stamp:.3f} s old (cmd_timeout_s {self.cfg.cmd_timeout_s})"
        cmd = {}
        clamped = False
        for a, spec in self.axes.items():
            v = float(values.get(a, 0.0))
            if abs(v) > spec.rated_speed:
                v, clamped = math.copysign(spec.rated_speed, v), True
            cmd[a] = v
        if clamped:
            self.counters.clamped += 1
        self._cmd, self._cmd_at = cmd, now
        return ""

    # ---- the cycle -----------------------------------------------------------------------------------------
    def _control_word(self, name: str, reset: bool) -> int:
        r = self.readings.get(name)
        run = (self.state == "active" or self.stopping) and not (r is not None and r.tripped)
        word = R.ControlWord.enabled() if run else int(R.ControlWord.ON | R.ControlWord.OFF2_N | R.ControlWord.OFF3_N)
        return word | (int(R.ControlWord.RESET) if reset else 0)

    def _axis_words(self, name: str, reset: bool) -> list[int]:
        return [self._control_word(name, reset), R.speed_to_ref(self._refs[name], self.axes[name].rated_speed),
                self._heartbeat]

    def _update_refs(self, now: float) -> None:
        dt = self.cfg.cycle_period_s if self._last_cycle is None else max(0.0, now - self._last_cycle)
        fresh = self.state == "active" and self._cmd is not None and now - self._cmd_at <= self.cfg.cmd_timeout_s
        for a, spec in self.axes.items():
            r = self.readings.get(a)
            if r is not None and r.tripped:
                self._refs[a] = 0.0
            elif fresh:
                self._refs[a] = self._cmd[a]  # type: ignore[index]
            else:  # no (fresh) command, or deactivated: ramp to zero
                step = spec.max_acceleration * dt
                v = self._refs[a]
                self._refs[a] = 0.0 if abs(v) <= step else v - math.copysign(step, v)

    def _parse_axis(self, name: str, regs: Sequence[int]) -> AxisReading:
        rated = self.axes[name].rated_speed
        return AxisReading(position=R.words_to_position(regs[2], regs[3]), velocity=R.ref_to_speed(regs[1], rated),
                           status=regs[0], fault=regs[4], reference=self._refs[name])

    def _exchange(self, reset: bool) -> tuple[dict[str, list[int]], list[int], float]:
        """The cycle's first requests: every axis's write block and the FIFO acknowledge written, every axis's read
        block and the IMU's (head + first FIFO window) read. (axis read blocks, IMU read block, wall time of the
        first answer: the axes' sample time.)"""
        if self.cfg.layout == "image":
            words = [0] * R.IMAGE_WRITE_COUNT
            for name in self.axes:
                at = R.IMAGE_AXIS_WRITE[name] - R.IMAGE_WRITE_START
                words[at:at + R.AXIS_WRITE_COUNT] = self._axis_words(name, reset)
            words[R.IMAGE_FIFO_ACK - R.IMAGE_WRITE_START] = self._ack
            regs = self.link.transact(R.IMAGE_UNIT, R.IMAGE_WRITE_START, words, R.IMAGE_READ_START,
                                      R.IMAGE_READ_COUNT)
            arrived = self.clock()
            axes = {}
            for name in self.axes:
                at = R.IMAGE_AXIS_READ[name] - R.IMAGE_READ_START
                axes[name] = regs[at:at + R.AXIS_READ_COUNT]
            return axes, regs[R.IMAGE_IMU_READ_START - R.IMAGE_READ_START:], arrived
        axes, arrived = {}, 0.0
        for name in self.axes:
            axes[name] = self.link.transact(R.AXIS_UNITS[name], R.AXIS_WRITE_START, self._axis_words(name, reset),
                                            R.AXIS_READ_START, R.AXIS_READ_COUNT)
            arrived = arrived or self.clock()  # the first axis's: one PLC scan latches every axis
        imu = self.link.transact(R.IMU_UNIT, R.IMU_WRITE_START, [self._ack], R.IMU_READ_START, R.IMU_READ_COUNT)
        return axes, imu, arrived

    def cycle(self, now: float) -> CycleResult:
        """One bridge cycle at wall time ``now``: write references, read everything (or try to reconnect)."""
        if self.state == "unconfigured":
            return CycleResult(False, error="unconfigured")
        if not self.link_up:
            if now < self._next_attempt:
                return CycleResult(False, error=self.last_error)
            try:
                self._connect_and_read(now)
            except (LinkError, ValueError) as exc:
                self._link_down(now, f"reconnect failed: {exc}")
                return CycleResult(False, error=self.last_error)
            self.counters.reconnects += 1
        self._update_refs(now)
        self._last_cycle = now
        self._heartbeat = (self._heartbeat + 1) & 0xFFFF
        reset, self._reset_pending = self._reset_pending, False
        t0 = self.clock()
        try:
            blocks, imu_regs, first_read = self._exchange(reset)
            axes = {name: self._parse_axis(name, regs) for name, regs in blocks.items()}
            sample = next(iter(blocks.values()))[9]  # LATCH_TIME (one PLC scan latches every axis)
            assert self.sample_clock is not None
            read_time = self.sample_clock.stamps([sample], first_read)[0]
            imu = self._drain_imu(imu_regs, self.clock())
        except LinkError as exc:
            self._link_down(now, f"{exc.kind}: {exc.detail}")
            return CycleResult(False, error=self.last_error)
        rtt = self.clock() - t0
        for a, r in axes.items():
            was = self.readings.get(a)
            if r.tripped and not (was is not None and was.tripped):
                self.counters.trips += 1
        self.readings = axes
        if self.stopping and all(abs(r.velocity) < self.cfg.stopped_speed and abs(self._refs[a]) == 0.0
                                 for a, r in axes.items()):
            self.stopping = False  # ramped down: RUN is cleared from the next cycle on
        return CycleResult(True, axes, imu, rtt, read_time)

    def _drain_imu(self, regs: list[int], read_time: float) -> list[ImuReading]:
        """The samples of the IMU read block ``regs`` (the cycle's first), and of more requests while the FIFO holds
        more than a window (up to 8 windows per cycle)."""
        out: list[ImuReading] = []
        unit, ack_address, address, count_words, size = LAYOUTS[self.cfg.layout]
        for request in range(8):
            if request:
                regs = self.link.transact(unit, ack_address, [self._ack], address, count_words)
            overflows = regs[3]
            self.counters.imu_overflows = overflows
            count = regs[2]
            window = []
            base = R.IMU_HEAD_COUNT
            for k in range(min(count, size)):
                words = regs[base + k * R.IMU_SAMPLE_WORDS: base + (k + 1) * R.IMU_SAMPLE_WORDS]
                window.append(R.decode_imu_sample(words))
            if not window:
                break
            assert self.imu_clock is not None
            stamps = self.imu_clock.stamps([c for c, _, _ in window], read_time)
            out += [ImuReading(s, a, g) for s, (_, a, g) in zip(stamps, window)]
            self._ack = window[-1][0]
            if count <= size:
                # acknowledge what this read took with the next cycle's first request
                break
        return out

    def _link_down(self, now: float, why: str) -> None:
        self.counters.link_errors += 1
        self.link.close()
        self._refs = {a: 0.0 for a in self.axes}  # a drive that comes back starts from standstill
        self.link_up = False
        self.last_error = why
        self._next_attempt = now + self._backoff
        self._backoff = min(self.cfg.reconnect_max_s, self._backoff * 2)
