"""Axis drives: velocity drive (lag, acceleration limit, quantizer), force drive, induction-motor drive."""
from __future__ import annotations

import math

import numpy as np
import pytest

from crane_description import load
from crane_sim.drives import AxisState, ForceDrive, SpeedQuantizer, VelocityDrive, make_drive
from crane_sim.induction_motor import (InductionMotorDrive, MotorCoefficients, rated_phase_peak, rk4_flux,
                                       steady_state_torque, torque)
from crane_sim.integrate import rk4_step
from crane_sim.numeric_model import AxisInput
from crane_sim.registry import make_model


def drive_trolley(model, drive, command, t_end, dt=1e-3):
    """Close the loop drive -> plant for the trolley; returns t, trolley velocity, inputs."""
    q, qd = model.rest_state()
    n = int(round(t_end / dt))
    vel, inputs = [qd[0]], []
    for k in range(n):
        inp = drive.update(command(k * dt), AxisState(q[0], qd[0]), dt)
        inputs.append(inp)
        q, qd = rk4_step(lambda t, qq, vv: model.solve(qq, vv, {"trolley": inp}).qdd, k * dt, q, qd, dt)
        vel.append(qd[0])
    return np.arange(n + 1) * dt, np.array(vel), inputs


def test_quantizer_levels_round_and_floor():
    q10 = SpeedQuantizer(10, 1.0)
    assert q10(0.54) == pytest.approx(0.5) and q10(0.56) == pytest.approx(0.6) and q10(-0.56) == pytest.approx(-0.6)
    assert SpeedQuantizer(10, 1.0, "floor")(0.59) == pytest.approx(0.5)
    assert SpeedQuantizer(5, 2.0, limit=2.0)(3.0) == pytest.approx(2.0)
    x = np.linspace(-1, 1, 1001)
    y = q10(x)
    assert np.allclose(np.round(y * 10), y * 10) and np.abs(y - x).max() <= 0.05 + 1e-12
    assert SpeedQuantizer(0, 1.0)(0.1234) == 0.1234


def test_velocity_drive_first_order_lag():
    """[imu2020] ideal drive + lag τ: v(t) = v_cmd (1 − e^{−t/τ}) regardless of the swinging load."""
    model = make_model("industrial_overhead_5t", "planar")
    tau = 0.3
    t, v, inputs = drive_trolley(model, VelocityDrive(tau), lambda t: 0.4, 1.5)
    assert all(i.mode == "acceleration" for i in inputs)
    assert np.allclose(v, 0.4 * (1 - np.exp(-t / tau)), atol=2e-3 * 0.4)


def test_velocity_drive_acceleration_limit_and_ideal_step():
    model = make_model("ornl_overhead", "planar")
    t, v, _ = drive_trolley(model, VelocityDrive(0.0, max_acceleration=0.5), lambda t: 1.0, 3.0, dt=1e-2)
    k = np.searchsorted(t, 1.0)
    assert v[k] == pytest.approx(0.5, rel=1e-6)  # ramp at 0.5 m/s²
    assert v[-1] == pytest.approx(1.0, rel=1e-9)  # then holds the command exactly
    t, v, _ = drive_trolley(model, VelocityDrive(0.0), lambda t: 0.7, 0.05, dt=1e-2)
    assert v[1] == pytest.approx(0.7, rel=1e-9)  # ideal drive: one step


def test_velocity_drive_quantizes_the_reference():
    d = VelocityDrive(0.0, quantizer=SpeedQuantizer(10, 1.0), max_velocity=1.0)
    assert d.reference(0.43) == pytest.approx(0.4) and d.reference(1.7) == pytest.approx(1.0)


def test_force_drive_clips():
    d = ForceDrive(100.0)
    out = d.update(250.0, AxisState(0.0, 0.0), 1e-3)
    assert isinstance(out, AxisInput) and out.mode == "force" and out.value == 100.0


def test_make_drive_follows_the_yaml():
    assert isinstance(make_drive(load("hoang_lab").trolley), ForceDrive)
    d = make_drive(load("industrial_overhead_5t").trolley)
    assert isinstance(d, VelocityDrive) and d.time_constant == 0.05
    assert isinstance(make_drive(load("container_gantry_45t").bridge), InductionMotorDrive)


def test_bad_drive_parameters():
    for call, name in ((lambda: VelocityDrive(-1.0), "time_constant"), (lambda: ForceDrive(0.0), "max_force"),
                       (lambda: SpeedQuantizer(3, 0.0), "full_scale"), (lambda: SpeedQuantizer(-1, 1.0), "steps"),
                       (lambda: SpeedQuantizer(3, 1.0, "ceil"), "mode")):
        with pytest.raises(ValueError, match=name):
            call()


# ---- induction motor ------------------------------------------------------------------------------------
MOTOR = load("container_gantry_45t").trolley.drive.motor


@pytest.mark.parametrize("slip", [0.005, 0.0167, 0.05, 0.2, -0.02])
def test_steady_state_torque_matches_equivalent_circuit(slip):
    """dq flux model ([alfares] eqs 7–17) at fixed speed and rated V/f settles to the T-circuit torque."""
    c = MotorCoefficients.from_motor(MOTOR)
    u, we = rated_phase_peak(MOTOR), 2 * math.pi * MOTOR.rated_frequency
    psi = (0.0, 0.0, 0.0, 0.0)
    for _ in range(20000):  # 2 s, > 10 electrical time constants
        psi = rk4_flux(psi, u, 0.0, we, (1 - slip) * we, c, 1e-4)
    expected = steady_state_torque(MOTOR, MOTOR.rated_voltage / math.sqrt(3), MOTOR.rated_frequency, slip)
    assert torque(psi, c) == pytest.approx(expected, rel=5e-3)


def test_rated_point_of_the_yaml_motors():
    """Motor data check: the T-circuit gives the rated torque at rated slip, breakdown 2–3x rated."""
    for ax in load("container_gantry_45t").axes:
        m = ax.drive.motor
        ns = 60 * m.rated_frequency / m.pole_pairs
        vph = m.rated_voltage / math.sqrt(3)
        t_rated = steady_state_torque(m, vph, m.rated_frequency, (ns - m.rated_speed) / ns)
        t_max = max(steady_state_torque(m, vph, m.rated_frequency, s / 500) for s in range(1, 500))
        assert t_rated == pytest.approx(m.rated_torque, rel=0.02), ax.name
        assert 2.0 <= t_max / m.rated_torque <= 3.0, ax.name


def test_no_load_speed_is_synchronous():
    c = MotorCoefficients.from_motor(MOTOR)
    u, we = rated_phase_peak(MOTOR), 2 * math.pi * MOTOR.rated_frequency
    psi, wm, h = (0.0, 0.0, 0.0, 0.0), 0.0, 1e-4
    for _ in range(50000):  # 5 s direct-on-line start of the bare rotor
        psi = rk4_flux(psi, u, 0.0, we, c.pole_pairs * wm, c, h)
        wm += h * torque(psi, c) / MOTOR.rotor_inertia
    rpm = wm * 60 / (2 * math.pi)
    assert rpm == pytest.approx(60 * MOTOR.rated_frequency / MOTOR.pole_pairs, abs=0.5)


@pytest.mark.parametrize("payload", [1e-3, None])
def test_foc_speed_step_settles_on_the_crane(payload):
    """Trolley of the 45 t gantry: 1 m/s step, ramp 0.3 m/s², force within the axis limit. Bare trolley: settles
    to 0.5 %; with the 45 t payload swinging on 20 m the speed loop (5 rad/s) leaves a sway-induced ripple."""
    crane = load("container_gantry_45t")
    drive = InductionMotorDrive.for_axis(crane.trolley)
    over = {"m_t": crane.trolley.mass + MOTOR.reflected_mass}
    if payload is not None:
        over["m_p"] = payload
    model = make_model(crane, "planar", overrides=over)
    t, v, inputs = drive_trolley(model, drive, lambda t: 1.0, 10.0, dt=2e-3)
    forces = np.array([i.value for i in inputs])
    assert np.abs(forces).max() <= crane.trolley.limits.max_force * 1.001
    k = np.searchsorted(t, 2.0)
    assert v[k] == pytest.approx(0.6, abs=0.05)  # following the 0.3 m/s² ramp
    late = v[t > 6.0]
    if payload is not None:
        assert np.abs(late - 1.0).max() < 0.005
    else:
        assert np.abs(late - 1.0).max() < 0.06 and abs(late.mean() - 1.0) < 0.02
