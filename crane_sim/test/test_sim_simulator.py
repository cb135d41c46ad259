"""The CraneSimulator facade (what sim_node wraps): command modes, disturbances and faults end to end."""
import math

import numpy as np
import pytest

from crane_sim.simulator import CraneSimulator, SimConfig, default_model


def _run(sim, seconds):
    out = []
    for _ in range(int(round(seconds / sim.config.control_period))):
        out.extend(sim.step().imu)
    return out


def test_default_models_follow_the_description():
    from crane_description import load

    assert [default_model(load(n)) for n in ("hoang_lab", "yusop_lab", "container_gantry_45t",
                                              "industrial_overhead_5t")] == \
        ["planar", "planar_hoist", "gantry_3d", "double_pendulum"]


def test_steady_wind_tilts_the_rope_by_atan_f_over_mg():
    """Static equilibrium of the payload under a horizontal force F: tan(sway) = F / (m g)."""
    sim = CraneSimulator(SimConfig(crane="ornl_overhead", imu_noise=False, wind_force=(20.0, 0.0, 0.0)))
    expected = math.atan(20.0 / (10.0 * 10.0))
    sim.reset({"sway_x": expected})  # start at the equilibrium, trolley held by its velocity drive
    _run(sim, 5.0)
    assert sim.truth()["sway_x"] == pytest.approx(expected, abs=2e-4)


def test_payload_mass_change_is_reported_and_changes_the_dynamics():
    sim = CraneSimulator(SimConfig(crane="hoang_lab", imu_noise=False, payload_mass_change_time=0.5,
                                   payload_mass_change=2.0))
    sim.command("force", {"trolley": 5.0})
    _run(sim, 0.4)
    assert sim.truth()["payload_mass"] == 0.85
    _run(sim, 0.4)
    assert sim.truth()["payload_mass"] == 2.0


def test_frozen_encoder_holds_its_own_axis_value():
    sim = CraneSimulator(SimConfig(crane="yusop_lab", imu_noise=False, encoder_freeze=(0.2, 1.0)))
    sim.command("velocity", {"trolley": 0.2, "hoist": 0.05})
    _run(sim, 0.5)
    frozen = sim.joints()
    _run(sim, 0.3)
    again = sim.joints()
    assert again["trolley"].position == frozen["trolley"].position
    assert again["hoist"].position == frozen["hoist"].position
    assert frozen["trolley"].position != frozen["hoist"].position  # each axis froze its own reading
    _run(sim, 0.5)
    assert sim.joints()["trolley"].position > again["trolley"].position  # after the window: live again


def test_imu_dropout_and_nan_burst_windows():
    sim = CraneSimulator(SimConfig(crane="hoang_lab", imu_rate=100.0, imu_latency_samples=0,
                                   imu_dropout=((0.2, 0.3),), imu_nan_burst=((0.5, 0.6),)))
    samples = _run(sim, 1.0)
    stamps = np.array([s.stamp for s in samples])
    assert not np.any((stamps > 0.2 + 1e-9) & (stamps < 0.3 - 1e-9))
    nan = [s for s in samples if np.isnan(s.accel).any()]
    assert nan and all(0.5 - 1e-9 <= s.stamp <= 0.6 + 1e-9 for s in nan)
    assert len(samples) > 80


def test_bad_commands_keep_the_last_valid_one():
    sim = CraneSimulator(SimConfig(crane="hoang_lab", imu_noise=False))
    sim.command("acceleration", {"trolley": 0.2})
    for mode, value in (("velocity", float("nan")), ("warp", 1.0), ("force", float("inf"))):
        with pytest.raises(ValueError):
            sim.command(mode, {"trolley": value})
    _run(sim, 1.0)
    assert sim.truth()["trolley_velocity"] == pytest.approx(0.2, abs=1e-9)


@pytest.mark.parametrize("field, value, message", [
    ("crane", "nope", "crane: unknown crane 'nope'"),
    ("physics_dt", -1.0, "physics_dt: must be a finite number > 0"),
    ("rope_length", 9.0, "rope_length: 9.0 m is outside"),
    ("wind_force", (1.0, float("nan"), 0.0), "wind_force: must be 3 finite numbers"),
    ("wind_gusts", ((1.0, 0.0, 1.0, 0.0, 0.0),), "wind_gusts: each gust"),
    ("payload_mass_change", -3.0, "payload_mass_change: must be >= 0"),
    ("quantizer_mode", "ceil", "quantizer_mode"),
])
def test_config_errors_name_the_field(field, value, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        SimConfig(**{field: value}).validate()


def test_induction_motor_hoist_holds_the_45t_load_from_the_start():
    """Pre-torque: the hoist drive starts with the holding force, so the load does not sag when released
    (without it the speed integrator winds up from zero and the 45 t load drops ~9 cm)."""
    sim = CraneSimulator(SimConfig(crane="container_gantry_45t", imu_noise=False, control_period=0.02))
    _run(sim, 1.0)
    assert abs(sim.truth()["rope_length"] - 20.0) < 1e-3
    sim.command("velocity", {"hoist": -0.2})  # hoist up at 0.2 m/s through the motor's speed loop
    _run(sim, 2.0)
    assert sim.truth()["rope_rate"] == pytest.approx(-0.2, abs=0.01)


@pytest.mark.parametrize("crane", ["hoang_lab", "industrial_overhead_5t"])
def test_constant_input_fast_path_equals_the_per_step_path(crane):
    """Force/acceleration commands run without per-step callbacks; a (no-op) force hook forces the per-step
    path: same states and the same IMU samples."""
    fast = CraneSimulator(SimConfig(crane=crane, imu_noise=False, imu_rate=200.0, control_period=0.02))
    slow = CraneSimulator(SimConfig(crane=crane, imu_noise=False, imu_rate=200.0, control_period=0.02))
    slow.plant.force_hooks.append(lambda t, plant: None)
    for sim in (fast, slow):
        sim.command("acceleration", {"trolley": 0.4})
    a, b = _run(fast, 1.0), _run(slow, 1.0)
    for sim in (fast, slow):
        sim.command("force", {"trolley": -3.0})
    a += _run(fast, 0.5)
    b += _run(slow, 0.5)
    assert [s.stamp for s in a] == [s.stamp for s in b]
    assert np.allclose([s.accel for s in a], [s.accel for s in b], atol=1e-8)
    assert np.allclose([s.gyro for s in a], [s.gyro for s in b], atol=1e-8)
    ta, tb = fast.truth(), slow.truth()
    for key in ("trolley", "trolley_velocity", "sway_x", "sway_x_rate"):
        assert ta[key] == pytest.approx(tb[key], abs=1e-9)


@pytest.mark.parametrize("crane", ["industrial_overhead_5t", "hoang_lab", "yusop_lab", "container_gantry_45t"])
def test_velocity_commands_on_the_compiled_path_equal_the_per_step_drive(crane):
    """Velocity drives run as sampled DriveCommands in C; the per-physics-step Python drive hook (taken when a
    force hook is present) must give the same trajectory and IMU samples."""
    fast, slow = (CraneSimulator(SimConfig(crane=crane, imu_noise=False)) for _ in range(2))
    slow.plant.force_hooks.append(lambda t, plant: None)  # forces the per-step path, adds no force
    imu = {id(s): [] for s in (fast, slow)}
    for k in range(300):
        for s in (fast, slow):
            s.command("velocity", {a: (0.4 if k < 150 else -0.2) for a in s.axes if a != "hoist"})
            imu[id(s)] += s.step().imu
    a, b = fast.truth(), slow.truth()
    for key in ("trolley", "trolley_velocity", "sway_x", "sway_x_rate"):
        assert a[key] == pytest.approx(b[key], abs=1e-9), key
    assert len(imu[id(fast)]) == len(imu[id(slow)]) > 0
    np.testing.assert_allclose([s.accel for s in imu[id(fast)]], [s.accel for s in imu[id(slow)]], atol=1e-7)
