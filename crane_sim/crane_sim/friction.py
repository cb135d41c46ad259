"""Axis friction: viscous + Coulomb + stiction with stick–slip ([kress] Kress & Noakes Sec. 3.4 / Table 2).

[kress] reduces the driving force of its physical model (eq. 13) "by a nonlinear friction force" with a stiction
(break-away) level F_s and a Coulomb (kinetic) level F_c; it does not print the friction law, so the standard
stick–slip (Karnopp-type) model is used [reconstructed]:

    sliding (|v| > 0):   F_f = −c v − F_c sign(v)
    stuck   (v = 0):     the axis is held (acceleration 0) as long as the force the contact must supply to hold
                         it, R = F_hold − F_applied, satisfies |R| ≤ F_s; then F_f = R.
    break-away:          |R| > F_s  →  sliding starts in the direction of the net force F_applied − F_hold,
                         with F_f = −F_c sign(F_applied − F_hold).
    re-sticking:         a sliding axis whose velocity reaches |v| ≤ ``stick_velocity`` or changes sign
                         between two calls is tested with the stuck rule above.

F_hold is what the plant reports as the axis force needed to keep that axis at zero acceleration (its holding /
constraint force for a prescribed acceleration of 0), F_applied the drive force; both N, along the axis.

Plant protocol, once per physics step for each axis with friction::

    out = friction.update(velocity, applied_force, hold_force)
    if out.stuck:  prescribe acceleration 0 on the axis and set its velocity to 0
    else:          apply applied_force + out.force as the axis force

:func:`friction_axis_force` runs this protocol on a :class:`crane_sim.numeric_model.CraneModel` (scalar or batched).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

from crane_description.model import Friction as FrictionData

ArrayLike = Union[float, np.ndarray]


@dataclass(frozen=True)
class FrictionParams:
    """Friction law parameters (units in the names' docstrings). Values may be numpy arrays of one batch shape
    (scenario sweeps, e.g. [kress] Table 2's rows in one run)."""

    viscous: ArrayLike = 0.0  #: N·s/m, viscous coefficient c
    coulomb: ArrayLike = 0.0  #: N, kinetic (Coulomb) force F_c
    stiction: ArrayLike = 0.0  #: N, break-away force F_s (0 = equal to coulomb: no stiction peak)
    stick_velocity: float = 1e-5  #: m/s, |v| at or below which a sliding axis is tested for sticking

    def __post_init__(self) -> None:
        for name in ("viscous", "coulomb", "stiction"):
            v = np.asarray(getattr(self, name), float)
            if not np.all(np.isfinite(v) & (v >= 0.0)):
                raise ValueError(f"{name} must be a finite force coefficient >= 0, got {getattr(self, name)}")
        st, co = np.asarray(self.stiction, float), np.asarray(self.coulomb, float)
        if np.any((st > 0.0) & (st < co)):
            raise ValueError(f"stiction ({self.stiction} N) must be >= coulomb ({self.coulomb} N) or 0")
        if not self.stick_velocity > 0.0:
            raise ValueError(f"stick_velocity must be > 0 m/s, got {self.stick_velocity}")

    @property
    def breakaway(self) -> np.ndarray:
        """N: the force that must be exceeded to start sliding (F_s, or F_c where no stiction is given)."""
        st = np.asarray(self.stiction, float)
        return np.where(st > 0.0, st, np.asarray(self.coulomb, float))

    @classmethod
    def from_description(cls, friction: FrictionData, stick_velocity: float = 1e-5) -> "FrictionParams":
        """From a crane YAML axis ``friction`` block (crane_description.Friction)."""
        return cls(friction.viscous, friction.coulomb, friction.stiction, stick_velocity)


@dataclass(frozen=True)
class FrictionOutput:
    stuck: np.ndarray  #: bool: the plant must hold the axis (acceleration 0, velocity 0)
    force: np.ndarray  #: N, friction force on the axis (sliding: −c v − F_c sign v; stuck: the holding reaction R)


def _out(x):
    return x.item() if isinstance(x, np.ndarray) and x.ndim == 0 else x


class StickSlipFriction:
    """Stateful stick–slip friction of one axis (see module docstring); scalar or batched (numpy arrays, one
    element per scenario). Starts stuck when ``initially_at_rest`` (and a break-away force is given)."""

    def __init__(self, params: FrictionParams, initially_at_rest: bool = True, shape: tuple[int, ...] = ()) -> None:
        self.params = params
        shape = np.broadcast_shapes(shape, np.shape(params.breakaway), np.shape(params.viscous))
        self.stuck = np.broadcast_to(bool(initially_at_rest) & (params.breakaway > 0.0), shape).copy()
        self._last_velocity = np.zeros(shape)

    def sliding_force(self, velocity: ArrayLike) -> ArrayLike:
        """N: −c v − F_c sign(v) (0 Coulomb part at v = 0)."""
        v = np.asarray(velocity, float)
        return _out(-np.asarray(self.params.viscous) * v - np.asarray(self.params.coulomb) * np.sign(v))

    def update(self, velocity: ArrayLike, applied_force: ArrayLike, hold_force: ArrayLike) -> FrictionOutput:
        """One step: decide stick or slip and return the friction force (N). ``velocity`` m/s, forces N."""
        p = self.params
        v = np.asarray(velocity, float)
        reaction = np.asarray(hold_force, float) - np.asarray(applied_force, float)  # contact must supply this
        f_s, f_c, c = p.breakaway, np.asarray(p.coulomb, float), np.asarray(p.viscous, float)
        near = (np.abs(v) <= p.stick_velocity) | (v * self._last_velocity < 0.0)
        holds = np.abs(reaction) <= f_s
        was_stuck = self.stuck
        breakaway = was_stuck & ~holds
        stuck = np.where(was_stuck, holds, near & (f_s > 0.0) & holds)
        # Coulomb opposes the net force when starting from (or passing through) zero speed, else the velocity
        slide = np.where(breakaway | near, -c * v + f_c * np.sign(reaction), -c * v - f_c * np.sign(v))
        force = np.where(stuck, reaction, slide)
        self.stuck = np.asarray(stuck)
        self._last_velocity = np.where(stuck | breakaway, 0.0, v)
        return FrictionOutput(_out(self.stuck.copy()), _out(force))


def friction_axis_force(model, q: np.ndarray, qd: np.ndarray, axis: str, applied: ArrayLike,
                        friction: StickSlipFriction, inputs: dict | None = None,
                        generalized: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The plant protocol above for one step of a :class:`crane_sim.numeric_model.CraneModel` (scalar or batched).

    Asks the model for the axis' holding force (prescribed acceleration 0, other ``inputs`` and ``generalized``
    forces as given), updates ``friction`` and returns (friction force N to add to ``applied`` as the axis force
    for this step, stuck mask). Where stuck, the returned force makes the total equal the holding force and the
    axis velocity in ``qd`` is set to 0 in place, so a batch with mixed stuck/sliding scenarios can be integrated
    with one force input per axis (the holding force is frozen over the step: O(dt²) drift, reset each step).
    """
    from .numeric_model import ACCELERATION, AxisInput  # local: keeps this module usable without the model stack

    i = model.axis_index(axis)
    hold_inputs = dict(inputs or {})
    hold_inputs[axis] = AxisInput(ACCELERATION, 0.0)
    hold = model.solve(q, qd, hold_inputs, generalized).axis_forces[axis]
    out = friction.update(qd[..., i], applied, hold)
    stuck = np.asarray(out.stuck)
    qd[..., i] = np.where(stuck, 0.0, qd[..., i])
    return np.where(stuck, np.asarray(hold) - np.asarray(applied, float), out.force), stuck
