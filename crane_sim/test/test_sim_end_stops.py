"""Rail end stops: the buffer holds an axis driven into it (every command mode), the warning is counted, the
compiled backend and the numpy stepper agree, and the one-table parameter declaration matches SimConfig."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from crane_description import load

from crane_sim.end_stops import EndStop, end_stops_for
from crane_sim.integrate import simulate
from crane_sim.params import NODE_ONLY, PARAMS, config_from_params
from crane_sim.registry import make_model
from crane_sim.simulator import CraneSimulator, SimConfig


def _drive_into_the_stop(crane: str, mode: str, value: float, seconds: float):
    sim = CraneSimulator(SimConfig(crane=crane, imu_noise=False))
    sim.command(mode, {"trolley": value})
    xs, hits = [], []
    for _ in range(int(round(seconds / sim.config.control_period))):
        hits += sim.step().end_stop_hits
        xs.append(sim.truth()["trolley"])
    return sim, np.array(xs), hits


@pytest.mark.parametrize("crane, mode, value", [
    ("hoang_lab", "velocity", 0.5),  # ideal force-kind drive at full speed: would reach 9 m in 18 s
    ("hoang_lab", "force", 100.0),  # a constant push well beyond the rail
    ("industrial_overhead_5t", "velocity", 1.0),  # lagged velocity drive, double pendulum
    ("hoang_lab", "acceleration", 0.5),
])
def test_buffer_holds_the_trolley_inside_its_stroke_and_counts_the_hit(crane, mode, value):
    lim = load(crane).trolley.limits
    sim, xs, hits = _drive_into_the_stop(crane, mode, value, 25.0)
    stop = next(e for e in sim.plant.end_stops if e.axis == "trolley")
    assert xs.max() > lim.position_max  # it reached the buffer ...
    assert xs.max() < lim.position_max + stop.stroke  # ... which stopped it within its design stroke
    assert xs[-1] < lim.position_max + stop.stroke / 2  # pressing with at most max_force: <= F_max/k = s/4
    assert hits[0] == "trolley" and sim.end_stop_hits["trolley"] >= 1
    assert sim.plant.in_contact() == ("trolley",)


def test_without_end_stops_the_same_command_leaves_the_rail():
    """The counter-check: the buffer, not something else, keeps the trolley on the rail."""
    sim = CraneSimulator(SimConfig(crane="hoang_lab", imu_noise=False))
    sim.plant.end_stops = ()
    sim.plant._fast_key = None
    sim.command("velocity", {"trolley": 0.5})
    for _ in range(2500):
        sim.step()
    assert sim.truth()["trolley"] > 9.0


def test_buffer_force_is_one_sided_spring_damper():
    e = EndStop("trolley", 0, 0.0, 1.0, stiffness=1e4, damping=100.0, max_force=50.0)
    assert e.force(0.5, 3.0) == 0.0  # inside: nothing
    assert e.force(1.01, 0.0) == pytest.approx(-100.0)  # 1 cm in: k d back toward the rail
    assert e.force(1.01, 0.5) == pytest.approx(-150.0)  # moving in: + c v
    assert e.force(1.01, -2.0) == 0.0  # leaving fast: never pulls
    assert e.force(-0.02, 0.0) == pytest.approx(200.0)


def test_buffer_stops_full_speed_within_the_stroke_by_energy():
    """k >= m v_max^2 / s^2: the spring alone absorbs the kinetic energy within the stroke."""
    for name in ("hoang_lab", "industrial_overhead_5t", "container_gantry_45t", "yusop_lab"):
        c = load(name)
        m = make_model(c, "planar" if c.bridge is None and c.hoist is None else "gantry_3d"
                       if c.hook is None else "double_pendulum")
        for e in end_stops_for(c, m):
            ax = c.axis(e.axis)
            assert 0.5 * e.stiffness * e.stroke ** 2 >= 0.5 * ax.mass * ax.limits.max_velocity ** 2
            assert ax.limits.max_force / e.stiffness <= e.stroke / 4 + 1e-12


@pytest.mark.parametrize("mode, value", [("force", 300.0), ("drive", 0.5), ("acceleration", 0.5)])
def test_compiled_backend_equals_the_numpy_stepper_through_the_buffer(mode, value):
    m = make_model("hoang_lab", "planar")
    stops = end_stops_for(load("hoang_lab"), m)
    q0 = np.array([4.7, 0.05])
    n = 3000
    kw = dict(time_constants={"trolley": 1e-3}, max_accelerations={"trolley": 0.5}) if mode == "drive" else {}
    runs = [simulate(m, q0, np.zeros(2), 1e-3, n, {"trolley": mode}, {"trolley": np.full(n + 1, value)},
                     interpolation="zoh", backend=b, end_stops=stops, record_every=10, **kw) for b in ("c", "numpy")]
    assert runs[0].q[:, 0].max() > 5.0  # the run goes through the buffer
    np.testing.assert_allclose(runs[0].q, runs[1].q, atol=1e-9)
    np.testing.assert_allclose(runs[0].axis_forces["trolley"], runs[1].axis_forces["trolley"], atol=1e-6)


def test_sim_parameter_table_and_simconfig_agree():
    """One declaration: every SimConfig field is a sim_node parameter and the table's defaults are
    SimConfig's defaults (through the same conversion the node uses)."""
    fields = {f.name for f in dataclasses.fields(SimConfig)}
    assert fields == set(PARAMS.names) - set(NODE_ONLY)
    assert config_from_params(PARAMS.defaults()) == SimConfig()
    tweaked = config_from_params({**PARAMS.defaults(), "imu_dropout": [1.0, 2.0], "wind_gusts": [1, 2, 3, 4, 5],
                                  "encoder_freeze": [3.0, 4.0]})
    assert tweaked.imu_dropout == ((1.0, 2.0),) and tweaked.wind_gusts == ((1, 2, 3, 4, 5),)
    assert tweaked.encoder_freeze == (3.0, 4.0)
    with pytest.raises(ValueError, match="wind_gusts"):
        config_from_params({**PARAMS.defaults(), "wind_gusts": [1.0, 2.0]})
    assert math.isclose(PARAMS["control_period"].default, SimConfig().control_period)
