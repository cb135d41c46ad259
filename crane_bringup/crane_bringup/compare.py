"""``compare`` — the metrics of recorded runs side by side, like with like.

    ./crane run crane_bringup compare BAG... [--crane C] [--goal X] [--start X] [--json|--markdown] [--csv FILE]
        [--plot DIR]

For each bag: move time and its ratio to the rigid-body minimum, max and residual sway, estimator error against
the recorded truth, peak command and control effort (definitions: :mod:`crane_bringup.run_metrics`). Any bag with
the ground truth (``/crane/state_truth``) compares: the run information comes from the bag, else from
``--crane/--goal/--start``, else it is inferred and a note says so (:mod:`crane_bringup.run_info`). Runs are
grouped by crane and move (start, goal); each group gets its own reference rows — the rigid-body minimum and the
time-optimal plan ([hoang2014]-style limits: same distance, v_max, a_max, design rope length) — and its own best
marks. Exit 2 with one line naming the bag and what it lacks.

A scripted operator session (``run_scenario`` with ``operator:``) gets a table per script instead: one row per
release — residual sway over the 3 periods after the stop (and as a fraction of the unshaped run's), overtravel
beyond where the unshaped ramp stops, the lag of the shaped speed, the final distance from the release point,
whether the load was at rest within ±10 mm within one period (:mod:`crane_bringup.operator_metrics`).
"""
from __future__ import annotations

from crane_description.sigint import quiet_interrupt

with quiet_interrupt():  # Ctrl-C while the imports load: exit 130 without a traceback
    import argparse
    import math
    import sys

    from crane_description.cliutil import ensure_dir, ensure_parent, fail, guard_pipe, interrupt_exits_130

    from .report import COMMAND_UNITS, csv_text, json_text, text_table
    from .bagio import bag_info
    from .operator_metrics import is_operator_run, run_outcome
    from .run_info import LoadedRun, Overrides, RunInfoError, check_bag, group_key, group_label, load
    from .run_metrics import metrics, move_spec
    from .runs import Run, load_run

PROG = "compare"


def run_row(run: Run) -> dict:
    row = {"run": run.name, "bag": str(run.path), "method": run.info.get("method", (run.reference or {}).get("method")),
           "crane": run.info.get("crane"), "rope_length": run.info.get("rope_length"),
           "design_rope_length": run.info.get("design_rope_length"), "complete": run.complete,
           "command_unit": COMMAND_UNITS.get(run.cmd_mode) if run.cmd is not None else None}
    row.update(metrics(run))
    return row


def reference_rows(run: Run) -> list[dict]:
    """The rigid-body minimum and the time-optimal plan for the move of ``run``."""
    spec = move_spec(run)
    rows = []
    m = metrics(run)
    rows.append({"run": "rigid-body minimum", "reference": True, "move_time": m["rigid_body_time"],
                 "time_ratio": 1.0})
    if run.info.get("crane") and abs(spec.goal - spec.start) > 1e-4:
        try:
            from crane_description import load as load_crane
            from crane_planner.api import plan_linear
            from crane_planner.request import PlanRequest

            req = PlanRequest.move(spec.goal - spec.start, start=spec.start, method="time_optimal",
                                   v_max=spec.v_max, a_max=spec.a_max,
                                   rope_length=run.info.get("design_rope_length"))
            p = plan_linear(req, load_crane(run.info["crane"]))
            rows.append({"run": "time-optimal (zero residual)", "reference": True, "move_time": p.duration,
                         "time_ratio": p.duration / m["rigid_body_time"],
                         "max_sway": math.degrees(p.predicted_max_sway),
                         "residual_sway": math.degrees(p.predicted_residual_sway)})
        except Exception as exc:  # noqa: BLE001 - a reference row is optional; say why it is missing
            print(f"{PROG}: note: no time-optimal reference row: {exc}", file=sys.stderr)
    return rows


def _load(bag: str, overrides: Overrides | None) -> LoadedRun:
    """A move run through run_info.load (its gaps filled, with notes); an operator session as recorded (it has
    no goal to infer)."""
    check_bag(bag)
    if is_operator_run(bag_info(bag).run_info):
        try:
            return LoadedRun(load_run(bag))
        except (ValueError, KeyError, AttributeError, TypeError) as exc:
            raise RunInfoError(f"{bag}: unreadable run ({type(exc).__name__}: {exc})") from None
    return load(bag, overrides)


def compare(bags: list[str], overrides: Overrides | None = None,
            notes: list[str] | None = None) -> tuple[list[Run], list[dict]]:
    """Load every bag (RunInfoError naming the first bad one), group the runs by move and return the rows:
    per group its reference rows then its runs, each row with its ``group`` label. Operator sessions give one
    row per release instead (``kind: release``, :func:`release_rows`), grouped by crane and script."""
    runs: list[Run] = []
    for b in bags:
        loaded = _load(b, overrides)
        runs.append(loaded.run)
        if notes is not None:
            notes += [f"{b}: {n}" for n in loaded.notes]
    groups: dict[tuple, list[Run]] = {}
    sessions: dict[str, list[Run]] = {}
    for r in runs:
        if is_operator_run(r.info):
            sessions.setdefault(session_key(r), []).append(r)
        else:
            groups.setdefault(group_key(r), []).append(r)
    rows = []
    for key, members in groups.items():
        label = group_label(key)
        for row in reference_rows(members[0]) + [run_row(r) for r in members]:
            row["group"] = label
            rows.append(row)
    for label, members in sessions.items():
        rows += release_rows(members, label)
    return runs, rows


def session_key(run: Run) -> str:
    """Operator runs compare when they are the same script on the same crane."""
    rows = run.info["operator"]
    return f"{run.info.get('crane', '?')}: operator script of {len(rows)} rows, {rows[0]['t']:g}–{rows[-1]['t']:g} s"


def unshaped(run: Run) -> bool:
    """The session's baseline: no shaper, or anti-sway switched off."""
    manual = run.info.get("manual") or {}
    return manual.get("manual_shaper") == "none" or manual.get("antisway") is False


def release_rows(members: list[Run], label: str) -> list[dict]:
    """One row per release and run (:class:`crane_bringup.operator_metrics.Release` fields, SI units), its
    verdict against the run's bounds, and ``vs_unshaped``: the residual sway as a fraction of the unshaped
    run's at the same release (when the group has one)."""
    results = {r.name: run_outcome(r) for r in members}
    base = next((r for r in members if unshaped(r)), None)
    base_res = {(d["axis"], d["index"]): d["residual_sway"] for d in results[base.name]["releases"]} if base else {}
    rows = []
    for r in members:
        manual = r.info.get("manual") or {}
        for d in results[r.name]["releases"]:
            row = {"kind": "release", "group": label, "run": r.name, "bag": str(r.path),
                   "crane": r.info.get("crane"), "controller": r.info.get("controller"), **manual, **d}
            ref = base_res.get((d["axis"], d["index"]))
            row["vs_unshaped"] = d["residual_sway"] / ref if ref and r is not base else math.nan
            row["verdict"] = "; ".join(d["failed"]) or "pass"
            rows.append(row)
    return rows


@interrupt_exits_130(PROG)
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("bags", nargs="+", help="bag directories (rosbag2 with metadata.yaml + .mcap) or .mcap files")
    ap.add_argument("--crane", help="crane of bags without run information (e.g. hoang_lab)")
    ap.add_argument("--goal", type=float, help="[m] trolley goal of bags without run information")
    ap.add_argument("--start", type=float, help="[m] trolley start of bags without run information")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    ap.add_argument("--markdown", action="store_true", help="print a markdown table")
    ap.add_argument("--csv", metavar="FILE", help="also write the rows as CSV")
    ap.add_argument("--plot", metavar="DIR", help="also write PNG plots into DIR")
    args = ap.parse_args(argv)
    for name in ("goal", "start"):
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            fail(f"--{name}: must be a finite number of metres, got {v}", PROG)
    notes: list[str] = []
    try:
        runs, rows = compare(args.bags, Overrides(args.crane, args.goal, args.start), notes)
    except RunInfoError as exc:
        fail(str(exc), PROG)
    for n in notes:
        print(f"{PROG}: note: {n}", file=sys.stderr)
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
