"""``notch`` — the notch prefilter of Kress & Noakes ([kress] eq. 17) on the velocity reference.

    N(s) = (s²/ω_n² + 1) / (s²/ω_n² + 2ζ s/ω_n + 1)                      ([kress] eq. 17; design ω_n = 1, ζ = 0.5)

The rigid-body trapezoid's velocity is passed through N(s). Because N is linear and time invariant, filtering
the velocity and differentiating equals filtering the (piecewise-constant) acceleration, so the plan is the
*exact* continuous response: with N(s) = 1 − 2ζω_n s/(s² + 2ζω_n s + ω_n²), σ = ζω_n, ω_d = ω_n sqrt(1−ζ²),
a unit acceleration step gives

    a(t) = 1 − (2ζω_n/ω_d) e^{−σt} sin ω_d t,     v(t) = t − 2ζω_n G1(t),     x(t) = t²/2 − 2ζω_n G2(t)

with G1 = [1 − e^{−σt}(cos ω_d t + (σ/ω_d) sin ω_d t)]/ω_n² and
G2 = [t − 2ζ/ω_n + e^{−σt}((2ζ/ω_n) cos ω_d t + ((2ζ² − 1)/ω_d) sin ω_d t)]/ω_n². No sampling error enters the plan.
For streaming use (a drive filtering its own velocity command) :func:`notch_biquad` discretises N(s) by the
bilinear transform *prewarped at ω_n*, so the discrete zero lies exactly at e^{±jω_n dt} (plain Tustin or
Euler would move the notch off the pendulum frequency).

Residual vs frequency ratio (infinite tail): |N(j rω)| times the trapezoid's residual at rω; the length-factor
curve of [kress] Study 2 is R(LF) = |N(jω_n/sqrt(LF))| = |1−r²|/sqrt((1−r²)² + (2ζr)²), r = 1/sqrt(LF).
"""
from __future__ import annotations

import math

import numpy as np
from crane_description import Crane
from crane_description.physics import length_factor_residual  # noqa: F401 (re-exported: [kress] Study 2)

from .. import pendulum
from ..plan import AxisTrajectory, Plan
from ..pendulum import step_sums
from ..profiles import StepProfile, rigid_body_time, sample_grid, trapezoid
from ..request import PlanRequest, resolve_move
from ..shapers import build_shaper
from .common import sampled_predictions


def notch_response(omega, omega_n: float, zeta: float = 0.5) -> np.ndarray:
    """Complex N(jω) of [kress] eq. 17 (vectorised)."""
    s = 1j * np.asarray(omega, dtype=float)
    return (s**2 / omega_n**2 + 1.0) / (s**2 / omega_n**2 + 2.0 * zeta * s / omega_n + 1.0)


def notch_biquad(omega_n: float, zeta: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of the discrete notch: bilinear transform prewarped at ω_n (zero exactly at ω_n, DC gain 1)."""
    c = omega_n / math.tan(omega_n * dt / 2.0)  # s = c (z − 1)/(z + 1)
    w2 = omega_n**2
    b = np.array([c**2 + w2, 2 * (w2 - c**2), c**2 + w2])
    a = np.array([c**2 + 2 * zeta * omega_n * c + w2, 2 * (w2 - c**2), c**2 - 2 * zeta * omega_n * c + w2])
    return b / a[0], a / a[0]


def filtered_steps(profile: StepProfile, t: np.ndarray, omega_n: float, zeta: float):
    """Exact (x, v, a) of the notch-filtered step profile at times ``t`` (formulas in the module docstring)."""
    sig, wd = zeta * omega_n, omega_n * math.sqrt(1.0 - zeta**2)
    t = np.asarray(t, dtype=float)
    sums = step_sums(profile, t, complex(-sig, wd))
    e_c, e_s = sums.phasor.real, sums.phasor.imag  # Σ a_i e^{−σs} cos ω_d s, Σ a_i e^{−σs} sin ω_d s
    a_s = t * sums.a - sums.a_tau  # Σ a_i s
    a_s2 = t**2 * sums.a - 2.0 * t * sums.a_tau + sums.a_tau2  # Σ a_i s²
    k = 2.0 * zeta * omega_n
    acc = sums.a - (k / wd) * e_s
    g1 = (sums.a - e_c - (sig / wd) * e_s) / omega_n**2
    g2 = (a_s - (2 * zeta / omega_n) * sums.a + (2 * zeta / omega_n) * e_c + ((2 * zeta**2 - 1) / wd) * e_s) / omega_n**2
    return 0.5 * a_s2 - k * g2, a_s - k * g1, acc


def notch_move(distance: float, v_max: float, a_max: float, omega_n: float, zeta: float = 0.5,
               settle: float = 1e-4) -> tuple[StepProfile, float, float, float]:
    """(base trapezoid steps, tail time, v_max used, a_max used): the base limits are lowered until the
    filtered profile respects v_max and a_max (the filter overshoots slightly)."""
    vb, ab = v_max, a_max
    tail = math.log(1.0 / settle) / (zeta * omega_n)
    for _ in range(4):
        base = trapezoid(distance, vb, ab).steps()
        t = np.linspace(0.0, base.duration + tail, 4000)
        _, v, a = filtered_steps(base, t, omega_n, zeta)
        kv, ka = np.max(np.abs(v)) / v_max, np.max(np.abs(a)) / a_max
        if kv <= 1 + 1e-9 and ka <= 1 + 1e-9:
            break
        vb, ab = vb / max(kv, 1.0) * (1 - 1e-6), ab / max(ka, 1.0) * (1 - 1e-6)
    return base, tail, vb, ab


def plan_notch(request: PlanRequest, crane: Crane) -> Plan:
    """Options: notch_frequency (rad/s, default sqrt(g/l)), notch_damping ζ (0.5), options["notch_settle"]
    (relative tail envelope at which the plan ends, default 1e-4)."""
    move = resolve_move(request, crane)
    wn = float(request.notch_frequency or move.omega)
    zeta = float(request.notch_damping)
    settle = float(request.options.get("notch_settle", 1e-4))
    base, tail, vb, ab = notch_move(move.distance, move.v_max, move.a_max, wn, zeta, settle)
    # hook block + load: the filtered move convolved with a ZV shaper at the second mode (exact: delayed copies)
    seqs = [build_shaper("zv", w) for w in move.extra_modes]
    impulses = [(1.0, 0.0)]
    for seq in seqs:
        impulses = [(a0 * a1, t0 + t1) for a0, t0 in impulses for a1, t1 in zip(seq.amplitudes, seq.times)]
    delay = max(t for _, t in impulses)
    duration = base.duration + tail + delay

    def evaluate(tt: np.ndarray):
        x = v = acc = 0.0
        for amp, tk in impulses:
            xi, vi, ai = filtered_steps(base, tt - tk, wn, zeta)
            x, v, acc = x + amp * xi, v + amp * vi, acc + amp * ai
        return x, v, acc

    t = sample_grid(duration, request.dt)
    x, v, _ = evaluate(t)
    a = np.zeros_like(t)  # interval averages, as common.held_acceleration (a ZOH drive reproduces v exactly)
    a[:-1] = np.diff(v) / np.diff(t)
    if move.hook is not None:
        predictions = sampled_predictions(move, t, a)
    else:
        # prediction on a fine grid of the exact signal (zero-order hold error < 1e-4 of the amplitude)
        tf = sample_grid(duration, min(request.dt, move.period / 400.0))
        _, _, af = evaluate(tf)
        theta, _ = pendulum.sway_response(tf, af, move.omega, move.gravity)
        base_rvr = pendulum.residual_vs_ratio(base, move.omega, move.gravity)

        def rvr(ratio):
            r = np.asarray(ratio, dtype=float)
            return np.abs(notch_response(r * move.omega, wn, zeta)) * base_rvr(r)

        predictions = dict(predicted_max_sway=float(np.max(np.abs(theta))),
                           predicted_residual_sway=float(rvr(np.array([1.0]))[0]), residual_vs_ratio=rvr,
                           modes=(move.omega,))
    axis = AxisTrajectory(t=t, position=move.start + x, velocity=v, acceleration=a,
                          exact={"base": base.to_dict(), "notch": {"omega_n": wn, "zeta": zeta}})
    params = {"notch_frequency": wn, "notch_damping": zeta, "v_max": vb, "a_max": ab, "tail_time": tail}
    msgs = () if (vb, ab) == (move.v_max, move.a_max) else (
        f"base limits lowered to v {vb:.4g} m/s, a {ab:.4g} m/s² so the filtered profile stays within limits",)
    msgs += tuple(f"second mode {w:.4g} rad/s covered by a zv shaper (+{seq.duration:.3f} s)"
                  for w, seq in zip(move.extra_modes, seqs))
    return Plan(method="notch", axes={move.axis: axis}, duration=duration,
                rigid_body_time=rigid_body_time(move.distance, move.v_max, move.a_max),
                design_frequency=move.omega, rope_length=move.rope_length, parameters=params, messages=msgs,
                **predictions)
