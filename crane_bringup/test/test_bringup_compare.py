"""``compare`` on bags written from the offline simulator (crane_sim.offline) of planned moves: the metrics it
reads back from the bag equal the simulator's own (crane_sim.metrics via SimResult), the estimator error equals
a known injected offset, the rigid-body reference is D/v + v/a, and the CLI writes JSON, CSV and plots."""
import contextlib
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from crane_description import load
from crane_planner.api import plan_linear
from crane_planner.request import PlanRequest
from crane_sim.offline import run_acceleration_profile

from crane_bringup import bagio, msgdefs
from crane_bringup.compare import compare
from crane_bringup.runs import load_run
from crane_bringup.run_metrics import metrics

DT = 0.01
EST_OFFSET = 1e-3  # rad added to the recorded truth as the "estimate"


def _write_bag(path, method, distance=2.0, rope_length=None, run_info=True):
    crane = load("hoang_lab")
    p = plan_linear(PlanRequest.move(distance, method=method, dt=DT), crane)
    ax = p.axes["trolley"]
    res = run_acceleration_profile(crane, ax.t, ax.acceleration, extra_time=3 * 2.2 * 1.2 + 1.0, interpolation="zoh",
                                   rope_length=rope_length)
    ts = msgdefs.typestore()
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]

    def hdr(t):
        ns = int(round(t * 1e9))
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="world")

    info = {"run": method, "crane": "hoang_lab", "method": method, "start": 0.0,
            "goal": distance, "move_start": 0.0, "plan_duration": p.duration,
            "v_max": 0.5, "a_max": 1.0, "position_tolerance": 0.005, "design_rope_length": 1.2}
    w = bagio.BagWriter(path, run_info=info if run_info else None)
    for name, typ in (("/crane/state_truth", "crane_msgs/msg/CraneState"), ("/crane/sway", "crane_msgs/msg/SwayEstimate"),
                      ("/crane/cmd", "crane_msgs/msg/AxisCommand")):
        w.add_topic(name, typ)
    accel = np.where(res.t < ax.t[-1] + DT / 2, ax.acceleration[np.minimum(np.searchsorted(ax.t, res.t - 1e-9), ax.t.size - 1)], 0.0)
    for k, t in enumerate(res.t):
        st = T["crane_msgs/msg/CraneState"](
            header=hdr(t), trolley=float(res.trolley[k]), trolley_velocity=float(res.trolley_velocity[k]),
            bridge=0.0, bridge_velocity=0.0, rope_length=float(res.rope_length[k]), rope_rate=0.0,
            sway_x=float(res.sway_x[k]), sway_y=0.0, sway_x_rate=float(res.sway_x_rate[k]), sway_y_rate=0.0,
            has_load_pendulum=False, load_sway_x=0.0, load_sway_y=0.0, load_sway_x_rate=0.0,
            load_sway_y_rate=0.0, twist=0.0, payload_mass=0.85)
        w.write("/crane/state_truth", msgdefs.serialize(st, "crane_msgs/msg/CraneState"), k * 1000)
        est = T["crane_msgs/msg/SwayEstimate"](
            header=hdr(t), sway_x=float(res.sway_x[k]) + EST_OFFSET, sway_y=0.0,
            sway_x_rate=float(res.sway_x_rate[k]), sway_y_rate=0.0, covariance=np.zeros(16), rope_length=1.2,
            natural_frequency=2.86, valid=True, status="", external_accel_x=0.0, external_accel_y=0.0)
        w.write("/crane/sway", msgdefs.serialize(est, "crane_msgs/msg/SwayEstimate"), k * 1000 + 1)
        cmd = T["crane_msgs/msg/AxisCommand"](header=hdr(t), mode=1, trolley=float(accel[k]), bridge=0.0, hoist=0.0)
        w.write("/crane/cmd", msgdefs.serialize(cmd, "crane_msgs/msg/AxisCommand"), k * 1000 + 2)
    w.close()
    return p, res, accel


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("bags")
    out = {}
    for method in ("zv", "trapezoid"):
        out[method] = (root / method, *_write_bag(root / method, method))
    return out


@pytest.mark.parametrize("method", ["zv", "trapezoid"])
def test_metrics_from_the_bag_equal_the_simulators(bags, method):
    path, plan, res, accel = bags[method]
    m = metrics(load_run(path))
    assert m["residual_sway"] == pytest.approx(math.degrees(float(res.residual_sway("x"))), rel=1e-9)
    assert m["max_sway"] == pytest.approx(math.degrees(float(res.max_sway("x"))), rel=1e-9)
    # rigid-body minimum for 2 m at 0.5 m/s, 1 m/s²: D/v + v/a = 4.5 s
    assert m["rigid_body_time"] == pytest.approx(2.0 / 0.5 + 0.5 / 1.0)
    assert m["est_rms"] == pytest.approx(math.degrees(EST_OFFSET), rel=1e-6)
    assert m["est_max"] == pytest.approx(math.degrees(EST_OFFSET), rel=1e-6)
    assert m["peak_command"] == pytest.approx(float(np.max(np.abs(accel))))
    assert m["effort"] == pytest.approx(float(np.sum(accel**2) * DT), rel=1e-6)
    # the kinematic move ends at the goal at the plan's end: settled within the tolerance before it
    assert m["move_time"] <= plan.duration + DT
    assert m["time_ratio"] == pytest.approx(m["move_time"] / 4.5)


def test_zv_cuts_the_residual_far_below_the_unshaped_trapezoid(bags):
    zv = metrics(load_run(bags["zv"][0]))["residual_sway"]
    trap = metrics(load_run(bags["trapezoid"][0]))["residual_sway"]
    assert zv < trap / 10


def test_reference_rows_and_best_marks(bags):
    _, rows = compare([str(bags["zv"][0]), str(bags["trapezoid"][0])])
    refs = [r for r in rows if r.get("reference")]
    assert refs[0]["move_time"] == pytest.approx(4.5)
    # the zero-residual time-optimal move is never faster than the rigid body, and no slower than ZV
    opt = [r for r in refs if r["run"].startswith("time-optimal")]
    zv_time = [r for r in rows if r["run"] == "zv"][0]["move_time"]
    assert opt and 4.5 <= opt[0]["move_time"] <= zv_time + 1e-6


def test_cli_json_csv_plots_and_bad_input(bags, tmp_path):
    exe = [sys.executable, "-c", "import sys; from crane_bringup.compare import main; sys.exit(main())"]
    out = subprocess.run(exe + [str(bags["zv"][0]), str(bags["trapezoid"][0]), "--json", "--csv",
                                str(tmp_path / "new" / "m.csv"), "--plot", str(tmp_path / "plots")],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)
    assert {r["run"] for r in rows} >= {"zv", "trapezoid", "rigid-body minimum"}
    assert (tmp_path / "new" / "m.csv").read_text().count("\n") == len(rows) + 1
    for f in ("sway.png", "trolley.png", "command.png", "estimate.png"):
        assert (tmp_path / "plots" / f).stat().st_size > 1000
    bad = subprocess.run(exe + [str(tmp_path / "nope")], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "no bag" in bad.stderr and "Traceback" not in bad.stderr


def _compare(*args) -> subprocess.CompletedProcess:
    """compare's main() in this process (test_cli_json_csv_plots_and_bad_input runs it as a process): exit code
    and both streams, as a subprocess would give them — without ~2 s of CPU in imports per call."""
    from crane_bringup.compare import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as exc:  # argparse's own errors
            rc = exc.code
    return subprocess.CompletedProcess(list(args), rc, out.getvalue(), err.getvalue())


def test_a_bag_without_run_information_compares_with_notes(bags, tmp_path):
    """A hand-recorded bag (no run information): goal = final position, move start and limits inferred from the
    record (the kinematic trapezoid peaks at v_max = 0.5 m/s, a_max = 1 m/s²: rigid body D/v + v/a = 4.5 s),
    each named in a note; --crane / --goal are used where the bag has nothing."""
    bag = tmp_path / "hand"
    _, res, _ = _write_bag(bag, "trapezoid", run_info=False)
    r = _compare(bag, "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    run = next(x for x in rows if x["run"] == "hand")
    ref = next(x for x in rows if x["run"] == "rigid-body minimum")
    assert ref["move_time"] == pytest.approx(4.5, rel=0.02)
    assert abs(run["final_error"]) < 1e-9  # the inferred goal is where the trolley ended
    assert run["max_sway"] == pytest.approx(math.degrees(float(res.max_sway("x"))), rel=0.01)
    for what in ("goal", "move start", "move duration", "v_max", "a_max", "--crane"):
        assert what in r.stderr, r.stderr
    # with --crane and --goal: the crane's limits and the time-optimal row, the given goal
    r = _compare(bag, "--crane", "hoang_lab", "--goal", "2.0", "--json")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    assert any(x["run"].startswith("time-optimal") for x in rows)
    assert "goal" not in r.stderr.replace("--goal", "") and "v_max" not in r.stderr
    assert next(x for x in rows if x["run"] == "hand")["final_error"] == pytest.approx(res.trolley[-1] - 2.0)


def test_moves_of_different_length_are_separate_groups(bags, tmp_path):
    """A 1 m move is not ranked against a 2 m move: two groups, each with its own rigid-body minimum
    (1 m: D/v + v/a = 2 + 0.5 = 2.5 s; 2 m: 4.5 s) and its own best marks."""
    short = tmp_path / "short"
    _write_bag(short, "zv", distance=1.0)
    _, rows = compare([str(bags["zv"][0]), str(short), str(bags["trapezoid"][0])])
    groups = {}
    for r in rows:
        groups.setdefault(r["group"], []).append(r)
    assert len(groups) == 2
    by_ref = {g: next(r["move_time"] for r in rs if r["run"] == "rigid-body minimum") for g, rs in groups.items()}
    assert sorted(by_ref.values()) == pytest.approx([2.5, 4.5])
    two = next(rs for g, rs in groups.items() if by_ref[g] == pytest.approx(4.5))
    assert {r["run"] for r in two if not r.get("reference")} == {"zv", "trapezoid"}
    text = _compare(bags["zv"][0], short).stdout
    assert text.count("rigid-body minimum") == 2 and "0.00 → 1.00 m" in text and "0.00 → 2.00 m" in text


def test_bad_bags_fail_in_one_line_naming_the_bag(bags, tmp_path):
    empty = tmp_path / "empty"
    bagio.BagWriter(empty).close()
    imu_only = tmp_path / "imu_only"
    w = bagio.BagWriter(imu_only)
    w.add_topic("/crane/sway", "crane_msgs/msg/SwayEstimate")
    for m in bagio.iter_messages(bags["zv"][0], ["/crane/sway"]):
        w.write(m.topic, m.data, m.log_time_ns)
    w.close()
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 40)
    folder = tmp_path / "folder"
    folder.mkdir()
    cases = [(empty, "holds no messages"), (imu_only, "needs /crane/state_truth"), (junk, "not a readable MCAP"),
             (tmp_path / "nope", "no bag at"), (folder, "no .mcap file")]
    for bag, text in cases:
        r = _compare(bags["zv"][0], bag)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert text in lines[0] and str(bag) in lines[0] and "Traceback" not in r.stderr
    r = _compare(bags["zv"][0], "--crane", "no_such_crane")
    assert r.returncode == 0  # the bag names its crane: the flag is noted, not used
    assert "--crane no_such_crane ignored" in r.stderr


def test_truncated_bag_compares_what_was_flushed(bags, tmp_path):
    chunked = tmp_path / "chunked"  # as the recorder writes: a chunk at least every flush
    bagio.copy_bag(bags["zv"][0], chunked, compression="none", chunk_size=64 << 10)
    data = bagio.mcap_file(chunked).read_bytes()
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "cut_0.mcap").write_bytes(data[: len(data) * 2 // 3])
    r = _compare(cut, "--crane", "hoang_lab", "--goal", "2.0", "--json")
    assert r.returncode == 0, r.stderr
    assert "no summary" in r.stderr
    row = next(x for x in json.loads(r.stdout) if x["run"] == "cut")
    assert row["complete"] is False


REFERENCE = Path(__file__).resolve().parents[2] / "bags" / "reference"


@pytest.mark.skipif(not (REFERENCE / "zvd").is_dir(), reason="bags/reference not in this checkout")
def test_reference_bags_from_the_real_nodes():
    """bags/reference (recorded through sim_node, planner_node, estimator_node, controller_node): ZVD leaves
    under a tenth of the unshaped trapezoid's residual sway on the same 1 m move, and every run is one group."""
    r = _compare(*sorted(p for p in REFERENCE.iterdir() if p.is_dir()), "--json")
    assert r.returncode == 0, r.stderr
    rows = {x["run"]: x for x in json.loads(r.stdout)}
    assert len({x["group"] for x in rows.values()}) == 1
    assert rows["zvd"]["residual_sway"] < rows["trapezoid"]["residual_sway"] / 10
    assert rows["zvd"]["command_unit"] == "N"
    assert rows["rigid-body minimum"]["move_time"] == pytest.approx(2.5)  # 1 m at 0.5 m/s, 1 m/s²
