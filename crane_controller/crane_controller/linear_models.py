"""Linear sway models the gains are designed on (ROS-free, SI, sway positive toward +x: a positive trolley
acceleration gives a negative sway).

- :func:`double_pendulum` — hook on the rope, load on the sling, pivot driven by the trolley acceleration a
  ([imu2020] eqs 10–13 linearised, point masses): M θ̈ + K θ = −b a with θ = (rope angle θ1, sling angle θ2, both
  absolute from the vertical), M = [[(m1+m2) l1², m2 l1 l2], [m2 l1 l2, m2 l2²]], K = diag((m1+m2) g l1, m2 g l2),
  b = ((m1+m2) l1, m2 l2). Its eigenfrequencies are :func:`crane_description.physics.double_pendulum_modes`.
- :func:`single_pendulum` — θ̈ = −(g/l) θ − a/l ([hoang2014] eq. 4).
- the reduced (mode-1) model of a double pendulum: :func:`reduced_mode1`.

State order of the acceleration-input models: [angles…, angle rates…, trolley velocity v] with v̇ = a.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinearModel:
    """ẋ = A x + B a; ``names`` label the state; ``theta``/``theta_rate``/``velocity`` index the measured states."""

    A: np.ndarray
    B: np.ndarray
    names: tuple[str, ...]
    theta: int
    theta_rate: int
    velocity: int

    def measured(self) -> np.ndarray:
        """C (3, n) picking the states the partial-state law feeds back: θ1, θ̇1, v."""
        C = np.zeros((3, self.A.shape[0]))
        C[0, self.theta] = C[1, self.theta_rate] = C[2, self.velocity] = 1.0
        return C


def single_pendulum(rope_length: float, gravity: float) -> LinearModel:
    w2 = gravity / rope_length
    A = np.array([[0.0, 1.0, 0.0], [-w2, 0.0, 0.0], [0.0, 0.0, 0.0]])
    B = np.array([[0.0], [-1.0 / rope_length], [1.0]])
    return LinearModel(A, B, ("theta", "theta_rate", "v"), 0, 1, 2)


def double_pendulum_matrices(hook_mass: float, load_mass: float, rope_length: float, sling_length: float,
                             gravity: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    m1, m2, l1, l2 = hook_mass, load_mass, rope_length, sling_length
    M = np.array([[(m1 + m2) * l1**2, m2 * l1 * l2], [m2 * l1 * l2, m2 * l2**2]])
    K = np.diag([(m1 + m2) * gravity * l1, m2 * gravity * l2])
    b = np.array([(m1 + m2) * l1, m2 * l2])
    return M, K, b


def double_pendulum(hook_mass: float, load_mass: float, rope_length: float, sling_length: float,
                    gravity: float, damping_ratios: tuple[float, float] = (0.0, 0.0)) -> LinearModel:
    """``damping_ratios``: modal damping (ζ1, ζ2) added as C = V diag(2 ζ_i ω_i) V⁻¹ ([imu2020]'s identified
    model has ζ1 = 0.00171, ζ2 = 0.00664)."""
    M, K, b = double_pendulum_matrices(hook_mass, load_mass, rope_length, sling_length, gravity)
    Minv = np.linalg.inv(M)
    A = np.zeros((5, 5))
    A[0:2, 2:4] = np.eye(2)
    A[2:4, 0:2] = -Minv @ K
    if any(damping_ratios):
        w2, V = np.linalg.eig(Minv @ K)
        order = np.argsort(w2.real)
        w2, V = w2.real[order], V.real[:, order]
        A[2:4, 2:4] = -V @ np.diag(2.0 * np.asarray(damping_ratios) * np.sqrt(w2)) @ np.linalg.inv(V)
    B = np.zeros((5, 1))
    B[2:4, 0] = -Minv @ b
    B[4, 0] = 1.0
    return LinearModel(A, B, ("theta1", "theta2", "theta1_rate", "theta2_rate", "v"), 0, 2, 4)


def modes(model: LinearModel) -> tuple[np.ndarray, np.ndarray]:
    """(ω_i ascending, r_i): θ1(s)/a(s) = Σ r_i / (s² + ω_i²) of a double-pendulum model (undamped part)."""
    Kt = -model.A[2:4, 0:2]
    bt = model.B[2:4, 0]
    w2, V = np.linalg.eig(Kt)
    order = np.argsort(w2.real)
    w2, V = w2.real[order], V.real[:, order]
    r = V[0, :] * np.linalg.solve(V, bt)
    return np.sqrt(w2), r


def modal_damping(model: LinearModel) -> np.ndarray:
    """(ζ1, ζ2) of a double-pendulum model (zeros when undamped)."""
    ev = np.linalg.eigvals(model.A[0:4, 0:4])
    ev = ev[ev.imag > 0]
    ev = ev[np.argsort(np.abs(ev))]
    return -ev.real / np.abs(ev)


def reduced_mode1(model: LinearModel) -> LinearModel:
    """[imu2020] eq. 23: keep mode 1 of θ1/a — θ̈1 = −ω1² θ1 + r1 a (3 states θ1, θ̇1, v)."""
    w, r = modes(model)
    z1 = modal_damping(model)[0]
    A = np.array([[0.0, 1.0, 0.0], [-w[0] ** 2, -2.0 * z1 * w[0], 0.0], [0.0, 0.0, 0.0]])
    B = np.array([[0.0], [r[0]], [1.0]])
    return LinearModel(A, B, ("theta1", "theta1_rate", "v"), 0, 1, 2)


def for_crane(crane, rope_length: float | None = None, damping_ratios: tuple[float, float] = (0.0, 0.0)
              ) -> LinearModel:
    """The acceleration-input sway model of ``crane`` at ``rope_length`` (default nominal): double pendulum when
    the crane has a hook block, else the single pendulum with the payload at the rope end."""
    l = crane.rope.length if rope_length is None else float(rope_length)
    if crane.hook is not None:
        return double_pendulum(crane.hook.mass, crane.payload.mass, l, crane.hook.sling_length, crane.gravity,
                               damping_ratios)
    return single_pendulum(l, crane.gravity)
