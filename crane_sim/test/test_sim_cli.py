"""The simulate CLI validates like sim_node (one path, crane_sim.validation) and writes where it is told."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from crane_description import load

from crane_sim import cli
from crane_sim.params import PARAMS
from crane_sim.simulator import CraneSimulator, SimConfig
from crane_sim.validation import check_rope_length, resolve_model


def _exit_code(argv, capsys) -> tuple[int, str]:
    with pytest.raises(SystemExit) as e:
        cli.simulate_main(argv)
    return e.value.code, capsys.readouterr().err


@pytest.mark.parametrize("argv, why", [
    (["--rope-length", "20"], "rope_length: 20.0 m is outside the crane's range [0.3, 1.5] m"),
    (["--model", "double_pendulum"], "double_pendulum needs a crane with a hook block"),
    (["--crane", "no_such_crane"], "crane: unknown crane 'no_such_crane'"),
    (["--sample-dt", "0.0015"], "must be a multiple of --physics-dt"),
])
def test_refused_like_sim_node(argv, why, capsys):
    code, err = _exit_code(argv, capsys)
    assert code == 2 and why in err and "Traceback" not in err
    # sim_node's configuration refuses the same values with the same reason
    cfg = dict(crane="hoang_lab")
    flag = {"--rope-length": "rope_length", "--model": "model", "--crane": "crane"}.get(argv[0])
    if flag:
        cfg[flag] = float(argv[1]) if flag == "rope_length" else argv[1]
        with pytest.raises(ValueError, match=why.split(":")[0]):
            SimConfig(**cfg).validate()


def test_default_model_is_the_one_sim_node_picks(capsys):
    assert cli.simulate_main(["--crane", "industrial_overhead_5t", "--distance", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    sim = CraneSimulator(SimConfig(crane="industrial_overhead_5t"))
    assert out["model"] == sim.model_name == "double_pendulum" == resolve_model(load("industrial_overhead_5t"),
                                                                                 PARAMS["model"].default)


@pytest.mark.parametrize("sample_dt", [0.01, 0.05])
def test_sample_dt_is_the_csv_rate_and_missing_folders_are_created(tmp_path, sample_dt):
    path = tmp_path / "new" / "deeper" / "run.csv"
    assert cli.simulate_main(["--distance", "1.0", "--sample-dt", str(sample_dt), "--csv", str(path)]) == 0
    with open(path) as f:
        t = np.array([float(r["t"]) for r in csv.DictReader(f)])
    assert np.allclose(np.diff(t), sample_dt, atol=1e-9)


def test_csv_onto_a_folder_fails_with_exit_2(tmp_path, capsys):
    code, err = _exit_code(["--csv", str(tmp_path)], capsys)
    assert code == 2 and "is a folder" in err


def test_rope_length_zero_means_nominal_and_the_range_is_inclusive():
    c = load("hoang_lab")
    assert check_rope_length(c, 0.0) is None
    assert check_rope_length(c, c.rope.max_length) == c.rope.max_length
    with pytest.raises(ValueError, match="rope_length"):
        check_rope_length(c, c.rope.max_length * 1.01)
