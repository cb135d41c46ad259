"""Plant stepper: a model + fixed-step RK4 integrator (default 1 ms), state get/set and per-step hooks.

``step(dt_control, inputs)`` holds the axis inputs over the control period and integrates it in inner physics
steps. Per inner step, in this order:

1. input hooks ``f(t, plant, inputs) -> inputs`` (e.g. a drive model turning a velocity command into a force or
   an acceleration),
2. stick–slip friction (:class:`crane_sim.friction.StickSlipFriction`, its documented protocol): for every force
   axis with friction the plant computes the holding force (axis force that gives zero acceleration), calls
   ``friction.update(velocity, applied_force, hold_force)`` and either holds the axis (acceleration 0, velocity
   0) or adds the friction force,
3. force hooks ``g(t, plant) -> generalized force (n,)`` (disturbances; use :meth:`Plant.payload_force` to map
   a world force on the payload),

then one RK4 step with everything held. Without hooks and friction the whole control period runs in one call
of the compiled backend (:mod:`crane_sim.cbackend`) when available.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from .integrate import rk4_step, simulate
from .kinematics import HookKinematics
from .numeric_model import ACCELERATION, FORCE, AxisInput, CraneModel, Inputs, Solution

InputHook = Callable[[float, "Plant", dict], dict]
ForceHook = Callable[[float, "Plant"], "np.ndarray | None"]


@dataclass(frozen=True)
class PlantState:
    t: float
    q: np.ndarray
    qd: np.ndarray


def _normalize(inputs: Inputs | None) -> dict[str, AxisInput]:
    return {a: (v if isinstance(v, AxisInput) else AxisInput(FORCE, float(v))) for a, v in (inputs or {}).items()}


class Plant:
    """Stateful simulated crane. ``default_inputs`` apply to axes without a command (default: hoist braked)."""

    def __init__(self, model: CraneModel, *, physics_dt: float = 1e-3, t0: float = 0.0,
                 rope_length: float | None = None, friction: Mapping[str, object] | None = None,
                 input_hooks: list[InputHook] | None = None, force_hooks: list[ForceHook] | None = None,
                 default_inputs: Inputs | None = None) -> None:
        if not physics_dt > 0:
            raise ValueError("physics_dt must be > 0 s")
        self.model = model
        self.physics_dt = float(physics_dt)
        self.friction = dict(friction or {})
        for a in self.friction:
            model.axis_index(a)
        self.input_hooks = list(input_hooks or [])
        self.force_hooks = list(force_hooks or [])
        if default_inputs is None:
            default_inputs = {"hoist": AxisInput(ACCELERATION, 0.0)} if "hoist" in model.axes else {}
        self.default_inputs = _normalize(default_inputs)
        self.t = float(t0)
        self.q, self.qd = model.rest_state(rope_length)
        self.last_solution: Solution = model.solve(self.q, self.qd, self.default_inputs)

    # ---- state -------------------------------------------------------------------------------------------
    def get_state(self) -> PlantState:
        return PlantState(self.t, self.q.copy(), self.qd.copy())

    def set_state(self, q=None, qd=None, t: float | None = None, **coordinates: float) -> None:
        """Set q and/or q' arrays, the time, or single coordinates by name (``sway_x=0.1``,
        ``trolley_rate=0.5`` for velocities)."""
        if q is not None:
            self.q = np.array(q, float).reshape(self.model.n)
        if qd is not None:
            self.qd = np.array(qd, float).reshape(self.model.n)
        for k, v in coordinates.items():
            if k in self.model.coordinate_names:
                self.q[self.model.index(k)] = v
            elif k.endswith("_rate") and k[:-5] in self.model.coordinate_names:
                self.qd[self.model.index(k[:-5])] = v
            else:
                raise KeyError(f"'{k}' is not a coordinate of model '{self.model.name}' "
                               f"({', '.join(self.model.coordinate_names)}, each also with _rate)")
        if t is not None:
            self.t = float(t)
        self.last_solution = self.model.solve(self.q, self.qd, self.default_inputs)

    def crane_state(self) -> dict[str, float]:
        return {k: float(v) for k, v in self.model.crane_state(self.q, self.qd).items()}

    def hook_kinematics(self) -> HookKinematics:
        """Hook kinematics at the current state with the accelerations of the last inner step's inputs."""
        return self.model.hook_kinematics(self.q, self.qd, self.last_solution.qdd)

    def payload_force(self, force_world, body: str = "payload") -> np.ndarray:
        """Generalized force (n,) of a world-frame force (N, (3,)) on the payload (or another body)."""
        return self.model.load_force_generalized(self.q, force_world, body)

    @property
    def axis_forces(self) -> dict[str, float]:
        """N per axis at the start of the last inner step (commanded, or holding force if prescribed)."""
        return {a: float(v) for a, v in self.last_solution.axis_forces.items()}

    # ---- stepping ----------------------------------------------------------------------------------------
    def substeps(self, dt_control: float) -> int:
        n = dt_control / self.physics_dt
        k = int(round(n))
        if k < 1 or abs(n - k) > 1e-6 * max(1.0, n):
            raise ValueError(f"control period {dt_control} s must be a positive multiple of the physics step "
                             f"{self.physics_dt} s")
        return k

    def step(self, dt_control: float, inputs: Inputs | None = None) -> None:
        """Advance by ``dt_control`` (a multiple of physics_dt) holding ``inputs`` (axis -> force or AxisInput)."""
        k = self.substeps(dt_control)
        given = {**self.default_inputs, **_normalize(inputs)}
        if not (self.input_hooks or self.force_hooks or self.friction) and self._step_compiled(k, given):
            return
        for _ in range(k):
            self._substep(given)

    def _step_compiled(self, k: int, given: dict[str, AxisInput]) -> bool:
        modes = {a: v.mode for a, v in given.items()}
        vals = {a: np.full(k + 1, float(v.value)) for a, v in given.items()}
        try:
            traj = simulate(self.model, self.q, self.qd, self.physics_dt, k, modes, vals, interpolation="zoh",
                            backend="auto")
        except RuntimeError:
            return False
        self.q, self.qd = traj.q[-1].copy(), traj.qd[-1].copy()
        self.t += k * self.physics_dt
        # accelerations/forces of the held inputs at the new state (for hook kinematics and axis forces)
        self.last_solution = self.model.solve(self.q, self.qd, given)
        return True

    def _substep(self, given: dict[str, AxisInput]) -> None:
        inputs = dict(given)
        for hook in self.input_hooks:
            inputs = _normalize(hook(self.t, self, inputs))
        gen = None
        for hook in self.force_hooks:
            f = hook(self.t, self)
            if f is not None:
                gen = f if gen is None else gen + f
        for axis, fr in self.friction.items():
            inp = inputs.get(axis, AxisInput(FORCE, 0.0))
            if inp.mode != FORCE:
                continue  # a kinematically driven axis: the drive absorbs friction
            i = self.model.axis_index(axis)
            # holding force: the total axis force that gives zero acceleration (applied force not included)
            trial = {**inputs, axis: AxisInput(ACCELERATION, 0.0)}
            hold = float(self.model.solve(self.q, self.qd, trial, gen).axis_forces[axis])
            applied = float(inp.value)
            out = fr.update(float(self.qd[i]), applied, hold)
            if out.stuck:
                self.qd[i] = 0.0
                inputs[axis] = AxisInput(ACCELERATION, 0.0)
            else:
                inputs[axis] = AxisInput(FORCE, applied + float(out.force))
        sol = self.model.solve(self.q, self.qd, inputs, gen)
        self.last_solution = sol
        f = lambda t, q, qd: self.model.solve(q, qd, inputs, gen).qdd  # noqa: E731
        self.q, self.qd = rk4_step(f, self.t, self.q, self.qd, self.physics_dt, sol.qdd)
        self.t += self.physics_dt


def make_plant(crane, model: str = "planar", *, physics_dt: float = 1e-3, with_friction: bool = True,
               **model_options) -> Plant:
    """A Plant for ``crane`` (name or Crane) with stick–slip friction on every axis that declares Coulomb or
    stiction friction (the viscous part stays in the model's Rayleigh dissipation, so it is not counted twice)."""
    from crane_description import Crane, load

    from .friction import FrictionParams, StickSlipFriction
    from .registry import make_model

    c = load(crane) if isinstance(crane, str) else crane
    assert isinstance(c, Crane)
    m = make_model(c, model, **model_options)
    fr = {}
    if with_friction:
        for ax in c.axes:
            if ax.name in m.axes and (ax.friction.coulomb > 0 or ax.friction.stiction > 0):
                fr[ax.name] = StickSlipFriction(FrictionParams(0.0, ax.friction.coulomb, ax.friction.stiction))
    return Plant(m, physics_dt=physics_dt, friction=fr, rope_length=model_options.get("rope_length"))
