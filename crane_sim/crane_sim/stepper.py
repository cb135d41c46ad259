"""One physics step of a :class:`~crane_sim.numeric_model.CraneModel`: the single stepping path of the numpy side.

Everything that advances the plant in Python goes through :func:`physics_step` — the numpy path of
:func:`crane_sim.integrate.simulate` (offline runs), :meth:`crane_sim.plant.Plant.step` with hooks, and the
[kress] reproduction (batched friction scenarios). The compiled backend (:mod:`crane_sim.cbackend`) is the same
step in C and is checked equal to this one by the tests.

Per step of ``dt`` (classical RK4, :func:`rk4_step`):

1. axis inputs at the step start (``inputs``) and, with ``inputs_end``, at the step end: the values are
   interpolated linearly at the RK4 stage times (same mode), otherwise held. Inputs are forces or prescribed
   accelerations (:class:`~crane_sim.numeric_model.AxisInput`), velocity commands through a continuous lag
   (:class:`VelocityCommand`, evaluated per stage) or a sampled digital drive (:class:`DriveCommand`);
2. stick–slip friction on force axes — the protocol of :mod:`crane_sim.friction`, implemented once in
   :func:`crane_sim.friction.friction_axis_force`: a stuck axis gets its holding force (frozen over the step,
   velocity reset to 0), a sliding one the command plus the friction force;
3. end-stop contact forces (:mod:`crane_sim.end_stops`) evaluated at every stage; a prescribed axis in contact
   becomes force-driven by its clipped drive force (:func:`accelerations`);
4. extra generalized forces ``generalized`` (an array held over the step, or ``f(t, q, q')`` per stage).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence, Union

import numpy as np

from .end_stops import EndStop
from .friction import friction_axis_force
from .numeric_model import ACCELERATION, FORCE, AxisInput, CraneModel, Inputs, Solution

Deriv = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
Generalized = Union[None, np.ndarray, Callable[[float, np.ndarray, np.ndarray], "np.ndarray | None"]]


def rk4_step(f: Deriv, t: float, q: np.ndarray, qd: np.ndarray, dt: float,
             a1: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One RK4 step of q'' = f(t, q, q'); ``a1`` reuses an already computed first-stage acceleration."""
    if a1 is None:
        a1 = f(t, q, qd)
    q2, v2 = q + 0.5 * dt * qd, qd + 0.5 * dt * a1
    a2 = f(t + 0.5 * dt, q2, v2)
    q3, v3 = q + 0.5 * dt * v2, qd + 0.5 * dt * a2
    a3 = f(t + 0.5 * dt, q3, v3)
    q4, v4 = q + dt * v3, qd + dt * a3
    a4 = f(t + dt, q4, v4)
    return (q + dt / 6.0 * (qd + 2.0 * v2 + 2.0 * v3 + v4),
            qd + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))


@dataclass(frozen=True)
class VelocityCommand:
    """A velocity command through a first-order lag: q_i'' = (value − q_i')/time_constant at every RK4 stage
    (the continuous lag of :func:`crane_sim.integrate.simulate`'s "velocity" mode)."""

    value: Union[float, np.ndarray]  #: m/s
    time_constant: float  #: s, > 0


@dataclass(frozen=True)
class DriveCommand:
    """A digital velocity drive sampled at the step start and held over it (crane_sim.drives.VelocityDrive):
    q_i'' = sat_{±max_acceleration}((value − q_i')/time_constant), time_constant > 0 (the ideal drive uses dt)."""

    value: Union[float, np.ndarray]  #: m/s, the drive's reference (clipped and quantized)
    time_constant: float  #: s
    max_acceleration: float  #: m/s²


@dataclass(frozen=True)
class MotorCommand:
    """A velocity command to a stateful drive with ``update(command, AxisState, dt) -> AxisInput(force)`` and
    ``held_force`` (crane_sim.induction_motor.InductionMotorDrive): updated once at each physics step start,
    its force held over the step. Between steps (solutions for sensors) the held force applies, no update."""

    drive: object
    value: float  #: m/s


StepInput = Union[AxisInput, VelocityCommand, DriveCommand, MotorCommand]
_COMMANDS = (AxisInput, VelocityCommand, DriveCommand, MotorCommand)


def normalize(inputs: Inputs | None) -> dict[str, StepInput]:
    """axis -> AxisInput / VelocityCommand / DriveCommand (a bare number is a force)."""
    return {a: (v if isinstance(v, _COMMANDS) else AxisInput(FORCE, v)) for a, v in (inputs or {}).items()}


def resolve(model: CraneModel, inputs: Mapping[str, StepInput], qd: np.ndarray) -> dict[str, AxisInput]:
    """Velocity and drive commands -> the prescribed acceleration at velocity ``qd``."""
    out = {}
    for a, inp in inputs.items():
        if isinstance(inp, VelocityCommand):
            out[a] = AxisInput(ACCELERATION, (inp.value - qd[..., model.axis_index(a)]) / inp.time_constant)
        elif isinstance(inp, DriveCommand):
            acc = (inp.value - qd[..., model.axis_index(a)]) / inp.time_constant
            out[a] = AxisInput(ACCELERATION, np.clip(acc, -inp.max_acceleration, inp.max_acceleration))
        elif isinstance(inp, MotorCommand):
            out[a] = AxisInput(FORCE, inp.drive.held_force)
        else:
            out[a] = inp
    return out


def accelerations(model: CraneModel, q, qd, inputs: Inputs | None, generalized=None,
                  end_stops: Sequence[EndStop] = ()) -> Solution:
    """:meth:`CraneModel.solve` plus end-stop contact (see :mod:`crane_sim.end_stops`).

    Buffer forces act on every axis with an end stop. A prescribed axis (acceleration input, including
    locked axes) in contact is switched to a force input: the drive force that realises its prescription
    without the buffer, clipped to ±max_force, plus the buffer force; out of contact its prescription holds.
    The reported axis force is the drive force (without the buffer)."""
    if not end_stops:
        return model.solve(q, qd, inputs, generalized)
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    given = normalize(inputs)
    for axis in model.locked_axes:
        given.setdefault(axis, AxisInput(ACCELERATION, 0.0))
    tau_free = np.zeros(q.shape)
    buffers, any_contact = {}, False
    for es in end_stops:
        f = es.force(q[..., es.index], qd[..., es.index])
        if not np.any(f != 0.0):
            continue
        any_contact = True
        inp = given.get(es.axis)
        if inp is not None and inp.mode == ACCELERATION:
            buffers[es.axis] = (es, f)
        else:
            tau_free[..., es.index] += f
    if not any_contact:
        return model.solve(q, qd, given, generalized)
    gen = tau_free if generalized is None else generalized + tau_free
    sol = model.solve(q, qd, given, gen)
    if not buffers:
        return sol
    switched = dict(given)
    drive = {}
    for axis, (es, f) in buffers.items():
        lam = np.asarray(sol.axis_forces[axis], float)
        contact = f != 0.0
        drive[axis] = np.where(contact, np.clip(lam, -es.max_force, es.max_force), lam)
        switched[axis] = AxisInput(FORCE, drive[axis] + f)
    out = model.solve(q, qd, switched, gen)
    forces = dict(out.axis_forces)
    forces.update(drive)
    return Solution(out.qdd, forces)


def _stage_inputs(inputs: dict[str, StepInput], end: dict[str, StepInput] | None,
                  frac: float) -> dict[str, StepInput]:
    if end is None or frac == 0.0:
        return inputs
    out = {}
    for a, inp in inputs.items():
        e = end.get(a)
        if e is None:
            out[a] = inp
        else:
            out[a] = replace(inp, value=(1.0 - frac) * np.asarray(inp.value, float) + frac * np.asarray(e.value, float))
    return out


def physics_step(model: CraneModel, t: float, q: np.ndarray, qd: np.ndarray, dt: float, inputs: Inputs | None, *,
                 inputs_end: Inputs | None = None, generalized: Generalized = None,
                 end_stops: Sequence[EndStop] = (), friction: Mapping[str, object] | None = None,
                 ) -> tuple[np.ndarray, np.ndarray, Solution]:
    """Advance (q, q') by one RK4 step of ``dt`` (see module docstring); scalar or batched.

    Returns the new (q, q') and the solution at the step start (accelerations, axis forces) with the inputs
    actually applied (friction included). ``qd`` of a stuck axis is reset to 0 in a copy, never in place."""
    q, qd = np.asarray(q, float), np.array(qd, float)
    given = normalize(inputs)
    drives = {a: inp for a, inp in given.items() if isinstance(inp, (DriveCommand, MotorCommand))}
    if any(isinstance(inp, MotorCommand) for inp in drives.values()):
        from .drives import AxisState  # local: drives imports this module

        for a, inp in drives.items():
            if isinstance(inp, MotorCommand):
                i = model.axis_index(a)
                inp.drive.update(inp.value, AxisState(float(q[i]), float(qd[i])), dt)
    given.update(resolve(model, drives, qd))  # drives are sampled (updated) at the step start and held
    end = None
    if inputs_end is not None:
        end = {a: v for a, v in normalize(inputs_end).items() if a not in drives}
    gen0 = generalized(t, q, qd) if callable(generalized) else generalized
    for axis, fr in (friction or {}).items():
        inp = given.get(axis, AxisInput(FORCE, 0.0))
        if not isinstance(inp, AxisInput) or inp.mode != FORCE:
            continue  # a kinematically driven axis: the drive absorbs friction
        f_fric, stuck = friction_axis_force(model, q, qd, axis, inp.value, fr, given, gen0)
        applied = np.asarray(inp.value, float)
        given[axis] = AxisInput(FORCE, applied + f_fric)
        if end is not None and axis in end:
            # stuck scenarios hold the holding force over the step; sliding ones interpolate the command
            end[axis] = AxisInput(FORCE, np.where(stuck, applied, np.asarray(end[axis].value, float)) + f_fric)

    def f(tt: float, qq: np.ndarray, vv: np.ndarray) -> np.ndarray:
        frac = (tt - t) / dt
        gen = generalized(tt, qq, vv) if callable(generalized) else generalized
        return accelerations(model, qq, vv, resolve(model, _stage_inputs(given, end, frac), vv), gen,
                             end_stops).qdd

    sol = accelerations(model, q, qd, resolve(model, given, qd), gen0, end_stops)
    q1, qd1 = rk4_step(f, t, q, qd, dt, sol.qdd)
    return q1, qd1, sol
