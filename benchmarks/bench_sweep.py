"""Benchmark of the robustness-map sweep (issue 19 goals): the CPU cost of one point (hoang_lab, a 20 s closed
loop at 20 ms, pendulum EKF on the 200 Hz hook IMU, 1 kHz physics, ZVD 2 m + partial_state) and its cProfile hot
spots per package; then rounds of in-process CPU per point and a LocalCluster of 1 worker beside one of 2 workers,
fed chunks of points in turn (both at the same load: the machine is shared), with the CPU per point split into
the thread that ran the closed loop, the worker process (dask's threads included) and this process (client,
scheduler, nannies); then a
slice of the real 10,080-point map (crane_sweep/specs/hoang_map.yaml, evenly spread over it) through the sweep's
own engine, and the map's minutes extrapolated to N workers from its measured per-point cost, start-up and
per-task round trip.

    ./crane shell -c "python benchmarks/bench_sweep.py [--points 16] [--chunks 3] [--batch-size 8] [--rounds 2]
                      [--repeats 3] [--map-points 96] [--compare-dask-defaults] [--skip-cluster] [--json out.json]
                      [--gust-force 0.4]"

``--compare-dask-defaults``: every round also on a cluster with dask's own settings (the profiler, 20 ms ticks)
instead of ``engine.LOCAL_CLUSTER_CONFIG``. ``--gust-force F``: the point with a 1 s gust of F newtons 2 s after
the start (a force hook on the plant).

Prints the load average too: the 2-worker figure needs two idle cores. Never fails on timing.
"""
import argparse
import cProfile
import io
import os
import pstats
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

from crane_sweep import engine, jsonout
from crane_sweep.point import PointSpec, run_point, run_points

POINT = PointSpec(crane="hoang_lab", distance=2.0, method="zvd", law="partial_state", estimator="pendulum",
                  control_period=0.02, physics_dt=1e-3, duration=20.0)
MAP_SPEC = Path(__file__).resolve().parents[1] / "crane_sweep" / "specs" / "hoang_map.yaml"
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


def cpu_per_point(repeats: int, seed0: int = 0) -> list[float]:
    run_point(POINT)  # imports, plant set-up caches (once per process)
    out = []
    for k in range(repeats):
        t = time.process_time()
        r = run_point(replace(POINT, seed=seed0 + k))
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
    """A task: its rows and the CPU (s) of the thread that ran it (the closed loop alone, no dask thread)."""
    t = time.thread_time()
    rows = run_points(specs)
    return rows, time.thread_time() - t


def _cpu(proc) -> float:
    t = proc.cpu_times()
    return t.user + t.system


class Measured:
    """A LocalCluster as the sweep starts it (``dask_defaults``: dask's own settings instead of
    engine.LOCAL_CLUSTER_CONFIG), its start-up and per-worker warm-up timed; :meth:`run` maps batches and counts
    the CPU of the worker processes (every thread) and of this process (client, scheduler, nannies)."""

    def __init__(self, workers: int, dask_defaults: bool = False) -> None:
        import psutil

        saved = engine.LOCAL_CLUSTER_CONFIG
        if dask_defaults:
            engine.LOCAL_CLUSTER_CONFIG = {}
        t0 = time.perf_counter()
        try:
            self.c = engine.Cluster(None, workers, dashboard=False, quiet=True)
        finally:
            engine.LOCAL_CLUSTER_CONFIG = saved
        self.start_s = time.perf_counter() - t0
        t0 = time.perf_counter()  # imports and plant caches, once per worker
        self.c.client.gather(self.c.client.map(run_points, [[replace(POINT, seed=5000 + k)] for k in range(workers)],
                                               pure=False))
        self.warm_s = time.perf_counter() - t0
        self.workers = workers
        self.procs = [psutil.Process(pid) for pid in self.c.client.run(os.getpid).values()]
        self.me = psutil.Process()

    def run(self, specs: list[PointSpec], batch: int) -> dict:
        w0, m0 = sum(_cpu(p) for p in self.procs), _cpu(self.me)
        t0 = time.perf_counter()
        done = self.c.client.gather(self.c.client.map(timed_points, engine.batches(specs, batch), pure=False))
        wall = time.perf_counter() - t0
        w1, m1 = sum(_cpu(p) for p in self.procs), _cpu(self.me)
        n = len(specs)
        assert all(r["error"] == "" for d in done for r in d[0]), [r["error"] for d in done for r in d[0]]
        return {"workers": self.workers, "points": n, "batch": batch, "wall_s": wall, "points_per_s": n / wall,
                "cores_used": (w1 - w0) / wall,
                "task_thread_cpu_per_point_s": sum(d[1] for d in done) / n,
                "worker_process_cpu_per_point_s": (w1 - w0) / n, "client_process_cpu_per_point_s": (m1 - m0) / n,
                "start_s": self.start_s, "warm_s": self.warm_s}

    def empty_task_s(self) -> float:
        """Scheduler round trip of an empty task (the per-task overhead a batch amortises)."""
        t0 = time.perf_counter()
        self.c.client.gather(self.c.client.map(len, [[]] * 50, pure=False))
        return (time.perf_counter() - t0) / 50

    def close(self) -> None:
        self.c.close()


def _sum(parts: list[dict]) -> dict:
    """Chunks of one cluster as one run: walls and CPU added up."""
    n, wall = sum(p["points"] for p in parts), sum(p["wall_s"] for p in parts)
    out = {k: sum(p[k] * p["points"] for p in parts) / n for k in parts[0] if k.endswith("_per_point_s")}
    cores = sum(p["cores_used"] * p["wall_s"] for p in parts) / wall
    return {**parts[0], **out, "points": n, "wall_s": wall, "points_per_s": n / wall, "cores_used": cores,
            "chunk_points_per_s": [p["points_per_s"] for p in parts]}


def throughput_pair(args, seed0: int, dask_defaults: bool) -> dict:
    """A 1-worker and a 2-worker cluster side by side (the idle one costs ~5-10 ms/s with the sweep's settings),
    fed ``args.chunks`` chunks of ``args.points`` points in turn (order alternating), so both see the same load."""
    ms = {w: Measured(w, dask_defaults=dask_defaults) for w in (1, 2)}
    try:
        parts = {1: [], 2: []}
        for j in range(args.chunks):
            specs = [replace(POINT, seed=seed0 + 100 * j + k) for k in range(args.points)]
            for w in ((1, 2) if j % 2 == 0 else (2, 1)):
                parts[w].append(ms[w].run(specs, args.batch_size))
        res = {w: _sum(parts[w]) for w in (1, 2)}
        for w in (1, 2):
            res[w]["empty_task_s"] = ms[w].empty_task_s()
    finally:  # last started, first closed: each cluster restores the log level it found (silence_logs)
        for m in reversed(list(ms.values())):
            m.close()
    pair = [b / a for a, b in zip(res[1]["chunk_points_per_s"], res[2]["chunk_points_per_s"])]
    return {"one": res[1], "two": res[2], "speedup": res[2]["points_per_s"] / res[1]["points_per_s"],
            "speedup_per_chunk": pair, "speedup_free_cores": free_core_speedup(res[1], res[2])}


def _line(r: dict) -> str:
    return (f"{r['workers']} worker(s): {r['wall_s']:5.1f} s wall, {r['points_per_s']:.2f} pt/s; CPU per point: "
            f"task thread {r['task_thread_cpu_per_point_s']:.3f}, worker process "
            f"{r['worker_process_cpu_per_point_s']:.3f}, client+scheduler+nannies "
            f"{r['client_process_cpu_per_point_s']:.3f} s; the workers got {r['cores_used']:.2f} cores")


def free_core_speedup(one: dict, two: dict) -> float:
    """2 vs 1 workers if each worker had a core of its own: 1 worker does a point per worker-process CPU; 2 workers
    share the 2 cores with this process (client, scheduler, nannies), so 2 cores / (worker + client CPU)."""
    return 2 * one["worker_process_cpu_per_point_s"] / (two["worker_process_cpu_per_point_s"]
                                                        + two["client_process_cpu_per_point_s"])


def cluster_rounds(args) -> dict:
    """Rounds of: in-process CPU per point, then per cluster setting (order alternating) a 1-worker / 2-worker
    pair in alternating chunks; the speed-up is the pair's (walls summed) and per chunk."""
    variants = [("sweep", False)] + ([("dask defaults", True)] if args.compare_dask_defaults else [])
    rounds = []
    for k in range(args.rounds):
        seed0 = 1000 + 1000 * k
        rnd = {"load_start": os.getloadavg()[0], "in_process_cpu_s": cpu_per_point(args.repeats, seed0)}
        for name, defaults in (variants if k % 2 == 0 else variants[::-1]):
            rnd[name] = throughput_pair(args, seed0, defaults)
        rnd["load_end"] = os.getloadavg()[0]
        print(f"\nround {k + 1}/{args.rounds} (load {rnd['load_start']:.2f} -> {rnd['load_end']:.2f}), "
              f"{args.chunks} x {args.points} points of the benchmark point per cluster, {args.batch_size} per task; "
              f"in process CPU per point median {_median(rnd['in_process_cpu_s']):.3f} s")
        for name, _ in variants:
            v = rnd[name]
            print(f"  cluster settings: {name}")
            print(f"    {_line(v['one'])}\n    {_line(v['two'])}\n    speed-up 2 vs 1: {v['speedup']:.2f}x measured "
                  f"(per chunk {', '.join(f'{x:.2f}' for x in v['speedup_per_chunk'])}); "
                  f"{v['speedup_free_cores']:.2f}x if each worker had a core (at this round's CPU per point)")
        rounds.append(rnd)
    return {"rounds": rounds}


def map_slice(n_points: int, workers: int) -> dict:
    """``n_points`` spread evenly over hoang_map.yaml (every method x law, rope and payload), in its batch size,
    on a LocalCluster as ``sweep`` runs it (engine.Cluster + engine.run_dask); plus a quarter of them in process."""
    from crane_sweep.spec import load_sweep

    sweep = load_sweep(MAP_SPEC)
    stride = max(1, len(sweep.points) // n_points)
    specs = sweep.points[::stride][:n_points]
    load0 = os.getloadavg()[0]
    inproc = []
    for s in specs[::4]:
        t = time.process_time()
        run_points([s])
        inproc.append(time.process_time() - t)
    m = Measured(workers)
    try:
        r = m.run(specs, sweep.batch_size)
        r["empty_task_s"] = m.empty_task_s()
    finally:
        m.close()
    r.update({"map_points": len(sweep.points), "in_process_cpu_per_point_s": statistics.median(inproc),
              "load_start": load0, "load_end": os.getloadavg()[0]})
    return r


def extrapolate(sl: dict) -> dict:
    """The map's minutes on N workers: from the worker-process CPU per point of the map's own points (N free cores,
    the scheduler elsewhere: + its per-task round trip), and from the wall per point measured here."""
    n_map, tasks = sl["map_points"], sl["map_points"] / sl["batch"]
    fixed = sl["start_s"] + sl["warm_s"]
    cpu_pt, wall_pt = sl["worker_process_cpu_per_point_s"], sl["wall_s"] / sl["points"] * sl["workers"]
    table = {}
    for n in (1, 2, 4, 8, 16, 32, 64):
        table[n] = {"from_cpu_min": (fixed + n_map * cpu_pt / n + tasks * sl["empty_task_s"]) / 60,
                    "from_wall_min": (fixed + n_map * wall_pt / n) / 60}
    return table


def _median(xs) -> float:
    return statistics.median(xs) if xs else float("nan")


def summarize(rounds: list[dict]) -> dict:
    inproc = [c for r in rounds for c in r["in_process_cpu_s"]]
    out = {"in_process_cpu_median_s": _median(inproc)}
    print(f"\nsummary over {len(rounds)} round(s):")
    print(f"  CPU per point in process: median {out['in_process_cpu_median_s']:.3f} s (goal <= 0.3 s)")
    for name in [k for k in ("sweep", "dask defaults") if k in rounds[0]]:
        speedups = [r[name]["speedup"] for r in rounds]
        free = [r[name]["speedup_free_cores"] for r in rounds]
        two = [r[name]["two"] for r in rounds]
        fig = {key: _median([t[f"{key}_cpu_per_point_s"] for t in two])
               for key in ("task_thread", "worker_process", "client_process")}
        out[name] = {"speedups": speedups, "speedups_free_cores": free, "two_workers_cpu_per_point_s": fig}
        print(f"  cluster settings '{name}': speed-up 2 workers vs 1 {', '.join(f'{x:.2f}x' for x in speedups)} "
              f"measured, {', '.join(f'{x:.2f}x' for x in free)} on two free cores (goal >= 1.7x)")
        print(f"    CPU per point on 2 workers (medians): task thread {fig['task_thread']:.3f} s, "
              f"worker process {fig['worker_process']:.3f} s, + client/scheduler/nannies {fig['client_process']:.3f} s")
    return out


def print_map(sl: dict, table: dict) -> None:
    print(f"\nhoang_map.yaml slice: {sl['points']} of its {sl['map_points']} points (evenly spread: every method x "
          f"law, rope, payload), batch {sl['batch']}, {sl['workers']} workers (load {sl['load_start']:.2f} -> "
          f"{sl['load_end']:.2f}):")
    print(f"  cluster start {sl['start_s']:.1f} s, warm-up (first point per worker) {sl['warm_s']:.1f} s, "
          f"{sl['wall_s']:.1f} s wall for the slice ({sl['points_per_s']:.2f} pt/s), "
          f"empty-task round trip {1e3 * sl['empty_task_s']:.1f} ms")
    print(f"  CPU per point: in process {sl['in_process_cpu_per_point_s']:.3f} s (median of {sl['points'] // 4}), "
          f"task thread {sl['task_thread_cpu_per_point_s']:.3f} s, worker process "
          f"{sl['worker_process_cpu_per_point_s']:.3f} s, + client/scheduler/nannies "
          f"{sl['client_process_cpu_per_point_s']:.3f} s (means); the workers got {sl['cores_used']:.2f} of the "
          f"{os.cpu_count()} cores")
    print(f"\n{sl['map_points']}-point map (hoang_map.yaml) extrapolated, start-up and warm-up included:")
    print("  workers  from worker CPU/point (a free core each)  from wall/point measured here")
    for n, v in table.items():
        here = "  <- this machine" if n == sl["workers"] else ""
        print(f"  {n:>7}  {v['from_cpu_min']:14.1f} min {v['from_wall_min']:30.1f} min{here}")
    print(f"  goal: <= 30 min here ({sl['workers']} workers)")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3, help="in-process points per round")
    ap.add_argument("--points", type=int, default=16, help="points per chunk of a throughput run")
    ap.add_argument("--chunks", type=int, default=3, help="chunks per cluster and round (1 and 2 workers in turn)")
    ap.add_argument("--batch-size", type=int, default=8, help="points per task in the throughput runs (the map's 8)")
    ap.add_argument("--rounds", type=int, default=2, help="rounds of in-process / 1 worker / 2 workers")
    ap.add_argument("--map-points", type=int, default=96, help="points of the hoang_map slice (0: skip it)")
    ap.add_argument("--compare-dask-defaults", action="store_true",
                    help="each round also with dask's own cluster settings (not engine.LOCAL_CLUSTER_CONFIG)")
    ap.add_argument("--skip-cluster", action="store_true", help="in-process CPU and profile only")
    ap.add_argument("--json", default="")
    ap.add_argument("--gust-force", type=float, default=0.0, help="N: a 1 s gust 2 s after the start")
    args = ap.parse_args()
    global POINT
    if args.gust_force:
        POINT = replace(POINT, gust_force=args.gust_force, gust_time=2.0, gust_duration=1.0)
    print(f"load average at start: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores")
    cpu = cpu_per_point(args.repeats)
    print(f"per point CPU in process (hoang_lab, 20 s at 20 ms, pendulum EKF 200 Hz, 1 kHz physics): "
          f"{', '.join(f'{c:.2f}' for c in cpu)} s; median {_median(cpu):.2f} s (goal <= 0.3 s)")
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
    doc = {"point": POINT.canonical(), "cpu_per_point_s": cpu, "profile_self_s": per_pkg, "profile_total_s": total}
    if not args.skip_cluster:
        rounds = cluster_rounds(args)["rounds"]
        doc.update({"rounds": rounds, "summary": summarize(rounds)})
        if args.map_points:
            sl = map_slice(args.map_points, 2)
            table = extrapolate(sl)
            print_map(sl, table)
            doc.update({"map_slice": sl, "map_minutes": table})
        print(f"\nload average at the end: {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            f.write(jsonout.dumps(doc, indent=1))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
