"""Fixed-step RK4 integration of a :class:`~crane_sim.numeric_model.CraneModel`, scalar or batched.

The state is (q, q'); the classical 4th-order Runge–Kutta method advances it by ``dt`` (default physics step
1 ms). Axis inputs may change within a step: :func:`simulate` evaluates each axis value at the RK4 stage times
by linear interpolation between samples (``interpolation="linear"``, exact for piecewise-linear profiles and
2nd-order accurate for smooth ones) or holds the sample of the step start (``"zoh"``, what a digital drive does).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from .numeric_model import AxisInput, CraneModel, Inputs



@dataclass(frozen=True)
class Trajectory:
    """Samples at the step boundaries: t (K,), q, qd, qdd (K, ..., n), axis_forces axis -> (K, ...) N (the
    commanded force, or the holding force that realises a prescribed acceleration)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    axis_forces: dict[str, np.ndarray]


Deriv = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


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


def simulate(model: CraneModel, q0: np.ndarray, qd0: np.ndarray, dt: float, steps: int,
             modes: Mapping[str, str], values: Mapping[str, np.ndarray], *, interpolation: str = "linear",
             generalized: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
             time_constants: Mapping[str, float] | None = None, backend: str = "auto",
             record_every: int = 1) -> "Trajectory":
    """Integrate ``steps`` RK4 steps of ``dt``.

    modes: axis -> "force" | "acceleration" | "velocity"; a "velocity" axis follows its commanded velocity through
    a first-order lag, prescribed acceleration (v_cmd - v)/tau with tau = time_constants[axis] > 0. values: axis -> samples at the step boundaries, shape
    (steps + 1,) + batch. Returns a :class:`Trajectory` sampled at the step boundaries.
    backend: "auto" (compiled C when available and no ``generalized`` callback), "c" or "numpy".
    record_every: keep every n-th step boundary only (must divide ``steps``).
    """
    if interpolation not in ("linear", "zoh"):
        raise ValueError(f"interpolation must be 'linear' or 'zoh', got {interpolation!r}")
    vals = {a: np.asarray(v, float) for a, v in values.items()}
    if record_every < 1 or steps % record_every:
        raise ValueError(f"record_every={record_every} must divide steps={steps}")
    if generalized is None and backend != "numpy":
        fast = _simulate_compiled(model, q0, qd0, dt, steps, modes, vals, interpolation, time_constants,
                                  record_every)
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
    state = {"k": 0}

    taus = dict(time_constants or {})
    for a, m in modes.items():
        if m == "velocity" and not taus.get(a, 0.0) > 0.0:
            raise ValueError(f"velocity mode on '{a}' needs a time constant > 0 (an ideal drive: use acceleration)")
    idx = {a: model.axis_index(a) for a in vals}

    def inputs_at(k: int, frac: float, vv: np.ndarray) -> Inputs:
        out = {}
        for a, v in vals.items():
            x = v[k] if (frac == 0.0 or interpolation == "zoh") else (1.0 - frac) * v[k] + frac * v[min(k + 1, steps)]
            if modes[a] == "velocity":
                out[a] = AxisInput("acceleration", (x - vv[..., idx[a]]) / taus[a])
            else:
                out[a] = AxisInput(modes[a], x)
        return out

    def f(t: float, qq: np.ndarray, vv: np.ndarray) -> np.ndarray:
        frac = (t - state["t0"]) / dt
        gen = generalized(t, qq, vv) if generalized is not None else None
        return model.solve(qq, vv, inputs_at(state["k"], frac, vv), gen).qdd

    for k in range(steps + 1):
        sol = model.solve(q, qd, inputs_at(k, 0.0, qd), generalized(k * dt, q, qd) if generalized else None)
        if k % record_every == 0:
            r = k // record_every
            Q[r], QD[r], QDD[r] = q, qd, sol.qdd
            for a, F in sol.axis_forces.items():
                forces.setdefault(a, []).append(np.asarray(F))
        if k == steps:
            break
        state["k"], state["t0"] = k, k * dt
        q, qd = rk4_step(f, k * dt, q, qd, dt, sol.qdd)
    t = np.arange(K) * dt * record_every
    return Trajectory(t, Q, QD, QDD, {a: np.stack(v) for a, v in forces.items()})


def _simulate_compiled(model: CraneModel, q0, qd0, dt, steps, modes, vals, interpolation, time_constants,
                       record_every: int = 1):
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
    out = cbackend.simulate_c(model.compiled, model.pvec, np.asarray(q0, float), np.asarray(qd0, float), dt, steps,
                              axes, mds, values, taus, interpolation == "linear", record_every)
    if out is None:
        return None
    Q, QD, QDD, F = out
    forces = {a: F[..., i] for i, a in enumerate(axes)}
    return Trajectory(np.arange(Q.shape[0]) * dt * record_every, Q, QD, QDD, forces)
