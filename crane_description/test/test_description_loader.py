"""Every crane loads and validates; broken YAML gives a message naming the field and the problem."""
import math

import pytest
import yaml

from crane_description import (CraneConfigError, available, double_pendulum_modes, load, load_file,
                               pendulum_frequency)
from crane_description.loader import search_path

EXPECTED = {"hoang_lab", "hoang_lab_experiment", "container_gantry_45t", "yusop_lab", "industrial_overhead_5t",
            "ornl_overhead"}


def test_every_named_crane_is_available_and_loads():
    names = set(available())
    assert EXPECTED <= names
    for name in names:
        crane = load(name)
        assert crane.rope.contains(crane.rope.length)
        assert crane.source and crane.description
        for axis in crane.axes:
            assert axis.limits.max_velocity > 0 and axis.limits.max_force > 0
        assert len(crane.imu.offset) == 3 and crane.imu.sensor_class


def test_paper_numbers():
    c = load("hoang_lab")  # [hoang2014]
    assert (c.trolley.mass, c.payload.mass, c.rope.length, c.trolley.friction.viscous) == (2.0, 0.85, 1.2, 10.0)
    assert c.trolley.limits.max_velocity == 0.5
    assert c.natural_frequency() == pytest.approx(2.8592, abs=1e-4)  # [hoang2014] notes check 1
    e = load("hoang_lab_experiment")
    assert e.rope.length == 0.6 and e.trolley.limits.max_velocity == 0.2
    assert e.natural_frequency() == pytest.approx(4.044, abs=1e-3)
    g = load("container_gantry_45t")  # [alfares] Table 1
    assert (g.bridge.mass, g.trolley.mass, g.payload.mass) == (1e6, 1e4, 45000.0)
    assert (g.payload.inertia_axial, g.payload.inertia_transverse, g.rope.twist_stiffness) == (4e4, 5e4, 150.0)
    assert g.rope.length == 20.0 and g.hoist is not None
    for axis in (g.trolley, g.bridge):
        assert axis.drive.kind == "induction_motor" and axis.drive.motor.motor_class
    y = load("yusop_lab")  # [yusop2006]
    assert (y.trolley.mass, y.payload.mass, y.rope.length) == (1.0, 0.8, 0.305) and y.hoist is not None
    o = load("ornl_overhead")  # [kress]
    assert (o.trolley.mass, o.payload.mass, o.rope.length, o.gravity) == (1000.0, 10.0, 10.0, 10.0)
    # [kress]: w_n^2 = (g/L)(1 + m/M) = 1.005 rad/s for the force-input model
    assert math.sqrt(o.gravity / o.rope.length * (1 + o.payload.mass / o.trolley.mass)) == pytest.approx(1.005, abs=1e-3)
    x = load("ornl_overhead:experiment_14m")
    assert x.rope.length == 14.0 and x.variant == "experiment_14m"
    assert x.natural_frequency() / (2 * math.pi) == pytest.approx(0.135, rel=0.01)


def test_industrial_overhead_modes_match_identified_model():
    """[imu2020]: the identified denominator factors into 1.737 and 6.487 rad/s; our hook/load must match within 2 %."""
    c = load("industrial_overhead_5t")
    w1, w2 = double_pendulum_modes(c.hook.mass, c.payload.mass, c.rope.length, c.hook.sling_length, c.gravity)
    assert w1 == pytest.approx(1.737, rel=0.02)
    assert w2 == pytest.approx(6.487, rel=0.02)
    # independent check: the characteristic polynomial's coefficients equal the identified a2 = 45.1, a0 = 127
    assert w1**2 + w2**2 == pytest.approx(45.1, rel=0.02)
    assert (w1 * w2) ** 2 == pytest.approx(127.0, rel=0.02)


def test_double_pendulum_limits():
    """A negligible load recovers the simple pendulum of the rope; physics helper agrees with sqrt(g/l)."""
    w1, _ = double_pendulum_modes(100.0, 1e-6, 2.0, 0.5, 9.81)
    assert w1 == pytest.approx(pendulum_frequency(2.0, 9.81), rel=1e-5)
    with pytest.raises(ValueError, match="rope_length"):
        pendulum_frequency(0.0)


def _write(tmp_path, mutate, base="hoang_lab"):
    raw = yaml.safe_load((search_path()[0] / f"{base}.yaml").read_text())
    mutate(raw)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.mark.parametrize("mutate, field, problem", [
    (lambda r: r["payload"].pop("mass"), "payload.mass", "missing"),
    (lambda r: r.pop("trolley"), "trolley", "missing"),
    (lambda r: r["payload"].__setitem__("mass", -1.0), "payload.mass", "must be >= 0"),
    (lambda r: r["trolley"].__setitem__("mass", 0.0), "trolley.mass", "must be > 0"),
    (lambda r: r["rope"].__setitem__("length", 3.0), "rope.length", "outside the rope length range"),
    (lambda r: r["rope"].__setitem__("min_length", 2.0), "rope.min_length", "must be <= rope.max_length"),
    (lambda r: r["trolley"]["limits"].__setitem__("max_velocity", float("nan")), "trolley.limits.max_velocity",
     "must be finite"),
    (lambda r: r["trolley"]["limits"].__setitem__("max_force", "lots"), "trolley.limits.max_force",
     "must be a number"),
    (lambda r: r["trolley"]["drive"].__setitem__("kind", "hydraulic"), "trolley.drive.kind", "unknown drive"),
    (lambda r: r["payload"].__setitem__("colour", "red"), "payload.colour", "unknown field"),
    (lambda r: r["assumed"].__setitem__("rope.diameter", "why"), "assumed.rope.diameter", "does not set"),
    (lambda r: r["trolley"]["friction"].update(coulomb=5.0, stiction=1.0), "trolley.friction.stiction",
     "must be >= coulomb"),
])
def test_broken_yaml_names_field_and_problem(tmp_path, mutate, field, problem):
    with pytest.raises(CraneConfigError) as err:
        load_file(_write(tmp_path, mutate))
    msg = str(err.value)
    assert f"field '{field}'" in msg and problem in msg and "broken.yaml" in msg


def test_unknown_name_lists_available():
    with pytest.raises(CraneConfigError, match=r"unknown crane 'no_such_crane'; available: .*hoang_lab"):
        load("no_such_crane")
    with pytest.raises(CraneConfigError, match="unknown variant 'nope'.*experiment_14m"):
        load("ornl_overhead", variant="nope")


def test_not_yaml_and_not_mapping(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed")
    with pytest.raises(CraneConfigError, match="not valid YAML"):
        load_file(bad)
    bad.write_text("- a list")
    with pytest.raises(CraneConfigError, match="top level must be a mapping"):
        load_file(bad)


def test_user_search_path(tmp_path, monkeypatch):
    raw = yaml.safe_load((search_path()[0] / "hoang_lab.yaml").read_text())
    raw["name"] = "my_crane"
    raw["rope"]["length"] = 1.0
    (tmp_path / "my_crane.yaml").write_text(yaml.safe_dump(raw))
    monkeypatch.setenv("CRANE_DESCRIPTION_PATH", str(tmp_path))
    assert "my_crane" in available()
    assert load("my_crane").rope.length == 1.0


def test_notch_and_force_input_helpers_004():
    """[kress]: ωn = 1.005 rad/s for M 1000, m 10, L 10, g 10; notch DC gain 1, zero at ωn, |N(j0.99)| ≈ 0.020 for
    the 1 rad/s design; R(LF) curve of the notes."""
    from crane_description.physics import force_input_frequency, length_factor_residual, notch_magnitude

    assert force_input_frequency(1000.0, 10.0, 10.0, 10.0) == pytest.approx(1.005, abs=5e-4)
    assert notch_magnitude(0.0) == pytest.approx(1.0) and notch_magnitude(1.0) == 0.0
    assert notch_magnitude(0.99) == pytest.approx(0.020, abs=5e-4)
    for lf, want in ((0.5, 0.577), (0.8, 0.218), (1.2, 0.180), (3.5, 0.801)):
        assert float(length_factor_residual(lf)) == pytest.approx(want, rel=0.01)


def test_a_rewritten_file_is_read_again_and_loads_are_independent(tmp_path):
    """load_file parses each version of a file once: a rewrite of the same size at once (same mtime on a coarse
    clock) gives the new values, and a loaded crane is not the cache's."""
    path = _write(tmp_path, lambda r: (r["rope"].__setitem__("length", 1.0), r.__setitem__("name", "broken")))
    first = load_file(path)
    path.write_text(path.read_text().replace("length: 1.0", "length: 1.1"))
    second = load_file(path)
    assert (first.rope.length, second.rope.length) == (1.0, 1.1)
    second.assumed["x"] = "changed by a caller"
    assert "x" not in load_file(path).assumed
