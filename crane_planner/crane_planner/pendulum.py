"""Linear-pendulum sway prediction shared by every planning method (groups A and B).

Model ([hoang2014] eq. 4, kinematic trolley acceleration a(t) as input, optional viscous damping ratio ζ):

    θ'' + 2ζω θ' + ω² θ = −(ω²/g) a(t),     ω = sqrt(g/l)

Sign convention (docs/architecture.md): a positive trolley acceleration gives a negative sway. With hoisting the
length-varying form ([yusop2006] eq. for lθ'' + 2l'θ' + x'' cosθ + g sinθ = 0, linearised) is used:

    l(t) θ'' + 2 l'(t) θ' + g θ = −a(t).

Functions:
- :func:`step_sway` — exact θ(t), θ'(t) for a step profile (piecewise-constant acceleration, [hoang2014] eq. 16).
- :func:`residual_amplitude` — exact residual amplitude after a step profile, vectorised over ω
  ([hoang2014] eq. 18: V/g with V = |Σ a_i e^{jωτ_i}| when ζ = 0).
- :func:`max_sway` — max |θ| during a step profile (fine sampling of the exact solution).
- :func:`sway_response` — θ, θ' for a sampled acceleration (zero-order hold between samples, exact per sample).
- :func:`varying_length_sway` — θ, θ' with a time-varying rope length (RK4 on the sample grid).
- :func:`residual_from_state` — amplitude sqrt(u² + ((u' + ζωu)/ω_d)²) of the free oscillation.

All angles are radians, frequencies rad/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from crane_description import pendulum_response

from .profiles import StepProfile


def _damped(omega: np.ndarray, damping: float) -> tuple[np.ndarray, np.ndarray]:
    if not 0.0 <= damping < 1.0:
        raise ValueError(f"damping ratio must be in [0, 1), got {damping}")
    sigma = damping * omega
    wd = omega * math.sqrt(1.0 - damping**2)
    return sigma, wd


@dataclass(frozen=True)
class StepSums:
    """Sums over the steps already applied at each time t (τ_i ≤ t), for closed-form responses:
    a = Σ a_i, a_tau = Σ a_i τ_i, a_tau2 = Σ a_i τ_i², phasor = Σ a_i e^{λ (t − τ_i)}."""

    a: np.ndarray
    a_tau: np.ndarray
    a_tau2: np.ndarray
    phasor: np.ndarray


def step_sums(profile: StepProfile, t: np.ndarray, lam: complex) -> StepSums:
    """Prefix sums of a step profile evaluated at times ``t`` in O(len(t) + steps) (sorted steps, searchsorted)."""
    order = np.argsort(profile.times, kind="stable")
    times, incs = profile.times[order], profile.increments[order]
    k = np.searchsorted(times, t, side="right")

    def prefix(x: np.ndarray) -> np.ndarray:
        return np.concatenate(([0.0], np.cumsum(x)))[k]

    return StepSums(prefix(incs), prefix(incs * times), prefix(incs * times**2),
                    np.exp(lam * t) * prefix(incs * np.exp(-lam * times)))


def step_sway(profile: StepProfile, omega: float, t: np.ndarray, gravity: float,
              damping: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Exact (θ, θ') of the linear pendulum at times ``t`` for a step profile, starting at rest ([hoang2014] eq. 16).

    θ(t) = −(1/g) Σ a_i [1 − e^{−σs}(cos ω_d s + (σ/ω_d) sin ω_d s)] σ(s),   s = t − τ_i,  σ = ζω.

    Evaluated in O(len(t) + steps) with prefix sums of phasors: with λ = −σ + jω_d and the steps sorted,
    e^{−σs}(cos ω_d s + (σ/ω_d) sin ω_d s) = Re((1 − jσ/ω_d) e^{λs}), so for the k steps with τ_i ≤ t
    θ(t) = −(1/g)[A_k − Re((1 − jσ/ω_d) e^{λt} S_k)],  θ'(t) = −(1/g)(ω²/ω_d) Im(e^{λt} S_k),
    A_k = Σ_{i≤k} a_i, S_k = Σ_{i≤k} a_i e^{−λτ_i}.
    """
    t = np.asarray(t, dtype=float)
    sigma, wd = _damped(np.asarray(omega, dtype=float), damping)
    sums = step_sums(profile, t, complex(-float(sigma), float(wd)))
    theta = -(sums.a - (sums.phasor * complex(1.0, -float(sigma) / float(wd))).real) / gravity
    theta_dot = -(float(omega) ** 2 / float(wd)) * sums.phasor.imag / gravity
    return theta, theta_dot


def residual_from_state(theta, theta_dot, omega, damping: float = 0.0, equilibrium=0.0):
    """rad: amplitude of the free oscillation through state (θ, θ') about ``equilibrium`` (vectorised)."""
    omega = np.asarray(omega, dtype=float)
    sigma, wd = _damped(omega, damping)
    u = np.asarray(theta) - equilibrium
    return np.sqrt(u**2 + ((np.asarray(theta_dot) + sigma * u) / wd) ** 2)


def residual_amplitude(profile: StepProfile, omega, gravity: float, damping: float = 0.0,
                       at_time: float | None = None) -> np.ndarray:
    """rad: residual sway amplitude after the last step (or at ``at_time``), vectorised over ``omega``.

    Undamped: (1/g)|Σ a_i e^{jωτ_i}| ([hoang2014] eq. 18) — independent of when it is evaluated. Damped: the envelope
    amplitude at the end of the move. The oscillation is about the equilibrium −A_final/g (0 for a move that
    ends at rest).
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    t_end = profile.duration if at_time is None else at_time
    if damping == 0.0:
        ph = np.exp(1j * omega[:, None] * profile.times[None, :])
        out = np.abs(ph @ profile.increments) / gravity
        return out
    sigma, wd = _damped(omega, damping)
    s = np.maximum(t_end - profile.times[None, :], 0.0)
    env = np.exp(-sigma[:, None] * s)
    c, sn = np.cos(wd[:, None] * s), np.sin(wd[:, None] * s)
    a = profile.increments[None, :]
    # deviation from equilibrium u = θ − θ_eq and its rate
    u = (a * env * (c + (sigma / wd)[:, None] * sn)).sum(axis=1) / gravity
    ud = -(a * (omega**2 / wd)[:, None] * env * sn).sum(axis=1) / gravity
    return np.sqrt(u**2 + ((ud + sigma * u) / wd) ** 2)


def residual_vs_ratio(profile: StepProfile, omega_design: float, gravity: float,
                      damping: float = 0.0) -> Callable[[np.ndarray], np.ndarray]:
    """The function r ↦ residual amplitude (rad) at ω = r ω_design (vectorised), for :attr:`Plan.residual_vs_ratio`."""

    def fn(ratio):
        r = np.asarray(ratio, dtype=float)
        return residual_amplitude(profile, r.ravel() * omega_design, gravity, damping).reshape(r.shape)

    return fn


def max_sway(profile: StepProfile, omega: float, gravity: float, damping: float = 0.0,
             samples_per_period: int = 400, until: float | None = None) -> float:
    """rad: max |θ| from 0 to ``until`` (default: the end of the move), exact solution sampled finely
    (plus every step time). Error < (π/samples_per_period)²/2 of the amplitude."""
    end = profile.duration if until is None else until
    dt = 2.0 * math.pi / omega / samples_per_period
    t = np.union1d(np.arange(0.0, end + dt, dt), profile.times)
    theta, _ = step_sway(profile, omega, t, gravity, damping)
    return float(np.max(np.abs(theta)))


def sway_response(t: np.ndarray, accel: np.ndarray, omega: float, gravity: float, damping: float = 0.0,
                  initial: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """(θ, θ') on the grid ``t`` for sampled acceleration ``accel`` held constant over each sample interval
    (zero-order hold, exact per interval; the discretisation the plant's drives apply):
    :func:`crane_description.pendulum_response.sway_response`."""
    return pendulum_response.sway_response(t, accel, omega, gravity, damping, "zoh", initial)


def varying_length_sway(t: np.ndarray, accel: np.ndarray, rope_length: np.ndarray, rope_rate: np.ndarray,
                        gravity: float, initial: tuple[float, float] = (0.0, 0.0), substeps: int = 2,
                        length_scale=1.0) -> tuple[np.ndarray, np.ndarray]:
    """(θ, θ') of l θ'' + 2 l' θ' + g θ = −a on the grid ``t`` (linearised [yusop2006] hoisting equation).

    RK4 with ``substeps`` per sample; ``accel`` is held over each sample interval, the rope length and rate are
    linearly interpolated. ``length_scale`` (scalar or array of S values) multiplies l and l' — a rope
    ``length_scale`` times longer, i.e. frequency ratio r = 1/sqrt(length_scale); the outputs are then (S, K).
    """
    t = np.asarray(t, dtype=float)
    scale = np.atleast_1d(np.asarray(length_scale, dtype=float))
    n = len(t)
    th = np.empty((len(scale), n))
    om = np.empty((len(scale), n))
    x = np.full(len(scale), float(initial[0]))
    w = np.full(len(scale), float(initial[1]))
    th[:, 0], om[:, 0] = x, w
    h = (t[1] - t[0]) / substeps
    a = np.asarray(accel, dtype=float)
    l = np.asarray(rope_length, dtype=float)
    # l'/l is scale-free; write the ODE as θ'' = −(a + g θ)/l − 2 (l'/l) θ'
    rate = np.asarray(rope_rate, dtype=float) / l
    inv_l = 1.0 / l
    fr = np.arange(2 * substeps + 1) / (2 * substeps)
    for k in range(n - 1):
        il = (inv_l[k] + (inv_l[k + 1] - inv_l[k]) * fr) / scale[:, None]
        rr = rate[k] + (rate[k + 1] - rate[k]) * fr
        ak = a[k]
        for j in range(substeps):
            i0, i1, i2 = 2 * j, 2 * j + 1, 2 * j + 2
            k1x, k1w = w, -(ak + gravity * x) * il[:, i0] - 2 * rr[i0] * w
            x1, w1 = x + 0.5 * h * k1x, w + 0.5 * h * k1w
            k2x, k2w = w1, -(ak + gravity * x1) * il[:, i1] - 2 * rr[i1] * w1
            x2, w2 = x + 0.5 * h * k2x, w + 0.5 * h * k2w
            k3x, k3w = w2, -(ak + gravity * x2) * il[:, i1] - 2 * rr[i1] * w2
            x3, w3 = x + h * k3x, w + h * k3w
            k4x, k4w = w3, -(ak + gravity * x3) * il[:, i2] - 2 * rr[i2] * w3
            x = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
            w = w + h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w)
        th[:, k + 1], om[:, k + 1] = x, w
    if np.ndim(length_scale) == 0:
        return th[0], om[0]
    return th, om


def varying_length_step_functionals(t: np.ndarray, rope_length: np.ndarray, rope_rate: np.ndarray,
                                    gravity: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ψ_θ(τ), Ψ_θ'(τ)) on the grid ``t``: θ(T) and θ'(T) at T = t[-1] of l θ'' + 2 l' θ' + g θ = −a for a unit
    acceleration step a = σ(t − τ), for every grid time τ at once (adjoint method: λ' = −Aᵀλ backwards from
    λ(T) = e_1, e_2; Ψ(τ) = ∫_τ^T λ(s)ᵀ B(s) ds with B = [0, −1/l]). The final state of any step profile
    Σ a_i σ(t − τ_i) is then Σ a_i Ψ(τ_i) (linear in the increments)."""
    t = np.asarray(t, float)
    l = np.asarray(rope_length, float)
    q = np.asarray(rope_rate, float) / l
    k = gravity / l
    n = len(t)
    lam = np.zeros((n, 2, 2))  # [grid, functional, component]
    lam[-1] = np.eye(2)
    # λ1' = k λ2, λ2' = −λ1 + 2 q λ2 ; integrate backwards with RK4 (coefficients linearly interpolated)
    for i in range(n - 1, 0, -1):
        h = t[i - 1] - t[i]
        km, qm = 0.5 * (k[i] + k[i - 1]), 0.5 * (q[i] + q[i - 1])

        def f(y, kk, qq):
            return np.stack([kk * y[:, 1], -y[:, 0] + 2.0 * qq * y[:, 1]], axis=1)

        y = lam[i]
        k1 = f(y, k[i], q[i])
        k2 = f(y + 0.5 * h * k1, km, qm)
        k3 = f(y + 0.5 * h * k2, km, qm)
        k4 = f(y + h * k3, k[i - 1], q[i - 1])
        lam[i - 1] = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    integrand = -lam[:, :, 1] / l[:, None]  # λᵀB
    seg = 0.5 * (integrand[1:] + integrand[:-1]) * np.diff(t)[:, None]
    psi = np.concatenate((np.cumsum(seg[::-1], axis=0)[::-1], np.zeros((1, 2))), axis=0)
    return psi[:, 0], psi[:, 1]
