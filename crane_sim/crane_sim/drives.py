"""Axis drives: what the plant receives for one axis each physics step.

Every drive has ``update(command, state, dt) -> AxisInput``, where AxisInput is the plant's
:class:`crane_sim.numeric_model.AxisInput` (``mode`` "force" N or "acceleration" m/s², ``value``); the plant applies the
returned input for the next step of ``dt`` seconds:

- :class:`ForceDrive`: the command is a force (N), clipped to ±max_force -> ``AxisInput("force", F)``.
- :class:`VelocityDrive`: the ideal velocity drive of [imu2020] (the cart acceleration is the input), with an optional
  first-order lag τ (VFD speed-loop/ramp lag), an acceleration limit and [kress]'s speed discretization:

      v_q = Q_N(v_cmd)                       (quantizer, below; identity when N = 0)
      a   = sat_{±a_max}((v_q − v)/τ)        (τ > 0: v follows v_q as 1/(τ s + 1))
      a   = sat_{±a_max}((v_q − v)/dt)       (τ = 0: reaches v_q in one step, the ideal drive)
      -> AxisInput("acceleration", a); the plant reports the force it took.

- :class:`crane_sim.induction_motor.InductionMotorDrive`: flux model + field-oriented speed control ([alfares]).

Speed discretization N:1 ([kress] Sec. 3.2: "10:1 means one has 0, 0.1·(full scale), 0.2·(full scale), …, (full
scale) available"). [kress] does not say how a value between two levels is mapped; :class:`SpeedQuantizer` rounds to
the nearest level (``mode="round"``, default) or truncates toward zero (``"floor"``) — the choice changes the
residual sway a lot (see docs/methods.md, crane_sim drives section); ``limit`` saturates the output (default: none, the
levels continue above full scale, which is what reproduces the reconstructed [kress] Fig. 2 values).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from crane_description.model import Axis

from .numeric_model import ACCELERATION, FORCE, AxisInput  # the plant's input type: AxisInput(mode, value)
from .stepper import DriveCommand

@dataclass(frozen=True)
class AxisState:
    """What a drive may see of its axis: position (m) and velocity (m/s) along the axis."""

    position: float
    velocity: float


@dataclass(frozen=True)
class SpeedQuantizer:
    """N:1 speed discretization ([kress] Sec. 3.2): levels k·full_scale/N, k integer.

    ``mode``: "round" (nearest level) or "floor" (toward zero). ``limit``: |output| cap (same unit as the input,
    ``None`` = no cap). ``steps`` = 0 means continuous (identity).
    """

    steps: int
    full_scale: float
    mode: str = "round"
    limit: float | None = None

    def __post_init__(self) -> None:
        if int(self.steps) != self.steps or self.steps < 0:
            raise ValueError(f"steps must be an integer >= 0, got {self.steps}")
        if not self.full_scale > 0.0:
            raise ValueError(f"full_scale must be > 0, got {self.full_scale}")
        if self.mode not in ("round", "floor"):
            raise ValueError(f"mode must be 'round' or 'floor', got '{self.mode}'")
        if self.limit is not None and not self.limit > 0.0:
            raise ValueError(f"limit must be > 0 or None, got {self.limit}")

    @property
    def level(self) -> float:
        """Quantization step full_scale/N."""
        return self.full_scale / self.steps if self.steps else 0.0

    def __call__(self, value):
        """Quantize a float or a numpy array (elementwise)."""
        v = np.asarray(value, float)
        out = v
        if self.steps:
            n = np.abs(v) / self.level
            k = np.floor(n + 0.5) if self.mode == "round" else np.floor(n + 1e-12)
            out = np.copysign(k * self.level, v)
        if self.limit is not None:
            out = np.clip(out, -self.limit, self.limit)
        return float(out) if np.ndim(out) == 0 else out


class ForceDrive:
    """Force input (N), clipped to ±``max_force``."""

    def __init__(self, max_force: float = math.inf) -> None:
        if not max_force > 0.0:
            raise ValueError(f"max_force must be > 0 N, got {max_force}")
        self.max_force = float(max_force)

    def update(self, command: float, state: AxisState, dt: float) -> AxisInput:
        return AxisInput(FORCE, max(-self.max_force, min(self.max_force, float(command))))


class VelocityDrive:
    """Velocity drive with lag ``time_constant`` (s), ``max_acceleration`` (m/s²) and a speed quantizer."""

    def __init__(self, time_constant: float = 0.0, max_acceleration: float = math.inf,
                 max_velocity: float = math.inf, quantizer: SpeedQuantizer | None = None) -> None:
        if not time_constant >= 0.0:
            raise ValueError(f"time_constant must be >= 0 s, got {time_constant}")
        if not max_acceleration > 0.0:
            raise ValueError(f"max_acceleration must be > 0 m/s², got {max_acceleration}")
        if not max_velocity > 0.0:
            raise ValueError(f"max_velocity must be > 0 m/s, got {max_velocity}")
        self.time_constant, self.max_acceleration = float(time_constant), float(max_acceleration)
        self.max_velocity, self.quantizer = float(max_velocity), quantizer

    def reference(self, command: float) -> float:
        """m/s: the speed the drive actually targets (clipped to ±max_velocity, then quantized)."""
        v = max(-self.max_velocity, min(self.max_velocity, float(command)))
        return self.quantizer(v) if self.quantizer is not None else v

    def command(self, command: float, dt: float) -> DriveCommand:
        """The drive as a step input sampled at each physics step start (:class:`crane_sim.stepper.DriveCommand`):
        the compiled backend runs it without a Python call per step."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        return DriveCommand(self.reference(command), self.time_constant if self.time_constant > 0.0 else dt,
                            self.max_acceleration)

    def update(self, command: float, state: AxisState, dt: float) -> AxisInput:
        d = self.command(command, dt)
        acc = (d.value - state.velocity) / d.time_constant
        return AxisInput(ACCELERATION, max(-self.max_acceleration, min(self.max_acceleration, acc)))


def make_drive(axis: Axis, quantizer_mode: str = "round"):
    """The drive an axis of a crane_description crane declares (``axis.drive.kind``).

    velocity: :class:`VelocityDrive` with the axis' time_constant, max_acceleration, max_velocity and, when
    ``speed_steps`` > 0, a :class:`SpeedQuantizer` of full scale max_velocity. force: :class:`ForceDrive`
    with max_force. induction_motor: :class:`crane_sim.induction_motor.InductionMotorDrive`.
    """
    d, lim = axis.drive, axis.limits
    if d.kind == "force":
        return ForceDrive(lim.max_force)
    if d.kind == "velocity":
        q = SpeedQuantizer(d.speed_steps, lim.max_velocity, quantizer_mode, lim.max_velocity) if d.speed_steps else None
        return VelocityDrive(d.time_constant, lim.max_acceleration, lim.max_velocity, q)
    if d.kind == "induction_motor":
        from .induction_motor import InductionMotorDrive  # local: the motor model is only needed here

        return InductionMotorDrive.for_axis(axis)
    raise ValueError(f"drive.kind must be one of force, velocity, induction_motor; got '{d.kind}'")
