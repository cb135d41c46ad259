"""Crane YAML checks: every problem at once, IMU class, name vs file, broken user files reported not listed."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from crane_description import loader
from crane_description.loader import CraneConfigError, load_file
from crane_description.model import IMU_SENSOR_CLASSES

HOANG = Path(loader.__file__).resolve().parent.parent / "config" / "cranes" / "hoang_lab.yaml"


def _write(tmp_path: Path, name: str, edit) -> Path:
    raw = yaml.safe_load(HOANG.read_text())
    edit(raw)
    f = tmp_path / f"{name}.yaml"
    f.write_text(yaml.safe_dump(raw))
    return f


def test_every_problem_is_reported_at_once(tmp_path):
    def edit(raw):
        raw["payload"]["mass"] = -1.0
        raw["rope"]["length"] = "long"
        raw["trolley"]["frobnicate"] = 1
        raw["imu"]["sensor_class"] = "Acme IMU-1"
    f = _write(tmp_path, "hoang_lab", edit)
    with pytest.raises(CraneConfigError) as exc:
        load_file(f)
    errs = exc.value.errors
    assert len(errs) == 4, errs
    text = str(exc.value)
    for part in ("4 problems", "payload.mass", "rope.length", "trolley.frobnicate", "imu.sensor_class",
                 "unknown IMU class 'Acme IMU-1'"):
        assert part in text


def test_name_must_match_the_file(tmp_path):
    f = _write(tmp_path, "my_crane", lambda raw: None)  # file my_crane.yaml says name: hoang_lab
    with pytest.raises(CraneConfigError, match="field 'name': must match the file name 'my_crane'"):
        load_file(f)


def test_sensor_classes_match_the_simulator():
    sensors = pytest.importorskip("crane_sim.sensors")
    assert set(IMU_SENSOR_CLASSES) == set(sensors.IMU_CLASSES)


def _cranes(*args: str, path: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if path is not None:
        env["CRANE_DESCRIPTION_PATH"] = str(path)
    return subprocess.run([sys.executable, "-m", "crane_description.cli", *args], capture_output=True, text=True,
                          env=env, timeout=60)


def test_broken_user_yaml_is_reported_not_listed(tmp_path):
    _write(tmp_path, "good_crane", lambda raw: raw.update(name="good_crane"))
    (tmp_path / "broken_crane.yaml").write_text("name: broken_crane\nrope: [1, 2\n")
    r = _cranes(path=tmp_path)
    assert r.returncode == 0
    listed = r.stdout.split()
    assert "good_crane" in listed and "broken_crane" not in listed and "hoang_lab" in listed
    assert "broken_crane.yaml does not load" in r.stderr and "not valid YAML" in r.stderr


def test_check_lists_every_error_and_exits_2(tmp_path):
    def edit(raw):
        raw["payload"]["mass"] = -1
        raw["trolley"]["mass"] = -2
    f = _write(tmp_path, "hoang_lab", edit)
    r = _cranes("check", str(f))
    assert r.returncode == 2
    assert "payload.mass" in r.stderr and "trolley.mass" in r.stderr and "2 problems" in r.stderr


def test_show_into_a_closed_pipe_has_no_traceback():
    p = subprocess.run(f"{sys.executable} -m crane_description.cli show container_gantry_45t | head -1",
                       shell=True, capture_output=True, text=True, timeout=60)
    assert p.stdout.strip() == "{" and "Traceback" not in p.stderr, p.stderr
