"""Benchmark: the disturbance suite of issue 15 item 3 in the library (crane_sweep.suite): every control law ×
every seed crane at its own cycle × {undisturbed; rope ±20 %; payload ±50 %; 3° initial swing; gust during the
move; gust after the stop; IMU noise + bias + 5 % dropouts; estimator latency 1 and 2 periods}. ZVD plans, the
pendulum EKF as the sway source. Prints a table (residual sway, final position error, settle time to ±10 mm at
the load, peak command) and writes JSON (strict, NaN -> null).

    ./crane shell -c "python benchmarks/bench_disturbance_suite.py [--cranes hoang_lab,ornl_overhead]
        [--laws feedforward,partial_state] [--cases undisturbed,gust_move] [--serial | --workers 2]
        [--json suite.json]"

Short run: --cranes hoang_lab --cases undisturbed,gust_move (a few seconds per point). Never fails on timing.
"""
import argparse
import math
import sys
import time

from crane_sweep import engine, jsonout, suite


def _csv(text):
    return [t for t in (text or "").split(",") if t] or None


def _fmt(v, scale=1.0, digits=3):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v * scale:.{digits}f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cranes", help=f"comma list (default all: {','.join(suite.CRANES)})")
    ap.add_argument("--laws", help="comma list (default: every law of crane_controller.controller.LAWS)")
    ap.add_argument("--cases", help=f"comma list (default all: {','.join(suite.CASES)})")
    ap.add_argument("--method", default="zvd")
    ap.add_argument("--estimator", default="pendulum", help="truth | pendulum | quaternion")
    ap.add_argument("--rope-id", action="store_true",
                    help="identify the rope from the hook IMU (cranes without a hook block or hoist joint)")
    ap.add_argument("--serial", action="store_true", help="run in this process (default: LocalCluster)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: cores)")
    ap.add_argument("--scheduler", default=None, help="tcp://HOST:PORT of an existing dask scheduler")
    ap.add_argument("--json", default="disturbance_suite.json", help="output JSON path")
    args = ap.parse_args()
    try:
        cases, notes = suite.build(_csv(args.cranes), _csv(args.laws), _csv(args.cases), args.method, args.estimator,
                                   rope_id=args.rope_id)
    except ValueError as exc:
        print(f"bench_disturbance_suite: {exc}", file=sys.stderr)
        return 2
    for n in notes:
        print(f"note: {n}")
    t0 = time.perf_counter()
    rows = engine.collect([c.spec for c in cases], serial=args.serial, scheduler=args.scheduler,
                          workers=args.workers, batch_size=1, progress=sys.stderr.isatty())
    wall = time.perf_counter() - t0
    by_id = {r["point_id"]: r for r in rows}
    out = []
    head = (f"{'crane':<24}{'law':<16}{'case':<13}{'residual °':>11}{'load res °':>11}{'final err mm':>13}"
            f"{'settle s':>9}{'peak cmd':>11}  error")
    print(head)
    print("-" * len(head))
    for c in cases:
        r = by_id[c.spec.point_id]
        out.append({"crane": c.spec.crane, "law": c.spec.law, "case": c.case, "control_period": c.spec.control_period,
                    **{k: r[k] for k in ("residual_sway_deg", "residual_sway_load_deg", "max_sway_deg",
                                         "final_position_error_m", "settle_time_s", "move_time_s",
                                         "plan_duration_s", "peak_command", "command_unit", "effort", "error",
                                         "seed", "point_id")}})
        print(f"{c.spec.crane:<24}{c.spec.law:<16}{c.case:<13}{_fmt(r['residual_sway_deg'], digits=4):>11}"
              f"{_fmt(r['residual_sway_load_deg'], digits=4):>11}{_fmt(r['final_position_error_m'], 1e3, 1):>13}"
              f"{_fmt(r['settle_time_s'], digits=2):>9}{_fmt(r['peak_command'], digits=3):>8} {r['command_unit']:<3}"
              f"  {r['error'][:60]}")
    print(f"\n{len(out)} points in {wall:.1f} s wall (settle: load within ±10 mm of the goal, s after the plan "
          f"ends, – = not within the run)")
    doc = {"benchmark": "disturbance_suite", "method": args.method, "estimator": args.estimator,
           "gust_force_per_payload_weight": suite.GUST_STATIC_ANGLE, "notes": notes, "wall_s": wall, "rows": out}
    with open(args.json, "w") as f:
        f.write(jsonout.dumps(doc, indent=1))
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
