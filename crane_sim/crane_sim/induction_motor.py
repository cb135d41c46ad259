"""Squirrel-cage induction motor: dq flux model ([alfares] Al-Fares et al., eqs 7–17) and a field-oriented
speed drive, so an axis can follow a velocity command with a realistic electromechanical response.

Model [reconstructed: [alfares] prints the state [ψsd ψsq ψrd ψrq] and F = α5/r [ψsd ψrq − ψrd ψsq] but its motor data
and α's are missing]. Per motor, in a dq frame rotating at ω_k (rad/s, electrical), rotor electrical speed
ω_r = p·ω_m, amplitude-invariant Park transform (dq magnitudes are phase peak values):

    L_s = L_m + L_ls,  L_r = L_m + L_lr,  σ = 1 − L_m²/(L_s L_r)            (total leakage factor)
    α1 = R_s/(σ L_s),  α2 = R_s L_m/(σ L_s L_r),  α3 = R_r/(σ L_r),  α4 = R_r L_m/(σ L_s L_r)     (1/s)
    α5 = (3/2) p L_m/(σ L_s L_r)                                                                (N·m/Wb²)

    ψsd' = u_sd − α1 ψsd + α2 ψrd + ω_k ψsq          ψrd' = −α3 ψrd + α4 ψsd + (ω_k − ω_r) ψrq
    ψsq' = u_sq − α1 ψsq + α2 ψrq − ω_k ψsd          ψrq' = −α3 ψrq + α4 ψsq − (ω_k − ω_r) ψrd
    T_e  = α5 (ψsq ψrd − ψsd ψrq)                    (positive = motoring for ω_r < ω_k; [alfares]'s bracket has the
                                                      opposite sign convention)
    axis force  F = count · T_e · gear_ratio / wheel_radius

(currents: i_s = (ψ_s − (L_m/L_r) ψ_r)/(σ L_s)). Steady state at stator frequency ω_e and slip s reproduces the
T-equivalent circuit torque T = 3 p/ω_e · |I_r|² R_r/s (RMS phase quantities), see :func:`steady_state_torque`.

Drive (indirect rotor-flux-oriented control with an ideal inverter, PWM averaged): rotor flux reference
ψ_r* = (L_m/L_s)·U_peak/ω_rated; i_sd* = ψ_r*/L_m; a speed PI (bandwidth ``speed_bandwidth``, ζ = 1, on the moving
mass ``moving_mass``) gives the axis force and i_sq* = T*/((3/2) p (L_m/L_r) ψ̂_r); slip ω_sl = R_r L_m i_sq*/(L_r ψ̂_r)
with ψ̂_r from the rotor flux model; dq current PI loops (bandwidth ``current_bandwidth``) with decoupling
feed-forward; voltage limited to ``voltage_margin``·U_peak (no field weakening above base speed). The speed set
point ramps at ``max_acceleration``. The plant must add the motors' reflected inertia
(:attr:`crane_description.InductionMotor.reflected_mass`) to the axis mass ([alfares]'s I/r² terms).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from crane_description.model import Axis, InductionMotor

from .drives import AxisState
from .numeric_model import FORCE, AxisInput


@dataclass(frozen=True)
class MotorCoefficients:
    """The [alfares] coefficients of one motor (see module docstring); all derived from the equivalent circuit."""

    Ls: float  #: H, stator self inductance
    Lr: float  #: H, rotor self inductance
    Lm: float  #: H
    sigma: float  #: total leakage factor
    a1: float  #: 1/s
    a2: float  #: 1/s
    a3: float  #: 1/s
    a4: float  #: 1/s
    a5: float  #: N·m/Wb²
    pole_pairs: int

    @classmethod
    def from_motor(cls, m: InductionMotor) -> "MotorCoefficients":
        for name in ("stator_resistance", "rotor_resistance", "stator_leakage_inductance",
                     "rotor_leakage_inductance", "magnetizing_inductance"):
            if not getattr(m, name) > 0.0:
                raise ValueError(f"motor.{name} must be > 0, got {getattr(m, name)}")
        if m.pole_pairs < 1:
            raise ValueError(f"motor.pole_pairs must be >= 1, got {m.pole_pairs}")
        ls, lr, lm = m.magnetizing_inductance + m.stator_leakage_inductance, \
            m.magnetizing_inductance + m.rotor_leakage_inductance, m.magnetizing_inductance
        sig = 1.0 - lm * lm / (ls * lr)
        d = sig * ls * lr
        return cls(ls, lr, lm, sig, m.stator_resistance / (sig * ls), m.stator_resistance * lm / d,
                   m.rotor_resistance / (sig * lr), m.rotor_resistance * lm / d, 1.5 * m.pole_pairs * lm / d,
                   m.pole_pairs)


def flux_derivative(psi: tuple[float, float, float, float], u_d: float, u_q: float, w_frame: float,
                    w_rotor: float, c: MotorCoefficients) -> tuple[float, float, float, float]:
    """d/dt [ψsd ψsq ψrd ψrq] (Wb/s); voltages V (peak), frame and rotor speeds rad/s electrical."""
    sd, sq, rd, rq = psi
    ws = w_frame - w_rotor
    return (u_d - c.a1 * sd + c.a2 * rd + w_frame * sq, u_q - c.a1 * sq + c.a2 * rq - w_frame * sd,
            -c.a3 * rd + c.a4 * sd + ws * rq, -c.a3 * rq + c.a4 * sq - ws * rd)


def torque(psi: tuple[float, float, float, float], c: MotorCoefficients) -> float:
    """N·m per motor: α5 (ψsq ψrd − ψsd ψrq)."""
    return c.a5 * (psi[1] * psi[2] - psi[0] * psi[3])


def stator_current(psi: tuple[float, float, float, float], c: MotorCoefficients) -> tuple[float, float]:
    """A (peak): i_s = (ψ_s − (L_m/L_r) ψ_r)/(σ L_s)."""
    k = c.Lm / c.Lr
    return (psi[0] - k * psi[2]) / (c.sigma * c.Ls), (psi[1] - k * psi[3]) / (c.sigma * c.Ls)


def rk4_flux(psi, u_d, u_q, w_frame, w_rotor, c: MotorCoefficients, h: float):
    """One RK4 step of :func:`flux_derivative` of length h (s) with inputs held."""
    def add(a, b, s):
        return tuple(x + s * y for x, y in zip(a, b))
    k1 = flux_derivative(psi, u_d, u_q, w_frame, w_rotor, c)
    k2 = flux_derivative(add(psi, k1, h / 2), u_d, u_q, w_frame, w_rotor, c)
    k3 = flux_derivative(add(psi, k2, h / 2), u_d, u_q, w_frame, w_rotor, c)
    k4 = flux_derivative(add(psi, k3, h), u_d, u_q, w_frame, w_rotor, c)
    return tuple(p + h / 6.0 * (a + 2 * b + 2 * cc + d) for p, a, b, cc, d in zip(psi, k1, k2, k3, k4))


def steady_state_torque(m: InductionMotor, phase_voltage_rms: float, frequency: float, slip: float) -> float:
    """N·m per motor from the T-equivalent circuit: T = 3 p/ω_e · |I_r|² R_r/s (I_r RMS)."""
    if slip == 0.0:
        return 0.0
    we = 2.0 * math.pi * frequency
    zm = 1j * we * m.magnetizing_inductance
    zr = m.rotor_resistance / slip + 1j * we * m.rotor_leakage_inductance
    zs = m.stator_resistance + 1j * we * m.stator_leakage_inductance
    i_s = phase_voltage_rms / (zs + zm * zr / (zm + zr))
    i_r = i_s * zm / (zm + zr)
    return 3.0 * m.pole_pairs / we * abs(i_r) ** 2 * m.rotor_resistance / slip


def rated_phase_peak(m: InductionMotor) -> float:
    """V: phase peak voltage √2·U_LL/√3 at rated line voltage (the dq magnitude)."""
    return m.rated_voltage * math.sqrt(2.0 / 3.0)


class InductionMotorDrive:
    """Field-oriented speed drive of ``motor.count`` identical motors on one axis (see module docstring).

    ``update(v_cmd m/s, AxisState, dt) -> AxisInput("force", N)``; electrical substeps of ``electrical_step``.
    """

    def __init__(self, motor: InductionMotor, moving_mass: float, max_acceleration: float = math.inf,
                 max_velocity: float = math.inf, max_torque: float | None = None, speed_bandwidth: float = 5.0,
                 current_bandwidth: float = 600.0, voltage_margin: float = 1.15,
                 electrical_step: float = 1e-4) -> None:
        if not moving_mass > 0.0:
            raise ValueError(f"moving_mass must be > 0 kg, got {moving_mass}")
        for name, v in (("speed_bandwidth", speed_bandwidth), ("current_bandwidth", current_bandwidth),
                        ("voltage_margin", voltage_margin), ("electrical_step", electrical_step),
                        ("max_acceleration", max_acceleration), ("max_velocity", max_velocity)):
            if not v > 0.0:
                raise ValueError(f"{name} must be > 0, got {v}")
        if motor.count < 1 or not motor.gear_ratio > 0.0 or not motor.wheel_radius > 0.0:
            raise ValueError("motor.count >= 1, motor.gear_ratio > 0 and motor.wheel_radius > 0 required")
        self.motor, self.c = motor, MotorCoefficients.from_motor(motor)
        self.moving_mass, self.max_acceleration, self.max_velocity = moving_mass, max_acceleration, max_velocity
        self.max_torque = 2.0 * motor.rated_torque if max_torque is None else float(max_torque)
        self.u_max = voltage_margin * rated_phase_peak(motor)
        self.h = electrical_step
        c = self.c
        self.psi_r_ref = c.Lm / c.Ls * rated_phase_peak(motor) / (2.0 * math.pi * motor.rated_frequency)
        self.i_d_ref = self.psi_r_ref / c.Lm
        r_sigma = motor.stator_resistance + motor.rotor_resistance * (c.Lm / c.Lr) ** 2
        self.kp_i, self.ki_i = c.sigma * c.Ls * current_bandwidth, r_sigma * current_bandwidth
        self.kp_v, self.ki_v = 2.0 * moving_mass * speed_bandwidth, moving_mass * speed_bandwidth**2
        self.force_per_torque = motor.count * motor.gear_ratio / motor.wheel_radius  # 1/m
        self.reset()

    @classmethod
    def for_axis(cls, axis: Axis, **kwargs) -> "InductionMotorDrive":
        """From a crane_description axis with ``drive.kind: induction_motor`` (moving mass = axis + rotors)."""
        m = axis.drive.motor
        if m is None:
            raise ValueError(f"axis '{axis.name}': drive.motor is required for an induction_motor drive")
        max_t = axis.limits.max_force / (m.count * m.gear_ratio / m.wheel_radius)
        kwargs.setdefault("max_torque", max_t)
        return cls(m, max(axis.mass, 1.0) + m.reflected_mass, axis.limits.max_acceleration,
                   axis.limits.max_velocity, **kwargs)

    def reset(self, velocity: float = 0.0) -> None:
        """Pre-magnetized motor at steady flux, zero torque, speed set point = ``velocity`` (m/s)."""
        c = self.c
        self.psi = (c.Ls / c.Lm * self.psi_r_ref, 0.0, self.psi_r_ref, 0.0)  # frame aligned with ψ_r
        self.psi_r_est = self.psi_r_ref
        self.int_d = self.int_q = self.int_v = 0.0
        self.v_set = velocity
        self.torque = 0.0  #: N·m per motor, last electromagnetic torque
        self.voltage = (0.0, 0.0)  #: V peak, last dq voltage

    def preload(self, force: float) -> None:
        """Pre-torque before the brake opens (what hoist drives do at start): set the speed integrator so the
        drive's first force command is ``force`` (N at the wheel/drum), e.g. the force that holds the load.
        Without it the integrator winds up from zero and a hanging load sags by about F/ki_v metres."""
        self.int_v = float(force) / self.ki_v
        self.torque = float(force) / self.force_per_torque  # torque proving: the held force is the preload

    # ---- the compiled backend's copy of this drive (crane_sim.cbackend motor_update) --------------------------
    def c_parameters(self) -> list[float]:
        c, m = self.c, self.motor
        return [c.Ls, c.Lr, c.Lm, c.sigma, c.a1, c.a2, c.a3, c.a4, c.a5, float(c.pole_pairs), m.rotor_resistance,
                m.gear_ratio, m.wheel_radius, self.kp_i, self.ki_i, self.kp_v, self.ki_v, self.moving_mass,
                self.max_acceleration, self.max_velocity, self.max_torque, self.force_per_torque, self.u_max,
                self.h, self.i_d_ref, self.psi_r_ref]

    def c_state(self) -> list[float]:
        return [*self.psi, self.psi_r_est, self.int_d, self.int_q, self.int_v, self.v_set, self.torque,
                *self.voltage]

    def set_c_state(self, s) -> None:
        s = [float(x) for x in s]
        self.psi, self.psi_r_est = tuple(s[0:4]), s[4]
        self.int_d, self.int_q, self.int_v, self.v_set, self.torque = s[5:10]
        self.voltage = (s[10], s[11])

    @property
    def held_force(self) -> float:
        """N: the force of the last update (what the axis gets until the next one)."""
        return self.torque * self.force_per_torque

    def _speed_loop(self, v_cmd: float, v: float, dt: float) -> float:
        v_cmd = max(-self.max_velocity, min(self.max_velocity, v_cmd))
        dv = max(-self.max_acceleration * dt, min(self.max_acceleration * dt, v_cmd - self.v_set))
        self.v_set += dv
        err = self.v_set - v
        f_max = self.max_torque * self.force_per_torque
        f = self.kp_v * err + self.ki_v * self.int_v + self.moving_mass * dv / dt
        if abs(f) < f_max or f * err < 0.0:  # conditional integration (anti-windup)
            self.int_v += err * dt
        return max(-f_max, min(f_max, f)) / self.force_per_torque

    def update(self, command: float, state: AxisState, dt: float) -> AxisInput:
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        c, m = self.c, self.motor
        t_ref = self._speed_loop(float(command), state.velocity, dt)
        w_r = c.pole_pairs * m.gear_ratio * state.velocity / m.wheel_radius
        n = max(1, int(math.ceil(dt / self.h - 1e-9)))
        h = dt / n
        k_t = 1.5 * c.pole_pairs * c.Lm / c.Lr
        t_sum = 0.0
        for _ in range(n):
            psi_r = max(self.psi_r_est, 1e-3 * self.psi_r_ref)
            i_q_ref = t_ref / (k_t * psi_r)
            w_k = w_r + m.rotor_resistance * c.Lm * i_q_ref / (c.Lr * psi_r)
            i_d, i_q = stator_current(self.psi, c)
            e_d, e_q = self.i_d_ref - i_d, i_q_ref - i_q
            u_d = self.kp_i * e_d + self.ki_i * self.int_d - w_k * c.sigma * c.Ls * i_q
            u_q = self.kp_i * e_q + self.ki_i * self.int_q + w_k * (c.sigma * c.Ls * i_d + c.Lm / c.Lr * psi_r)
            mag = math.hypot(u_d, u_q)
            if mag > self.u_max:  # voltage limit; hold the integrators (anti-windup)
                u_d, u_q = u_d * self.u_max / mag, u_q * self.u_max / mag
            else:
                self.int_d += e_d * h
                self.int_q += e_q * h
            self.psi = rk4_flux(self.psi, u_d, u_q, w_k, w_r, c, h)
            self.psi_r_est += h * m.rotor_resistance / c.Lr * (c.Lm * stator_current(self.psi, c)[0]
                                                               - self.psi_r_est)
            t_sum += torque(self.psi, c)
        self.torque, self.voltage = t_sum / n, (u_d, u_q)
        return AxisInput(FORCE, self.torque * self.force_per_torque)
