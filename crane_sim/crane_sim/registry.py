"""Model registry: build any plant model by name from a crane parameter set (crane_description).

| name | coordinates | paper |
|---|---|---|
| planar | trolley, sway_x | [hoang2014] eqs (1)-(2) |
| planar_hoist | trolley, hoist, sway_x | [yusop2006] eqs 4.8-4.10 |
| gantry_3d | trolley, bridge, hoist, swing_x, swing_y [, twist] | [alfares] eqs 1-2 (exact equations re-derived in the tests) |
| double_pendulum | trolley, bridge, swing_x, swing_y, load_swing_x, load_swing_y | [imu2020] eqs 10-13 |

Parameter values come from the :class:`crane_description.Crane` (documented per model in
docs/methods.md, crane_sim plant models section); ``overrides`` replaces any by its symbol name (see
:mod:`crane_sim.model_specs`).
Axes the crane does not have (e.g. the bridge of a lab crane in gantry_3d) are locked (zero acceleration).
"""
from __future__ import annotations

from typing import Union

from crane_description import Crane, load

from .model_cache import compiled
from .numeric_model import CraneModel

MODEL_NAMES = ("planar", "planar_hoist", "gantry_3d", "double_pendulum")


def _crane(crane: Union[str, Crane]) -> Crane:
    return load(crane) if isinstance(crane, str) else crane


def _visc(axis) -> float:
    return float(axis.friction.viscous) if axis is not None else 0.0


def _mass(axis) -> float:
    """kg: the axis's own mass plus, for induction-motor drives, the motors' reflected rotor inertia
    ([alfares]'s I/r² terms in M_u, M_v, M_l)."""
    if axis is None:
        return 0.0
    motor = axis.drive.motor if axis.drive.kind == "induction_motor" else None
    return float(axis.mass) + (motor.reflected_mass if motor is not None else 0.0)


def make_model(crane: Union[str, Crane], model: str = "planar", *, rope_length: float | None = None,
               twist: bool | None = None, rope_damping: float = 0.0, sling_damping: float = 0.0,
               viscous: bool = True, overrides: dict | None = None) -> CraneModel:
    """Build plant model ``model`` for ``crane`` (a name for crane_description.load or a Crane).

    rope_length: fixed rope length of planar/double_pendulum, or the nominal (rest) length of the hoisting
        models; default ``crane.rope.length``.
    twist: gantry_3d only — integrate the payload rotation about the rope against Q; default: when the crane has
        Q > 0 and an axial payload inertia.
    rope_damping, sling_damping: double_pendulum joint damping b1, b2 (N m s/rad, [imu2020]'s Rayleigh function (6)).
    viscous: include the axes' viscous friction (Friction.viscous, [hoang2014]'s f11) as Rayleigh dissipation. Coulomb
        friction and stiction are not part of the model (crane_sim.friction applies them as axis forces).
    """
    c = _crane(crane)
    l = float(c.rope.length if rope_length is None else rope_length)
    k = 1.0 if viscous else 0.0
    hook_mass = float(c.hook.mass) if c.hook is not None else 0.0
    locked: list[str] = []
    fixed: float | None = None
    if model == "planar":
        comp = compiled("planar")
        p = dict(m_t=_mass(c.trolley), m_p=float(c.payload.mass) + hook_mass, l=l, c_x=k * _visc(c.trolley))
        fixed = l
    elif model == "planar_hoist":
        comp = compiled("planar_hoist")
        p = dict(m_t=_mass(c.trolley), m_h=_mass(c.hoist), m_p=float(c.payload.mass) + hook_mass,
                 c_x=k * _visc(c.trolley), c_l=k * _visc(c.hoist), l0=l)
        if c.hoist is None:
            locked.append("hoist")
    elif model == "gantry_3d":
        Ia = float(c.payload.inertia_axial)
        use_twist = (c.rope.twist_stiffness > 0 and Ia > 0) if twist is None else bool(twist)
        if use_twist and Ia <= 0:
            raise ValueError("gantry_3d twist needs a payload axial inertia (payload.inertia_axial > 0)")
        comp = compiled("gantry_3d", use_twist)
        p = dict(m_t=_mass(c.trolley), m_b=_mass(c.bridge), m_h=_mass(c.hoist), m_p=float(c.payload.mass) + hook_mass,
                 I_t=float(c.payload.inertia_transverse), I_a=Ia, Q=float(c.rope.twist_stiffness),
                 c_x=k * _visc(c.trolley), c_y=k * _visc(c.bridge), c_l=k * _visc(c.hoist), l0=l)
        locked += [a for a, ax in (("bridge", c.bridge), ("hoist", c.hoist)) if ax is None]
    elif model == "double_pendulum":
        if c.hook is None:
            raise ValueError(f"double_pendulum needs a crane with a hook block (crane '{c.name}' has no 'hook')")
        comp = compiled("double_pendulum")
        p = dict(m_t=_mass(c.trolley), m_b=_mass(c.bridge), m_k=hook_mass, m_p=float(c.payload.mass), l=l,
                 l2=float(c.hook.sling_length), c_x=k * _visc(c.trolley), c_y=k * _visc(c.bridge),
                 b1=float(rope_damping), b2=float(sling_damping))
        fixed = l
        if c.bridge is None:
            locked.append("bridge")
    else:
        raise ValueError(f"unknown model '{model}' (choose from: {', '.join(MODEL_NAMES)})")
    p["g"] = float(c.gravity)
    m = CraneModel(model, comp, p, fixed_rope_length=fixed, locked_axes=tuple(locked),
                   info={"crane": c.name})
    return m.with_params(**overrides) if overrides else m
