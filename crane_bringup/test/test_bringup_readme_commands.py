"""Every fenced ``./crane`` line of every README either runs here, as a new user would type it, or stands in
:data:`SKIP` with the reason — so the READMEs cannot drift from the tools again.

- The top README's quick start runs as written: the four nodes by hand (real_time_factor 1.0, the by-hand
  default), one ``execute_move`` whose result is checked against the sim's truth, then the status echo, the stop
  and the acknowledge calls.
- A line whose comment says ``exit N`` must exit N; other one-shot lines must exit 0.
"""
from __future__ import annotations

import json
import re
import shlex
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"```(?:bash|sh|console)?\n(.*?)```", re.S)

#: fenced lines that do not run here, and why (matched on the command up to its comment)
SKIP = {
    "./crane test": "the suite itself",
    "./crane demo": "5 minutes of scenario runs; its runs are the demo scenario's, one of which runs in "
                    "test_bringup_scenarios_all",
    "./crane run crane_sim sim_node --ros-args -p imu_rate:=10": "starts the node (runs until Ctrl-C); an integer for "
                                                               "a float is tested in test_description_params",
    "./crane run crane_sim sim_node --ros-args --params-file my.yaml": "needs the user's own file; --params-file "
                                                                       "checking is tested in test_description_params",
    "./crane run crane_sim reproduce [--json]": "placeholder syntax; every package's reproduce runs in "
                                                "test_bringup_reproduce_all",
    "./crane run crane_planner reproduce [--json]": "as above",
    "./crane run crane_papers reproduce_estimator [--json]": "as above",
    "./crane run crane_papers reproduce_controller [--json]": "as above",
    "./crane run crane_bringup run_scenario bags/reference/scenario.yaml --out /tmp/ref --jobs 1":
        "minutes through the nodes; the bags it makes are committed under bags/reference",
    "./crane run crane_sim sim_node --ros-args -p crane:=container_gantry_45t -p mode:=realtime":
        "runs until Ctrl-C; realtime sim_node is tested in test_sim_node_realtime",
    "./crane run crane_controller teleop_keyboard": "interactive (a terminal, until q); typed keys through a "
                                                    "pseudo-terminal are tested in test_controller_teleop_dds",
    "./crane run crane_bringup topic_pub /crane/cmd crane_msgs/msg/AxisCommand '{mode: 0, trolley: 0.5}' --rate 10":
        "publishes until Ctrl-C; topic_pub is tested in test_bringup_topic_tools",
    "./crane run crane_bringup service_call /crane/sim_node/set_parameters rcl_interfaces/srv/SetParameters "
    "\"{parameters: [{name: end_time_s, value: {type: 3, double_value: 30.0}}]}\"":
        "needs a running sim_node; end_time_s through set_parameters is tested in crane_sim's test_sim_node, "
        "service_call in test_bringup_tools_graph",
    "./crane run crane_bringup param_get /crane/sim_node end_time_s":
        "needs a running sim_node; param_get is tested in test_bringup_tools_graph",
}
#: stacks shown in READMEs that other tests run: README -> why
STACK_COVERED = {
    "crane_controller/README.md": "the same four nodes + execute_move as the top README's quick start (run here)",
    "crane_drive/README.md": "vfd_sim + drive_bridge + estimator + planner + controller: "
                             "crane_drive_sim/test/test_drive_sim_closed_loop_dds.py runs that stack",
}
QUICK_START = "Quick start"


def fenced_lines(path: Path) -> list[str]:
    out = []
    for block in FENCE.findall(path.read_text()):
        out += [ln.strip() for ln in block.split("\n") if ln.strip().startswith("./crane")]
    return out


def _command(line: str) -> str:
    return line.split("  #")[0].split(" #")[0].strip()


def readmes() -> list[Path]:
    return [ROOT / "README.md"] + sorted(ROOT.glob("*/README.md")) + [ROOT / "docs" / "performance.md"]


def _quick_start_lines() -> list[str]:
    text = (ROOT / "README.md").read_text()
    part = text[text.index(f"## {QUICK_START}"):]
    part = part[:part.index("\n## ", 4)]
    return [ln.strip() for b in FENCE.findall(part) for ln in b.split("\n") if ln.strip().startswith("./crane")]


def _one_shot() -> list[tuple[str, str]]:
    quick = {_command(x) for x in _quick_start_lines()}
    out = []
    for path in readmes():
        if path.relative_to(ROOT).as_posix() in STACK_COVERED:
            continue
        for line in fenced_lines(path):
            cmd = _command(line)
            if cmd in SKIP or cmd in quick:
                continue
            out.append((path.relative_to(ROOT).as_posix(), line))
    return out


def test_every_fenced_line_is_run_or_skipped_with_a_reason():
    known = set(SKIP) | {_command(x) for x in _quick_start_lines()} | {_command(x) for _, x in _one_shot()}
    for path in readmes():
        if path.relative_to(ROOT).as_posix() in STACK_COVERED:
            continue
        for line in fenced_lines(path):
            assert _command(line) in known, f"{path}: {line}"
    assert all(SKIP.values()) and all(STACK_COVERED.values())
    used = {_command(x) for p in readmes() for x in fenced_lines(p)}
    assert set(SKIP) <= used, f"SKIP names lines no README has any more: {sorted(set(SKIP) - used)}"


@pytest.mark.parametrize("where, line", _one_shot(), ids=lambda v: v if isinstance(v, str) and len(v) < 40 else None)
def test_one_shot_line_runs_as_documented(harness, where, line):
    m = re.search(r"#\s*exit (\d+)", line)
    want = int(m.group(1)) if m else 0
    argv = shlex.split(_command(line))
    if argv[:2] == ["./crane", "run"] and not m and "--help" not in argv:
        pytest.fail(f"{where}: '{line}' is neither a one-shot (--help or '# exit N') nor in SKIP")
    proc = subprocess.run([str(ROOT / "crane")] + argv[1:], cwd=ROOT, env=harness.env(), capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)
    out = proc.stdout + proc.stderr
    assert proc.returncode == want, f"{where}: '{line}' exited {proc.returncode}, want {want}:\n{out[-2000:]}"
    assert "Traceback" not in out


@pytest.mark.dds
@pytest.mark.timeout(300)
def test_the_quick_start_runs_as_written(harness, ros):
    """The four nodes as the README shows them, then its commands in order; the move is judged by the truth."""
    from crane_msgs.msg import CraneState

    lines = [_command(x) for x in _quick_start_lines()]
    nodes = [x for x in lines if "_node" in x.split()[3]]
    assert len(nodes) == 4, lines
    truth = ros.collect(CraneState, "/crane/state_truth", 1000)
    for line in nodes:
        argv = shlex.split(line)
        harness.start(argv[2], argv[3], *argv[4:])
    ros.spin_until(lambda: truth, 60, "the sim's first state")

    def run(line: str, timeout_s: float) -> subprocess.CompletedProcess:
        return subprocess.run([str(ROOT / "crane")] + shlex.split(line)[1:], cwd=ROOT, env=harness.env(),
                              capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL)

    rest = lines[4:]
    move = next(x for x in rest if "execute_move" in x)
    goal = float(shlex.split(move)[shlex.split(move).index("--goal") + 1])
    # the controller refuses a goal until it has states and a converged estimate (the README says so): retry
    for _ in range(20):
        proc = run(move, 120)
        results = [json.loads(x) for x in proc.stdout.splitlines() if x.startswith("{")]
        final = results[-1] if results else {}
        if not re.search(r"rejected: no [^\"]* yet", json.dumps(final)):
            break
        ros.spin_for(1.0)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    # the probe catches up with the states queued while execute_move ran (hundreds at 50 steps/s; slow under
    # load), then the truth must show the trolley at the goal, at rest, and staying there for 1 s of sim time
    def stamp(m) -> float:
        return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9

    ros.spin_until(lambda: abs(truth[-1].trolley - goal) < 0.005 and abs(truth[-1].trolley_velocity) < 0.01, 60,
                   f"the truth's trolley at rest at the goal {goal} m (last: {truth[-1].trolley:.4f} m)")
    at_goal = len(truth) - 1
    ros.spin_until(lambda: stamp(truth[-1]) >= stamp(truth[at_goal]) + 1.0, 30, "1 s of sim time at the goal")
    worst = max(abs(m.trolley - goal) for m in truth[at_goal:])
    assert worst < 0.005, f"the trolley left the goal {goal} m by {worst * 1000:.1f} mm"
    for line in rest:
        if line == move:
            continue
        proc = run(line, 60)
        out = proc.stdout + proc.stderr
        assert "Traceback" not in out, out
        if "acknowledge" in line:  # nothing to acknowledge: refused with the reason (success false)
            assert "not in fault" in out, out
        else:
            assert proc.returncode == 0, f"'{line}' exited {proc.returncode}:\n{out[-2000:]}"
