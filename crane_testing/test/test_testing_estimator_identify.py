"""identify: natural frequencies and damping from a rosbag2 (written with rosbags from crane_sim runs), the
[imu2020] eq. 21 factorization, the CLI's JSON/plot/errors."""
import json
import math
import subprocess
import sys

import pytest
from crane_description import double_pendulum_modes, load

from crane_estimator.bags import write_bag
from crane_estimator.identify import imu2020_eq21
from crane_testing.estimator_scenario import Move, Scenario, record


def _bag(tmp_path, crane, noise, name="bag", duration=30.0):
    rec = record(Scenario(crane, duration=duration, moves=(Move(0.5, 1.0, 0.6, 0.5),), sim={"imu_noise": noise}))
    imu = [(s.stamp, s.accel, s.gyro) for ev in rec.events if ev[0] == "imu" for s in [ev[1]]]
    joints = [(ev[1], ev[2], ev[3]) for ev in rec.events if ev[0] == "joints"]
    return write_bag(tmp_path / name, imu, joints)


def _identify(*args):
    return subprocess.run([sys.executable, "-m", "crane_estimator.identify_cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_imu2020_eq21_factors_into_the_two_modes():
    """[imu2020] eq. 21 (identified sΘ1/V): denominator roots at 1.7372 and 6.4870 rad/s."""
    f = imu2020_eq21()
    (w1, z1), (w2, z2) = f["modes"]
    assert w1 == pytest.approx(1.7372, abs=5e-5) and w2 == pytest.approx(6.4870, abs=5e-5)
    assert 0 < z1 < 0.01 and 0 < z2 < 0.01
    assert f["zeros"][1][1] < 0  # the right-half-plane zero pair


@pytest.mark.parametrize("noise, tol", [(False, 0.01), (True, 0.03)])
def test_single_pendulum_frequency(tmp_path, noise, tol):
    bag = _bag(tmp_path, "hoang_lab", noise)
    r = _identify(bag, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    w = math.sqrt(9.81 / load("hoang_lab").rope.length)
    assert len(out["modes"]) == 1
    assert out["natural_frequency"] == pytest.approx(w, rel=tol)
    assert out["effective_rope_length"] == pytest.approx(1.2, rel=2 * tol)
    assert 0 <= out["modes"][0]["damping"] < 0.01  # the lab crane's rope is undamped in the sim
    rec = out["recommendation"]
    assert rec["method"] in ("zv", "mzv", "zvd", "ei", "zvdd", "ei2", "ei3", "auto")
    assert rec["design_frequency"] == pytest.approx(out["natural_frequency"])


def test_double_pendulum_both_modes(tmp_path):
    bag = _bag(tmp_path, "industrial_overhead_5t", True)
    plot = tmp_path / "new" / "folder" / "psd.png"
    r = _identify(bag, "--json", "--plot", plot)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    c = load("industrial_overhead_5t")
    w1, w2 = double_pendulum_modes(c.hook.mass, c.payload.mass, c.rope.length, c.hook.sling_length)
    got = [m["frequency"] for m in out["modes"]]
    assert len(got) == 2
    assert got[0] == pytest.approx(w1, rel=0.03) and got[1] == pytest.approx(w2, rel=0.03)
    assert plot.stat().st_size > 10_000
    # one shaper cannot cover both modes within 5 %: the recommendation says so and lists the design modes
    assert out["recommendation"]["design_modes"] == pytest.approx(got)


def test_identify_text_and_bad_input(tmp_path, capsys):
    from crane_estimator import identify_cli

    bag = _bag(tmp_path, "hoang_lab", False, duration=12.0)
    r = _identify(bag)  # the executable itself, once
    assert r.returncode == 0 and "mode 1:" in r.stdout and "recommendation:" in r.stdout
    r = _identify(tmp_path / "missing")
    assert r.returncode == 2 and "no such bag" in r.stderr and "Traceback" not in r.stderr
    # the other refusals in this process (the same main(); a subprocess each cost ~2 s of start-up)
    for args, text in (([tmp_path], "not a readable rosbag2"), ([bag, "--tolerance", "2"], "--tolerance")):
        try:
            code = identify_cli.main([str(a) for a in args])
        except SystemExit as exc:  # argparse's own refusals
            code = exc.code
        err = capsys.readouterr().err
        assert code == 2 and text in err and "Traceback" not in err, (args, code, err)
