"""The offline `plan` CLI and the `plan_move` service client, through the installed executables."""
import csv
import json
import math
import subprocess

import pytest

from crane_testing.harness import CRANE
from crane_planner import cli


def _plan(*args):
    """Through the installed executable (one test keeps that path checked: entry point, exit code, streams)."""
    return subprocess.run([str(CRANE), "run", "crane_planner", "plan", *args], capture_output=True, text=True,
                          timeout=120)


def _plan_here(capsys, *args) -> subprocess.CompletedProcess:
    """The same main() in this process (a subprocess costs ~2.3 s of CPU in imports): exit code and streams."""
    try:
        rc = cli.plan_main(list(args))
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(list(args), rc, out, err)


def test_staircase_json_has_the_documented_fields():
    r = _plan("--crane", "hoang_lab", "--method", "staircase", "--distance", "4", "--stairs", "5",
              "--constraint", "zvd", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in ("method", "duration", "rigid_body_time", "predicted_max_sway", "predicted_residual_sway",
                "samples", "stairs", "constant_velocity_time"):
        assert key in out
    # [hoang2014] Table 1, N = 5 ZVD: amplitudes, stair times, tau_c, T_f
    assert out["stairs"]["amplitudes"] == pytest.approx([0.1107, 0.0261, 0.1268, -0.1268, -0.0261, -0.1107],
                                                        abs=6e-5)
    assert out["stairs"]["times"][-1] == pytest.approx(3.2963, abs=1e-4)
    assert out["constant_velocity_time"] == pytest.approx(4.703, abs=0.002)
    assert out["duration"] == pytest.approx(11.296, abs=0.002)
    s = out["samples"]
    assert s["t"][1] - s["t"][0] == pytest.approx(0.01)
    assert s["x"][-1] == pytest.approx(4.0, abs=1e-6) and max(s["v"]) == pytest.approx(0.5, abs=1e-6)
    assert len(s["t"]) == len(s["x"]) == len(s["v"]) == len(s["a"])


def test_dt_csv_and_plot(tmp_path, capsys):
    path, png = tmp_path / "plan.csv", tmp_path / "plan.png"
    assert cli.plan_main(["--method", "zvd", "--distance", "2", "--dt", "0.05", "--json", "--csv", str(path),
                          "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["samples"]["t"][1] == pytest.approx(0.05)
    rows = list(csv.reader(path.open()))
    assert rows[0] == ["t", "trolley_position", "trolley_velocity", "trolley_acceleration"]
    assert float(rows[-1][1]) == pytest.approx(2.0, abs=1e-6)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


@pytest.mark.parametrize("args, reason", [
    (["--method", "warp", "--distance", "1"], "method: unknown 'warp'; valid:"),
    (["--method", "zv", "--distance", "40"], "--distance (goal trolley position): 40.0 m is outside the rail"),
    (["--method", "zv", "--distance", "1", "--max-velocity", "-1"], "--max-velocity: must be > 0"),
    (["--method", "zv", "--distance", "1", "--max-velocity", "nan"], "--max-velocity: must be finite"),
    (["--method", "zv", "--distance", "1", "--rope-length", "9"], "--rope-length: 9.0 m is outside"),
    (["--method", "staircase", "--distance", "1", "--stairs", "-3"], "--stairs: must be an integer >= 1"),
    (["--method", "zv", "--distance", "1", "--crane", "nope"], "unknown crane 'nope'"),
    (["--method", "zv"], "--distance"),
    (["--distance", "1"], "--method (every method at once: --compare)"),
    (["--method", "zv", "--distance", "abc"], "invalid float value"),
])
def test_bad_arguments_exit_2_with_the_reason(args, reason, capsys):
    r = _plan_here(capsys, *args)
    assert r.returncode == 2
    assert reason in r.stderr, r.stderr


def test_the_installed_executable_exits_2_with_the_reason():
    r = _plan("--method", "warp", "--distance", "1")
    assert r.returncode == 2 and "method: unknown 'warp'; valid:" in r.stderr, r.stderr


def test_plan_move_client_against_the_node(harness):
    harness.start("crane_planner", "planner_node")
    client = harness.start("crane_planner", "plan_move", "--method", "zv", "--distance", "2", "--json",
                           "--timeout-s", "30", name="client")
    assert harness.wait_exit(client, timeout_s=60) == 0, client.tail()
    line = next(ln for ln in client.log().splitlines() if ln.startswith("{"))
    out = json.loads(line)
    assert out["method"] == "zv" and out["joint_names"] == ["trolley"] and out["points"] > 100
    bad = harness.start("crane_planner", "plan_move", "--method", "zv", "--distance", "99", "--timeout-s", "30",
                        name="bad_client")
    assert harness.wait_exit(bad, timeout_s=60) == 2
    assert "goal_trolley: 99.0 m is outside the rail" in bad.log()


def test_options_the_method_ignores_are_noted(capsys):
    r = _plan_here(capsys, "--method", "zv", "--distance", "2", "--stairs", "4", "--robust-band", "0.1")
    assert r.returncode == 0, r.stderr
    assert "stairs is ignored by zv (used by staircase)" in r.stderr
    assert "robust_band is ignored by zv (used by time_optimal, auto)" in r.stderr
    r = _plan_here(capsys, "--method", "staircase", "--distance", "2", "--stairs", "4")
    assert "ignored" not in r.stderr


def test_compare_needs_no_method_and_prints_strict_json(capsys):
    """``plan --compare --crane C --distance D`` (the README's Performance line): every method, strict JSON."""
    assert cli.plan_main(["--compare", "--crane", "hoang_lab", "--distance", "2", "--json"]) == 0
    text = capsys.readouterr().out
    assert "NaN" not in text and "Infinity" not in text
    rows = {r["method"]: r for r in json.loads(text)}
    assert {"trapezoid", "zv", "zvd", "time_optimal"} <= set(rows)
    assert rows["trapezoid"]["duration"] == pytest.approx(4.5, abs=0.011)  # D/v + v/a = 4 + 0.5 s


def test_plot_panels_share_the_time_span_and_robustness_is_over_rope_length(tmp_path, capsys):
    """Trolley-only move: no rope panel (the rope does not change); every time panel spans [0, t_end] (three
    periods after the longer run); the robustness curve is over rope length and is ~0 at the design rope."""
    import matplotlib.image as mpimg

    png = tmp_path / "zvd.png"
    assert cli.plan_main(["--crane", "hoang_lab", "--method", "zvd", "--distance", "2", "--json",
                          "--plot", str(png)]) == 0
    plan = json.loads(capsys.readouterr().out)
    data = json.loads((tmp_path / "zvd.png.json").read_text())
    assert data["panels"] == ["position", "velocity", "sway", "robustness"]
    assert data["t_end"] == pytest.approx(data["sway"]["t"][-1])
    assert data["t_end"] >= plan["duration"] + 3 * 2 * math.pi * math.sqrt(1.2 / 9.81) - 0.05
    rv = data["residual_vs_rope_length"]
    assert rv["design_rope_length"] == pytest.approx(1.2)
    assert min(rv["rope_length"]) >= 0.3 - 1e-9 and max(rv["rope_length"]) <= 1.5 + 1e-9  # hoang_lab's hoist range
    at_design = rv["residual_deg"][min(range(len(rv["rope_length"])), key=lambda i: abs(rv["rope_length"][i] - 1.2))]
    assert at_design < 0.05 and max(rv["residual_deg"]) > 1.0  # ZVD: zero at its design, not at 0.55 m
    height, width = mpimg.imread(png).shape[:2]
    assert height > width  # four stacked panels, drawn
