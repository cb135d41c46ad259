"""``run_scenario`` — run every run of a scenario file through the real nodes and write one bag per run.

    ./crane run crane_bringup run_scenario demo [--out bags/demo] [--jobs 2] [--json] [--only zv,trapezoid]

Each run starts sim_node, planner_node, estimator_node and controller_node as their own processes on its own
ROS_DOMAIN_ID, waits until each is ready, plans the move with ``plan_move``, starts ``record``, executes the
plan with ``execute_move``, and stops the processes by PID (the recorder with SIGINT, so the bag is finalized).
``--jobs N`` runs N runs at the same time (each on its own domain). A progress bar on a terminal, plain lines
otherwise. Exit 0 when every run succeeded; 1 when a run failed (the failing node is named, with its log tail;
the bags written so far stay readable); 2 for a bad scenario file or arguments.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path

from crane_description.cliutil import ensure_dir, fail, guard_pipe, positive_int

from .scenario import RunSpec, scenario_or_exit

PROG = "run_scenario"


def domain_base() -> int:
    """First ROS_DOMAIN_ID of this runner's slots: from CRANE_DOMAIN_BASE, else derived from the PID in
    110..229 (tests use 10..99), so two runners rarely meet."""
    env = os.environ.get("CRANE_DOMAIN_BASE")
    if env:
        return int(env)
    return 110 + (os.getpid() % 30) * 4


class Progress:
    def __init__(self, total: int, stream=sys.stderr):
        self.total, self.done, self.stream = total, 0, stream
        self.tty = stream.isatty()
        self.t0 = time.monotonic()

    def update(self, line: str) -> None:
        self.done += 1
        if self.tty:
            width = 30
            filled = int(width * self.done / self.total)
            bar = "#" * filled + "-" * (width - filled)
            self.stream.write(f"\r\033[K[{bar}] {self.done}/{self.total} {time.monotonic() - self.t0:5.0f} s  {line}")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"[{self.done}/{self.total}] {line}\n")
        self.stream.flush()


def _describe(r: dict) -> str:
    if r["ok"]:
        a = r.get("action", {})
        err = a.get("final_position_error")
        return (f"{r['name']}: done in {r['wall_s']:.1f} s wall"
                + (f", final position error {err * 1000:.1f} mm" if isinstance(err, float) else ""))
    return f"{r['name']}: FAILED: {r['message']}"


def run_all(runs: list[RunSpec], out: Path, jobs: int, log_root: Path, progress: bool = True,
            fault: tuple[float, str] | None = None) -> list[dict]:
    from .runner import run_one

    base = domain_base()
    prog = Progress(len(runs)) if progress else None
    results: list[dict] = []
    args = []
    for i, spec in enumerate(runs):
        bag = out / spec.name
        if bag.exists():
            shutil.rmtree(bag)
        kw = {}
        if fault:
            kw = {"kill_after_s": fault[0], "kill_node": fault[1]}
        args.append((spec, str(bag), base + (i % max(jobs, 1)), str(log_root / spec.name), kw))
    if jobs <= 1:
        for spec, bag, dom, logs, kw in args:
            r = run_one(spec, bag, dom, logs, **kw)
            results.append(r)
            if prog:
                prog.update(_describe(r))
            if not r["ok"]:
                break
        return results
    # parallel: a slot per domain; a slot's next run starts when its previous one ended
    ctx = get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        pending = list(args)
        slots: dict = {}
        failed = False
        while pending or slots:
            while pending and len(slots) < jobs and not failed:
                spec, bag, _, logs, kw = pending.pop(0)
                used = {d for d in slots.values()}
                dom = next(base + k for k in range(jobs) if base + k not in used)
                slots[pool.submit(run_one, spec, bag, dom, logs, **kw)] = dom
            if failed:
                pending.clear()
            if not slots:
                break
            fut = next(as_completed(list(slots)))
            slots.pop(fut)
            r = fut.result()
            results.append(r)
            if prog:
                prog.update(_describe(r))
            failed = failed or not r["ok"]
    order = {s.name: i for i, s in enumerate(runs)}
    return sorted(results, key=lambda r: order[r["name"]])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", help="scenario file, or a name in crane_bringup/scenarios (demo, full)")
    ap.add_argument("--out", help="folder for the bags (default bags/<scenario>)")
    ap.add_argument("--jobs", type=positive_int, default=1, help="runs at the same time, each on its own ROS_DOMAIN_ID")
    ap.add_argument("--json", action="store_true", help="print the run results as JSON")
    ap.add_argument("--only", help="comma-separated run names to run (default: all)")
    ap.add_argument("--logs", help="folder for the node logs (default: a temporary folder, kept on failure)")
    ap.add_argument("--kill-after", nargs=2, metavar=("SECONDS", "NODE"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    sc = scenario_or_exit(args.scenario, PROG)
    runs = sc.runs
    if args.only:
        want = [w.strip() for w in args.only.split(",") if w.strip()]
        unknown = [w for w in want if w not in {r.name for r in runs}]
        if unknown:
            fail(f"--only: unknown run(s) {', '.join(unknown)}; runs: {', '.join(r.name for r in runs)}", PROG)
        runs = [r for r in runs if r.name in want]
    out = ensure_dir(args.out or Path("bags") / sc.name, PROG)
    logs = ensure_dir(args.logs, PROG) if args.logs else Path(tempfile.mkdtemp(prefix=f"crane-{sc.name}-"))
    fault = None
    if args.kill_after:
        fault = (float(args.kill_after[0]), args.kill_after[1])
    print(f"{PROG}: {sc.name}: {len(runs)} runs, {args.jobs} at a time, bags in {out}, logs in {logs}",
          file=sys.stderr, flush=True)
    t0 = time.monotonic()
    results = run_all(runs, out, args.jobs, logs, fault=fault)
    wall = time.monotonic() - t0
    failed = [r for r in results if not r["ok"]]
    with guard_pipe():
        if args.json:
            print(json.dumps({"scenario": sc.name, "wall_s": wall, "runs": results}, indent=2))
    for r in failed:
        print(f"{PROG}: run {r['name']} failed: {r['message']}", file=sys.stderr)
        if r.get("failed_node"):
            print(f"{PROG}: node {r['failed_node']} log tail:\n{r['log_tail']}", file=sys.stderr)
        print(f"{PROG}: partial bag: {r['bag']}", file=sys.stderr)
    skipped = len(runs) - len(results)
    if skipped:
        print(f"{PROG}: {skipped} runs not started after the failure", file=sys.stderr)
    print(f"{PROG}: {len(results) - len(failed)}/{len(runs)} runs succeeded in {wall:.1f} s", file=sys.stderr)
    if not failed and not args.logs:
        shutil.rmtree(logs, ignore_errors=True)
    return 1 if failed or skipped else 0


if __name__ == "__main__":
    sys.exit(main())
