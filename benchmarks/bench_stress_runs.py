"""Benchmark: many feedback scenario runs in a row through the real nodes (sim, planner, estimator, controller,
recorder), each judged on its bag's ground truth — does any stall, fault at start-up or miss its goal while the
machine is loaded (e.g. with `./crane test` running beside it)? Prints one line per run and a summary with the
load average; never fails on timing.

    ./crane shell -c "python benchmarks/bench_stress_runs.py --runs 50 [--scenario demo --run zvd+lqr] [--json F]"

A run "stalls" when the runner gives no result within its timeouts (status not completed, a node failure or a
start-up timeout); "faults at start-up" when the controller refused or aborted the goal before it moved.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import tempfile
import time
from pathlib import Path

from crane_bringup.run_scenario import judge
from crane_bringup.runner import run_one
from crane_bringup.scenario import load_scenario
from crane_testing.harness import domain_for, release_domain


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--scenario", default="demo")
    ap.add_argument("--run", default="zvd+lqr", help="a run of the scenario with sway feedback")
    ap.add_argument("--json", default="", help="write every run's record here")
    args = ap.parse_args()
    runs = load_scenario(args.scenario).runs
    spec = next((r for r in runs if r.name == args.run), None)
    if spec is None:
        raise SystemExit(f"no run {args.run!r} in {args.scenario} (runs: {[r.name for r in runs]})")
    tmp = Path(tempfile.mkdtemp(prefix="bench-stress-"))
    domain = domain_for("bench_stress_runs")
    rows, loads = [], []
    t0 = time.monotonic()
    try:
        for i in range(args.runs):
            load_before = os.getloadavg()[0]
            r = judge(run_one(spec, str(tmp / f"bag{i}"), domain, str(tmp / f"logs{i}")))
            loads.append((load_before + os.getloadavg()[0]) / 2)
            status = (r.get("action") or {}).get("status", "")
            row = {"i": i, "outcome": r["outcome"], "ok": r["ok"], "status": status, "message": r.get("message", ""),
                   "wall_s": r.get("wall_s", 0.0), "loop_wall_s": r.get("loop_wall_s", 0.0),
                   "sim_s": r.get("sim_s", 0.0), "final_error_m": (r.get("truth") or {}).get("final_error"),
                   "residual_deg": math.degrees((r.get("truth") or {}).get("residual_sway", math.nan)), "load": loads[-1]}
            rows.append(row)
            print(f"{i + 1:3d}/{args.runs} {r['verdict']} (load {loads[-1]:.1f})", flush=True)
    finally:
        release_domain(domain)
    ok = sum(r["ok"] for r in rows)
    stalled = [r for r in rows if r["outcome"] == "failed"]
    startup = [r for r in rows if r["outcome"] in ("refused", "aborted")]
    speeds = [r["sim_s"] / r["loop_wall_s"] for r in rows if r["loop_wall_s"] > 0 and r["sim_s"] > 0]
    print(f"\n{spec.name} on {spec.crane}: {ok}/{len(rows)} reached their goal on the truth; {len(stalled)} "
          f"stalled or failed, {len(startup)} refused/aborted at start-up; load average mean "
          f"{statistics.fmean(loads):.1f} (min {min(loads):.1f}, max {max(loads):.1f}); wall "
          f"{time.monotonic() - t0:.0f} s")
    if speeds:
        print(f"loop speed (sim s / loop wall s): median {statistics.median(speeds):.2f}x, min {min(speeds):.2f}x")
    for r in stalled + startup:
        print(f"  run {r['i'] + 1}: {r['outcome']} {r['status']}: {r['message'][:200]}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
