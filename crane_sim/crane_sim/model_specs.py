"""The four crane model structures, declared with :mod:`crane_sim.derivation` (no equations written by hand).

World frame x (trolley), y (bridge), z up. Rope direction in the 3-D models (unit vector from the suspension point
down the rope), with the non-singular "Cardan" swing angles (a, b) = (swing_x, swing_y):

    e(a, b) = (sin a, cos a sin b, -cos a cos b),   R_world_hook = Rx(b) Ry(-a) [Rz(twist)]

so that the hook frame's z axis (-e) points up the rope toward the trolley and its x axis points to +x at rest;
e is regular at zero sway (singular only at a = ±90°). Planar models use e = (sin θ, 0, -cos θ), θ = sway_x:
positive when the load is displaced toward +x, so positive trolley acceleration gives negative sway_x.

Parameter symbols (all SI): m_t trolley mass, m_b bridge/gantry structure mass (without trolley), m_h hoist
inertia reduced to the rope (kg, no weight), m_k hook mass, m_p payload mass, l rope length, l2 sling length (hook
to load), I_t / I_a payload inertia transverse / about the rope axis, Q rope twist stiffness (N m/rad),
c_x c_y c_l viscous damping of trolley, bridge, hoist (N s/m), b1 b2 rope / sling joint damping (N m s/rad), g.
"""
from __future__ import annotations

import sympy as sp

from .derivation import Body, ModelSpec, time_derivative


def _rx(a) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def _ry(a) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def _rz(a) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def _coords(*names: str) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    q = sp.symbols(names, real=True)
    qd = sp.symbols(tuple(f"{n}_rate" for n in names), real=True)
    return tuple(q), tuple(qd)


def _params(names: str) -> tuple[sp.Symbol, ...]:
    return tuple(sp.symbols(names, real=True))


def _planar_rope(theta) -> sp.Matrix:
    return sp.Matrix([sp.sin(theta), 0, -sp.cos(theta)])


def swing_direction(a, b) -> sp.Matrix:
    """Unit rope vector e(a, b) of the 3-D models (see module docstring)."""
    return sp.Matrix([sp.sin(a), sp.cos(a) * sp.sin(b), -sp.cos(a) * sp.cos(b)])


def swing_rotation(a, b) -> sp.Matrix:
    return _rx(b) * _ry(-a)


def planar() -> ModelSpec:
    """Trolley + point-mass pendulum, fixed rope, force on the trolley, viscous trolley damping ([hoang2014] eqs
    1-2)."""
    q, qd = _coords("trolley", "sway_x")
    m_t, m_p, l, c_x, g = p = _params("m_t m_p l c_x g")
    x, th = q
    e = _planar_rope(th)
    load = Body("payload", m_p, sp.Matrix([x, 0, 0]) + l * e, _ry(-th))
    return ModelSpec("planar", q, qd, p, (Body("trolley", m_t, sp.Matrix([x, 0, 0])), load),
                     {"trolley": 0}, dissipation=c_x * qd[0] ** 2 / 2, hook="payload", ropes={"rope": e})


def planar_hoist() -> ModelSpec:
    """Planar crane with the rope length as a coordinate ([yusop2006] eqs 4.8-4.10); hoist force = generalized force
    along +rope length (pays out rope; holding the load needs about -m_p g)."""
    q, qd = _coords("trolley", "hoist", "sway_x")
    m_t, m_h, m_p, c_x, c_l, g = p = _params("m_t m_h m_p c_x c_l g")
    x, l, th = q
    e = _planar_rope(th)
    bodies = (Body("trolley", m_t, sp.Matrix([x, 0, 0])),
              Body("hoist_drum", m_h, sp.Matrix([0, 0, l]), gravity=False),
              Body("payload", m_p, sp.Matrix([x, 0, 0]) + l * e, _ry(-th)))
    D = (c_x * qd[0] ** 2 + c_l * qd[1] ** 2) / 2
    return ModelSpec("planar_hoist", q, qd, p, bodies, {"trolley": 0, "hoist": 1}, dissipation=D,
                     hook="payload", ropes={"rope": e})


def gantry_3d(twist: bool = False) -> ModelSpec:
    """Travel (bridge), trolley, hoist and two swing angles of a rigid payload ([alfares] eqs 1-2 energies); with
    ``twist`` an extra coordinate rotates the payload about the rope against the twist stiffness Q ([alfares]'s Q
    phi)."""
    names = ("trolley", "bridge", "hoist", "swing_x", "swing_y") + (("twist",) if twist else ())
    q, qd = _coords(*names)
    m_t, m_b, m_h, m_p, I_t, I_a, Q, c_x, c_y, c_l, g = p = _params("m_t m_b m_h m_p I_t I_a Q c_x c_y c_l g")
    x, y, l, a, b = q[:5]
    e = swing_direction(a, b)
    R = swing_rotation(a, b) * (_rz(q[5]) if twist else sp.eye(3))
    bodies = (Body("bridge", m_b, sp.Matrix([0, y, 0])),
              Body("trolley", m_t, sp.Matrix([x, y, 0])),
              Body("hoist_drum", m_h, sp.Matrix([0, 0, l]), gravity=False),
              Body("payload", m_p, sp.Matrix([x, y, 0]) + l * e, R, (I_t, I_t, I_a)))
    V = Q * q[5] ** 2 / 2 if twist else sp.Integer(0)
    D = (c_x * qd[0] ** 2 + c_y * qd[1] ** 2 + c_l * qd[2] ** 2) / 2
    return ModelSpec("gantry_3d", q, qd, p, bodies, {"trolley": 0, "bridge": 1, "hoist": 2}, potential=V,
                     dissipation=D, hook="payload", ropes={"rope": e})


def double_pendulum() -> ModelSpec:
    """Hook (point mass on the rope) + load (point mass on the sling) in x and y, fixed rope ([imu2020] eqs 10-13)."""
    q, qd = _coords("trolley", "bridge", "swing_x", "swing_y", "load_swing_x", "load_swing_y")
    m_t, m_b, m_k, m_p, l, l2, c_x, c_y, b1, b2, g = p = _params("m_t m_b m_k m_p l l2 c_x c_y b1 b2 g")
    x, y, a1, b1_, a2, b2_ = q
    e1, e2 = swing_direction(a1, b1_), swing_direction(a2, b2_)
    hook_pos = sp.Matrix([x, y, 0]) + l * e1
    bodies = (Body("bridge", m_b, sp.Matrix([0, y, 0])),
              Body("trolley", m_t, sp.Matrix([x, y, 0])),
              Body("hook", m_k, hook_pos, swing_rotation(a1, b1_)),
              Body("payload", m_p, hook_pos + l2 * e2, swing_rotation(a2, b2_)))
    # rope / sling angular velocities (of the direction vectors) w_i = e_i x e_i'; [imu2020] (6): b1 on the rope's
    # absolute rate, b2 on the sling's rate relative to the rope
    w1, w2 = e1.cross(time_derivative(e1, q, qd)), e2.cross(time_derivative(e2, q, qd))
    rel = w2 - w1
    D = (c_x * qd[0] ** 2 + c_y * qd[1] ** 2 + b1 * (w1.T * w1)[0] + b2 * (rel.T * rel)[0]) / 2
    return ModelSpec("double_pendulum", q, qd, p, bodies, {"trolley": 0, "bridge": 1}, dissipation=D,
                     hook="hook", ropes={"rope": e1, "sling": e2})
