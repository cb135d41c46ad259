"""Duty cycles through the drive bridge: the whole stack (vfd_sim + drive_bridge over Modbus TCP on 127.0.0.1,
estimator and controller in realtime mode, planner) moves the trolley back and forth between two goals with ZVD +
sway feedback for N minutes, and reports per cycle the final error and the residual sway from the plant's truth
(vfd_sim's state_truth; residual = max |sway| over the 3 pendulum periods after the move's result, the final
error at the end of that window), and the bridge's missed Modbus cycles and drive trips (comm loss or other) from
/diagnostics.

Run: ./crane shell -c "nice -n 5 python benchmarks/bench_drive_cycles.py [--minutes 10] [--crane industrial_overhead_5t]
[--law lqr] [--a 2.0 --b 4.0]"
Bounded (at most --minutes, ≤ 60; one process set on its own ROS_DOMAIN_ID, loopback only, stopped by PID).
Prints figures; never fails on timing.
"""
from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path

from crane_description import double_pendulum_modes, load, pendulum_frequency
from crane_bringup.stack import MODBUS_RUN_TIMEOUTS
from crane_drive_sim.stack import bridge_stack, free_port
from crane_testing.harness import Harness, RosProbe, domain_for, release_domain
from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import Trigger

from crane_msgs.action import ExecuteMove
from crane_msgs.msg import AxisCommand, CraneState, SwayEstimate
from sensor_msgs.msg import JointState

BRIDGE, PLANT = "crane_drive: drive_bridge", "crane_drive_sim: vfd_sim"


def first_mode(crane_name: str) -> float:
    c = load(crane_name)
    if c.hook is not None:
        return min(double_pendulum_modes(c.hook.mass, c.payload.mass, c.rope.length, c.hook.sling_length, c.gravity))
    return pendulum_frequency(c.rope.length, c.gravity)


def _s(stamp) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def _log_topics(probe, log: dict[str, list]) -> None:
    """Rows of (stamp, arrival wall time, values...) of what the law sees: the estimate, the joints, the command."""
    sub = probe.node.create_subscription
    sub(SwayEstimate, "/crane/sway", lambda m: log["sway"].append(
        (_s(m.header.stamp), time.time(), m.sway_x, m.sway_x_rate, float(m.valid), m.external_accel_x)), 1000)

    def on_joints(m) -> None:
        i = list(m.name).index("trolley")
        log["joints"].append((_s(m.header.stamp), time.time(), m.position[i], m.velocity[i]))
    sub(JointState, "/crane/joint_states", on_joints, 1000)
    sub(AxisCommand, "/crane/cmd", lambda m: log["cmd"].append((_s(m.header.stamp), time.time(), m.trolley)), 1000)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0, help="length of the campaign (default 10, at most 60)")
    ap.add_argument("--crane", default="industrial_overhead_5t")
    ap.add_argument("--law", default="lqr", help="controller_node control_law (default lqr)")
    ap.add_argument("--command-latency", type=float, default=None,
                    help="controller_node command_latency [s] (the dead time lqr is designed for; default: bridge_stack's loop_dead_time)")
    ap.add_argument("--a", type=float, default=2.0, help="first goal, trolley [m]")
    ap.add_argument("--b", type=float, default=4.0, help="second goal, trolley [m]")
    ap.add_argument("--tolerance", type=float, default=0.005, help="position tolerance of each goal [m]")
    ap.add_argument("--log", type=Path, default=None,
                    help="write what the law saw next to the truth (.npz: truth, sway, joint_states, cmd, each row "
                         "stamp + arrival wall time + values) for offline analysis")
    a = ap.parse_args()
    if not 0 < a.minutes <= 60:
        ap.error("--minutes must be in (0, 60]")
    h = Harness(domain_id=domain_for("bench_drive_cycles"), log_dir=Path(tempfile.mkdtemp(prefix="bench-cycles-")))
    probe = None
    rows: list[dict] = []
    try:
        t = MODBUS_RUN_TIMEOUTS  # a shared machine's stalls, as a scenario run (crane_bringup.stack)
        for p in bridge_stack(a.crane, port=free_port(), plant_params=t["vfd_sim"], bridge_params=t["drive_bridge"],
                              estimator_params=t["estimator_node"],
                              controller_params={"control_law": a.law, **t["controller_node"],
                                                 **({} if a.command_latency is None
                                                    else {"command_latency": a.command_latency})}):
            h.start(p.package, p.executable, params=p.params)
        probe = RosProbe(h.domain_id)
        truth: list = []  # (arrival wall time, message)
        probe.node.create_subscription(CraneState, "/crane/state_truth", lambda m: truth.append((time.time(), m)),
                                       5000)
        diag: dict[str, dict[str, str]] = {}

        def on_diag(arr) -> None:
            for st in arr.status:
                if st.name in (BRIDGE, PLANT):
                    diag[st.name] = {kv.key: kv.value for kv in st.values}
        probe.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 50)
        sway = probe.collect(SwayEstimate, "/crane/sway", 100)
        log: dict[str, list] = {"truth": [], "sway": [], "joints": [], "cmd": []}
        if a.log is not None:
            _log_topics(probe, log)
        client = probe.execute_move_client(h, timeout_s=120)
        probe.spin_until(lambda: truth and sway and sway[-1].valid and BRIDGE in diag, 90, "the stack up")
        period = 2 * math.pi / first_mode(a.crane)
        t_stop = time.monotonic() + 60.0 * a.minutes
        base_missed = int(diag[BRIDGE].get("missed_cycles", 0))
        base_trips = int(diag[BRIDGE].get("trips", 0))
        goal = a.a
        print(f"crane {a.crane}, zvd + {a.law} between {a.a} and {a.b} m through the bridge, {a.minutes:g} min; "
              f"logs {h.log_dir}", flush=True)
        print(" cycle   goal  result                     final_mm  residual_deg  missed  trips", flush=True)
        while time.monotonic() < t_stop:
            missed0, trips0 = int(diag[BRIDGE].get("missed_cycles", 0)), int(diag[BRIDGE].get("trips", 0))
            fut = client.send_goal_async(ExecuteMove.Goal(method="zvd", goal_trolley=goal,
                                                            position_tolerance=a.tolerance, preempt=True))
            probe.spin_until(fut.done, 60, "goal response")
            res = fut.result().get_result_async()
            probe.spin_until(res.done, 180, "the move result")
            t_end = time.time()
            # judged on the truth's stamps (the plant's time on the wall clock), not on arrival: a starved probe
            # receives a backlog, and arrival windows then held states of the move itself
            probe.spin_until(lambda: _s(truth[-1][1].header.stamp) > t_end + 3 * period, 60,
                             "3 periods after the move")
            after = [m for _, m in truth if t_end < _s(m.header.stamp) <= t_end + 3 * period]
            if a.log is not None:
                log["truth"] += [(_s(m.header.stamp), t, m.trolley, m.trolley_velocity, m.sway_x, m.sway_x_rate)
                                 for t, m in truth[:-10]]
            del truth[:-10]
            r = res.result().result
            row = {"goal": goal, "success": r.success, "message": r.message[:26],
                   "final_mm": 1e3 * (after[-1].trolley - goal) if after else math.nan,
                   "residual_deg": math.degrees(max(abs(m.sway_x) for m in after)) if after else math.nan,
                   "missed": int(diag[BRIDGE].get("missed_cycles", 0)) - missed0,
                   "trips": int(diag[BRIDGE].get("trips", 0)) - trips0}
            rows.append(row)
            print(f"{len(rows):6d} {goal:6.2f}  {row['message']:26} {row['final_mm']:+9.2f} {row['residual_deg']:13.4f} "
                  f"{row['missed']:7d} {row['trips']:6d}", flush=True)
            if r.message.startswith("rejected"):  # the controller in FAULT (or refusing): the campaign ends here
                print(f"campaign stopped: {r.message}", flush=True)
                break
            if row["trips"]:  # counted; reset so that the campaign goes on
                probe.call(probe.wait_for_service(Trigger, "/crane/drive/reset_fault", 10), Trigger.Request())
            goal = a.b if goal == a.a else a.a
        if a.log is not None:
            import numpy as np

            np.savez(a.log, **{k: np.array(v, float) for k, v in log.items()})
            print(f"log: {a.log}")
        cycles = int(diag[BRIDGE].get("cycles", 0))
        missed = int(diag[BRIDGE].get("missed_cycles", 0)) - base_missed
        trips = int(diag[BRIDGE].get("trips", 0)) - base_trips
        finals = [abs(r["final_mm"]) for r in rows if math.isfinite(r["final_mm"])]
        resid = [r["residual_deg"] for r in rows if math.isfinite(r["residual_deg"])]
        print(f"\n{len(rows)} moves; reached (truth within {a.tolerance * 1e3:g} mm): "
              f"{sum(f <= a.tolerance * 1e3 for f in finals)}/{len(rows)}; controller success "
              f"{sum(r['success'] for r in rows)}/{len(rows)}")
        if finals:
            print(f"|final error| mm: median {statistics.median(finals):.2f}, max {max(finals):.2f}; residual deg: "
                  f"median {statistics.median(resid):.4f}, max {max(resid):.4f}")
        print(f"bridge: {cycles} cycles, {missed} missed during the campaign "
              f"({100.0 * missed / max(cycles, 1):.2f} % of all cycles), {trips} drive trips; round trip p99 "
              f"{diag[BRIDGE].get('round_trip_p99_ms')} ms; vfd_sim lag resets {diag.get(PLANT, {}).get('lag_resets')}")
        return 0
    finally:
        if probe is not None:
            probe.close()
        h.stop_all()
        release_domain(h.domain_id)


if __name__ == "__main__":
    raise SystemExit(main())
