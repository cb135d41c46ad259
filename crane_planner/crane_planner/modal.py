"""Linear predictions for a single pendulum or a hook block + load (double pendulum), in modal form.

Double pendulum ([imu2020] eqs 10–13 with point masses, no damping, pivot acceleration a as input), with θ1 the
rope angle (hook) and θ2 the absolute sling angle (load):

    M θ'' + K θ = −B a,   M = [[(m1+m2) l1², m2 l1 l2], [m2 l1 l2, m2 l2²]],
                          K = diag((m1+m2) g l1, m2 g l2),   B = [(m1+m2) l1, m2 l2]ᵀ.

With M⁻¹K = V diag(ω_i²) V⁻¹ and θ = V q every mode is a single pendulum q_i'' + ω_i² q_i = −b_i a,
b = V⁻¹ M⁻¹ B (for the single pendulum: ω² = g/l, b = 1/l = ω²/g, [hoang2014] eq. 4). After a step profile
a = Σ a_k σ(t − τ_k) that ends at rest, mode i keeps the amplitude A_i = (b_i/ω_i²)|Σ a_k e^{jω_i τ_k}|
([hoang2014] eq. 18 per mode), and the residual envelope of angle j is Σ_i |V_ji| A_i (the largest |θ_j| the free
oscillation reaches over time).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import pendulum
from .profiles import StepProfile


@dataclass(frozen=True)
class ModalModel:
    omegas: np.ndarray  #: rad/s, ascending
    shapes: np.ndarray  #: V, rows: angle (hook[, load]), columns: mode
    gains: np.ndarray  #: b_i in q_i'' + ω_i² q_i = −b_i a  [rad/m]
    gravity: float

    @property
    def angles(self) -> int:
        return self.shapes.shape[0]


def single_model(rope_length: float, gravity: float) -> ModalModel:
    return ModalModel(np.array([math.sqrt(gravity / rope_length)]), np.eye(1), np.array([1.0 / rope_length]),
                      gravity)


def double_model(hook_mass: float, load_mass: float, rope_length: float, sling_length: float,
                 gravity: float) -> ModalModel:
    m1, m2, l1, l2 = hook_mass, load_mass, rope_length, sling_length
    mass = np.array([[(m1 + m2) * l1**2, m2 * l1 * l2], [m2 * l1 * l2, m2 * l2**2]])
    stiff = np.diag([(m1 + m2) * gravity * l1, m2 * gravity * l2])
    b = np.array([(m1 + m2) * l1, m2 * l2])
    lam, vec = np.linalg.eig(np.linalg.solve(mass, stiff))
    order = np.argsort(lam.real)
    lam, vec = lam.real[order], vec.real[:, order]
    gains = np.linalg.solve(vec, np.linalg.solve(mass, b))
    return ModalModel(np.sqrt(lam), vec, gains, gravity)


def model_for(rope_length: float, gravity: float, hook: tuple[float, float, float] | None) -> ModalModel:
    """The crane's linear model at ``rope_length`` (``hook``: (hook mass, load mass, sling length) or None)."""
    if hook is None:
        return single_model(rope_length, gravity)
    return double_model(hook[0], hook[1], rope_length, hook[2], gravity)


def mode_amplitudes(model: ModalModel, profile: StepProfile, scale: float = 1.0) -> np.ndarray:
    """Residual amplitude of every mode (frequencies × ``scale``) after ``profile``."""
    w = model.omegas * scale
    ph = np.abs(np.exp(1j * w[:, None] * profile.times[None, :]) @ profile.increments)
    return np.abs(model.gains) * scale**2 / w**2 * ph


def residuals(model: ModalModel, profile: StepProfile) -> np.ndarray:
    """rad: residual envelope per angle (hook[, load])."""
    return np.abs(model.shapes) @ mode_amplitudes(model, profile)


def sway(model: ModalModel, profile: StepProfile, t: np.ndarray) -> np.ndarray:
    """rad: (angles, len(t)) linear sway of every angle at times ``t`` (exact, from rest)."""
    q = []
    for w, b in zip(model.omegas, model.gains):
        th, _ = pendulum.step_sway(profile, float(w), t, model.gravity)  # the mode with gain ω²/g
        q.append(th * b * model.gravity / w**2)
    return model.shapes @ np.array(q)


def max_sway(model: ModalModel, profile: StepProfile, samples_per_period: int = 400) -> np.ndarray:
    """rad: max |θ_j| during the move, per angle."""
    dt = 2.0 * math.pi / float(model.omegas[-1]) / samples_per_period
    t = np.union1d(np.arange(0.0, profile.duration + dt, dt), profile.times)
    return np.max(np.abs(sway(model, profile, t)), axis=1)


def profile_from_samples(t: np.ndarray, accel: np.ndarray) -> StepProfile:
    """The zero-order-hold sampled acceleration as exact steps at the sample times."""
    steps = np.diff(np.concatenate(([0.0], np.asarray(accel, float))))
    nz = np.abs(steps) > 0.0
    return StepProfile(np.asarray(t, float)[nz], steps[nz])
