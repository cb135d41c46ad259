"""Round trip and missed cycles of the drive bridge as deployed: the vfd_sim and drive_bridge nodes as processes
(their DDS sides included: vfd_sim publishes state_truth every plant step, the bridge joint_states and every IMU
sample), a 50 Hz cmd stream as a controller's (trolley ±0.3 m/s, switching every 8 s), the figures from the
bridge's own /diagnostics (round_trip_p99_ms over its last 1500 cycles, missed_cycles, cycles) and vfd_sim's
(lag_resets, realtime_factor). bench_drive_roundtrip measures the bridge core alone against the PLC.

Run: ./crane shell -c "python benchmarks/bench_drive_nodes.py [--duration-s 60] [--layout image|units]
[--crane industrial_overhead_5t]"   Own ROS_DOMAIN_ID (loopback only); processes stopped by PID. Prints figures
and the load average; never fails on timing.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from crane_drive_sim.stack import free_port, plant_processes
from crane_testing.harness import Harness, RosProbe, domain_for, release_domain
from diagnostic_msgs.msg import DiagnosticArray

from crane_msgs.msg import AxisCommand

BRIDGE, PLANT = "crane_drive: drive_bridge", "crane_drive_sim: vfd_sim"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=60.0, help="measured time after start-up (default 60 s)")
    ap.add_argument("--crane", default="industrial_overhead_5t")
    ap.add_argument("--layout", choices=("image", "units"), default="image")
    a = ap.parse_args()
    if not 0 < a.duration_s <= 3600:
        ap.error("--duration-s must be in (0, 3600]")
    load0 = os.getloadavg()
    h = Harness(domain_id=domain_for("bench_drive_nodes"), log_dir=Path(tempfile.mkdtemp(prefix="bench-nodes-")))
    probe = None
    try:
        for p in plant_processes(a.crane, port=free_port(), bridge_params={"layout": a.layout}):
            h.start(p.package, p.executable, params=p.params)
        probe = RosProbe(h.domain_id)
        diag: dict[str, dict[str, str]] = {}

        def on_diag(arr) -> None:
            for st in arr.status:
                if st.name.startswith(BRIDGE) or st.name.startswith(PLANT):
                    diag[BRIDGE if st.name.startswith(BRIDGE) else PLANT] = {kv.key: kv.value for kv in st.values}
        probe.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 50)
        pub = probe.node.create_publisher(AxisCommand, "/crane/cmd", 10)
        probe.spin_until(lambda: BRIDGE in diag and int(diag[BRIDGE].get("cycles", 0)) > 0, 60, "the bridge up")
        start = time.monotonic()
        base = {k: int(diag[BRIDGE].get(k, 0)) for k in ("cycles", "missed_cycles")}
        next_cmd = start
        while time.monotonic() - start < a.duration_s + 1.0:
            now = time.monotonic()
            if now >= next_cmd:
                msg = AxisCommand(mode=AxisCommand.MODE_VELOCITY,
                                  trolley=0.3 if int((now - start) / 8.0) % 2 == 0 else -0.3)
                ns = time.time_ns()
                msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
                pub.publish(msg)
                next_cmd += 0.02
            probe.spin_for(max(0.0, min(0.02, next_cmd - time.monotonic())))
        b, v = diag[BRIDGE], diag.get(PLANT, {})
    finally:
        if probe is not None:
            probe.close()
        h.stop_all()
        release_domain(h.domain_id)
    load1 = os.getloadavg()
    cycles = int(b.get("cycles", 0)) - base["cycles"]
    missed = int(b.get("missed_cycles", 0)) - base["missed_cycles"]
    print(f"crane {a.crane}, layout {a.layout}, vfd_sim + drive_bridge nodes, {a.duration_s:g} s; load average "
          f"(1/5/15 min) before {load0[0]:.2f}/{load0[1]:.2f}/{load0[2]:.2f}, after "
          f"{load1[0]:.2f}/{load1[1]:.2f}/{load1[2]:.2f}")
    print(f"bridge: round trip p99 {b.get('round_trip_p99_ms')} ms (its last 1500 cycles; goal <= 5 ms), "
          f"{missed} missed of {cycles + missed} = {100 * missed / max(1, cycles + missed):.2f} % (goal < 1 %)")
    print(f"vfd_sim: lag resets {v.get('lag_resets')}, realtime factor {v.get('realtime_factor')}, "
          f"Modbus requests {v.get('modbus_requests')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
