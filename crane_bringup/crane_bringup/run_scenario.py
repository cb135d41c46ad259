"""``run_scenario`` — run every run of a scenario file through the real nodes and write one bag per run.

    ./crane run crane_bringup run_scenario demo [--out bags/demo] [--jobs 2] [--json] [--only zv,trapezoid]

Each run starts sim_node, planner_node, estimator_node and controller_node as their own processes on its own
ROS_DOMAIN_ID, waits until each is ready, plans the move with ``plan_move``, starts ``record``, executes the
plan with ``execute_move``, and stops the processes by PID (the recorder with SIGINT, so the bag is finalized).
``--jobs N`` runs N runs at the same time (each on its own domain). A progress bar on a terminal, plain lines
otherwise.

Verdicts (:func:`judge`): a refused or aborted goal, or a failed node, fails the run. A run that completes is
judged by the ground truth in its bag (the trolley's final position against the goal, within the move's
``position_tolerance``): *reached* or *missed*. A miss fails the run when it expects to reach (``expect:
reach``, the default for feedback laws) and is reported as a metric otherwise (``expect: report``, the default
for the open-loop ``feedforward`` baseline). Exit 0 when every run passes; 1 when one fails (a failed node is
named with its log tail; the bags written so far stay readable); 2 for a bad scenario file or arguments; 130
after Ctrl-C (the run in progress stops its nodes and closes its partial bag; no further run starts).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import signal
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import active_children, get_context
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


#: outcome -> does it fail the run whatever it expects
OUTCOMES = {"reached": False, "missed": None, "no_truth": None, "refused": True, "aborted": True, "failed": True}


def judge(r: dict) -> dict:
    """The verdict on one runner result (pure; returns ``r`` with ``outcome``, ``ok`` and ``verdict`` set).

    outcome: ``failed`` (a node failed or the run machinery broke), ``refused`` (the planner or the controller
    refused the goal), ``aborted`` (the move stopped early), else from the truth: ``reached``/``missed``, or
    ``no_truth`` (the bag has no ground truth: the run cannot be judged). ``ok``: refused, aborted and failed
    runs fail; a miss or a run without truth fails where ``expect`` is ``reach``."""
    r = dict(r)
    truth = r.get("truth") or {}
    status = (r.get("action") or {}).get("status")
    expect = r.get("expect", "report")
    if not r.get("ok", False) or r.get("failed_node"):
        outcome = "failed"
    elif status in ("refused", "aborted"):
        outcome = status
    elif status != "completed":
        outcome = "failed"  # no result from the controller (should not happen without a NodeFailure)
    elif "reached" not in truth:
        outcome = "no_truth"
    else:
        outcome = "reached" if truth["reached"] else "missed"
    fails = OUTCOMES[outcome]
    if fails is None:
        fails = expect == "reach"
    r["outcome"], r["ok"] = outcome, not fails
    r["verdict"] = describe(r)
    return r


def _mm(v) -> str:
    if not (isinstance(v, (int, float)) and math.isfinite(v)):
        return "unknown"
    return f"{round(v * 1000, 1) + 0.0:+.1f} mm"  # + 0.0: no "-0.0"


def describe(r: dict) -> str:
    """The per-run line: what happened, and the truth's final error (never a default)."""
    truth = r.get("truth") or {}
    outcome = r.get("outcome", "")
    name = r["name"]
    wall = f"{r.get('wall_s', 0.0):.1f} s wall"
    if outcome in ("failed", "refused", "aborted"):
        where = f" (node {r['failed_node']})" if r.get("failed_node") else ""
        msg = r.get("message") or (r.get("action") or {}).get("message", "")
        line = f"{name}: {outcome.upper()}{where}: {msg}"
        if "final_error" in truth:
            line += f"; truth: trolley {_mm(truth['final_error'])} from the goal at the end"
        return line
    if outcome == "no_truth":
        return (f"{name}: completed, but the bag has no ground truth ({truth.get('error', 'no state_truth')}): "
                f"final error unknown{'; FAILED (expect: reach)' if not r.get('ok') else ''}; {wall}")
    if truth.get("operator"):  # a scripted operator session: judged per release (crane_bringup.operator_metrics)
        n = len(truth.get("releases", []))
        res = truth.get("residual_sway")
        sway = f", worst residual sway {res:.4f}°" if isinstance(res, float) and math.isfinite(res) else ""
        if outcome == "reached":
            return f"{name}: {n} releases, each within its bounds (truth){sway}; {wall}"
        verdict = "FAILED (expect: reach)" if not r.get("ok") else "reported (expect: report)"
        return f"{name}: outside its bounds: {'; '.join(truth.get('failed', []))}{sway}; {verdict}; {wall}"
    err = f"final error {_mm(truth.get('final_error'))}"
    if "final_error_bridge" in truth:
        err += f" (bridge {_mm(truth['final_error_bridge'])})"
    res = truth.get("residual_sway")
    sway = f", residual sway {res:.4f}°" if isinstance(res, float) and math.isfinite(res) else ""
    tol = f"{truth.get('tolerance', 0.0) * 1000:.0f} mm"
    if outcome == "reached":
        return f"{name}: reached the goal: {err} (truth, tolerance {tol}){sway}; {wall}"
    verdict = "FAILED (expect: reach)" if not r.get("ok") else "reported (expect: report)"
    return f"{name}: MISSED the goal: {err} (truth, tolerance {tol}){sway}; {verdict}; {wall}"


def summary(results: list[dict], total: int) -> str:
    """``k/N runs reached the goal; j of N missed the goal (...); ...`` — never "succeeded" for a miss."""
    count = {o: sum(1 for r in results if r.get("outcome") == o) for o in OUTCOMES}
    parts = [f"{count['reached']}/{total} runs reached the goal"]
    if count["missed"]:
        failing = sum(1 for r in results if r.get("outcome") == "missed" and not r.get("ok"))
        parts.append(f"{count['missed']} of {total} missed the goal"
                     + (f" ({failing} expected to reach it)" if failing else " (open loop, reported)"))
    for o in ("no_truth", "refused", "aborted", "failed"):
        if count[o]:
            parts.append(f"{count[o]} {o.replace('_', ' ')}" if o != "no_truth" else f"{count[o]} without truth")
    if total > len(results):
        parts.append(f"{total - len(results)} not started")
    bad = sum(1 for r in results if not r.get("ok")) + total - len(results)
    return "; ".join(parts) + (f" — {bad} of {total} runs FAILED" if bad else " — every run passes")


def strict_json(value):
    """``value`` with NaN/inf replaced by None (strict JSON, what jq accepts)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    return value


def _describe(r: dict) -> str:
    return r.get("verdict") or describe(r)


class RunsInterrupted(Exception):
    """Ctrl-C (SIGINT) during :func:`run_all`: the run in progress was stopped (its nodes stopped, its bag closed
    by the recorder); ``results`` are the runs that had ended before."""

    def __init__(self, results: list[dict]) -> None:
        super().__init__(f"interrupted after {len(results)} runs")
        self.results = results


def run_all(runs: list[RunSpec], out: Path, jobs: int, log_root: Path, progress: bool = True,
            fault: tuple[float, str] | None = None, domains: list[int] | None = None) -> list[dict]:
    """Run ``runs`` (``jobs`` at a time, on ``domains`` or :func:`domain_base` + 0..jobs-1); returns the judged
    results (:func:`judge`) in the order of ``runs``. A failed node stops the campaign (runs not started are
    missing from the list); refused, aborted and missed runs do not. Ctrl-C raises :class:`RunsInterrupted` once
    the runs in progress have stopped their nodes."""
    from .runner import RunInterrupted, run_one

    base = domain_base()
    slots_domains = list(domains) if domains else [base + k for k in range(max(jobs, 1))]
    jobs = min(jobs, len(slots_domains))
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
        args.append((spec, str(bag), slots_domains[i % max(jobs, 1)], str(log_root / spec.name), kw))
    if jobs <= 1:
        try:
            for spec, bag, dom, logs, kw in args:
                r = judge(run_one(spec, bag, dom, logs, **kw))  # RunInterrupted after its cleanup
                results.append(r)
                if prog:
                    prog.update(_describe(r))
                if r["outcome"] == "failed":
                    break
        except (KeyboardInterrupt, RunInterrupted):
            raise RunsInterrupted(results) from None
        return results
    # parallel: a slot per domain; a slot's next run starts when its previous one ended
    order = {s.name: i for i, s in enumerate(runs)}

    def in_order() -> list[dict]:
        return sorted(results, key=lambda r: order[r["name"]])
    ctx = get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        pending = list(args)
        slots: dict = {}
        failed = interrupted = False
        while pending or slots:
            while pending and len(slots) < jobs and not (failed or interrupted):
                spec, bag, _, logs, kw = pending.pop(0)
                used = {d for d in slots.values()}
                dom = next(d for d in slots_domains if d not in used)
                slots[pool.submit(run_one, spec, bag, dom, logs, **kw)] = dom
            if failed or interrupted:
                pending.clear()
            if not slots:
                break
            try:
                fut = next(as_completed(list(slots)))
            except (KeyboardInterrupt, RunInterrupted):
                # a terminal's Ctrl-C reaches the workers too; a SIGINT to this process alone does not: pass it on,
                # by PID, and wait for their runs to stop their nodes
                for child in active_children():
                    os.kill(child.pid, signal.SIGINT)
                pool.shutdown(wait=True, cancel_futures=True)
                raise RunsInterrupted(in_order()) from None
            slots.pop(fut)
            try:
                r = judge(fut.result())
            except RunInterrupted:  # the worker's run was interrupted (by the same Ctrl-C, or passed on to it)
                interrupted = True
                continue
            results.append(r)
            if prog:
                prog.update(_describe(r))
            failed = failed or r["outcome"] == "failed"
    if interrupted:
        raise RunsInterrupted(in_order())
    return in_order()


def report_failures(failed: list[dict], prog: str) -> None:
    """On stderr: each failed run's verdict, the failed node's log tail, the bag."""
    for r in failed:
        print(f"{prog}: run {r['verdict']}", file=sys.stderr)
        if r.get("log_tail"):
            who = f"node {r['failed_node']} log tail" if r.get("failed_node") else "log tail"
            print(f"{prog}: {who}:\n{r['log_tail']}", file=sys.stderr)
        print(f"{prog}: bag: {r['bag']}", file=sys.stderr)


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
    try:
        results = run_all(runs, out, args.jobs, logs, fault=fault)
    except RunsInterrupted as exc:
        print(f"{PROG}: interrupted (Ctrl-C): {len(exc.results)} of {len(runs)} runs had ended; the runs in "
              f"progress stopped their nodes and closed their partial bags; bags in {out}, logs in {logs}",
              file=sys.stderr)
        return 130
    wall = time.monotonic() - t0
    failed = [r for r in results if not r["ok"]]
    with guard_pipe():
        if args.json:
            print(json.dumps(strict_json({"scenario": sc.name, "wall_s": wall, "runs": results}), indent=2))
    report_failures(failed, PROG)
    skipped = len(runs) - len(results)
    if skipped:
        print(f"{PROG}: {skipped} runs not started after the failure", file=sys.stderr)
    print(f"{PROG}: {summary(results, len(runs))} ({wall:.1f} s)", file=sys.stderr)
    if not failed and not args.logs:
        shutil.rmtree(logs, ignore_errors=True)
    return 1 if failed or skipped else 0


if __name__ == "__main__":
    sys.exit(main())
