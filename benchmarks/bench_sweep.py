"""Benchmark of the robustness-map sweep (issue 19 goals): the CPU cost of one point (hoang_lab, a 20 s closed
loop at 20 ms, pendulum EKF on the 200 Hz hook IMU, 1 kHz physics, ZVD 2 m + partial_state), its cProfile hot
spots per package, the throughput of a LocalCluster with 2 workers vs 1, and the extrapolation of a 10,000-point
map of hoang_lab to N workers from the measured per-point cost and per-task scheduler overhead.

    ./crane shell -c "python benchmarks/bench_sweep.py [--points 8] [--repeats 3] [--skip-cluster] [--json out.json]
                      [--gust-force 0.4]"

``--gust-force F``: the point with a 1 s gust of F newtons 2 s after the start (a force hook on the plant).

Prints the load average too: the 2-worker figure needs two idle cores. Never fails on timing.
"""
import argparse
import cProfile
import io
import os
import pstats
import sys
import time
from dataclasses import replace

from crane_sweep import engine, jsonout
from crane_sweep.point import PointSpec, run_point, run_points

POINT = PointSpec(crane="hoang_lab", distance=2.0, method="zvd", law="partial_state", estimator="pendulum",
                  control_period=0.02, physics_dt=1e-3, duration=20.0)
#: where a control step spends its time (cumulative, profiler time)
ENTRY_POINTS = {"estimator: Estimator.imu_batch (per step)": ("crane_estimator", "imu_batch"),
                "estimator: Estimator.imu (special samples)": ("crane_estimator", "imu"),
                "estimator: Estimator.joints (per step)": ("crane_estimator", "joints"),
                "sim: CraneSimulator.step (physics + IMU)": ("crane_sim", "step"),
                "sim: HookImu.update_ideal (IMU model)": ("crane_sim", "update_ideal"),
                "sim: CraneSimulator.truth": ("crane_sim", "truth"),
                "sim: CraneSimulator.joints": ("crane_sim", "joints"),
                "controller: Controller.update": ("crane_controller", "update"),
                "closed loop: crane_testing.closed_loop.run": ("crane_testing", "run"),
                "planner: plan": ("crane_planner", "plan")}
PACKAGES = ("crane_estimator", "crane_sim", "crane_controller", "crane_planner", "crane_testing", "crane_sweep",
            "crane_bringup", "numpy", "scipy")


def cpu_per_point(repeats: int) -> list[float]:
    run_point(POINT)  # imports, plant set-up caches
    out = []
    for k in range(repeats):
        t = time.process_time()
        r = run_point(replace(POINT, seed=k))
        out.append(time.process_time() - t)
        assert r.ok, r.error
    return out


def profile() -> tuple[dict[str, float], str, float]:
    pr = cProfile.Profile()
    pr.enable()
    run_point(replace(POINT, seed=99))
    pr.disable()
    st = pstats.Stats(pr)
    total = sum(v[2] for v in st.stats.values())
    per_pkg = {p: 0.0 for p in PACKAGES}
    per_pkg["other"] = 0.0
    for (fname, _, _), v in st.stats.items():
        pkg = next((p for p in PACKAGES if f"/{p}/" in fname), "other")
        per_pkg[pkg] += v[2]  # tottime: time inside the function itself
    entries = {}
    for (fname, _, func), v in st.stats.items():
        for key, (pkg, name) in ENTRY_POINTS.items():
            if f"/{pkg}/" in fname and func == name:
                entries[key] = entries.get(key, 0.0) + v[3]  # cumtime
    per_pkg["entry_points_cumulative"] = entries
    buf = io.StringIO()
    pstats.Stats(pr, stream=buf).sort_stats("tottime").print_stats(18)
    text = "\n".join(line for line in buf.getvalue().splitlines() if line.strip())
    return per_pkg, text, total


def timed_points(specs):
    """A task that also returns its process CPU time (s)."""
    t = time.process_time()
    rows = run_points(specs)
    return rows, time.process_time() - t


def throughput(workers: int, n_points: int) -> dict:
    specs = [replace(POINT, seed=1000 + k) for k in range(n_points)]
    with engine.Cluster(None, workers, dashboard=False, quiet=True) as c:
        warm = c.client.map(run_points, [[replace(POINT, seed=5000 + k)] for k in range(workers)], pure=False)
        c.client.gather(warm)  # imports and caches on every worker
        t0 = time.perf_counter()
        futs = c.client.map(timed_points, [[s] for s in specs], pure=False)
        done = c.client.gather(futs)
        wall = time.perf_counter() - t0
        worker_cpu = sum(d[1] for d in done) / n_points
        # scheduler round trip of an empty task (the per-task overhead a batch amortises)
        t1 = time.perf_counter()
        c.client.gather(c.client.map(len, [[]] * 50, pure=False))
        overhead = (time.perf_counter() - t1) / 50
    return {"workers": workers, "points": n_points, "wall_s": wall, "points_per_s": n_points / wall,
            "empty_task_s": overhead, "worker_cpu_per_point_s": worker_cpu}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--points", type=int, default=8, help="points per throughput run")
    ap.add_argument("--skip-cluster", action="store_true")
    ap.add_argument("--json", default="")
    ap.add_argument("--gust-force", type=float, default=0.0, help="N: a 1 s gust 2 s after the start")
    args = ap.parse_args()
    global POINT
    if args.gust_force:
        POINT = replace(POINT, gust_force=args.gust_force, gust_time=2.0, gust_duration=1.0)
    print(f"load average at start: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores")
    cpu = cpu_per_point(args.repeats)
    mean_cpu = sum(cpu) / len(cpu)
    print(f"per point CPU (hoang_lab, 20 s at 20 ms, pendulum EKF 200 Hz, 1 kHz physics): "
          f"{', '.join(f'{c:.2f}' for c in cpu)} s; mean {mean_cpu:.2f} s (goal <= 0.3 s)")
    per_pkg, text, total = profile()
    print(f"\ncProfile, self time per package (total {total:.2f} s under the profiler):")
    entries = per_pkg.pop("entry_points_cumulative")
    for p, v in sorted(per_pkg.items(), key=lambda kv: -kv[1]):
        if v > 0:
            label = "other (builtins: numpy C calls made by the above, ...)" if p == "other" else p
            print(f"  {label:<18}{v:6.2f} s  {100 * v / total:5.1f} %")
    print("cumulative per entry point (profiler time, several times the real time: read the shares):")
    for k, v in entries.items():
        print(f"  {k:<44}{v:6.2f} s  {100 * v / total:5.1f} %")
    per_pkg["entry_points_cumulative"] = entries
    print("\n" + text)
    doc = {"point": POINT.canonical(), "cpu_per_point_s": cpu, "cpu_mean_s": mean_cpu,
           "profile_self_s": per_pkg, "profile_total_s": total}
    if not args.skip_cluster:
        one = throughput(1, args.points)
        two = throughput(2, args.points)
        speedup = two["points_per_s"] / one["points_per_s"]
        print(f"\nLocalCluster, {args.points} points of the benchmark point, one point per task:")
        for r in (one, two):
            print(f"  {r['workers']} worker(s): {r['wall_s']:.1f} s wall, {r['points_per_s']:.3f} points/s, "
                  f"empty-task round trip {1e3 * r['empty_task_s']:.1f} ms")
        print(f"  speed-up 2 vs 1: {speedup:.2f}x (goal >= 1.7x); load average now {os.getloadavg()[0]:.2f}")
        cpu_point = two["worker_cpu_per_point_s"]
        wall_point = 2.0 / two["points_per_s"]
        task = two["empty_task_s"]
        print(f"  CPU per point on the workers: {cpu_point:.2f} s; wall per point per worker now {wall_point:.2f} s")
        print(f"\n10,000-point map (hoang_lab: 6 methods x 2 laws x rope x payload), batch 8, "
              f"{1e3 * task:.1f} ms per task:")
        print("  workers  from CPU/point (cores to itself)  from wall/point (this load)")
        table = {}
        for n in (1, 2, 4, 8, 16, 32, 64):
            a = (10000 * cpu_point / n + 1250 * task) / 60
            b = (10000 * wall_point / n + 1250 * task) / 60
            table[n] = {"from_cpu_min": a, "from_wall_min": b}
            print(f"  {n:>7}  {a:12.1f} min {b:24.1f} min")
        doc.update({"one_worker": one, "two_workers": two, "speedup_2_vs_1": speedup, "map_10000": table})
    if args.json:
        with open(args.json, "w") as f:
            f.write(jsonout.dumps(doc, indent=1))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
