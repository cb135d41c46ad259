"""Planner benchmark: plan computation time p50/p99 for every method in the METHODS registry, with ruckig (the
jerk-limited time-optimal trajectory generator, PyPI) side by side: computation time, move time and the residual
sway each leaves on the linear pendulum at the design rope length. Prints figures; never fails on timing.

Targets (docs/methods.md, crane_planner inverse dynamics/time-optimal section): closed-form methods <= 1 ms, time_optimal <= 250 ms for a
30 s move. Second part (issue 11): the compute time of multi-mode plans (hook block + load), of the nonlinear
prediction and of the nonlinear refinement (target <= 50 ms for a 30 s move), and the move-time penalty over the
rigid-body minimum in periods T for every method at the design rope and robust over ±25 % rope (the table of
``plan --compare``; goal <= 0.6 T robust at <= 1 % residual).

    ./crane shell -c "python benchmarks/bench_planner.py [--repeats N] [--part 1|2]"
"""
from __future__ import annotations

import argparse
import math
import os
import time

# single-threaded BLAS: on small shared machines OpenBLAS thread hand-off costs ~15 ms per tiny expm (measured)
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):  # not OMP: HiGHS is faster with its threads
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from crane_description import load  # noqa: E402
from crane_planner.api import plan  # noqa: E402
from crane_planner.methods import METHODS  # noqa: E402
from crane_planner.pendulum import residual_from_state, sway_response  # noqa: E402
from crane_planner.plan import PlanningError  # noqa: E402
from crane_planner.request import PlanRequest  # noqa: E402

#: (label, crane, distance m, v_max, a_max) — None: the crane's limits
SCENARIOS = [
    ("yusop_lab 1 m ([yusop2006])", "yusop_lab", 1.0, None, None),
    ("hoang_lab 4 m ([hoang2014])", "hoang_lab", 4.0, None, None),
    ("ornl_overhead 29 m (~30 s move)", "ornl_overhead", 29.0, None, None),
]
SLOW = {"time_optimal", "auto"}


def percentiles(samples: list[float]) -> tuple[float, float]:
    arr = np.asarray(samples) * 1e3
    return float(np.percentile(arr, 50)), float(np.percentile(arr, 99))


def time_call(fn, repeats: int) -> tuple[list[float], object]:
    out, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn()
        out.append(time.perf_counter() - t0)
    return out, result


def ruckig_rows(distance: float, v_max: float, a_max: float, omega: float, gravity: float, repeats: int):
    try:
        from ruckig import InputParameter, Result, Ruckig, Trajectory
    except ImportError:
        return [("ruckig", "not installed")]
    rows = []
    for jerk_factor in (2.0, 10.0, 50.0):
        j_max = jerk_factor * a_max
        otg, inp, traj = Ruckig(1), InputParameter(1), Trajectory(1)
        inp.current_position, inp.target_position = [0.0], [distance]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v_max], [a_max], [j_max]

        def calc():
            res = otg.calculate(inp, traj)
            if res not in (Result.Working, Result.Finished):
                raise RuntimeError(res)
            return traj.duration

        times, duration = time_call(calc, repeats)
        dt = 1e-3
        t = np.arange(0.0, duration + dt, dt)
        acc = np.array([traj.at_time(min(ti + 0.5 * dt, duration))[2][0] for ti in t])  # held, mid-interval
        acc[-1] = 0.0
        th, thd = sway_response(t, acc, omega, gravity)
        resid = float(residual_from_state(th[-1], thd[-1], omega))
        rows.append((f"ruckig j={j_max:g} m/s³", *percentiles(times), duration, float(np.max(np.abs(th))), resid))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=50, help="calls per closed-form method (default 50)")
    ap.add_argument("--slow-repeats", type=int, default=10, help="calls for time_optimal/auto (default 10)")
    ap.add_argument("--part", type=int, choices=(1, 2), default=None, help="run only part 1 or part 2")
    args = ap.parse_args()
    if args.part != 1:
        part2(args.slow_repeats)
    if args.part == 2:
        return
    for label, crane_name, distance, v_max, a_max in SCENARIOS:
        crane = load(crane_name)
        req = PlanRequest.move(distance, v_max=v_max, a_max=a_max)
        v = v_max or crane.trolley.limits.max_velocity
        a = a_max or crane.trolley.limits.max_acceleration
        omega = crane.natural_frequency()
        print(f"\n== {label}: D {distance} m, v_max {v} m/s, a_max {a} m/s², l {crane.rope.length} m, "
              f"T {2 * math.pi / omega:.3f} s, dt {req.dt} s")
        print(f"{'method':28s} {'p50 ms':>10s} {'p99 ms':>10s} {'move s':>8s} {'/rigid':>7s} {'max sway°':>9s} "
              f"{'resid°':>9s}")
        rigid = None
        for name in METHODS:
            r = req.with_changes(method=name, predict_nonlinear=False)
            if name == "auto":  # auto needs the uncertainty band: rope length ±20 %, residual tolerance 0.05°
                lo, hi = 0.8 * crane.rope.length, 1.2 * crane.rope.length
                r = r.with_changes(rope_length_band=(max(lo, crane.rope.min_length), min(hi, crane.rope.max_length)),
                                   sway_tolerance=math.radians(0.05))
            try:
                p = plan(r, crane)
            except PlanningError as e:
                print(f"{name:28s} infeasible: {str(e)[:80]}")
                continue
            times, p = time_call(lambda: plan(r, crane), args.slow_repeats if name in SLOW else args.repeats)
            p50, p99 = percentiles(times)
            rigid = p.rigid_body_time
            print(f"{name:28s} {p50:10.4f} {p99:10.4f} {p.duration:8.3f} {p.duration / rigid:7.3f} "
                  f"{math.degrees(p.predicted_max_sway):9.3f} {math.degrees(p.predicted_residual_sway):9.4f}")
        for row in ruckig_rows(distance, v, a, omega, crane.gravity, args.repeats):
            if len(row) == 2:
                print(f"{row[0]:28s} {row[1]}")
                continue
            name, p50, p99, dur, mx, res = row
            print(f"{name:28s} {p50:10.4f} {p99:10.4f} {dur:8.3f} {dur / rigid:7.3f} {math.degrees(mx):9.3f} "
                  f"{math.degrees(res):9.4f}")


def part2(repeats: int) -> None:
    from crane_planner.compare import compare, format_rows  # noqa: PLC0415

    print("== compute time (p50 of", repeats, "calls)")
    cases = [("industrial_overhead_5t 4 m multi-mode", "industrial_overhead_5t", 4.0, None),
             ("ornl_overhead 29 m (~30 s move)", "ornl_overhead", 29.0, None)]
    for label, crane_name, distance, rope in cases:
        crane = load(crane_name)
        for method in ("zvd", "time_optimal"):
            req = PlanRequest.move(distance, method=method, rope_length=rope, predict_nonlinear=False)
            lin, p = time_call(lambda: plan(req, crane), repeats)
            nl, _ = time_call(lambda: plan(req.with_changes(predict_nonlinear=True), crane), repeats)
            ref, q = time_call(lambda: plan(req.with_changes(refine_nonlinear=True), crane), max(1, repeats // 3))
            rep = q.parameters["nonlinear_refinement"]
            print(f"{label:40s} {method:13s} plan {percentiles(lin)[0]:8.1f} ms, with nonlinear prediction "
                  f"{percentiles(nl)[0]:8.1f} ms, refined {percentiles(ref)[0]:8.1f} ms (s = {rep['scale']:.5f}, "
                  f"{rep['evaluations']} candidates), move {p.duration:.3f} s")
    for label, crane_name, distance, rope in (("hoang_lab 4 m", "hoang_lab", 4.0, None),
                                              ("ornl_overhead 11.5 m, 7.3 m rope", "ornl_overhead", 11.5, 7.3),
                                              ("industrial_overhead_5t 4 m", "industrial_overhead_5t", 4.0, None)):
        print(f"\n== {label}: every method, robustness over ±25 % rope")
        print(format_rows(compare(PlanRequest.move(distance, rope_length=rope), load(crane_name), 0.25)))


if __name__ == "__main__":
    main()
