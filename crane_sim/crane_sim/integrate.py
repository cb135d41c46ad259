"""Fixed-step RK4 integration of a :class:`~crane_sim.numeric_model.CraneModel`, scalar or batched.

The state is (q, q'); the classical 4th-order Runge–Kutta method advances it by ``dt`` (default physics step
1 ms). Axis inputs may change within a step: :func:`simulate` evaluates each axis value at the RK4 stage times
by linear interpolation between samples (``interpolation="linear"``, exact for piecewise-linear profiles and
2nd-order accurate for smooth ones) or holds the sample of the step start (``"zoh"``, what a digital drive does).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .end_stops import EndStop
from .numeric_model import AxisInput, CraneModel
from .stepper import DriveCommand, StepInput, VelocityCommand, physics_step, rk4_step  # noqa: F401 (rk4_step re-export)

MODES = ("force", "acceleration", "velocity", "drive")



@dataclass(frozen=True)
class Trajectory:
    """Samples at the step boundaries: t (K,), q, qd, qdd (K, ..., n), axis_forces axis -> (K, ...) N (the
    commanded force, or the holding force that realises a prescribed acceleration)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    axis_forces: dict[str, np.ndarray]


def simulate(model: CraneModel, q0: np.ndarray, qd0: np.ndarray, dt: float, steps: int,
             modes: Mapping[str, str], values: Mapping[str, np.ndarray], *, interpolation: str = "linear",
             generalized: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
             time_constants: Mapping[str, float] | None = None, backend: str = "auto",
             record_every: int = 1, end_stops: Sequence[EndStop] = (),
             max_accelerations: Mapping[str, float] | None = None) -> "Trajectory":
    """Integrate ``steps`` RK4 steps of ``dt`` (each one :func:`crane_sim.stepper.physics_step`, or the same step
    in the compiled backend).

    modes: axis -> "force" | "acceleration" | "velocity" | "drive". A "velocity" axis follows its commanded
    velocity through a continuous first-order lag, prescribed acceleration (v_cmd - v)/tau at every RK4 stage,
    tau = time_constants[axis] > 0; a "drive" axis is a digital velocity drive
    (:class:`crane_sim.stepper.DriveCommand`): sat((v_ref - v)/tau) with max_accelerations[axis], sampled at
    each step start and held (tau = time_constants[axis] > 0; the ideal drive passes dt). values: axis -> samples
    at the step boundaries, shape (steps + 1,) + batch. end_stops: rail buffers (:mod:`crane_sim.end_stops`).
    Returns a :class:`Trajectory` sampled at the step boundaries.
    backend: "auto" (compiled C when available and no ``generalized`` callback), "c" or "numpy".
    record_every: keep every n-th step boundary only (must divide ``steps``).
    """
    if interpolation not in ("linear", "zoh"):
        raise ValueError(f"interpolation must be 'linear' or 'zoh', got {interpolation!r}")
    vals = {a: np.asarray(v, float) for a, v in values.items()}
    if record_every < 1 or steps % record_every:
        raise ValueError(f"record_every={record_every} must divide steps={steps}")
    taus = dict(time_constants or {})
    amax = dict(max_accelerations or {})
    for a, m in modes.items():
        if m not in MODES:
            raise ValueError(f"mode of '{a}' must be one of {', '.join(MODES)}, got {m!r}")
        if m in ("velocity", "drive") and not taus.get(a, 0.0) > 0.0:
            raise ValueError(f"{m} mode on '{a}' needs a time constant > 0 (an ideal drive: use acceleration)")
        if m == "drive" and not amax.get(a, 0.0) > 0.0:
            raise ValueError(f"drive mode on '{a}' needs max_accelerations['{a}'] > 0")
    if generalized is None and backend != "numpy":
        fast = _simulate_compiled(model, q0, qd0, dt, steps, modes, vals, interpolation, taus, record_every,
                                  end_stops, amax)
        if fast is not None:
            return fast
        if backend == "c":
            raise RuntimeError("the compiled backend is not available (no C compiler?)")
    q, qd = np.array(q0, float), np.array(qd0, float)
    K = steps // record_every + 1
    Q = np.empty((K,) + q.shape)
    QD = np.empty_like(Q)
    QDD = np.empty_like(Q)
    forces: dict[str, list] = {}

    def command(a: str, x) -> StepInput:
        if modes[a] == "velocity":
            return VelocityCommand(x, taus[a])
        if modes[a] == "drive":
            return DriveCommand(x, taus[a], amax[a])
        return AxisInput(modes[a], x)

    def inputs_at(k: int) -> dict[str, StepInput]:
        return {a: command(a, v[min(k, steps)]) for a, v in vals.items()}

    for k in range(steps + 1):
        end = inputs_at(k + 1) if interpolation == "linear" else None
        q1, qd1, sol = physics_step(model, k * dt, q, qd, dt, inputs_at(k), inputs_end=end,
                                    generalized=generalized, end_stops=end_stops)
        if k % record_every == 0:
            r = k // record_every
            Q[r], QD[r], QDD[r] = q, qd, sol.qdd
            for a, F in sol.axis_forces.items():
                forces.setdefault(a, []).append(np.asarray(F))
        if k == steps:
            break
        q, qd = q1, qd1
    t = np.arange(K) * dt * record_every
    return Trajectory(t, Q, QD, QDD, {a: np.stack(v) for a, v in forces.items()})


def _simulate_compiled(model: CraneModel, q0, qd0, dt, steps, modes, vals, interpolation, time_constants,
                       record_every: int = 1, end_stops: Sequence[EndStop] = (), max_accelerations=None):
    from . import cbackend

    if not cbackend.available(model.compiled):
        return None
    axes = list(vals) + [a for a in model.locked_axes if a not in vals]
    mds = [modes[a] if a in vals else "acceleration" for a in axes]
    batch = np.broadcast_shapes(*(v.shape[1:] for v in vals.values())) if vals else ()
    cols = [np.broadcast_to(vals[a], (steps + 1,) + batch) if a in vals else np.zeros((steps + 1,) + batch)
            for a in axes]
    values = np.stack(cols, axis=-1) if cols else np.zeros((steps + 1, 0))
    taus = [float((time_constants or {}).get(a, 0.0)) for a in axes]
    amax = [float((max_accelerations or {}).get(a, 0.0)) for a in axes]
    out = cbackend.simulate_c(model.compiled, model.pvec, np.asarray(q0, float), np.asarray(qd0, float), dt, steps,
                              axes, mds, values, taus, interpolation == "linear", record_every, end_stops, amax)
    if out is None:
        return None
    Q, QD, QDD, F = out
    forces = {a: F[..., i] for i, a in enumerate(axes)}
    return Trajectory(np.arange(Q.shape[0]) * dt * record_every, Q, QD, QDD, forces)
