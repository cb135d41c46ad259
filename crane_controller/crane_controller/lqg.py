"""Discrete-time LQG sway feedback around the plan's nominal motion (ROS-free).

One travel axis is modelled, linearised at the rope length ``l``, in the input the controller commands:

- velocity-driven axes (``drive.kind`` velocity / induction_motor): the drive's first-order lag τ,
  v̇ = (u − v)/τ (τ = 0 is taken as the simulator's 1 ms physics step: an ideal drive reaches the command in
  one step), the sway driven by the trolley acceleration v̇ ([hoang2014] eq. 4 / [imu2020] eqs 10–13);
- force-driven axes: the commanded trolley acceleration u (the controller turns it into a force by the inverse
  dynamics of [hoang2014] eqs 1–2 with the measured sway, :meth:`Controller._force_for`).

State x = [trolley position p, velocity v, rope (and sling) angles, their rates]. The model is discretised
exactly for a command held over the control period h (zero-order hold, matrix exponential) with a command
latency τ_d = D h + r (0 ≤ r < h) of the drive: x_{k+1} = Φ x_k + Γ0 u_{k−D} + Γ1 u_{k−D−1}, Γ0 = ∫₀^{h−r} e^{As} ds B,
Γ1 = e^{A(h−r)} ∫₀^{r} e^{As} ds B (Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed., Sec. 2.3), and
augmented with the past commands z = [x, u_{k−1}, …, u_{k−M}] so the delay is part of the design.

Feedback acts only on the *deviation* from the nominal: the same discrete model driven by the feedforward
(the planned speed, or the planned acceleration), propagated step by step in the controller. On an undisturbed
move on the design rope the deviation stays at the model error and the feedback stays quiet; a gust, a long rope
or an initial swing appear as deviation. The gain K minimises Σ zᵀQz + uᵀRu (scipy.linalg.solve_discrete_are);
the deviation state is estimated by a steady-state Kalman filter (current-estimator form) from the encoder
position and speed and, when a valid estimate arrives, the hook sway and rate (for a double pendulum the sling
states come from the filter; without a sway estimate the sway deviation is the model's response to the
feedback's own commands, so the feedback never throws the load it cannot see).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import linear_models, lqg_nominal

from .lqg_nominal import IDEAL_DRIVE_LAG  # s, τ of an ideal velocity drive

REPLAY_STEPS = 20000  #: :meth:`LqgAxis.retune` replays at most this many steps of motion since the last rest


@dataclass(frozen=True)
class LqgWeights:
    """Bryson-style scales (the deviation that costs as much as the input scale)."""

    position: float = 0.02  #: m
    #: m/s (0 = the axis's max_velocity: the speed deviation is what damps the sway; with ``velocity_swing`` the
    #: swing-equivalent speed sway·g/ω — a speed step of that size starts a swing of the ``sway`` scale)
    velocity: float = 0.0
    velocity_swing: bool = False
    #: rad, hook angle deviation of the first mode (0 = 0.5° on force drives, 0.1° on velocity drives: the speed
    #: command buys less damping per unit of input cost; both give ζ ≈ 0.3–0.5 on the seed cranes)
    sway: float = 0.0
    #: relative sway cost of a double pendulum's second (hook-load) mode. 0.1 left it at ζ ≈ 0.01 (6.5 rad/s,
    #: industrial_overhead_5t at 40 ms): a gust's hook-load swing rang for minutes (1.7° open loop, 0.2–0.33° at
    #: later releases with feedback); 5 gives ζ ≈ 0.07 with ~40 % more peak command per unit of swing, still
    #: stable with two control periods of unmodelled dead time (30, ζ ≈ 0.17, amplified the EKF's noise: worse)
    mode2: float = 2.0
    input_fraction: float = 0.25  #: input scale as a fraction of max_velocity (velocity) / max_acceleration (force)
    #: Kalman filter: std of the unknown acceleration of the load (a gust), m/s², and of the drive's error
    load_acceleration: float = 0.5
    drive_error_fraction: float = 0.02
    #: measurement noise std: encoder position m, speed m/s, sway rad, sway rate rad/s
    noise: tuple[float, float, float, float] = (1e-4, 2e-3, math.radians(0.05), math.radians(0.2))
    #: operator mode (MANUAL, :meth:`for_operator`): the operator commands a speed, so the deviation costs speed
    #: (at the swing-equivalent scale) and hardly position (``operator_position`` m)
    operator_position: float = 1.0

    def for_operator(self) -> LqgWeights:
        """The weights of operator mode: a gust pushes the load and the feedback has to let the trolley run with
        it to catch it; pulling the trolley back to the shaped reference's position afterwards (``position``
        0.02 m) is a second move that swings the load again (hoang_lab: 68 mm back within the shaped stop left
        0.25° at its end). An operator drives by speed, so the speed deviation is what is held; the position
        deviation left when the reference comes to rest is accepted (:meth:`LqgAxis.accept_position`)."""
        return replace(self, position=self.operator_position, velocity=0.0, velocity_swing=True)


@dataclass(frozen=True)
class AxisPlant:
    """Continuous model of one axis: ẋ = A x + B u, y = C x (rows: position, velocity, hook angle, rate)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    n_angles: int  #: 1 (single pendulum) or 2 (hook + load)
    input: str  #: velocity | acceleration


def axis_plant(crane, axis: str, rope_length: float, command: str) -> AxisPlant:
    """The axis model at ``rope_length`` for the ``command`` kind (velocity | force)."""
    lin = linear_models.for_crane(crane, rope_length)
    na = 1 if lin.A.shape[0] == 3 else 2
    n = 2 + 2 * na
    # reorder [angles, rates, v] -> [p, v, angles, rates]
    A = np.zeros((n, n))
    Ba = np.zeros(n)  # effect of a trolley acceleration
    A[0, 1] = 1.0
    A[2:, 2:] = lin.A[:2 * na, :2 * na]
    Ba[1] = 1.0
    Ba[2:] = lin.B[:2 * na, 0]
    if command == "force":
        B = Ba[:, None]
        inp = "acceleration"
    else:
        tau = max(crane.axis(axis).drive.time_constant, IDEAL_DRIVE_LAG)
        A = A - np.outer(Ba, np.eye(n)[1]) / tau  # a = (u − v)/τ
        B = (Ba / tau)[:, None]
        inp = "velocity"
    C = np.zeros((4, n))
    C[0, 0] = C[1, 1] = C[2, 2] = C[3, 2 + na] = 1.0
    return AxisPlant(A, B, C, na, inp)


def load_force_response(crane, rope_length: float) -> np.ndarray:
    """Angular accelerations (rad/s² per m/s²) of a horizontal force on the load, per unit load mass: the
    direction the Kalman filter's unknown load acceleration acts in. Single pendulum: 1/l. Double pendulum (rope
    angle θ1, sling angle θ2, both absolute; :func:`crane_controller.linear_models.double_pendulum_matrices`):
    the force's generalised forces are m2 a (l1, l2), so θ̈ = M⁻¹ m2 (l1, l2) a = (0, 1/l2) a — it turns the
    sling first. (Spreading it as 1/l over both angles, as on a single pendulum, put 80x less noise on the
    second mode than on the first: the filter then trusted its own mode-2 prediction for minutes, pole
    ζ = 0.0008 at 6.45 rad/s on industrial_overhead_5t, and a mode-2 error from any timing mismatch
    accumulated move after move while the feedback drove it — issue 18's divergence through the bridge.)"""
    if crane.hook is None:
        return np.array([1.0 / rope_length])
    M, _, _ = linear_models.double_pendulum_matrices(crane.hook.mass, crane.payload.mass, rope_length,
                                                     crane.hook.sling_length, crane.gravity)
    return np.linalg.solve(M, crane.payload.mass * np.array([rope_length, crane.hook.sling_length]))


def _zoh(A: np.ndarray, B: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{At}, ∫₀^t e^{As} ds B) by one matrix exponential."""
    n, m = A.shape[0], B.shape[1]
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    from scipy.linalg import expm  # lazy: scipy.linalg is ~0.3 s of every controller start, lqr or not

    E = expm(M * t)
    return E[:n, :n], E[:n, n:]


def discretise(plant: AxisPlant, dt: float, latency: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(Φa, Γa, Ca, M): the exact discretisation with the latency, augmented with the last M commands."""
    if not (dt > 0 and latency >= 0 and math.isfinite(latency)):
        raise ValueError(f"lqg: control_period must be > 0 and command_latency >= 0, got {dt}, {latency}")
    n = plant.A.shape[0]
    D = int(math.floor(latency / dt + 1e-9))
    r = latency - D * dt
    if r < 1e-9 * dt:
        r = 0.0
    Phi, Gam = _zoh(plant.A, plant.B, dt)
    if r == 0.0:
        taps = {D: Gam[:, 0]}
    else:
        E0, G0 = _zoh(plant.A, plant.B, dt - r)
        _, Gr = _zoh(plant.A, plant.B, r)
        taps = {D: G0[:, 0], D + 1: (E0 @ Gr)[:, 0]}
    M = max(taps)
    N = n + M
    Pa = np.zeros((N, N))
    Ga = np.zeros((N, 1))
    Pa[:n, :n] = Phi
    for lag, g in taps.items():
        if lag == 0:
            Ga[:n, 0] += g
        else:
            Pa[:n, n + lag - 1] += g
    if M:
        Ga[n, 0] = 1.0  # u_k becomes u_{k-1} ...
        for i in range(1, M):
            Pa[n + i, n + i - 1] = 1.0
    Ca = np.zeros((4, N))
    Ca[:, :n] = plant.C
    return Pa, Ga, Ca, M


@dataclass
class LqgDesign:
    """Discrete model, LQR gain and Kalman gains of one axis at one rope length."""

    rope_length: float
    Phi: np.ndarray
    Gamma: np.ndarray
    C: np.ndarray
    K: np.ndarray  #: (1, N)
    L_full: np.ndarray  #: Kalman gain with the sway measured (N, 4)
    L_enc: np.ndarray  #: Kalman gain on the encoders only (N, 2)
    n_angles: int
    input: str

    @property
    def closed_loop_poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.Phi - self.Gamma @ self.K)


def _kalman_gain(Phi, C, Qw, Rv) -> np.ndarray:
    """Steady-state current-estimator gain (a priori covariance from the dual DARE)."""
    from scipy.linalg import solve_discrete_are

    P = solve_discrete_are(Phi.T, C.T, Qw, Rv)
    return P @ C.T @ np.linalg.inv(C @ P @ C.T + Rv)


def design(crane, axis: str, rope_length: float, command: str, dt: float, latency: float = 0.0,
           weights: LqgWeights = LqgWeights()) -> LqgDesign:
    plant = axis_plant(crane, axis, rope_length, command)
    Phi, Gam, C, M = discretise(plant, dt, latency)
    n, na, N = plant.A.shape[0], plant.n_angles, Phi.shape[0]
    lim = crane.axis(axis).limits
    u_scale = weights.input_fraction * (lim.max_velocity if plant.input == "velocity" else lim.max_acceleration)
    w = crane.natural_frequency(rope_length)
    sway = weights.sway or math.radians(0.5 if plant.input == "acceleration" else 0.1)
    Q = np.zeros((N, N))
    Q[0, 0] = 1 / weights.position**2
    v_scale = weights.velocity or (sway * crane.gravity / w if weights.velocity_swing else lim.max_velocity)
    Q[1, 1] = 1 / v_scale**2
    # sway cost on the modal amplitudes (hook angle of each mode): mode 1 in full, a double pendulum's second
    # (hook-load) mode by ``mode2`` — damping it fast needs more acceleration than the drive has
    Ang = plant.A[2 + na:n, 2:2 + na]  # θ̈ = Ang θ + ...
    lam, V = np.linalg.eig(-Ang)
    order = np.argsort(lam.real)
    lam, V = lam.real[order], V.real[:, order]
    V = V / V[0]  # each mode scaled to a unit hook angle
    Vi = np.linalg.inv(V)
    mode_w = np.array([1.0, weights.mode2][:na]) / sway**2
    Qa = Vi.T @ np.diag(mode_w) @ Vi
    Q[2:2 + na, 2:2 + na] = Qa
    Q[2 + na:n, 2 + na:n] = Vi.T @ np.diag(mode_w / np.maximum(lam, w * w)) @ Vi
    R = np.array([[1 / u_scale**2]])
    from scipy.linalg import solve_discrete_are

    P = solve_discrete_are(Phi, Gam, Q, R)
    K = np.linalg.solve(R + Gam.T @ P @ Gam, Gam.T @ P @ Phi)
    # process noise: an unknown acceleration of the load (a force on it per unit load mass) and a drive error
    g_load = np.zeros(N)
    g_load[2 + na:n] = load_force_response(crane, rope_length)
    Qw = (np.outer(g_load, g_load) * (weights.load_acceleration * dt) ** 2
          + Gam @ Gam.T * (weights.drive_error_fraction * u_scale / weights.input_fraction) ** 2
          + np.eye(N) * 1e-12)
    Rv = np.diag(np.asarray(weights.noise) ** 2)
    L_full = _kalman_gain(Phi, C, Qw, Rv)
    # encoders only: the sway is not observable from them (acceleration-input model), so the sway deviation is
    # the model's prediction and the encoders set the position and speed deviation directly
    L_enc = np.zeros((N, 2))
    L_enc[0, 0] = L_enc[1, 1] = 1.0
    return LqgDesign(rope_length, Phi, Gam, C, K, L_full, L_enc, na, plant.input)


@dataclass
class LqgAxis:
    """Runtime of one axis: the nominal model, the deviation filter, the gain (redesigned when the rope changes
    by more than ``reschedule`` relative)."""

    crane: object
    axis: str
    command: str  #: velocity | force
    dt: float
    latency: float = 0.0
    weights: LqgWeights = field(default_factory=LqgWeights)
    rope_length: float = 0.0
    reschedule: float = 0.02
    _cache: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.d = self._design(self.rope_length or self.crane.rope.length)
        N = self.d.Phi.shape[0]
        self.z_nom = np.zeros(N)
        self.z_dev = np.zeros(N)
        self._restart_history()

    def _design(self, l: float) -> LqgDesign:
        self._rope = l
        key = (round(math.log(l) / math.log1p(self.reschedule)), self.weights)
        if key not in self._cache:
            l_key = math.exp(key[0] * math.log1p(self.reschedule))
            l_key = min(max(l_key, self.crane.rope.min_length), self.crane.rope.max_length)
            self._cache[key] = design(self.crane, self.axis, l_key, self.command, self.dt, self.latency, self.weights)
        return self._cache[key]

    def schedule(self, rope_length: float | None) -> None:
        """Use the design for the current rope (hoist joint); states carry over."""
        if rope_length and math.isfinite(rope_length) and self.crane.rope.contains(rope_length):
            self.d = self._design(rope_length)

    def use_weights(self, weights: LqgWeights) -> None:
        """Switch the design's weights (operator mode and back) at the current rope; states carry over (the same
        model, only the gain and the filter change)."""
        if weights is not self.weights and weights != self.weights:
            self.weights = weights
            self.d = self._design(self._rope)

    def accept_position(self) -> None:
        """The position deviation becomes the nominal's: the feedback stops where the disturbance left the axis
        instead of pulling it back (operator mode, when the reference comes to rest)."""
        shift, self.z_dev[0] = self.z_dev[0], 0.0
        self.z_nom[0] += shift
        if self._history is not None:
            self._base[0] += shift  # the position enters the nominal linearly: the replay takes the same shift

    def reset(self, position: float, velocity: float = 0.0) -> None:
        """Nominal at rest (or at ``velocity``) at ``position``, no sway; the deviation keeps what is measured."""
        self.z_nom[:] = 0.0
        self.z_nom[0], self.z_nom[1] = position, velocity
        self.z_dev[:] = 0.0
        self._restart_history()

    def rebase(self, position: float, velocity: float = 0.0) -> None:
        """A new nominal at rest (or at ``velocity``) at ``position``; the deviation takes the rest, so the total
        (nominal + deviation) the filter believes in is unchanged."""
        total = self.z_nom + self.z_dev
        self.z_nom = np.zeros_like(total)
        self.z_nom[0], self.z_nom[1] = position, velocity
        self.z_dev = total - self.z_nom
        self._restart_history()

    def align_motion(self) -> None:
        """Move the position and speed deviation into the nominal (a stop abandons the plan's position: the
        feedback must not chase it during the stop); the sway deviation stays."""
        self.z_nom[:2] += self.z_dev[:2]
        self.z_dev[:2] = 0.0
        self._restart_history()  # (the sway of the nominal is mid-swing here: a retune replays from this state)

    def total_sway(self) -> tuple[float, float]:
        """(hook angle, rate) the filter believes the load has (nominal + deviation)."""
        y = self.d.C @ (self.z_nom + self.z_dev)
        return float(y[2]), float(y[3])

    @property
    def nominal(self) -> tuple[float, float, float, float]:
        """(position, velocity, hook angle, rate) the model predicts for the plan."""
        y = self.d.C @ self.z_nom
        return float(y[0]), float(y[1]), float(y[2]), float(y[3])

    def correct(self, position: float, velocity: float, sway: tuple[float, float] | None) -> np.ndarray:
        """Filter update with this step's measurements; returns the deviation estimate."""
        y_nom = self.d.C @ self.z_nom
        if sway is None:
            y = np.array([position, velocity]) - y_nom[:2]
            self.z_dev = self.z_dev + self.d.L_enc @ (y - self.d.C[:2] @ self.z_dev)
        else:
            y = np.array([position, velocity, sway[0], sway[1]]) - y_nom
            self.z_dev = self.z_dev + self.d.L_full @ (y - self.d.C @ self.z_dev)
        return self.z_dev

    def feedback(self) -> float:
        """δu = −K ẑ (in the command's unit: m/s, or m/s² for a force drive)."""
        return float(-(self.d.K @ self.z_dev)[0])

    def advance(self, u_ff: float, du_applied: float) -> None:
        """Predict the next step: the nominal with the feedforward, the deviation with the applied correction."""
        self.z_nom = self._nominal_step(self.z_nom, u_ff)
        self.z_dev = self.d.Phi @ self.z_dev + self.d.Gamma[:, 0] * du_applied
        if self._history is not None:
            self._history.append(u_ff)
            if len(self._history) > REPLAY_STEPS:
                self._history = None  # too long a motion to replay: a retune then waits for the next rest

    def _nominal_step(self, z: np.ndarray, u_ff: float) -> np.ndarray:
        z_lin = self.d.Phi @ z + self.d.Gamma[:, 0] * u_ff
        if self.d.n_angles == 1:  # the pendulum's own nonlinearity, so a large planned swing is not a deviation
            z_lin[:4] = lqg_nominal.nonlinear_step(self.crane, self.axis, self.d, self.dt, self.latency, z, u_ff)
        return z_lin

    def _nonlinear_nominal(self, u_now: float, substeps: int = 8) -> np.ndarray:
        """[p, v, θ, θ̇] of the nominal after one period (:func:`crane_controller.lqg_nominal.nonlinear_step`)."""
        return lqg_nominal.nonlinear_step(self.crane, self.axis, self.d, self.dt, self.latency, self.z_nom, u_now,
                                          substeps)

    def retune(self, rope_length: float) -> bool:
        """The design at an identified ``rope_length`` (a rope the crane does not measure: no hoist joint), mid
        motion included: the nominal is replayed on the new model from the last rest with the feedforward applied
        since, and the deviation takes the rest of the filter's belief (nominal + deviation unchanged). Switching
        the model without the replay leaves the old model's swing in the nominal: the feedback then drives that
        difference into the load. False (nothing changed) when the rope is outside the crane's range or the
        motion since the last rest is longer than ``REPLAY_STEPS``."""
        if not (math.isfinite(rope_length) and self.crane.rope.contains(rope_length)) or self._history is None:
            return False
        total = self.z_nom + self.z_dev
        self.d = self._design(rope_length)
        z = self._base.copy()
        for u in self._history:
            z = self._nominal_step(z, u)
        self.z_nom = z
        self.z_dev = total - z
        return True

    def _restart_history(self) -> None:
        """The nominal is at rest (or was set) here: the replay of :meth:`retune` starts from it."""
        self._base = self.z_nom.copy()
        self._history = []
