"""The simulated crane as the sim node sees it: plant + drives + hook IMU + encoders + faults, stepped one control
period at a time. ROS-free; :mod:`crane_sim.sim_node` only translates messages.

Commands (crane_msgs/AxisCommand modes), per axis:

- ``force`` [N]: applied directly to the axis, clipped to ±max_force (the plant's force input);
- ``acceleration`` [m/s²]: prescribed axis acceleration (kinematic input), clipped to ±max_acceleration;
- ``velocity`` [m/s]: through the axis's drive model from crane_description (``drive.kind``: ``velocity`` →
  lag + acceleration limit + N:1 speed quantizer ([imu2020], [kress]); ``induction_motor`` → flux model with speed
  control
  ([alfares]); ``force`` → the ideal velocity drive with the axis's acceleration limit).

Axes without a command keep their last one (initially: zero velocity for travel axes, a braked hoist).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
from crane_description import Crane

from .disturbances import Gust, PayloadMassChange, WindForce
from .drives import AxisState, VelocityDrive, make_drive
from .faults import Dropout, FrozenValue, NanBurst
from .numeric_model import ACCELERATION, FORCE, AxisInput
from .validation import check_rope_length, default_model, load_crane, resolve_model  # noqa: F401 (re-export)
from .plant import Plant, make_plant
from .stepper import DriveCommand, MotorCommand
from .sensors import Encoder, EncoderReading, HookImu, ImuSample, imu_spec

COMMAND_MODES = ("velocity", "acceleration", "force")


Windows = Sequence[tuple[float, float]]


@dataclass(frozen=True)
class SimConfig:
    """Everything the simulated crane needs; every field is a sim_node parameter of the same name."""

    crane: str = "hoang_lab"  #: crane_description name (optionally name:variant)
    model: str = "auto"  #: planar | planar_hoist | gantry_3d | double_pendulum; auto (or '') = the richest
    physics_dt: float = 1e-3  #: s, fixed inner integration step (RK4)
    control_period: float = 0.01  #: s, one lockstep step / realtime timer period (multiple of physics_dt)
    rope_length: float = 0.0  #: m, initial rope length (0 = the crane's nominal)
    imu_rate: float = 0.0  #: Hz (0 = the crane's imu.rate)
    imu_noise: bool = True  #: white noise + bias random walk of the crane's IMU class
    imu_latency_samples: int = 1  #: output delay in IMU samples
    seed: int = 0  #: random seed of all noise
    encoder_resolution: float = 1e-4  #: m per count of every joint encoder
    initial_sway_x: float = 0.0  #: rad, initial rope angle in x-z (disturbance "initial swing")
    initial_sway_y: float = 0.0  #: rad
    imu_dropout: tuple[tuple[float, float], ...] = ()  #: s, windows without IMU samples
    imu_nan_burst: tuple[tuple[float, float], ...] = ()  #: s, windows whose IMU samples are NaN
    encoder_freeze: tuple[float, float] | None = None  #: s, (start, end) during which encoders repeat a value
    quantizer_mode: str = "round"  #: [kress] speed quantizer of velocity drives: round | floor
    wind_force: tuple[float, float, float] = (0.0, 0.0, 0.0)  #: N, steady world-frame wind force on the payload
    wind_turbulence_std: float = 0.0  #: N, std of the Gauss–Markov turbulence force per axis
    wind_correlation_time: float = 5.0  #: s, turbulence correlation time
    wind_gusts: tuple[tuple[float, float, float, float, float], ...] = ()  #: (t0 s, duration s, Fx, Fy, Fz N)
    payload_mass_change_time: float = 0.0  #: s, when the payload mass changes (with payload_mass_change > 0)
    payload_mass_change: float = 0.0  #: kg, the new payload mass (0 = no change)
    #: s, dead time between a command and the drive acting on it (a real drive's bus + servo-cycle latency);
    #: a multiple of physics_dt, applied exactly (a command takes effect mid-period when it is not a multiple
    #: of control_period)
    command_latency: float = 0.0

    def validate(self, crane: Crane | None = None) -> Crane:
        """Raise ValueError naming the first invalid field; returns the loaded crane. ``crane``: the description
        ``load_crane(self.crane)`` gives, already loaded by the caller (a sweep parses each crane once)."""
        crane = load_crane(self.crane) if crane is None else crane
        resolve_model(crane, self.model)
        for name in ("physics_dt", "control_period", "encoder_resolution"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
        n = self.control_period / self.physics_dt
        if abs(n - round(n)) > 1e-6 * max(1.0, n) or round(n) < 1:
            raise ValueError(f"control_period: {self.control_period} s must be a multiple of physics_dt "
                             f"{self.physics_dt} s")
        for name in ("imu_rate", "rope_length"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be >= 0 (0 = crane default), got {v!r}")
        check_rope_length(crane, self.rope_length)
        if self.imu_latency_samples < 0:
            raise ValueError(f"imu_latency_samples: must be >= 0, got {self.imu_latency_samples}")
        for name in ("initial_sway_x", "initial_sway_y"):
            v = getattr(self, name)
            if not (math.isfinite(v) and abs(v) < math.pi / 2):
                raise ValueError(f"{name}: must be a finite angle below 90 deg (rad), got {v!r}")
        for name in ("imu_dropout", "imu_nan_burst"):
            for w in getattr(self, name):
                if len(w) != 2 or not w[0] <= w[1]:
                    raise ValueError(f"{name}: windows must be (start, end) with start <= end, got {w!r}")
        if len(self.wind_force) != 3 or not all(math.isfinite(v) for v in self.wind_force):
            raise ValueError(f"wind_force: must be 3 finite numbers (N), got {self.wind_force!r}")
        if not (math.isfinite(self.wind_turbulence_std) and self.wind_turbulence_std >= 0):
            raise ValueError(f"wind_turbulence_std: must be >= 0 N, got {self.wind_turbulence_std!r}")
        if not (math.isfinite(self.wind_correlation_time) and self.wind_correlation_time > 0):
            raise ValueError(f"wind_correlation_time: must be > 0 s, got {self.wind_correlation_time!r}")
        for g in self.wind_gusts:
            if len(g) != 5 or not all(math.isfinite(v) for v in g) or not g[1] > 0:
                raise ValueError(f"wind_gusts: each gust is (t0, duration > 0, Fx, Fy, Fz), got {g!r}")
        if not (math.isfinite(self.payload_mass_change) and self.payload_mass_change >= 0):
            raise ValueError(f"payload_mass_change: must be >= 0 kg (0 = none), got {self.payload_mass_change!r}")
        if not (math.isfinite(self.payload_mass_change_time) and self.payload_mass_change_time >= 0):
            raise ValueError(f"payload_mass_change_time: must be >= 0 s, got {self.payload_mass_change_time!r}")
        lat = self.command_latency
        if not (isinstance(lat, (int, float)) and math.isfinite(lat) and lat >= 0):
            raise ValueError(f"command_latency: must be a finite number >= 0 s, got {lat!r}")
        n_lat = lat / self.physics_dt
        if abs(n_lat - round(n_lat)) > 1e-6 * max(1.0, n_lat):
            raise ValueError(f"command_latency: {lat} s must be a multiple of physics_dt {self.physics_dt} s")
        if self.quantizer_mode not in ("round", "floor"):
            raise ValueError(f"quantizer_mode: must be 'round' or 'floor', got '{self.quantizer_mode}'")
        return crane


@dataclass(frozen=True)
class StepOutput:
    """What one control step produced: the IMU samples that came out during it (sim-time stamps)."""

    imu: tuple[ImuSample, ...] = field(default_factory=tuple)
    end_stop_hits: tuple[str, ...] = ()  #: axes that started pressing an end stop (buffer) during the step


class CraneSimulator:
    #: compiled periods also compute the ideal IMU readings (False: from the hook kinematics in numpy, the
    #: reference the tests compare it with)
    fast_imu: bool = True

    def __init__(self, config: SimConfig, crane: Crane | None = None) -> None:
        """``crane``: ``load_crane(config.crane)`` when the caller has it already (:meth:`SimConfig.validate`)."""
        self.config = config
        self.crane = config.validate(crane)
        self.model_name = resolve_model(self.crane, config.model)
        self.steps_per_control = int(round(config.control_period / config.physics_dt))
        self.reset()

    # ---- construction / reset ------------------------------------------------------------------------------
    def reset(self, state: Mapping[str, float] | None = None) -> None:
        """Back to t = 0 at rest (or at ``state``: CraneState field names, e.g. trolley, sway_x, rope_length)."""
        c, cfg = self.crane, self.config
        rope = cfg.rope_length or None
        if state and state.get("rope_length"):
            rope = check_rope_length(c, float(state["rope_length"]))
        self.plant: Plant = make_plant(c, self.model_name, physics_dt=cfg.physics_dt, rope_length=rope)
        self.axes = tuple(a for a in ("trolley", "bridge", "hoist") if a in self.plant.model.axes
                          and any(ax.name == a for ax in c.axes))
        self.drives = {a: make_drive(c.axis(a), cfg.quantizer_mode) for a in self.axes}
        self._ideal = {a: VelocityDrive(0.0, c.axis(a).limits.max_acceleration, c.axis(a).limits.max_velocity)
                       for a in self.axes}
        self._limits = {a: c.axis(a).limits for a in self.axes}
        #: the drive a velocity command goes through: the YAML's, or the ideal one for force-driven axes
        self._velocity_drive = {a: self._ideal[a] if c.axis(a).drive.kind == "force" else self.drives[a]
                                for a in self.axes}
        self.command_mode = "velocity"
        self.command_values = {a: 0.0 for a in self.axes}
        #: commands on their way to the drives (command_latency): (physics step index when applied, mode, values)
        self._command_queue: list[tuple[int, str, dict[str, float]]] = []
        self.k = 0
        start = {a: c.axis(a).limits.start_position for a in self.axes if a != "hoist"}
        initial = {**{a: x for a, x in start.items() if x},
                   "sway_x": cfg.initial_sway_x, "sway_y": cfg.initial_sway_y, **(state or {})}
        self._apply_state(initial)
        rate = cfg.imu_rate or c.imu.rate
        imu_faults = [Dropout(cfg.imu_dropout)] if cfg.imu_dropout else []
        imu_faults += [NanBurst(cfg.imu_nan_burst)] if cfg.imu_nan_burst else []
        self.imu = HookImu(imu_spec(c.imu.sensor_class), c.imu.offset, rate, c.gravity, cfg.imu_latency_samples,
                           cfg.seed, cfg.imu_noise, imu_faults)
        # one fault object per encoder: a frozen encoder keeps its own last value
        self.encoders = {a: Encoder(cfg.encoder_resolution,
                                    [FrozenValue(*cfg.encoder_freeze)] if cfg.encoder_freeze else [])
                         for a in self.axes}
        self._pending_imu: list[ImuSample] = []
        self._ideal_now = None  #: the ideal IMU reading at the current state (from the compiled period), if known
        self.end_stop_hits: dict[str, int] = {}  #: axis -> how often it hit a buffer since the reset
        self._contact: set[str] = set(self.plant.in_contact())
        self.plant.input_hooks = [self._drive_hook]
        self._pretorque()
        self.wind = None
        if any(cfg.wind_force) or cfg.wind_turbulence_std or cfg.wind_gusts:
            self.wind = WindForce(tuple(cfg.wind_force), cfg.wind_turbulence_std, cfg.wind_correlation_time,
                                  tuple(Gust(g[0], g[1], (g[2], g[3], g[4])) for g in cfg.wind_gusts), cfg.seed)
            self.plant.force_hooks.append(self.wind)
        self.mass_change = None
        if cfg.payload_mass_change:
            self.mass_change = PayloadMassChange(cfg.payload_mass_change_time, cfg.payload_mass_change)
            self.plant.force_hooks.append(self.mass_change)
        self._sample_imu(self._inputs_now())

    def _pretorque(self) -> None:
        """Induction-motor drives start holding their axis's static load (torque proving before brake release)."""
        held = {a: AxisInput(ACCELERATION, 0.0) for a in self.axes}
        forces = self.plant.model.solve(self.plant.q, self.plant.qd, {**self.plant.default_inputs, **held}).axis_forces
        for a, drive in self.drives.items():
            if hasattr(drive, "preload"):
                drive.preload(float(forces[a]))

    def _apply_state(self, state: Mapping[str, float]) -> None:
        names = self.plant.model.coordinate_names
        alias = {"sway_x": ("sway_x", "swing_x"), "sway_y": ("sway_y", "swing_y"),
                 "load_sway_x": ("load_swing_x",), "load_sway_y": ("load_swing_y",)}
        coords: dict[str, float] = {}
        for key, value in state.items():
            if key == "rope_length":
                continue
            base, rate = (key[:-5], "_rate") if key.endswith("_rate") else (key, "")
            base = {"trolley_velocity": "trolley", "bridge_velocity": "bridge"}.get(key, base)
            rate = "_rate" if key.endswith("_velocity") else rate
            targets = [n for n in alias.get(base, (base,)) if n in names]
            if not targets:
                if value:
                    raise ValueError(f"state.{key}: model '{self.model_name}' has no such coordinate "
                                     f"(coordinates: {', '.join(names)})")
                continue
            coords[targets[0] + rate] = float(value)
        if coords:
            self.plant.set_state(**coords)

    # ---- commands ----------------------------------------------------------------------------------------
    def command(self, mode: str, values: Mapping[str, float]) -> None:
        """Set the held command (after ``command_latency``: it reaches the drives that much later). Raises
        ValueError (and keeps the previous command) on an unknown mode, an unknown axis or a non-finite value."""
        if mode not in COMMAND_MODES:
            raise ValueError(f"unknown command mode '{mode}'; valid: {', '.join(COMMAND_MODES)}")
        for axis, v in values.items():
            if axis not in self.axes:
                continue  # axes this crane/model does not have are ignored (documented in AxisCommand)
            if not math.isfinite(v):
                raise ValueError(f"command {axis} = {v} is not finite")
        delay = int(round(self.config.command_latency / self.config.physics_dt))
        if delay:
            self._command_queue.append((self._physics_step() + delay, mode, dict(values)))
            return
        self._apply_command(mode, values)

    def _physics_step(self) -> int:
        return int(round(self.plant.t / self.config.physics_dt))

    def _apply_command(self, mode: str, values: Mapping[str, float]) -> None:
        if mode != self.command_mode:
            self.command_values = {a: 0.0 for a in self.axes}
            if mode == "velocity":  # take over from the current speed without a jolt
                for a in self.axes:
                    self.command_values[a] = self._axis_state(a).velocity
        self.command_mode = mode
        for axis, v in values.items():
            if axis in self.axes:
                self.command_values[axis] = float(v)

    def _axis_state(self, axis: str) -> AxisState:
        i = self.plant.model.axis_index(axis)
        return AxisState(float(self.plant.q[i]), float(self.plant.qd[i]))

    def _input_for(self, axis: str, dt: float) -> AxisInput | DriveCommand | MotorCommand:
        lim = self._limits[axis]
        v = self.command_values[axis]
        if self.command_mode == "force":
            return AxisInput(FORCE, max(-lim.max_force, min(lim.max_force, v)))
        if self.command_mode == "acceleration":
            return AxisInput(ACCELERATION, max(-lim.max_acceleration, min(lim.max_acceleration, v)))
        drive = self._velocity_drive[axis]
        if isinstance(drive, VelocityDrive):
            return drive.command(v, dt)  # sampled each physics step (also on the compiled path)
        return MotorCommand(drive, v)  # stateful (induction motor): updated each physics step by the stepper

    def _inputs_now(self) -> dict[str, AxisInput]:
        return {a: self._input_for(a, self.config.physics_dt) for a in self.axes}

    def _drive_hook(self, t: float, plant: Plant, inputs: dict) -> dict:
        out = dict(inputs)
        out.update(self._inputs_now())
        self._sample_imu(out)
        return out

    def _sample_imu(self, inputs: dict | None = None, current: bool = False, ideal=None) -> None:
        """A sample when one is due; ``current``: the plant's last solution is that of ``inputs`` at this state
        (after a compiled period), so it is reused instead of solving again. ``inputs`` None: the held ones.
        ``ideal``: the noise-free reading (f, w) at this state, already computed by the compiled plant."""
        if self.plant.t + 1e-9 < self.imu.next_sample_time():
            return
        if ideal is not None:
            sample = self.imu.update_ideal(self.plant.t, *ideal)
        else:
            sol = self.plant.current_solution() if current and not self.plant.force_hooks else None
            if sol is None:  # the accelerometer sees the external forces on the load too (wind, a gust)
                sol = self.plant.solve(self._inputs_now() if inputs is None else inputs,
                                       generalized=self.plant.external_forces())
            kin = self.plant.model.hook_kinematics(self.plant.q, self.plant.qd, sol.qdd)
            sample = self.imu.update(self.plant.t, kin)
        if sample is not None:
            self._pending_imu.append(sample)

    # ---- stepping ----------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """s, simulation time of the current state (k × control_period)."""
        return self.k * self.config.control_period

    def step(self) -> StepOutput:
        """Advance one control period holding the command; returns the IMU samples output during it
        (the samples at the new state's time included) and the axes that newly hit an end stop."""
        constant = not self.plant.force_hooks
        steps_left = self.steps_per_control
        while True:
            now = self._physics_step()
            while self._command_queue and self._command_queue[0][0] <= now:  # latency elapsed: at the drives
                _, mode, values = self._command_queue.pop(0)
                self._apply_command(mode, values)
            n = steps_left
            if self._command_queue:
                n = min(n, self._command_queue[0][0] - now)
            if constant:
                self._step_constant_inputs(n)
            else:
                self.plant.step(n * self.config.physics_dt, {})  # stateful drives update every physics step
            steps_left -= n
            if not steps_left:
                break
            self._sample_imu(None)  # a sample due at the instant the delayed command arrives
        self.k += 1
        self.plant.t = self.t  # no drift from summing physics_dt
        self._sample_imu(None, current=constant, ideal=self._ideal_now if constant else None)
        self._ideal_now = None
        out, self._pending_imu = tuple(self._pending_imu), []
        return StepOutput(imu=out, end_stop_hits=self._check_end_stops())

    def _check_end_stops(self) -> tuple[str, ...]:
        if not self._contact:  # mostly every axis is well inside its travel: no contact to look at
            q = self.plant.q.tolist()
            if all(e.position_min <= q[e.index] <= e.position_max for e in self.plant.end_stops):
                return ()
        now = set(self.plant.in_contact())
        new = tuple(sorted(now - self._contact))
        self._contact = now
        for a in new:
            self.end_stop_hits[a] = self.end_stop_hits.get(a, 0) + 1
        return new

    def _imu_schedule(self, steps: int) -> list[int]:
        """The chunks (physics steps) between IMU sample instants over the next ``steps`` steps, as
        :meth:`_step_constant_inputs` takes them (a sample is due at each chunk's end but the last)."""
        dt, t, k, rate = self.config.physics_dt, self.plant.t, self.imu._k, self.imu.rate
        chunks = []
        while steps > 0:
            n = math.ceil((k / rate - t) / dt - 1e-9)  # min(steps, max(1, .)) as comparisons
            n = steps if n >= steps else (n if n > 1 else 1)
            chunks.append(n)
            steps -= n
            t += n * dt
            if steps and t + 1e-9 >= k / rate:
                k += 1
        return chunks

    def _step_constant_inputs(self, steps: int | None = None) -> None:
        """Commands held over the period (forces, accelerations, sampled velocity and motor drives): integrate in chunks
        between IMU sample instants without per-step Python callbacks (the plant's compiled path when friction
        does not act), sampling the IMU at each. On the compiled path the whole period is one call that also
        evaluates the ideal IMU at the chunk ends (:meth:`crane_sim.plant.Plant.step_sampled`); otherwise one
        plant step per chunk and the IMU from the hook kinematics (the reference; ``fast_imu = False``)."""
        inputs = self._inputs_now()
        dt = self.config.physics_dt
        steps_left = self.steps_per_control if steps is None else steps
        self._ideal_now = None
        hooks, self.plant.input_hooks = self.plant.input_hooks, []
        try:
            done = None
            if self.fast_imu:
                done = self.plant.step_sampled(self._imu_schedule(steps_left), inputs, self.imu.offset,
                                               self.imu.gravity)
            if done is not None:
                for t, f, w in done[:-1]:  # the sample at the period's end is taken by step()
                    sample = self.imu.update_ideal(t, f, w)
                    if sample is not None:
                        self._pending_imu.append(sample)
                self._ideal_now = done[-1][1:]
                steps_left = 0
            while steps_left > 0:
                due = self.imu.next_sample_time() - self.plant.t
                n = min(steps_left, max(1, math.ceil(due / dt - 1e-9)))
                self.plant.step(n * dt, inputs)
                steps_left -= n
                if steps_left:  # the sample at the period's end is taken by step()
                    self._sample_imu(inputs, current=True)
        finally:
            self.plant.input_hooks = hooks

    def take_imu(self) -> tuple[ImuSample, ...]:
        """IMU samples produced since the last step/take (e.g. the t = 0 sample after reset)."""
        out, self._pending_imu = tuple(self._pending_imu), []
        return out

    # ---- readouts ----------------------------------------------------------------------------------------
    def truth(self) -> dict[str, float]:
        s = self.plant.crane_state()
        changed = self.mass_change is not None and self.mass_change.done
        s["payload_mass"] = float(self.mass_change.new_mass if changed else self.crane.payload.mass)
        return s

    def joints(self) -> dict[str, EncoderReading]:
        q, t, index = self.plant.q.tolist(), self.t, self.plant.model.axis_index
        return {a: self.encoders[a].read(t, q[index(a)]) for a in self.axes}

    def imu_covariances(self) -> tuple[float, float]:
        return self.imu.covariances()

    def geometry(self) -> dict[str, np.ndarray]:
        """World positions for visualization: trolley point, hook, load (m)."""
        q, qd = self.plant.q, self.plant.qd
        kin = self.plant.model.hook_kinematics(q, qd, np.zeros_like(q))
        s = self.plant.crane_state()
        trolley = np.array([s["trolley"], s["bridge"], 0.0])
        out = {"trolley": trolley, "hook": np.asarray(kin.position, float)}
        if self.crane.hook is not None and "load_sway_x" in s:
            l2 = self.crane.hook.sling_length
            ax, ay = s["load_sway_x"], s["load_sway_y"]
            d = np.array([math.tan(ax), math.tan(ay), -1.0])
            out["load"] = out["hook"] + l2 * d / np.linalg.norm(d)
        return out
