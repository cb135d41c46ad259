"""The simulator's fast paths against their reference forms (docs/performance.md): the compiled period that also
evaluates the ideal hook IMU (``CraneSimulator.fast_imu``) against the IMU from the numpy hook kinematics, the
IMU error model on floats with block-drawn noise against its numpy form, and the truth on floats against the
batched ``CraneModel.crane_state``."""
import math

import numpy as np
import pytest

from crane_sim.registry import make_model
from crane_sim.sensors import HookImu, imu_spec
from crane_sim.simulator import CraneSimulator, SimConfig

#: crane, command mode, command per control step k (a move, a stop, a hoist), extra SimConfig fields
RUNS = [
    ("hoang_lab", "force", lambda k: {"trolley": 2.0 if k < 60 else (-2.0 if k < 120 else 0.0)}, {}),
    ("industrial_overhead_5t", "velocity", lambda k: {"trolley": 0.4 if k < 150 else 0.0,
                                                      "bridge": 0.2 if k < 100 else 0.0}, {}),
    ("container_gantry_45t", "velocity", lambda k: {"trolley": 0.6 if k < 150 else 0.0,
                                                    "hoist": 0.1 if k < 60 else 0.0}, {"imu_noise": True}),
    ("yusop_lab", "velocity", lambda k: {"trolley": 0.3 if k < 100 else 0.0, "hoist": 0.05 if k < 80 else 0.0},
     {"command_latency": 0.005}),
    ("ornl_overhead", "velocity", lambda k: {"trolley": 0.5 if k < 100 else 0.0}, {"imu_rate": 333.0}),
]


def _run(fast: bool, crane: str, mode: str, command, extra: dict, steps: int = 200):
    CraneSimulator.fast_imu = fast
    try:
        sim = CraneSimulator(SimConfig(crane=crane, control_period=0.02, seed=7, **extra))
        states, samples = [], list(sim.take_imu())
        for k in range(steps):
            sim.command(mode, command(k))
            samples += sim.step().imu
            states.append(np.concatenate([sim.plant.q, sim.plant.qd]))
        return np.array(states), samples, sim
    finally:
        CraneSimulator.fast_imu = True


@pytest.mark.parametrize("crane, mode, command, extra", RUNS, ids=[r[0] for r in RUNS])
def test_compiled_period_with_imu_equals_the_reference(crane, mode, command, extra):
    """2–4 s of commands (moves, stops, hoisting, a command latency, a 333 Hz IMU off the physics grid): the plant
    states are bit-identical (the same compiled integration, chunked alike), the IMU samples come at the same
    stamps and agree to 1e-11 m/s² and rad/s — the ideal reading is the same expression compiled to C instead of
    numpy's evaluation of the hook kinematics, so only the rounding differs (measured ≤ 8e-15)."""
    steps = 100 if crane == "container_gantry_45t" else 200  # its numpy reference is the slowest (~50 ms/step)
    xa, sa, sim = _run(True, crane, mode, command, extra, steps)
    xb, sb, _ = _run(False, crane, mode, command, extra, steps)
    assert np.array_equal(xa, xb)
    assert [s.stamp for s in sa] == [s.stamp for s in sb] and len(sa) > 150
    acc = np.array([s.accel for s in sa])
    assert np.max(np.abs(acc - np.array([s.accel for s in sb]))) <= 1e-11
    assert np.max(np.abs(np.array([s.gyro for s in sa]) - np.array([s.gyro for s in sb]))) <= 1e-11
    assert np.ptp(acc[:, 0]) > 0.01  # the run swings the hook: the readings are not constant (>= 0.03 m/s²)
    assert sim.plant.model.compiled is not None


def test_imu_error_model_on_floats_equals_its_numpy_form():
    """Noise, bias random walks and the range clip on floats with the normals drawn 3072 at a time give exactly
    the numpy form's readings with four draws of 3 per sample (the same generator stream, the same operations)."""
    model = make_model("hoang_lab", "planar")
    spec = imu_spec("Bosch BMI088")
    a = HookImu(spec, (0.0, 0.0, 0.02), 200.0, 9.81, 1, seed=11)
    b = HookImu(spec, (0.0, 0.0, 0.02), 200.0, 9.81, 1, seed=11)
    rng = np.random.default_rng(3)
    from crane_sim.sensors import ideal_imu

    noise, clipped = [], 0
    for _ in range(1000):  # more than one block of draws
        q, qd, qdd = rng.normal(0, 0.3, 2), rng.normal(0, 0.5, 2), rng.normal(0, 60.0, 2)  # some readings clip
        kin = model.hook_kinematics(q, qd, qdd)
        fr, wr = a._measure(kin)
        f0, w0 = ideal_imu(kin, b.offset, b.gravity)
        ff, wf = b._measure_ideal(f0.tolist(), w0.tolist())
        assert np.array_equal(fr, ff) and np.array_equal(wr, wf)
        inside = np.abs(f0) < 0.9 * spec.accel_range
        clipped += int(np.sum(np.abs(ff) == spec.accel_range))
        noise += (ff - f0)[inside].tolist()
    assert np.array_equal(a.accel_bias, b.accel_bias) and np.array_equal(a.gyro_bias, b.gyro_bias)
    assert clipped > 0  # the range clip was exercised
    sigma = spec.accel_noise_density * math.sqrt(200.0 / 2.0)  # the white noise is there, at its datasheet level
    assert np.std(noise) == pytest.approx(sigma, rel=0.1)


@pytest.mark.parametrize("crane, model", [("hoang_lab", "planar"), ("yusop_lab", "planar_hoist"),
                                          ("container_gantry_45t", "gantry_3d"),
                                          ("industrial_overhead_5t", "double_pendulum")])
def test_truth_on_floats_equals_the_batched_crane_state(crane, model):
    """The per-step truth (Plant.crane_state, plain floats) equals CraneModel.crane_state at random states: the
    same keys in the same order, values to 1e-12 (rounding of the rope-rate product only)."""
    m = make_model(crane, model)
    rng = np.random.default_rng(5)
    for _ in range(50):
        q, qd = rng.normal(0, 0.4, m.n), rng.normal(0, 0.6, m.n)
        if "hoist" in m.coordinate_names:
            q[m.index("hoist")] = 5.0 + abs(q[m.index("hoist")])
        ref = {k: float(v) for k, v in m.crane_state(q, qd).items()}
        fast = m.crane_state_floats(q, qd)
        assert list(fast) == list(ref)
        for k, v in ref.items():
            assert math.isclose(fast[k], v, rel_tol=1e-12, abs_tol=1e-12), k


@pytest.mark.parametrize("crane, mode, command, extra", [
    ("hoang_lab", "force", lambda k: {"trolley": 2.0 if k < 60 else 0.0},
     {"wind_gusts": ((1.0, 1.0, 0.4, 0.2, 0.0),), "wind_turbulence_std": 0.1, "wind_force": (0.1, 0.0, 0.0)}),
    ("yusop_lab", "force", lambda k: {"trolley": 2.0 if k < 60 else 0.0, "hoist": -5.0},
     {"wind_gusts": ((1.0, 1.0, 0.4, 0.0, 0.0),), "payload_mass_change": 1.5, "payload_mass_change_time": 1.5,
      "command_latency": 0.005}),
], ids=["hoang_lab-gust-turbulence", "yusop_lab-gust-mass-change-hoist"])
def test_force_hook_steps_compiled_equal_the_numpy_step(crane, mode, command, extra):
    """Wind, a gust, turbulence and a payload-mass change are force hooks evaluated per physics step; the step
    itself now runs compiled with the hook's generalized force held over it (Plant.compiled_hooks). Against the
    numpy RK4 step: states to 1e-10 and IMU readings to 1e-9 over 2 s (the two RK4s round differently; measured
    ≤ 1e-13 / 4e-12), the same samples, and the gust moves the load (the hook acts)."""
    from crane_sim.plant import Plant

    def run(compiled: bool):
        Plant.compiled_hooks = compiled
        try:
            return _run(True, crane, mode, command, extra, steps=100)
        finally:
            Plant.compiled_hooks = True

    xa, sa, sim = run(True)
    xb, sb, _ = run(False)
    calm, _, _ = _run(True, crane, mode, command, {k: v for k, v in extra.items() if k == "command_latency"}, 100)
    assert np.max(np.abs(xa - xb)) <= 1e-10
    assert [s.stamp for s in sa] == [s.stamp for s in sb]
    assert np.max(np.abs(np.array([s.accel for s in sa]) - np.array([s.accel for s in sb]))) <= 1e-9
    assert np.max(np.abs(xa - calm)) > 1e-3  # the disturbance changed the motion
    assert sim.plant.force_hooks


def test_stepper_reused_across_changing_inputs_equals_a_fresh_one():
    """ScalarStepper keeps the modes, time constants, limits and chunks of the last period in its C buffers and
    rewrites them only when they change: a stepper reused over periods whose mode, drive parameters and IMU
    chunks change gives bit-identically what a new stepper per period gives."""
    from crane_sim.cbackend import ScalarStepper

    m = make_model("hoang_lab", "planar")
    periods = [("force", 3.0, 0.0, 0.0, [5, 5, 5, 5]), ("force", -1.0, 0.0, 0.0, [5, 5, 5, 5]),
               ("acceleration", 0.5, 0.0, 0.0, [3, 7, 10]), ("velocity", 0.4, 0.2, 0.0, [3, 7, 10]),
               ("drive", 0.3, 0.1, 1.5, [20]), ("drive", 0.3, 0.05, 1.5, [20]), ("force", 0.0, 0.0, 0.0, [4, 16])]
    reused = ScalarStepper(m.compiled, m.pvec, ["trolley"])
    q, qd = np.array([0.5, 0.02]), np.zeros(2)
    for mode, value, tau, amax, chunks in periods:
        args = (q, qd, chunks, 1e-3, [mode], [value], [tau], [amax], None, (0.0, 0.0, 0.02), 9.81)
        a = reused.advance_sampled(*args)
        b = ScalarStepper(m.compiled, m.pvec, ["trolley"]).advance_sampled(*args)
        for x, y in zip(a, b):
            assert x == y if isinstance(x, dict) else np.array_equal(x, y)
        q, qd = a[0], a[1]
    assert abs(q[1]) > 1e-3  # the inputs swung the load


def test_imu_error_model_on_floats_keeps_nan_readings_as_its_numpy_form():
    """A NaN state (a diverged plant) gives NaN readings on the float path exactly where the numpy form has them
    (its clip written as comparisons lets NaN through, as np.clip does), and the bias walks go on alike."""
    model = make_model("hoang_lab", "planar")
    spec = imu_spec("Bosch BMI088")
    a = HookImu(spec, (0.0, 0.0, 0.02), 200.0, 9.81, 1, seed=4)
    b = HookImu(spec, (0.0, 0.0, 0.02), 200.0, 9.81, 1, seed=4)
    from crane_sim.sensors import ideal_imu

    nan = 0
    for q in ([0.1, float("nan")], [0.1, 0.2], [float("nan"), 0.0]):
        kin = model.hook_kinematics(np.array(q), np.array([0.0, 0.3]), np.array([0.5, -2.0]))
        fr, wr = a._measure(kin)
        f0, w0 = ideal_imu(kin, b.offset, b.gravity)
        ff, wf = b._measure_ideal(f0.tolist(), w0.tolist())
        assert np.array_equal(fr, ff, equal_nan=True) and np.array_equal(wr, wf, equal_nan=True)
        nan += int(np.isnan(ff).sum())
    assert nan >= 3  # the NaN sway angle made the whole specific force NaN
    assert np.array_equal(a.accel_bias, b.accel_bias) and np.array_equal(a.gyro_bias, b.gyro_bias)
