"""CPU of every process of one ``run_scenario`` run, from /proc (utime + stime of the runner's process tree,
sampled every 0.1 s: a process's last sample before it exits, so a figure can miss its last 0.1 s).

    python benchmarks/bench_bringup_run_cpu.py [SCENARIO.yaml] [--repeat N]

Default scenario: hoang_lab, a 2 m ZVD move with ``partial_state`` feedback at 20 ms, seed 5. Prints one line per
run: each process's CPU seconds, the total, the states in the bag (the loop's steps) and the run's wall time. Runs
on its own ROS_DOMAIN_ID base (``CRANE_DOMAIN_BASE``, default 72), loopback only (``./crane`` exports the range).
Used for docs/performance.md's runner rows: alternate two versions of the code, the machine's speed drifts.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = """name: run_cpu
crane: hoang_lab
control_period: 0.02
seed: 5
moves:
  - {distance: 2.0}
runs:
  - {method: zvd, controller: partial_state}
"""
TICK = os.sysconf("SC_CLK_TCK")


def _tree(root: int) -> dict[int, int]:
    """pid -> utime + stime (ticks) of ``root`` and every descendant."""
    stats = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            st = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue
        fields = st[st.rindex(")") + 2:].split()
        stats[int(d)] = (int(fields[1]), int(fields[11]) + int(fields[12]))
    tree, grew = {root}, True
    while grew:
        grew = False
        for pid, (ppid, _) in stats.items():
            if ppid in tree and pid not in tree:
                tree.add(pid)
                grew = True
    return {pid: stats[pid][1] for pid in tree if pid in stats}


def _name(pid: int) -> str:
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_text().split("\0")
    except OSError:
        return "?"
    exe = next((a for a in argv[1:2] if a), argv[0])
    return "runner" if exe.endswith("crane") or "run_scenario" in " ".join(argv[:4]) else Path(exe).name


def one_run(scenario: Path, out: Path) -> str:
    env = {**os.environ, "CRANE_DOMAIN_BASE": os.environ.get("CRANE_DOMAIN_BASE", "72")}
    t0 = time.monotonic()
    proc = subprocess.Popen([str(ROOT / "crane"), "run", "crane_bringup", "run_scenario", str(scenario), "--out",
                             str(out), "--json"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env,
                            cwd=ROOT, text=True)
    cpu: dict[int, tuple[str, int]] = {}
    while proc.poll() is None:
        for pid, ticks in _tree(proc.pid).items():
            name = cpu[pid][0] if pid in cpu else _name(pid)
            cpu[pid] = (name, max(ticks, cpu.get(pid, ("", 0))[1]))
        time.sleep(0.1)
    stdout = proc.stdout.read() if proc.stdout else ""
    wall = time.monotonic() - t0
    per: dict[str, float] = {}
    for name, ticks in cpu.values():
        per[name] = per.get(name, 0.0) + ticks / TICK
    try:
        run = json.loads(stdout)["runs"][0]
        states, outcome = run["truth"].get("states"), run["outcome"]
    except (ValueError, KeyError, IndexError):
        states, outcome = None, f"no result (exit {proc.returncode})"
    parts = " ".join(f"{k}={v:.2f}" for k, v in sorted(per.items(), key=lambda kv: -kv[1]) if v >= 0.05)
    return f"{parts} | total {sum(per.values()):.2f} s CPU | states {states} | {outcome} | {wall:.1f} s wall"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", nargs="?", help="scenario YAML (default: the 2 m ZVD + partial_state run above)")
    ap.add_argument("--repeat", type=int, default=1, help="runs, one after the other (default 1)")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")
    with tempfile.TemporaryDirectory(prefix="crane-run-cpu-") as tmp:
        scenario = Path(args.scenario) if args.scenario else Path(tmp) / "run_cpu.yaml"
        if not args.scenario:
            scenario.write_text(DEFAULT)
        elif not scenario.is_file():
            print(f"bench_bringup_run_cpu: no scenario file {scenario}", file=sys.stderr)
            return 2
        for k in range(args.repeat):
            print(f"run {k + 1}: {one_run(scenario, Path(tmp) / f'bags{k}')}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
