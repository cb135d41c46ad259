"""``demo`` (``./crane demo``) — run the ``demo`` scenario through the real nodes, print the comparison, write
the bags, a markdown report with plots and an animated GIF of one run.

    ./crane demo [--scenario demo] [--operator operator_demo] [--out bags/demo] [--jobs 2] [--gif-run zvd]

The demo set compares the planning methods open loop, then closes the loop: the ZVD move with a rope 20 %
longer than planned and with a gust during the move, open loop (feedforward) and with the sway feedback from the
hook IMU, in the same table and plots, and a verdict table from the ground truth in each bag. Then one scripted
operator session (operator_demo.yaml: a full-speed stick step released, unshaped vs ZVD vs ZVD + lqr), with its
per-release table and its own plots (report/operator/).

Output: ``<out>/<run>/`` (one rosbag2 directory per run) and ``<out>/report/`` (report.md, sway.png,
trolley.png, command.png, estimate.png, <run>.gif). Exit 1 if a run fails (run_scenario's verdicts: a refused
or aborted goal, a failed node — named with its log tail —, a feedback run that missed its goal), 2 for bad
arguments.
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from crane_description.cliutil import ensure_dir, fail, guard_pipe, interrupt_exits_130, positive_int

from .scenario import Scenario, scenario_or_exit

PROG = "demo"


@interrupt_exits_130(PROG, "interrupted (Ctrl-C) while writing the report")
def main(argv: list[str] | None = None) -> int:
    """Ctrl-C during the runs: they stop their nodes first (:class:`crane_bringup.run_scenario.RunsInterrupted`);
    during the report the bags written stay."""
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="demo", help="scenario name or file (default demo)")
    ap.add_argument("--out", default="bags/demo", help="folder for the bags and the report")
    ap.add_argument("--jobs", type=positive_int, default=2, help="runs at the same time (default 2: the machine's cores)")
    ap.add_argument("--gif-run", default="", help="run to animate (default: the first shaped run)")
    ap.add_argument("--operator", default="operator_demo",
                    help="operator-session scenario run after the set, its runs named <name>/<run> ('' = none)")
    args = ap.parse_args(argv)
    sc = scenario_or_exit(args.scenario, PROG)
    if args.gif_run and args.gif_run not in {r.name for r in sc.runs}:
        fail(f"--gif-run: no run {args.gif_run!r} in {sc.name}", PROG)
    if args.operator:
        op = scenario_or_exit(args.operator, PROG)
        if not op.runs or not all(r.operator for r in op.runs):
            fail(f"--operator: {op.path} is not an operator session (it has no operator: rows)", PROG)
        sc = replace(sc, runs=sc.runs + [replace(r, name=f"{op.name}/{r.name}") for r in op.runs])
    out = ensure_dir(args.out, PROG)
    t0 = time.monotonic()
    from .run_scenario import RunsInterrupted, report_failures, run_all, summary

    logs = Path(tempfile.mkdtemp(prefix="crane-demo-"))
    print(f"{PROG}: {sc.name}: {len(sc.runs)} runs through sim_node, planner_node, estimator_node, "
          f"controller_node and record, {args.jobs} at a time", file=sys.stderr, flush=True)
    try:
        results = run_all(sc.runs, out, args.jobs, logs)
    except RunsInterrupted as exc:
        print(f"{PROG}: interrupted (Ctrl-C): {len(exc.results)} of {len(sc.runs)} runs had ended; no report "
              f"written; bags in {out}", file=sys.stderr)
        return 130
    t_runs = time.monotonic() - t0
    failed = [r for r in results if not r["ok"]]
    report_failures(failed, PROG)
    verdict = summary(results, len(sc.runs))
    print(f"{PROG}: {verdict}", file=sys.stderr)
    done = [r for r in results if "reached" in (r.get("truth") or {})]  # a bag with the truth: in the table
    if not done:
        return 1
    from .compare import compare
    from .plots import animate_run, plot_runs
    from .report import text_table

    from .operator_metrics import is_operator_run

    runs, rows = compare([r["bag"] for r in done])
    with guard_pipe():
        print(text_table(rows))
    report = ensure_dir(out / "report", PROG)
    moves = [r for r in runs if not is_operator_run(r.info)] or runs
    sessions = [r for r in runs if is_operator_run(r.info)]
    plots = plot_runs(moves, report)
    if sessions and len(sessions) < len(runs):
        plots += plot_runs(sessions, ensure_dir(report / "operator", PROG))
    gif_name = args.gif_run or next((r.name for r in moves if r.info.get("method") not in ("trapezoid",)
                                     and r.info.get("rope_factor", 1.0) == 1.0), moves[0].name)
    gif_run = next(r for r in runs if r.name == gif_name)
    gif = animate_run(gif_run, report / f"{gif_name}.gif")
    wall = time.monotonic() - t0
    verdicts = verdict_table(sc, results)
    with guard_pipe():
        print(verdicts)
    md = [f"# {sc.name}: {sc.description}", "",
          f"{len(results)}/{len(sc.runs)} runs through the real nodes in {t_runs:.0f} s "
          f"({args.jobs} at a time); report written in {wall:.0f} s in total. {verdict}.", "",
          text_table(rows, markdown=True), "",
          "Verdicts, from the ground truth in each bag (final trolley position against the goal; feedback runs "
          "must reach it, open-loop misses are reported; an operator session: every release within its bounds, "
          "operator_metrics):", "", verdict_table(sc, results, markdown=True), "",
          "Metric definitions: docs/architecture.md \"Metrics\" (crane_bringup.run_metrics).", ""]
    md += [f"![{p.parent.name + '/' if p.parent != report else ''}{p.stem}]({p.relative_to(report)})"
           for p in plots] + ["", f"![{gif_name}]({gif.name})", ""]
    (report / "report.md").write_text("\n".join(md))
    print(f"{PROG}: bags in {out}, report {report / 'report.md'}, animation {gif}; {wall:.0f} s wall",
          file=sys.stderr)
    return 1 if failed else 0


def _disturbance_text(d: dict, rope_factor: float) -> str:
    parts = []
    if rope_factor != 1.0:
        parts.append(f"rope {rope_factor - 1:+.0%}")
    gusts = d.get("wind_gusts") or []
    flat = [float(v) for g in gusts for v in (g if isinstance(g, (list, tuple)) else [g])]
    for i in range(0, len(flat) - 4, 5):
        t0, dur, fx = flat[i:i + 3]
        parts.append(f"gust {fx:g} N for {dur:g} s at t = {t0:g} s")
    if any(d.get("wind_force") or []):
        parts.append(f"wind {d['wind_force']} N")
    if d.get("payload_mass_change"):
        parts.append(f"payload -> {d['payload_mass_change']['mass']} kg")
    return ", ".join(parts) or "none"


def verdict_table(sc: Scenario, results: list[dict], markdown: bool = False) -> str:
    """Per run: law, disturbance, what it expects, the verdict, and the truth's final error and residual sway (an
    operator session: its releases within their bounds or not, and the worst release's residual)."""
    specs = {s.name: s for s in sc.runs}
    head = ["run", "law", "disturbance", "expect", "verdict", "final error [mm]", "residual [°]"]
    body = []
    session_cells = {"reached": "within bounds", "missed": "outside bounds"}
    for r in results:
        spec, truth = specs[r["name"]], r.get("truth") or {}
        err, res = truth.get("final_error"), truth.get("residual_sway")
        outcome = r.get("outcome", "?")
        cell = (session_cells.get(outcome, outcome) if spec.operator else outcome) + ("" if r.get("ok") else " (FAIL)")
        body.append([r["name"], spec.controller, _disturbance_text(spec.disturbances, spec.rope_factor),
                     r.get("expect", spec.expect), cell,
                     f"{round(err * 1000, 1) + 0.0:+.1f}" if isinstance(err, float) and math.isfinite(err) else "–",
                     f"{res:.4f}" if isinstance(res, float) and math.isfinite(res) else "–"])
    if markdown:
        return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] +
                         ["| " + " | ".join(b) + " |" for b in body])
    widths = [max(len(x[i]) for x in [head, *body]) for i in range(len(head))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(row, widths)) for row in [head, *body])


if __name__ == "__main__":
    sys.exit(main())
