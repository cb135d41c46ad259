"""Numeric crane model: a derived :class:`~crane_sim.derivation.CompiledModel` plus parameter values.

Each axis input is either a force (N, generalized force on the axis coordinate; for the hoist along +rope length)
or a prescribed acceleration (m/s², kinematic input: [imu2020]'s ideal velocity drive, the planners' profiles, an axis
held by stiction). Prescribed accelerations are realised by partitioning M q'' + h = tau into free (f) and
prescribed (p) coordinates:

    M_ff q''_f = tau_f - h_f - M_fp a_p,    lambda_p = M_pf q''_f + M_pp a_p + h_p - tau_p

where lambda_p is the extra axis force (N) the drive/brake must exert to realise a_p (returned as ``axis_forces``).
All arrays may carry a leading batch shape (..., n) — scenarios vectorized by numpy broadcasting; parameters may
be arrays of the batch shape (e.g. a rope-length sweep).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from operator import mul
from typing import Mapping, Union

import numpy as np

from .kinematics import HookKinematics
from .compiled_model import CompiledModel

FORCE, ACCELERATION = "force", "acceleration"


@dataclass(frozen=True)
class AxisInput:
    """One axis input: ``mode`` "force" (N) or "acceleration" (m/s², prescribed)."""

    mode: str
    value: Union[float, np.ndarray]

    def __post_init__(self) -> None:
        if self.mode not in (FORCE, ACCELERATION):
            raise ValueError(f"axis input mode must be 'force' or 'acceleration', got {self.mode!r}")


def force(value) -> AxisInput:
    return AxisInput(FORCE, value)


def acceleration(value) -> AxisInput:
    return AxisInput(ACCELERATION, value)


Inputs = Mapping[str, Union[AxisInput, float]]  #: axis -> input; a bare number is a force


@dataclass(frozen=True)
class Solution:
    qdd: np.ndarray  #: (..., n) generalized accelerations
    axis_forces: dict[str, np.ndarray]  #: axis -> force the axis exerts (commanded, or holding force if prescribed)


@dataclass(frozen=True)
class CraneModel:
    """A plant model with parameter values. Build with :func:`crane_sim.registry.make_model`."""

    name: str
    compiled: CompiledModel
    params: dict[str, Union[float, np.ndarray]]
    fixed_rope_length: float | None = None  #: rope length when it is a parameter, None if a coordinate
    locked_axes: tuple[str, ...] = ()  #: axes the crane does not have: held at zero acceleration by default
    info: dict[str, str] = field(default_factory=dict)  #: parameter -> where its value came from

    # ---- structure ---------------------------------------------------------------------------------------
    @property
    def coordinate_names(self) -> tuple[str, ...]:
        return self.compiled.info.coordinate_names

    @property
    def n(self) -> int:
        return self.compiled.n

    @property
    def axes(self) -> tuple[str, ...]:
        """Actuated axes (trolley, bridge, hoist) of this model, including locked ones."""
        return tuple(self.compiled.info.actuated)

    def index(self, coordinate: str) -> int:
        return self.coordinate_names.index(coordinate)

    def axis_index(self, axis: str) -> int:
        try:
            return self.compiled.info.actuated[axis]
        except KeyError:
            raise KeyError(f"model '{self.name}' has no axis '{axis}' (has: {', '.join(self.axes)})") from None

    def __post_init__(self) -> None:
        names = self.compiled.parameter_names
        object.__setattr__(self, "_pvec", [self.params[n] for n in names])
        object.__setattr__(self, "_scalar", not any(np.ndim(p) for p in self._pvec))

    @property
    def scalar_parameters(self) -> bool:
        """True when no parameter is an array (one scenario, not a batch)."""
        return self._scalar

    @property
    def pvec(self) -> list:
        """Parameter values in the order of the model's parameter symbols (computed once per instance)."""
        return self._pvec

    def with_params(self, **values) -> "CraneModel":
        unknown = set(values) - set(self.params)
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)} for model '{self.name}'")
        p = dict(self.params)
        p.update(values)
        fixed = p.get("l", self.fixed_rope_length) if self.fixed_rope_length is not None else None
        return replace(self, params=p, fixed_rope_length=fixed if np.ndim(fixed) == 0 else None)

    def rest_state(self, rope_length: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(q, q') at rest with the load hanging straight down; ``rope_length`` for models that hoist."""
        q = np.zeros(self.n)
        if "hoist" in self.coordinate_names:
            q[self.index("hoist")] = self.params.get("l0", 1.0) if rope_length is None else rope_length
        return q, np.zeros(self.n)

    # ---- dynamics ----------------------------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        return self.compiled.mass_matrix(np.asarray(q, float), self.pvec)

    def bias(self, q, qd) -> np.ndarray:
        return self.compiled.bias(np.asarray(q, float), np.asarray(qd, float), self.pvec)

    def solve(self, q, qd, inputs: Inputs | None = None, generalized=None) -> Solution:
        """Accelerations and axis forces for the given axis inputs and extra generalized forces (..., n)."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        p = self.pvec
        M, h = self.compiled.mass_matrix(q, p), self.compiled.bias(q, qd, p)
        batch = M.shape[:-2]
        tau = np.zeros(batch + (self.n,))
        if generalized is not None:
            tau = tau + generalized
        given = dict(inputs or {})
        for axis in self.locked_axes:
            given.setdefault(axis, AxisInput(ACCELERATION, 0.0))
        pres_idx, pres_val, pres_axes, forces = [], [], [], {}
        for axis, inp in given.items():
            i = self.axis_index(axis)
            if not isinstance(inp, AxisInput):
                inp = AxisInput(FORCE, inp)
            if inp.mode == FORCE:
                tau[..., i] += inp.value
                forces[axis] = np.asarray(inp.value, float)
            else:
                pres_idx.append(i)
                pres_val.append(np.broadcast_to(np.asarray(inp.value, float), batch))
                pres_axes.append(axis)
        rhs = tau - h
        if not pres_idx:
            return Solution(np.linalg.solve(M, rhs[..., None])[..., 0], forces)
        pi = np.array(pres_idx)
        fi = np.array([i for i in range(self.n) if i not in pres_idx], dtype=int)
        a_p = np.stack(pres_val, axis=-1)
        qdd = np.empty(batch + (self.n,))
        qdd[..., pi] = a_p
        if fi.size:
            Mff = M[..., fi[:, None], fi[None, :]]
            r = rhs[..., fi] - np.einsum("...ij,...j->...i", M[..., fi[:, None], pi[None, :]], a_p)
            qdd[..., fi] = np.linalg.solve(Mff, r[..., None])[..., 0]
        lam = np.einsum("...ij,...j->...i", M[..., pi, :], qdd) - rhs[..., pi]
        for k, axis in enumerate(pres_axes):
            forces[axis] = lam[..., k]
        return Solution(qdd, forces)

    def accelerations(self, q, qd, inputs: Inputs | None = None, generalized=None) -> np.ndarray:
        return self.solve(q, qd, inputs, generalized).qdd

    # ---- energies ----------------------------------------------------------------------------------------
    def kinetic_energy(self, q, qd) -> np.ndarray:
        return self.compiled.kinetic(np.asarray(q, float), np.asarray(qd, float), self.pvec)

    def potential_energy(self, q) -> np.ndarray:
        """J, gravity (zero at the trolley rail height) plus springs (rope twist)."""
        return self.compiled.potential(np.asarray(q, float), self.pvec)

    def energy(self, q, qd) -> np.ndarray:
        return self.kinetic_energy(q, qd) + self.potential_energy(q)

    # ---- outputs -----------------------------------------------------------------------------------------
    def load_force_generalized(self, q, force_world, body: str = "payload") -> np.ndarray:
        """Generalized force J^T F of a world-frame force F (..., 3) acting at a body's centre (wind, a push)."""
        J = self.compiled.point_jacobian(body, np.asarray(q, float), self.pvec)
        return np.einsum("...ji,...j->...i", J, np.asarray(force_world, float))

    def _axis_value(self, q, qd, axis: str, default: float):
        if axis in self.axes:
            i = self.axis_index(axis)
            return q[..., i], qd[..., i]
        z = np.zeros(q.shape[:-1])
        return z + default, z

    def crane_state(self, q, qd) -> dict[str, np.ndarray]:
        """Named state (crane_msgs/CraneState field names). Sway angles are the rope angles in the x–z and
        y–z planes, sway_x = atan2(e_x, -e_z), positive when the load is displaced toward +x."""
        q, qd = np.asarray(q, float), np.asarray(qd, float)
        out: dict[str, np.ndarray] = {}
        out["trolley"], out["trolley_velocity"] = self._axis_value(q, qd, "trolley", 0.0)
        out["bridge"], out["bridge_velocity"] = self._axis_value(q, qd, "bridge", 0.0)
        if "hoist" in self.axes:
            out["rope_length"], out["rope_rate"] = self._axis_value(q, qd, "hoist", 0.0)
        else:
            out["rope_length"] = np.zeros(q.shape[:-1]) + self.params["l"]
            out["rope_rate"] = np.zeros(q.shape[:-1])
        out["hoist"], out["hoist_velocity"] = out["rope_length"], out["rope_rate"]
        for rope, prefix in (("rope", ""), ("sling", "load_")):
            if rope not in self.compiled.info.ropes:
                continue
            e, J = self.compiled.rope(rope, q, self.pvec)
            ed = np.einsum("...ij,...j->...i", J, qd)
            for ax, k in (("x", 0), ("y", 1)):
                den = e[..., k] ** 2 + e[..., 2] ** 2
                out[f"{prefix}sway_{ax}"] = np.arctan2(e[..., k], -e[..., 2])
                out[f"{prefix}sway_{ax}_rate"] = (-e[..., 2] * ed[..., k] + e[..., k] * ed[..., 2]) / den
            if rope == "rope":
                # [alfares]'s polar angle theta1 and azimuth theta2 (x_001 = our y, y_001 = our x, z_001 down)
                out["theta1"] = np.arccos(np.clip(-e[..., 2], -1.0, 1.0))
                out["theta2"] = np.arctan2(e[..., 1], e[..., 0])
        out["twist"] = q[..., self.index("twist")] if "twist" in self.coordinate_names else np.zeros(q.shape[:-1])
        return out

    def crane_state_floats(self, q, qd) -> dict[str, float]:
        """:meth:`crane_state` of one state (q, qd of shape (n,), scalar parameters) as plain floats: the same
        quantities in the same order, on Python floats (the simulator reads its truth every control step; the
        model's indices and keys are looked up once, :meth:`_floats_plan`)."""
        plan = self.__dict__.get("_fplan") or self._floats_plan()
        axes, hoist, ropes, twist = plan
        ql, qdl = np.asarray(q, float).tolist(), np.asarray(qd, float).tolist()
        n, args = len(ql), ql + self._pvec
        out: dict[str, float] = {}
        for key, vkey, i in axes:
            out[key], out[vkey] = (ql[i], qdl[i]) if i is not None else (0.0, 0.0)
        rope = (ql[hoist], qdl[hoist]) if hoist is not None else (float(self.params["l"]), 0.0)
        out["rope_length"], out["rope_rate"] = rope
        out["hoist"], out["hoist_velocity"] = rope
        for fe, fJ, keys, polar in ropes:
            e = list(map(float, fe(*args)))
            J = list(map(float, fJ(*args)))
            ed = [sum(map(mul, J[k * n:k * n + n], qdl)) for k in range(3)]  # J q', row by row in order
            for (key, rkey), k in zip(keys, (0, 1)):
                den = e[k] ** 2 + e[2] ** 2
                out[key] = math.atan2(e[k], -e[2])
                out[rkey] = (-e[2] * ed[k] + e[k] * ed[2]) / den
            if polar:
                out["theta1"] = math.acos(min(max(-e[2], -1.0), 1.0))
                out["theta2"] = math.atan2(e[1], e[0])
        out["twist"] = ql[twist] if twist is not None else 0.0
        return out

    def _floats_plan(self) -> tuple:
        """What :meth:`crane_state_floats` reads where: ((key, velocity key, index | None) per travel axis, the
        hoist index | None, (e, J_e, keys, is the rope) per rope, the twist index | None); kept on the model."""
        c = self.compiled
        act, names = c.info.actuated, c.info.coordinate_names
        axes = tuple((a, f"{a}_velocity", act.get(a)) for a in ("trolley", "bridge"))
        ropes = tuple((*c._ropes[r], tuple((f"{prefix}sway_{ax}", f"{prefix}sway_{ax}_rate") for ax in "xy"),
                       r == "rope")
                      for r, prefix in (("rope", ""), ("sling", "load_")) if r in c.info.ropes)
        plan = (axes, act.get("hoist"), ropes, names.index("twist") if "twist" in names else None)
        object.__setattr__(self, "_fplan", plan)
        return plan

    def hook_kinematics(self, q, qd, qdd) -> HookKinematics:
        """World-frame kinematics of the hook point and frame (single pendulums: the rope end = load point)."""
        q, qd, qdd = (np.asarray(a, float) for a in (q, qd, qdd))
        hook = self.compiled.info.hook
        p, J, Jdqd = self.compiled.point(hook, q, qd, self.pvec)
        R, W, Wdqd = self.compiled.frame(hook, q, qd, self.pvec)
        mv = lambda A, x: np.einsum("...ij,...j->...i", A, x)  # noqa: E731
        return HookKinematics(position=p, velocity=mv(J, qd), acceleration=mv(J, qdd) + Jdqd, R_world_hook=R,
                              angular_velocity=mv(W, qd), angular_acceleration=mv(W, qdd) + Wdqd)
