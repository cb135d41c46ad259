"""``evaluate`` — run a sway scenario (a move on every travel axis, then free swing; the crane's IMU class with
noise and bias) through crane_sim's simulator and print, per method, angle and rate RMSE and max error
against the truth after the convergence time.

    ./crane run crane_estimator evaluate --crane industrial_overhead_5t [--method pendulum] [--json]

``--json`` prints a list of objects with method, angle_rmse, rate_rmse, angle_max_error, rate_max_error,
convergence_time, samples, load_angle_rmse (rad, rad/s, s).
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from crane_description import load
from crane_description.cliutil import fail, guard_pipe

from .core import METHODS, config_for_crane
from .scenario import default_scenario, errors, record, run_estimator

PROG = "evaluate"


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("--crane", default="hoang_lab", help="crane description name (default hoang_lab)")
    ap.add_argument("--method", default="all", help=f"{' | '.join(METHODS)} | all (default)")
    ap.add_argument("--duration", type=float, default=20.0, help="scenario length in s (default 20)")
    ap.add_argument("--after", type=float, default=2.0, help="convergence time: errors count from here (s)")
    ap.add_argument("--seed", type=int, default=0, help="noise seed")
    ap.add_argument("--adaptive", action="store_true", help="pendulum: estimate the natural frequency online")
    ap.add_argument("--json", action="store_true", help="print JSON")
    a = ap.parse_args(argv)
    if a.method != "all" and a.method not in METHODS:
        fail(f"--method: must be one of {', '.join(METHODS)} or all; got {a.method!r}", PROG)
    if not (math.isfinite(a.duration) and a.duration > 0):
        fail(f"--duration: must be > 0 s; got {a.duration}", PROG)
    if not (math.isfinite(a.after) and 0 <= a.after < a.duration):
        fail(f"--after: must be in [0, duration); got {a.after}", PROG)
    return a


def main(argv: list[str] | None = None) -> int:
    a = parse(sys.argv[1:] if argv is None else argv)
    try:
        crane = load(a.crane)
    except ValueError as exc:
        fail(f"--crane: {exc}", PROG)
    sc = default_scenario(crane.name if not crane.variant else a.crane, duration=a.duration, sim={"seed": a.seed})
    rec = record(sc)
    rows = []
    for m in (METHODS if a.method == "all" else (a.method,)):
        est = run_estimator(rec, config_for_crane(rec.crane, method=m, adaptive=a.adaptive))
        rows.append(errors(rec, est, m, after=a.after).as_dict())
    with guard_pipe():
        if a.json:
            print(json.dumps(rows, indent=1))
        else:
            mv = sc.moves[0]
            print(f"crane {a.crane}: {a.duration:g} s (move {mv.start:g}-{mv.end:.2f} s, then free swing), errors "
                  f"after {a.after:g} s")
            print(f"{'method':<11} {'angle RMSE':>11} {'angle max':>10} {'rate RMSE':>10} {'rate max':>9}  "
                  f"{'load RMSE':>9}")
            for r in rows:
                load_txt = f"{math.degrees(r['load_angle_rmse']):.4f}°" if r["load_angle_rmse"] else "-"
                print(f"{r['method']:<11} {math.degrees(r['angle_rmse']):>10.4f}° "
                      f"{math.degrees(r['angle_max_error']):>9.4f}° {math.degrees(r['rate_rmse']):>7.4f}°/s "
                      f"{math.degrees(r['rate_max_error']):>6.3f}°/s {load_txt:>9}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
