"""Benchmark: the CPU an idle by-hand stack burns — sim_node (lockstep, real_time_factor 1.0, the by-hand default),
estimator_node, planner_node and controller_node (partial_state) on hoang_lab at a 20 ms period, nothing moving.
Prints each process's CPU time over the window as a share of one core, and the sum (goal: <= 25 % summed); per
process also its threads' shares (``main``: the Python thread — executor and callbacks; the rest Fast DDS's).

    ./crane shell -c "python benchmarks/bench_stack_idle.py [--seconds 60] [--rtf 1.0] [--period 0.02]"

CPU time (utime + stime from /proc), not wall time: the figure does not depend on what else the machine does,
except through cache and scheduling effects. Never fails.
"""
import argparse
import os
import tempfile
import time
from pathlib import Path

from crane_testing.harness import Harness, RosProbe, domain_for, release_domain

TICK = os.sysconf("SC_CLK_TCK")


def _ticks(stat: Path) -> int:
    fields = stat.read_text().rsplit(")", 1)[1].split()
    return int(fields[11]) + int(fields[12])  # utime, stime (fields 14, 15 of stat)


def cpu_s(pid: int) -> dict[str, float]:
    """CPU seconds of process ``pid``: ``total``, ``main`` (the Python thread: executor and callbacks) and per
    other thread name (Fast DDS's receive, event and shared-memory threads; names with their numbers cut)."""
    out = {"total": _ticks(Path(f"/proc/{pid}/stat")) / TICK, "main": 0.0}
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            ticks, name = _ticks(task / "stat"), (task / "comm").read_text().strip()
        except OSError:  # a thread that just ended
            continue
        key = "main" if task.name == str(pid) else name.rstrip("0123456789.") or name
        out[key] = out.get(key, 0.0) + ticks / TICK
    return out


def sim_clock(probe, diags: list) -> tuple[float, float]:
    """(wall, sim time) of the next sim_node /diagnostics message (after what came in the meantime)."""
    def sim_t(arr):
        for st in arr.status:
            if st.name.startswith("crane_sim"):
                return float(next(kv.value for kv in st.values if kv.key == "sim_time_s"))
        return None
    probe.spin_for(0.2)
    n = len(diags)
    probe.spin_until(lambda: any(sim_t(d) is not None for d in diags[n:]), 10, "the sim's /diagnostics")
    return time.monotonic(), next(sim_t(d) for d in diags[n:] if sim_t(d) is not None)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rtf", type=float, default=1.0)
    ap.add_argument("--period", type=float, default=0.02)
    ap.add_argument("--law", default="partial_state")
    args = ap.parse_args()
    domain = domain_for("bench_stack_idle")
    h = Harness(domain_id=domain, log_dir=Path(tempfile.mkdtemp(prefix="bench-idle-")))
    try:
        crane = {"crane": "hoang_lab"}
        procs = [h.start("crane_sim", "sim_node", params={**crane, "control_period": args.period,
                                                          "real_time_factor": args.rtf}),
                 h.start("crane_estimator", "estimator_node", params=crane),
                 h.start("crane_planner", "planner_node", params=crane),
                 h.start("crane_controller", "controller_node", params={**crane, "control_period": args.period,
                                                                        "control_law": args.law})]
        probe = RosProbe(domain)
        from crane_msgs.msg import CraneState
        truth = probe.collect(CraneState, "/crane/state_truth", 10)
        probe.spin_until(lambda: truth and truth[-1].header.stamp.sec >= 2, 120, "the loop running (t > 2 s)")
        probe.close()  # (a reader of state_truth would cost the sim a delivery per step)
        probe = RosProbe(domain)
        from diagnostic_msgs.msg import DiagnosticArray
        diags = probe.collect(DiagnosticArray, "/diagnostics", 50)  # the sim's sim_time_s, once a second
        sim_a = sim_clock(probe, diags)
        c0, t0 = {p.name: cpu_s(p.pid) for p in procs}, time.monotonic()
        time.sleep(args.seconds)
        c1, wall = {p.name: cpu_s(p.pid) for p in procs}, time.monotonic() - t0
        sim_b = sim_clock(probe, diags)
        probe.close()
        total = 0.0
        for p in procs:
            d = {k: (v - c0[p.name].get(k, 0.0)) / wall for k, v in c1[p.name].items()}
            total += d["total"]
            threads = ", ".join(f"{k} {100 * v:.1f}" for k, v in sorted(d.items(), key=lambda kv: -kv[1])
                                if k != "total" and v >= 0.001)
            print(f"{p.name:16s} {100 * d['total']:6.1f} % of one core ({threads})")
        print(f"{'sum':16s} {100 * total:6.1f} % of one core over {wall:.0f} s (real_time_factor {args.rtf}, "
              f"period {args.period * 1000:g} ms, load average {os.getloadavg()[0]:.1f})")
        print(f"the loop ran {(sim_b[1] - sim_a[1]) / (sim_b[0] - sim_a[0]):.3f}x real time over the window "
              f"(sim_time_s of the sim's /diagnostics)")
    finally:
        h.stop_all()
        release_domain(domain)


if __name__ == "__main__":
    main()
