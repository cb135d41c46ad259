"""``demo`` (``./crane demo``) — run the ``demo`` scenario through the real nodes, print the comparison, write
the bags, a markdown report with plots and an animated GIF of one run.

    ./crane demo [--scenario demo] [--out bags/demo] [--jobs 2] [--gif-run zvd]

Output: ``<out>/<run>/`` (one rosbag2 directory per run) and ``<out>/report/`` (report.md, sway.png,
trolley.png, command.png, estimate.png, <run>.gif). Exit 1 if a run failed (the failing node and its log tail
are printed), 2 for bad arguments.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from crane_description.cliutil import ensure_dir, fail, guard_pipe, positive_int

from .scenario import scenario_or_exit

PROG = "demo"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="demo", help="scenario name or file (default demo)")
    ap.add_argument("--out", default="bags/demo", help="folder for the bags and the report")
    ap.add_argument("--jobs", type=positive_int, default=2, help="runs at the same time (default 2: the machine's cores)")
    ap.add_argument("--gif-run", default="", help="run to animate (default: the first shaped run)")
    args = ap.parse_args(argv)
    sc = scenario_or_exit(args.scenario, PROG)
    if args.gif_run and args.gif_run not in {r.name for r in sc.runs}:
        fail(f"--gif-run: no run {args.gif_run!r} in {sc.name}", PROG)
    out = ensure_dir(args.out, PROG)
    t0 = time.monotonic()
    from .run_scenario import run_all

    logs = Path(tempfile.mkdtemp(prefix="crane-demo-"))
    print(f"{PROG}: {sc.name}: {len(sc.runs)} runs through sim_node, planner_node, estimator_node, "
          f"controller_node and record, {args.jobs} at a time", file=sys.stderr, flush=True)
    results = run_all(sc.runs, out, args.jobs, logs)
    t_runs = time.monotonic() - t0
    failed = [r for r in results if not r["ok"]]
    for r in failed:
        print(f"{PROG}: run {r['name']} failed: {r['message']}", file=sys.stderr)
        if r.get("failed_node"):
            print(f"{PROG}: node {r['failed_node']} log tail:\n{r['log_tail']}", file=sys.stderr)
    done = [r for r in results if r["ok"]]
    if not done:
        return 1
    from .compare import compare
    from .plots import animate_run, plot_runs
    from .report import text_table

    runs, rows = compare([r["bag"] for r in done])
    with guard_pipe():
        print(text_table(rows))
    report = ensure_dir(out / "report", PROG)
    plots = plot_runs(runs, report)
    gif_name = args.gif_run or next((r.name for r in runs if r.info.get("method") not in ("trapezoid",)
                                     and r.info.get("rope_factor", 1.0) == 1.0), runs[0].name)
    gif_run = next(r for r in runs if r.name == gif_name)
    gif = animate_run(gif_run, report / f"{gif_name}.gif")
    wall = time.monotonic() - t0
    md = [f"# {sc.name}: {sc.description}", "",
          f"{len(done)}/{len(sc.runs)} runs through the real nodes in {t_runs:.0f} s "
          f"({args.jobs} at a time); report written in {wall:.0f} s in total.", "",
          text_table(rows, markdown=True), "",
          "Metric definitions: docs/architecture.md \"Metrics\" (crane_bringup.run_metrics).", ""]
    md += [f"![{p.stem}]({p.name})" for p in plots] + ["", f"![{gif_name}]({gif.name})", ""]
    (report / "report.md").write_text("\n".join(md))
    print(f"{PROG}: bags in {out}, report {report / 'report.md'}, animation {gif}; {wall:.0f} s wall",
          file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
