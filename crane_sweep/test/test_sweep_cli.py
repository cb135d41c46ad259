"""`sweep SPEC.yaml`: bad specs exit 2 naming the key; --resume skips the points already done; the summary is
strict JSON; grids and Latin hypercubes expand as specified."""
import json
import math

import numpy as np
import pytest
import yaml

from crane_sweep import cli, results
from crane_sweep.spec import SpecError, lhs_unit, load_sweep

BASE = {"name": "t", "crane": "hoang_lab", "moves": [{"distance": 0.5}], "methods": ["zvd"],
        "laws": ["feedforward"], "estimator": "truth", "physics_dt": 0.005,
        "factors": {"rope_length_factors": [1.0, 1.2]}}


def _write(tmp_path, doc, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


def _with(**changes):
    doc = json.loads(json.dumps(BASE))
    for dotted, v in changes.items():
        d = doc
        *path, last = dotted.split("__")
        for k in path:
            d = d.setdefault(k, {})
        if v is None:
            d.pop(last, None)
        else:
            d[last] = v
    return doc


@pytest.mark.parametrize("changes, key", [
    (dict(factor={"x": 1}), "factor: unknown key (did you mean factors?)"),
    (dict(methods=["zvd", "nope"]), "methods[1]: unknown 'nope'"),
    (dict(laws=["pid"]), "laws[0]: unknown 'pid'"),
    (dict(crane=None), "crane: missing"),
    (dict(moves=None), "moves: missing"),
    (dict(factors__rope_length_factors=[1.0, 2.0]), "factors.rope_length_factors: 2.0 gives a 2.400 m rope"),
    (dict(factors__rope_lenght_factors=[1.0]), "factors.rope_lenght_factors: unknown key (did you mean "
                                                "rope_length_factors?)"),
    (dict(factors__payload_mass_factor={"min": 0.5, "max": 1.5}), "factors.payload_mass_factor.num: missing"),
    (dict(sample="lhs"), "samples: missing"),
    (dict(estimator="ukf"), "estimator: unknown 'ukf'"),
    (dict(disturbances__wind_gusts=[[1.0, 0.0, 1, 0, 0]]), "disturbances.wind_gusts[0][1]: duration must be > 0"),
    (dict(sensors__imu_dropout_fraction=1.5), "sensors.imu_dropout_fraction: must be < 1"),
    (dict(moves=[{"distance": 0.5, "start": 99.0}]), "moves[0].start: 99.0 m is outside the rails"),
    (dict(rope_id="yes"), "rope_id: true or false, got 'yes'"),
    (dict(rope_id=True), "rope_id: needs the pendulum estimator"),  # BASE runs on the truth
    (dict(rope_id=True, estimator="pendulum", crane="industrial_overhead_5t"), "rope_id: needs the pendulum "
     "estimator (adaptive off) and a single-pendulum crane whose rope no hoist joint measures (crane "
     "'industrial_overhead_5t': a hook block"),
])
def test_a_bad_spec_exits_2_naming_the_key(tmp_path, capsys, changes, key):
    spec = _write(tmp_path, _with(**changes))
    assert cli.main([str(spec), "--serial", "-o", str(tmp_path / "o.parquet")]) == 2
    err = capsys.readouterr().err
    assert key in err and "Traceback" not in err
    assert not (tmp_path / "o.parquet").exists()


def test_missing_spec_file_and_bad_arguments_exit_2(tmp_path, capsys):
    assert cli.main([str(tmp_path / "none.yaml")]) == 2
    assert "no such spec file" in capsys.readouterr().err
    spec = _write(tmp_path, BASE)
    assert cli.main([str(spec), "--serial", "--batch-size", "0"]) == 2
    assert "--batch-size: must be >= 1" in capsys.readouterr().err


def test_grid_and_latin_hypercube_expand_as_specified(tmp_path):
    doc = _with(methods=["zv", "zvd"], laws=["feedforward", "partial_state"],
                factors={"rope_length_factors": {"min": 0.8, "max": 1.2, "num": 5},
                         "payload_mass_factor": [0.5, 1.5], "initial_sway_x_deg": [3.0]})
    sw = load_sweep(_write(tmp_path, doc))
    assert len(sw.points) == 2 * 2 * 5 * 2
    assert sorted({p.rope_length_factor for p in sw.points}) == pytest.approx([0.8, 0.9, 1.0, 1.1, 1.2])
    assert {p.initial_sway_x for p in sw.points} == {math.radians(3.0)}
    doc = _with(sample="lhs", samples=20, sample_seed=7,
                factors={"rope_length_factors": {"min": 0.75, "max": 1.25}, "payload_mass_factor": {"min": 0.5,
                                                                                                   "max": 1.5}})
    sw = load_sweep(_write(tmp_path, doc, "lhs.yaml"))
    ropes = np.array([p.rope_length_factor for p in sw.points])
    # a Latin hypercube: exactly one sample in each of the 20 strata of every factor
    assert sorted(np.floor((ropes - 0.75) / 0.5 * 20).astype(int)) == list(range(20))
    assert [p.point_id for p in load_sweep(_write(tmp_path, doc, "lhs2.yaml")).points] == \
        [p.point_id for p in sw.points]  # seeded: the same spec gives the same sample
    ided = load_sweep(_write(tmp_path, _with(rope_id=True, estimator="pendulum"), "rope_id.yaml")).points
    assert len(ided) == 2 and all(p.rope_id for p in ided)  # a map with the rope identified from the hook IMU
    u = lhs_unit(10, 2, seed=1)
    assert (np.sort(np.floor(u * 10), axis=0) == np.arange(10)[:, None]).all()
    with pytest.raises(SpecError, match="factors.rope_length_factors.num: not used by sample: lhs"):
        load_sweep(_write(tmp_path, _with(sample="lhs", samples=3,
                                          factors={"rope_length_factors": {"min": 0.9, "max": 1.1, "num": 3}})))


def test_resume_skips_the_points_already_in_the_output(tmp_path, capsys):
    spec = _write(tmp_path, BASE)
    out = tmp_path / "map.parquet"
    assert cli.main([str(spec), "--serial", "--no-progress", "-o", str(out), "--limit", "1"]) == 0
    first = results.read_table(out)
    assert len(first) == 1
    assert cli.main([str(spec), "--serial", "--no-progress", "-o", str(out)]) == 2  # exists: never overwritten
    assert "--resume" in capsys.readouterr().err
    summary = tmp_path / "s.json"
    assert cli.main([str(spec), "--serial", "--no-progress", "-o", str(out), "--resume", "--json",
                     str(summary)]) == 0
    err = capsys.readouterr().err
    assert "2 points (1 already in" in err and "1 to run" in err
    rows = results.read_table(out)
    assert len(rows) == 2 and repr(rows[0]) == repr(first[0])  # the done point was not rerun (same row, same place)
    assert [r["rope_length_factor"] for r in rows] == [1.0, 1.2]
    assert rows[1]["residual_sway_deg"] > rows[0]["residual_sway_deg"]
    doc = json.loads(summary.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in strict JSON"))
    assert doc["points"] == 2 and doc["points_run"] == 1 and doc["failed"] == 0
    assert doc["by_method_law"][0]["worst_residual_sway_deg"] == pytest.approx(rows[1]["residual_sway_deg"])
    assert not results.journal_path(out).exists()


def test_interrupted_journal_rows_are_kept_and_csv_output(tmp_path):
    """A sweep killed mid-way leaves its journal; --resume takes those rows (a cut last line runs again)."""
    spec = _write(tmp_path, BASE)
    out = tmp_path / "map.csv"
    assert cli.main([str(spec), "--serial", "--no-progress", "--csv", "-o", str(out), "--limit", "1"]) == 0
    row = results.read_table(out)[0]
    out.unlink()
    results.journal_path(out).write_text(json.dumps(row) + "\n" + '{"point_id": "cut')
    done = results.read_done(out)
    assert list(done) == [row["point_id"]]
