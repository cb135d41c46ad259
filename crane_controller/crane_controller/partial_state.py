"""Partial-state sway feedback from the hook IMU — [imu2020].

Law (the paper's controller, integrated to a velocity command):

    a = −k1 θ1 − k2 θ̇1 − k3 (v − v_sp),   v̇_cmd = a

θ1, θ̇1: rope angle and rate at the hook (the IMU's estimate), v: the trolley speed (the integrator state). The
closed-loop poles are a third-order Butterworth pattern of radius ω_d (scipy.signal.buttap):
−ω_d and ω_d(−½ ± j√3/2).

- design 1 — full state feedback on the reduced model (mode 1 only, [imu2020] eq. 23): pole placement
  (Ackermann's formula, :func:`place_single_input`).
  Applied to the full double pendulum it destabilises the second mode.
- design 2 — partial pole placement on the full model ([imu2020] eq. 25): the characteristic polynomial of
  the closed loop is affine in k, χ(s) = χ_ol(s) (1 + k·N(s) G(s)) with G(s) = C (sI − A)⁻¹ B; the three
  Butterworth poles p_i are placed exactly by solving k·N(p_i) G(p_i) = −1 (three real equations; the
  other poles are free).
- the notch of [imu2020] eq. 26 on the sway feedback, N(s) = (s² + 2ζ2 ω2 s + ω2²)/(s² + 2ζd ω2 s + ω2²),
  ζd = 0.8: its zeros cancel the second (hook–load) mode in the loop, so design 2 stays stable for
  ω_d ∈ [0.01, 1.8] rad/s on the paper's crane.

The gains are designed on the crane description's linear model (:mod:`crane_controller.linear_models`) in SI
units (the paper's k ≈ (1959, −10438, 0.5175) are in its identified units and are not comparable).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .linear_models import LinearModel, modes, reduced_mode1

NOTCH_DAMPING = 0.8  #: ζd of [imu2020] eq. 26


def butterworth_poles(omega_d: float, order: int = 3) -> np.ndarray:
    """Poles of the order-``order`` Butterworth filter with cut-off ω_d: ω_d e^{jπ(2k+n−1)/(2n)}, k = 1…n (what
    scipy.signal.buttap gives, scaled; a test checks it — computed here so a node need not import scipy.signal,
    ~1 s of its start-up CPU)."""
    if not omega_d > 0:
        raise ValueError(f"omega_d: must be > 0 rad/s, got {omega_d!r}")
    upper = omega_d * np.exp(1j * np.pi * (2 * np.arange(1, order // 2 + 1) + order - 1) / (2 * order))
    real = [-omega_d] if order % 2 else []
    return np.sort_complex(np.concatenate([upper, upper.conj(), real]))  # exact conjugate pairs


def place_single_input(A: np.ndarray, B: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """K (1 × n) with eig(A − B K) = ``poles`` for a single input, by Ackermann's formula
    K = [0 … 0 1] W_c⁻¹ φ(A), W_c = [B, AB, …, Aⁿ⁻¹B], φ the desired characteristic polynomial. For one input
    the gain is unique, so this is scipy.signal.place_poles's result (a test checks both agree)."""
    A = np.asarray(A, float)
    b = np.asarray(B, float).reshape(-1)
    n = A.shape[0]
    if b.size != n:
        raise ValueError(f"place_single_input: B must have one column of {n} rows, got shape {np.shape(B)}")
    Wc = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    if np.linalg.matrix_rank(Wc) < n:
        raise ValueError("place_single_input: (A, B) is not controllable")
    phi = np.poly(poles).real  # monic, highest power first
    phiA = sum(c * np.linalg.matrix_power(A, n - i) for i, c in enumerate(phi))
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    return np.atleast_2d(np.linalg.solve(Wc.T, e_n) @ phiA)


@dataclass(frozen=True)
class Notch:
    """[imu2020] eq. 26 notch at the second mode ω2 (zeros damped ζ2, poles damped ζd)."""

    omega: float  #: rad/s, ω2
    zeta_zero: float = 0.0  #: ζ2, the mode's own damping (0 for the undamped model)
    zeta_pole: float = NOTCH_DAMPING  #: ζd

    def tf(self) -> tuple[np.ndarray, np.ndarray]:
        w = self.omega
        return (np.array([1.0, 2 * self.zeta_zero * w, w * w]), np.array([1.0, 2 * self.zeta_pole * w, w * w]))

    def __call__(self, s: complex) -> complex:
        num, den = self.tf()
        return complex(np.polyval(num, s) / np.polyval(den, s))


@dataclass(frozen=True)
class PartialStateGains:
    """a = −k1 θ1 − k2 θ̇1 − k3 (v − v_sp), the sway part through ``notch`` when given."""

    k1: float  #: m/s² per rad
    k2: float  #: m/s² per rad/s
    k3: float  #: 1/s
    omega_d: float  #: rad/s, Butterworth radius the gains were designed for
    design: str  #: "design1" | "design2"
    notch: Notch | None = None

    @property
    def k(self) -> np.ndarray:
        return np.array([self.k1, self.k2, self.k3])


def design1(model: LinearModel, omega_d: float) -> PartialStateGains:
    """Design 1: full-state pole placement on the reduced (mode-1) model. A single pendulum is its own
    reduced model."""
    red = model if model.A.shape[0] == 3 else reduced_mode1(model)
    K = place_single_input(red.A, red.B, butterworth_poles(omega_d)).ravel()
    return PartialStateGains(float(K[0]), float(K[1]), float(K[2]), omega_d, "design1")


def second_mode_notch(model: LinearModel, zeta_pole: float = NOTCH_DAMPING) -> Notch:
    """Zeros exactly on the model's second mode (frequency and damping), poles damped ``zeta_pole``."""
    ev = np.linalg.eigvals(model.A[0:4, 0:4])
    ev = ev[ev.imag > 0]
    p2 = ev[np.argmax(np.abs(ev))]
    return Notch(float(abs(p2)), float(-p2.real / abs(p2)), zeta_pole)


def design2(model: LinearModel, omega_d: float, notch: Notch | None = None) -> PartialStateGains:
    """Design 2: place the three Butterworth poles exactly on the full model (the other poles are free)."""
    C = model.measured()
    n = model.A.shape[0]
    rows, rhs = [], []
    poles = butterworth_poles(omega_d)
    for p in poles[poles.imag >= 0]:
        G = C @ np.linalg.solve(p * np.eye(n) - model.A, model.B).ravel()
        if notch is not None:
            G = G * np.array([notch(p), notch(p), 1.0])
        rows.append(G.real)
        rhs.append(-1.0)
        if abs(p.imag) > 1e-12:
            rows.append(G.imag)
            rhs.append(0.0)
    K = np.linalg.solve(np.array(rows), np.array(rhs))
    return PartialStateGains(float(K[0]), float(K[1]), float(K[2]), omega_d, "design2", notch)


def closed_loop_matrix(model: LinearModel, gains: PartialStateGains, position_gain: float = 0.0) -> np.ndarray:
    """State matrix of plant + law (+ notch states, + trolley position when ``position_gain`` > 0, with
    v_sp = −position_gain·x)."""
    from scipy import signal  # lazy: importing scipy.signal costs a node ~1 s of start-up CPU
    A, B = model.A, model.B
    n = A.shape[0]
    C = model.measured()
    r_row = -(gains.k1 * C[0] + gains.k2 * C[1])  # sway part of the feedback
    v_row = -gains.k3 * C[2]
    if gains.notch is not None:
        num, den = gains.notch.tf()
        An, Bn, Cn, Dn = signal.tf2ss(num, den)
    else:
        An, Bn, Cn, Dn = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[1.0]])
    m = An.shape[0]
    extra = 1 if position_gain > 0 else 0
    N = n + m + extra
    Acl = np.zeros((N, N))
    # a = Cn z + Dn r − k3 v − k3 kp x
    a_row = np.zeros(N)
    a_row[:n] = float(Dn[0, 0]) * r_row + v_row
    a_row[n:n + m] = Cn.ravel()
    if extra:
        a_row[N - 1] = -gains.k3 * position_gain
    Acl[:n, :n] = A
    Acl[:n, :] += B @ a_row[None, :]
    Acl[n:n + m, :n] = Bn @ r_row[None, :]
    Acl[n:n + m, n:n + m] = An
    if extra:
        Acl[N - 1, model.velocity] = 1.0
    return Acl


def closed_loop_poles(model: LinearModel, gains: PartialStateGains, position_gain: float = 0.0) -> np.ndarray:
    return np.sort_complex(np.linalg.eigvals(closed_loop_matrix(model, gains, position_gain)))


def bilinear_biquad(num, den, dt: float) -> tuple[list[float], list[float]]:
    """(b, a) of the second-order H(s) = num/den under Tustin's s = (2/dt)(z − 1)/(z + 1), normalised a[0] = 1 —
    scipy.signal.cont2discrete(…, method="bilinear") in closed form (a test checks both agree)."""
    K = 2.0 / dt

    def z_coefficients(c) -> list[float]:
        c2, c1, c0 = (float(x) for x in c)
        return [c2 * K * K + c1 * K + c0, 2.0 * (c0 - c2 * K * K), c2 * K * K - c1 * K + c0]
    b, a = z_coefficients(num), z_coefficients(den)
    return [x / a[0] for x in b], [x / a[0] for x in a]


class DiscreteNotch:
    """The notch discretised for the control period (Tustin, :func:`bilinear_biquad`), as a biquad."""

    def __init__(self, notch: Notch | None, dt: float) -> None:
        self.passthrough = notch is None
        if notch is not None:
            self.b, self.a = bilinear_biquad(*notch.tf(), dt)
        self.reset()

    def reset(self) -> None:
        self.x1 = self.x2 = self.y1 = self.y2 = 0.0

    def __call__(self, x: float) -> float:
        if self.passthrough:
            return x
        b, a = self.b, self.a
        y = b[0] * x + b[1] * self.x1 + b[2] * self.x2 - a[1] * self.y1 - a[2] * self.y2
        self.x2, self.x1, self.y2, self.y1 = self.x1, x, self.y1, y
        return y


def default_omega_d(model: LinearModel) -> float:
    """[imu2020] chose ω_d = 1.8 rad/s on a crane whose first mode is 1.737 rad/s: the same ratio here."""
    w = modes(model)[0][0] if model.A.shape[0] == 5 else math.sqrt(-model.A[1, 0])
    return float(w * 1.8 / 1.7372)


def free_real_pole(model: LinearModel, omega_d: float, notch: Notch | None) -> float:
    """Design 2: the free real closed-loop pole nearest to the placed −ω_d (nan if none is real)."""
    poles = closed_loop_poles(model, design2(model, omega_d, notch))
    real = poles[np.abs(poles.imag) < 1e-7].real
    real = real[np.abs(real + omega_d) > 1e-6 * omega_d]
    return float(real[np.argmin(np.abs(real + omega_d))]) if real.size else math.nan


def free_pole_meets_omega_d(model: LinearModel, notch: Notch | None, lo: float = 1.0, hi: float = 2.5,
                            step: float = 0.005) -> float:
    """ω_d at which the free real pole of design 2 crosses −ω_d (first sign change of free + ω_d on a grid,
    refined linearly)."""
    grid = np.arange(lo, hi + step / 2, step)
    gaps = np.array([free_real_pole(model, w, notch) + w for w in grid])
    for i in range(len(grid) - 1):
        if np.isfinite(gaps[i]) and np.isfinite(gaps[i + 1]) and gaps[i] < 0 <= gaps[i + 1]:
            return float(grid[i] - gaps[i] * (grid[i + 1] - grid[i]) / (gaps[i + 1] - gaps[i]))
    return math.nan
