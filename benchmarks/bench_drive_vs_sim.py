"""The same ZVD move with sway feedback through the bridge (vfd_sim + drive_bridge over Modbus TCP) and on sim_node
(realtime), judged from each plant's state_truth: final position, max sway during the move, residual sway over
the 3 pendulum periods after the result (issue 18's goal: bridge residual within 2x sim_node's).

Run: ./crane shell -c "python benchmarks/bench_drive_vs_sim.py [--crane industrial_overhead_5t] [--goal 3.0]
[--law partial_state|lqr ...]"   (each law on both plants; the controller's command_latency is the bridge loop's
dead time on both, crane_drive_sim.stack.loop_dead_time)
Each run starts its processes on its own ROS_DOMAIN_ID (loopback only) and stops them by PID. Prints figures;
never fails on timing.
"""
from __future__ import annotations

import argparse
import math
import os
import socket
import tempfile
import time
from pathlib import Path

from crane_testing.harness import Harness, RosProbe, domain_for, release_domain
from crane_description import load, double_pendulum_modes, pendulum_frequency
from crane_bringup.stack import MODBUS_RUN_TIMEOUTS
from crane_drive_sim.stack import bridge_stack

from crane_msgs.action import ExecuteMove
from crane_msgs.msg import CraneState, SwayEstimate


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def first_mode(crane_name: str) -> float:
    c = load(crane_name)
    g = c.gravity
    if c.hook is not None:
        return min(double_pendulum_modes(c.hook.mass, c.payload.mass, c.rope.length, c.hook.sling_length, g))
    return pendulum_frequency(c.rope.length, g)


def run(plant: str, crane: str, goal: float, seed: int, law: str) -> dict[str, float]:
    h = Harness(domain_id=domain_for(f"bench_drive_vs_sim_{plant}"),
                log_dir=Path(tempfile.mkdtemp(prefix=f"bench-drive-{plant}-")))
    probe = None
    try:
        t = MODBUS_RUN_TIMEOUTS  # a shared machine's stalls (crane_bringup.stack): both plants get the same
        procs = bridge_stack(crane, port=_free_port(), plant_params={"seed": seed, **t["vfd_sim"]},
                             bridge_params=t["drive_bridge"], estimator_params=t["estimator_node"],
                             controller_params={**t["controller_node"], "control_law": law})
        if plant == "sim_node":
            h.start("crane_sim", "sim_node", params={"crane": crane, "mode": "realtime", "seed": seed})
            procs = procs[2:]
        for p in procs:
            h.start(p.package, p.executable, params=p.params)
        probe = RosProbe(h.domain_id)
        # (arrival wall time, message): sim_node stamps its plant time, vfd_sim the wall clock; windows by arrival
        truth: list = []
        probe.node.create_subscription(CraneState, "/crane/state_truth", lambda m: truth.append((time.time(), m)),
                                       5000)
        sway = probe.collect(SwayEstimate, "/crane/sway", 100)
        client = probe.execute_move_client(h, timeout_s=120)
        probe.spin_until(lambda: truth, 60, "state_truth")
        probe.spin_until(lambda: sway and sway[-1].valid, 60, "a valid sway estimate")
        probe.spin_for(1.0)
        for _ in range(3):  # a planner starved at start-up answers the retry
            fut = client.send_goal_async(ExecuteMove.Goal(method="zvd", goal_trolley=goal, position_tolerance=0.02,
                                                            preempt=True))
            probe.spin_until(fut.done, 30, "goal response")
            t0 = time.time()
            res = fut.result().get_result_async()
            probe.spin_until(res.done, 180, "the move result")
            if "plan_move: no answer" not in res.result().result.message:
                break
        t_end = time.time()
        period = 2 * math.pi / first_mode(crane)
        probe.spin_until(lambda: truth[-1][0] > t_end + 3 * period, 60, "3 periods after the move")
        during = [m for t, m in truth if t0 <= t <= t_end]
        after = [m for t, m in truth if t_end < t <= t_end + 3 * period]
        r = res.result().result
        if not r.success or not during or not after:
            print(f"{plant}: the move failed: {r.message}", flush=True)
            nan = float("nan")
            return {"success": 0.0, "move_s": nan, "final_error_m": nan, "max_sway_deg": nan, "residual_deg": nan,
                    "residual_load_deg": nan}
        return {"success": float(r.success), "move_s": t_end - t0, "final_error_m": abs(after[-1].trolley - goal),
                "max_sway_deg": math.degrees(max(abs(m.sway_x) for m in during)),
                "residual_deg": math.degrees(max(abs(m.sway_x) for m in after)),
                "residual_load_deg": math.degrees(max(abs(getattr(m, "load_sway_x", 0.0)) for m in after))}
    finally:
        if probe is not None:
            probe.close()
        h.stop_all()
        release_domain(h.domain_id)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--crane", default="industrial_overhead_5t")
    ap.add_argument("--goal", type=float, default=3.0, help="trolley goal [m]")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--law", nargs="+", default=["partial_state"], choices=("partial_state", "lqr"),
                    help="controller laws, each run on both plants (default partial_state)")
    a = ap.parse_args()
    for law in a.law:
        rows = {}
        for plant in ("modbus", "sim_node"):
            load0 = os.getloadavg()[0]
            rows[plant] = run(plant, a.crane, a.goal, a.seed, law)
            print(plant, law, f"load {load0:.2f} -> {os.getloadavg()[0]:.2f}", {k: round(v, 4) for k, v in rows[plant].items()}, flush=True)
        keys = list(rows["modbus"])
        print(f"crane {a.crane}, ZVD + {law} to trolley {a.goal} m (truth; residual over 3 periods after the result)")
        print("plant     " + "  ".join(f"{k:>17}" for k in keys))
        for plant, r in rows.items():
            print(f"{plant:9} " + "  ".join(f"{r[k]:17.4f}" for k in keys))
        ratio = rows["modbus"]["residual_deg"] / max(rows["sim_node"]["residual_deg"], 1e-9)
        print(f"{law}: residual ratio bridge / sim_node: {ratio:.2f} (goal <= 2)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
