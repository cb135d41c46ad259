"""A derived model's equations printed to C by sympy (the sympy half of :mod:`crane_sim.cbackend`).

:func:`model_functions` prints M(q) (``eval_M``), h(q, q') (``eval_h``) and the ideal hook IMU (``imu_ideal``) with
common-subexpression elimination; :mod:`crane_sim.model_cache` stores the text, so the compiled backend of a
known model needs no sympy.
"""
from __future__ import annotations

import sympy as sp

from .compiled_model import CompiledModel
from .derivation import angular_velocity, time_derivative


def _c_function(name: str, args: str, exprs: list, out: str, subs: dict) -> str:
    reps, reduced = sp.cse([e.xreplace(subs) for e in exprs], symbols=sp.numbered_symbols("t"))
    lines = [f"static void {name}({args}, double *{out}) {{"]
    lines += [f"    const double {s} = {sp.ccode(v)};" for s, v in reps]
    lines += [f"    {out}[{i}] = {sp.ccode(e)};" for i, e in enumerate(reduced)]
    return "\n".join(lines + ["}"])


def imu_expressions(spec) -> list:
    """The ideal hook IMU as expressions: specific force Rᵀ(J q'' + J' q' + α×(R r) + ω×(ω×(R r)) + g e_z) and
    angular rate Rᵀ ω (ω = W q', α = W q'' + W' q'), hook frame, at the mount offset r — the same quantities
    :func:`crane_sim.sensors.ideal_imu` evaluates from the plant's HookKinematics. Free symbols beyond the model's:
    ``qdd[i]``, ``r[i]`` and ``grav``."""
    q, qd = list(spec.coordinates), list(spec.velocities)
    body = next(b for b in spec.bodies if b.name == spec.hook)
    qdd = sp.Matrix([sp.Symbol(f"qdd[{i}]", real=True) for i in range(len(q))])
    r = sp.Matrix([sp.Symbol(f"r[{i}]", real=True) for i in range(3)])
    grav = sp.Symbol("grav", real=True)
    R, J = body.rotation, body.position.jacobian(q)
    W = angular_velocity(R, q, qd).jacobian(qd)
    w = W * sp.Matrix(qd)
    alpha = W * qdd + time_derivative(W, q, qd) * sp.Matrix(qd)
    Rr = R * r
    acc = J * qdd + time_derivative(J, q, qd) * sp.Matrix(qd) + alpha.cross(Rr) + w.cross(w.cross(Rr))
    return list(R.T * (acc + sp.Matrix([0, 0, grav]))) + list(R.T * w)


def model_functions(cm: CompiledModel) -> str:
    """``eval_M``, ``eval_h`` and ``imu_ideal`` of ``cm`` in C (the integrator, in :mod:`crane_sim.cbackend`,
    follows them)."""
    spec, d = cm.spec, cm.derived
    subs = {s: sp.Symbol(f"q[{i}]", real=True) for i, s in enumerate(spec.coordinates)}
    subs.update({s: sp.Symbol(f"qd[{i}]", real=True) for i, s in enumerate(spec.velocities)})
    subs.update({s: sp.Symbol(f"p[{i}]", real=True) for i, s in enumerate(spec.parameters)})
    head = f"#include <math.h>\n#define NQ {cm.n}\n#define NA 8\n"
    fM = _c_function("eval_M", "const double *q, const double *p", list(d.mass_matrix), "M", subs)
    fh = _c_function("eval_h", "const double *q, const double *qd, const double *p", list(d.bias), "h", subs)
    fi = _c_function("imu_ideal", "const double *q, const double *qd, const double *qdd, const double *p, "
                     "const double *r, double grav", imu_expressions(spec), "out", subs)
    return head + fM + "\n" + fh + "\n" + fi
