"""Declarative crane models: from bodies, energies and dissipation to numpy equations of motion.

A model is declared once as a :class:`ModelSpec` — generalized coordinates, point masses and rigid bodies whose
world positions (and orientations) are functions of the coordinates, extra potential energy (springs), a Rayleigh
dissipation function and which coordinate each axis drives. The equations of motion

    M(q) q'' + h(q, q') = tau,   h = (d/dq (dT/dq')) q' - dT/dq + dV/dq + dD/dq'

follow by Lagrange's equations. The symbolic work is done by sympy (a well-kept, widely used computer-algebra
library — it beats a hand-written Lagrange derivation per model, whose sign slips are exactly what the printed
appendix of [alfares] shows) exactly once per model structure, then lambdified to numpy with common-subexpression
elimination (:mod:`crane_sim.compiled_model`); :mod:`crane_sim.model_cache` stores the result on disk, so each
structure is derived once per machine. The numeric functions broadcast over any leading batch shape (scenarios).

World frame: x along the trolley girder, y along the rails, z up (REP-103); gravity is -g e_z.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable, Sequence

import sympy as sp

from .compiled_model import CompiledModel, ModelInfo


@dataclass(frozen=True, eq=False)
class Body:
    """A point mass (``rotation`` None) or rigid body.

    position: world position of the centre of mass, a 3-vector of expressions in the coordinates.
    rotation: R_world_body (3x3) as expressions, for rotational kinetic energy and frame kinematics.
    inertia: principal moments (kg m^2) about the body axes through the centre of mass.
    gravity: False for reduced inertias (e.g. a hoist drum reflected to the rope) that have no weight.
    """

    name: str
    mass: sp.Expr
    position: sp.Matrix
    rotation: sp.Matrix | None = None
    inertia: tuple[sp.Expr, sp.Expr, sp.Expr] = (0, 0, 0)
    gravity: bool = True


@dataclass(frozen=True, eq=False)
class ModelSpec:
    """Everything a crane model declares; the equations of motion are derived from it (:func:`derive`)."""

    name: str
    coordinates: tuple[sp.Symbol, ...]
    velocities: tuple[sp.Symbol, ...]
    parameters: tuple[sp.Symbol, ...]  #: must include the gravity symbol ``g``
    bodies: tuple[Body, ...]
    actuated: dict[str, int]  #: axis name -> index of the coordinate its force drives
    potential: sp.Expr = sp.Integer(0)  #: extra potential energy (springs); gravity is added from the bodies
    dissipation: sp.Expr = sp.Integer(0)  #: Rayleigh function D(q, q'), generalized damping force dD/dq'
    hook: str = ""  #: name of the body whose frame is the hook (position + rotation)
    ropes: dict[str, sp.Matrix] = field(default_factory=dict)  #: unit vectors down each rope/sling, for sway angles

    @functools.cached_property
    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(str(c) for c in self.coordinates)


def time_derivative(expr: sp.Matrix | sp.Expr, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]):
    """d/dt of an expression of q along q' (chain rule)."""
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(lambda e: time_derivative(e, q, qd))
    return sum((sp.diff(expr, qi) * qdi for qi, qdi in zip(q, qd)), sp.Integer(0))


def angular_velocity(R: sp.Matrix, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]) -> sp.Matrix:
    """World-frame angular velocity omega of R_world_body: [omega]x = R' R^T."""
    W = time_derivative(R, q, qd) * R.T
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])


def kinetic_energy(spec: ModelSpec) -> sp.Expr:
    q, qd = spec.coordinates, spec.velocities
    T = sp.Integer(0)
    for b in spec.bodies:
        v = time_derivative(b.position, q, qd)
        T += b.mass * (v.T * v)[0] / 2
        if b.rotation is not None and any(i != 0 for i in b.inertia):
            w_body = b.rotation.T * angular_velocity(b.rotation, q, qd)
            T += sum((I * w_body[k] ** 2 for k, I in enumerate(b.inertia)), sp.Integer(0)) / 2
    return T


def potential_energy(spec: ModelSpec) -> sp.Expr:
    g = next(p for p in spec.parameters if str(p) == "g")
    return spec.potential + sum((b.mass * g * b.position[2] for b in spec.bodies if b.gravity), sp.Integer(0))


@dataclass(frozen=True, eq=False)
class Derived:
    """Symbolic results of :func:`derive` (kept for tests and documentation)."""

    mass_matrix: sp.Matrix
    bias: sp.Matrix  #: h(q, q') = Coriolis/centrifugal + gravity + spring + damping
    kinetic: sp.Expr
    potential: sp.Expr


def derive(spec: ModelSpec) -> Derived:
    """Lagrange's equations M q'' + h = tau from the declared energies and dissipation."""
    q, qd = list(spec.coordinates), list(spec.velocities)
    T, V = kinetic_energy(spec), potential_energy(spec)
    dT_dqd = sp.Matrix([sp.diff(T, v) for v in qd])
    M = dT_dqd.jacobian(qd)
    h = dT_dqd.jacobian(q) * sp.Matrix(qd) - sp.Matrix([sp.diff(T, c) for c in q]) \
        + sp.Matrix([sp.diff(V, c) for c in q]) + sp.Matrix([sp.diff(spec.dissipation, v) for v in qd])
    return Derived(M, h, T, V)


def _lambdify(args: Sequence[sp.Symbol], exprs: Sequence[sp.Expr]) -> Callable[..., list]:
    return sp.lambdify(list(args), list(exprs), modules="numpy", cse=True)


def model_info(spec: ModelSpec, key: str = "") -> ModelInfo:
    return ModelInfo(spec.name, spec.coordinate_names, tuple(str(p) for p in spec.parameters), dict(spec.actuated),
                     spec.hook, tuple(spec.ropes), key)


def compile_spec(spec: ModelSpec, key: str = "") -> CompiledModel:
    """Derive and lambdify (numpy, with common-subexpression elimination). Processes get their models through
    :func:`crane_sim.model_cache.compiled`, which does this once per model structure and machine."""
    d = derive(spec)
    q, qd, p = list(spec.coordinates), list(spec.velocities), list(spec.parameters)
    aq, aqd = q + p, q + qd + p
    points, frames, ropes = {}, {}, {}
    for b in spec.bodies:
        J = b.position.jacobian(q)
        points[b.name] = (_lambdify(aq, list(b.position)), _lambdify(aq, list(J)),
                          _lambdify(aqd, list(time_derivative(J, q, qd) * sp.Matrix(qd))))
        if b.rotation is not None:
            W = angular_velocity(b.rotation, q, qd).jacobian(qd)
            frames[b.name] = (_lambdify(aq, list(b.rotation)), _lambdify(aq, list(W)),
                              _lambdify(aqd, list(time_derivative(W, q, qd) * sp.Matrix(qd))))
    for name, e in spec.ropes.items():
        ropes[name] = (_lambdify(aq, list(e)), _lambdify(aq, list(e.jacobian(q))))
    cm = CompiledModel(model_info(spec, key), lambda: spec, _lambdify(aq, list(d.mass_matrix)),
                       _lambdify(aqd, list(d.bias)), _lambdify(aqd, [d.kinetic]), _lambdify(aq, [d.potential]),
                       points, frames, ropes)
    cm.__dict__["derived"] = d  # (functools.cached_property's slot: no second derivation)
    return cm
