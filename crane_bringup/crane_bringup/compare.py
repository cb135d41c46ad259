"""``compare`` — the metrics of recorded runs side by side.

    ./crane run crane_bringup compare bags/demo/*/ [--json] [--markdown] [--csv FILE] [--plot DIR]

For each bag: move time and its ratio to the rigid-body minimum, max and residual sway, estimator error against
the recorded truth, peak command and control effort (definitions: :mod:`crane_bringup.run_metrics`). Reference
rows: the rigid-body minimum and the time-optimal plan ([hoang2014]-style limits: same distance, v_max, a_max,
design rope length) of the first run's move. Exit 2 with the reason for a missing or unreadable bag.
"""
from __future__ import annotations

import argparse
import math
import sys

from crane_description.cliutil import ensure_dir, ensure_parent, fail, guard_pipe

from .report import csv_text, json_text, text_table
from .run_metrics import metrics, move_spec
from .runs import Run, load_run

PROG = "compare"


def run_row(run: Run) -> dict:
    row = {"run": run.name, "bag": str(run.path), "method": run.info.get("method", (run.reference or {}).get("method")),
           "crane": run.info.get("crane"), "rope_length": run.info.get("rope_length"),
           "design_rope_length": run.info.get("design_rope_length"), "complete": run.complete}
    row.update(metrics(run))
    return row


def reference_rows(run: Run) -> list[dict]:
    """The rigid-body minimum and the time-optimal plan for the move of ``run``."""
    spec = move_spec(run)
    rows = []
    m = metrics(run)
    rows.append({"run": "rigid-body minimum", "reference": True, "move_time": m["rigid_body_time"],
                 "time_ratio": 1.0})
    if run.info.get("crane"):
        try:
            from crane_description import load
            from crane_planner.api import plan_linear
            from crane_planner.request import PlanRequest

            req = PlanRequest.move(spec.goal - spec.start, start=spec.start, method="time_optimal",
                                   v_max=spec.v_max, a_max=spec.a_max,
                                   rope_length=run.info.get("design_rope_length"))
            p = plan_linear(req, load(run.info["crane"]))
            rows.append({"run": "time-optimal (zero residual)", "reference": True, "move_time": p.duration,
                         "time_ratio": p.duration / m["rigid_body_time"],
                         "max_sway": math.degrees(p.predicted_max_sway),
                         "residual_sway": math.degrees(p.predicted_residual_sway)})
        except Exception as exc:  # noqa: BLE001 - a reference row is optional; say why it is missing
            print(f"{PROG}: note: no time-optimal reference row: {exc}", file=sys.stderr)
    return rows


def compare(bags: list[str]) -> tuple[list[Run], list[dict]]:
    runs = []
    for b in bags:
        try:
            runs.append(load_run(b))
        except FileNotFoundError as exc:
            fail(str(exc), PROG)
        except ValueError as exc:
            fail(str(exc), PROG)
    rows = reference_rows(runs[0]) + [run_row(r) for r in runs]
    return runs, rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("bags", nargs="+", help="bag directories (rosbag2 with metadata.yaml + .mcap)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    ap.add_argument("--markdown", action="store_true", help="print a markdown table")
    ap.add_argument("--csv", metavar="FILE", help="also write the rows as CSV")
    ap.add_argument("--plot", metavar="DIR", help="also write PNG plots into DIR")
    args = ap.parse_args(argv)
    runs, rows = compare(args.bags)
    with guard_pipe():
        if args.json:
            print(json_text(rows))
        else:
            print(text_table(rows, markdown=args.markdown))
    if args.csv:
        ensure_parent(args.csv, PROG).write_text(csv_text(rows))
    if args.plot:
        from .plots import plot_runs

        for f in plot_runs(runs, ensure_dir(args.plot, PROG)):
            print(f"{PROG}: wrote {f}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
