"""Benchmark: closed-loop lockstep speed through the four nodes (sim_node, planner_node, estimator_node,
controller_node) plus the recorder — one scenario run, sim seconds per wall second of the executed move, and the
wall time of the whole run (process start-up, planning, recording, shutdown), and the CPU the runner itself (this
process: its probe's readers, the run's bookkeeping) spent on it; the median and longest step of the loop from
the bag's receive times.

    ./crane shell -c "python benchmarks/bench_bringup_closed_loop.py [--scenario demo] [--run zvd] [--period 0.04]
                      [--controller partial_state]"

Never fails on timing.
"""
import argparse
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from crane_testing.harness import domain_for
from crane_bringup import bagio, msgdefs
from crane_bringup.runner import run_one
from crane_bringup.runs import load_run
from crane_bringup.scenario import load_scenario


def step_walls_ms(bag: Path, t_from: float) -> tuple[np.ndarray, np.ndarray]:
    """(sim time [s], wall time to the next step [ms]) per lockstep step from ``t_from`` on: the recorder's
    receive times of joint_states (each stamp once), blurred by the recorder's own latency: ~1 ms on a quiet
    machine, but a starved recorder (or a sample DDS repairs) shows up as one long step here (1.57 s once at 15 %
    host steal, while the cmds of the same steps had reached it in time)."""
    first: dict[int, int] = {}
    for m in bagio.iter_messages(bag, ["/crane/joint_states"]):
        s = msgdefs.deserialize(m.data, m.msgtype)
        first.setdefault(s.header.stamp.sec * 1_000_000_000 + s.header.stamp.nanosec, m.log_time_ns)
    stamps = np.array(sorted(k for k in first if k >= t_from * 1e9))
    walls = np.array([first[k] for k in stamps], dtype=float)
    return stamps[:-1] * 1e-9, np.diff(walls) * 1e-6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="demo")
    ap.add_argument("--run", default="zvd")
    ap.add_argument("--period", type=float, default=0.0, help="override the control period [s]")
    ap.add_argument("--controller", default="", help="override the run's control law (e.g. partial_state)")
    args = ap.parse_args()
    spec = next(r for r in load_scenario(args.scenario).runs if r.name == args.run)
    if args.period:
        spec = replace(spec, control_period=args.period)
    if args.controller:
        spec = replace(spec, controller=args.controller)
    tmp = Path(tempfile.mkdtemp(prefix="bench-loop-"))
    cpu0 = time.process_time()
    r = run_one(spec, str(tmp / "bag"), domain_for("bench_bringup_closed_loop"), str(tmp / "logs"))
    runner_cpu = time.process_time() - cpu0  # this process is the runner (its probe, the run's bookkeeping)
    if not r["ok"]:
        print(f"run failed: {r['message']}\n{r['log_tail']}")
        return
    run = load_run(tmp / "bag")
    t_move = run.info["move_start"]
    sim_s = float(run.truth.t[-1] - t_move)
    loop_wall = r["loop_wall_s"]
    t_step, wall_ms = step_walls_ms(tmp / "bag", t_move)
    worst = int(np.argmax(wall_ms))
    print(f"steps: median {np.median(wall_ms):.2f} ms, p90 {np.percentile(wall_ms, 90):.2f} ms, longest "
          f"{wall_ms[worst]:.1f} ms at t = {t_step[worst]:.2f} s (the move starts at {t_move:.2f} s)")
    print(f"{spec.name} ({spec.controller}) at {spec.control_period * 1000:g} ms: {sim_s:.1f} sim s of closed loop in {loop_wall:.1f} "
          f"wall s = {sim_s / loop_wall:.2f}x real time; whole run {r['wall_s']:.1f} s wall "
          f"(start-up, plan, record, stop); the runner's own CPU {runner_cpu:.2f} s")


if __name__ == "__main__":
    main()
