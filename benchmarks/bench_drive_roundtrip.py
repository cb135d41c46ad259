"""Round trip of one drive_bridge cycle (write the references + read everything: each drive's status block and
the hook IMU FIFO) against vfd_sim's PLC on 127.0.0.1, and the share of missed 40 ms cycles over a bounded run;
both request layouts in the same run: ``image`` (one function-23 request to the PLC image, unit 255) and ``units``
(one per device, the old way), alternating every --block cycles so both see the same load.

The PLC (crane_sim's plant stepped in real time behind the pymodbus server, exactly what vfd_sim serves, without
its DDS side) runs in a child process; this process runs the bridge core (crane_drive.core.BridgeCore over
crane_drive.link.ModbusLink) on a fixed-rate 40 ms schedule with a 0.3 m/s trolley command. A cycle is missed
when it starts a whole period or more after its slot (the slot is skipped), or when it fails.

Run: ./crane shell -c "python benchmarks/bench_drive_roundtrip.py [--duration-s 20] [--period-s 0.04]
[--crane industrial_overhead_5t] [--layout both|image|units]"   (issue 18's figure is --duration-s 600)
Goal (issue 18): p99 <= 5 ms on loopback; < 1 % missed cycles over 10 minutes. Prints figures and the load
average (os.getloadavg, before and after); never fails on timing.
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import socket
import time
from dataclasses import replace


def _plc_process(crane: str, port: int, ready, stop) -> None:
    from crane_drive_sim.plc import CranePlc
    from crane_drive_sim.server import PlcServer
    from crane_sim.simulator import CraneSimulator, SimConfig

    sim = CraneSimulator(SimConfig(crane=crane, control_period=0.01))
    plc = CranePlc(sim)
    server = PlcServer(plc, port)
    server.start()
    ready.set()
    t0 = time.monotonic()
    while not stop.is_set():
        now = time.monotonic()
        while sim.t + 0.01 <= now - t0:
            plc.step(now)
        time.sleep(0.002)
    server.stop()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _figures(rtts: list[float]) -> str:
    if not rtts:
        return "no successful cycle"
    rtts = sorted(rtts)

    def q(p: float) -> float:
        return rtts[min(len(rtts) - 1, int(p * len(rtts)))] * 1e3

    return f"p50 {q(0.5):.2f} ms, p90 {q(0.9):.2f} ms, p99 {q(0.99):.2f} ms, max {rtts[-1] * 1e3:.2f} ms"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=20.0, help="length of the run (default 20 s; bounded)")
    ap.add_argument("--period-s", type=float, default=0.04, help="bridge cycle (default 0.04 s)")
    ap.add_argument("--crane", default="industrial_overhead_5t")
    ap.add_argument("--layout", choices=("both", "image", "units"), default="both",
                    help="request layout; both (default): alternate every --block cycles")
    ap.add_argument("--block", type=int, default=25, help="cycles per layout before switching (--layout both)")
    a = ap.parse_args()
    if not 0 < a.duration_s <= 3600 or not 0.005 <= a.period_s <= 1.0 or a.block < 1:
        ap.error("--duration-s must be in (0, 3600], --period-s in [0.005, 1], --block >= 1")
    from crane_drive.bridge_node import axis_specs
    from crane_drive.core import BridgeConfig, BridgeCore
    from crane_drive.link import ModbusLink

    layouts = ("image", "units") if a.layout == "both" else (a.layout,)
    load0 = os.getloadavg()
    port = _free_port()
    ctx = mp.get_context("spawn")
    ready, stop = ctx.Event(), ctx.Event()
    child = ctx.Process(target=_plc_process, args=(a.crane, port, ready, stop), daemon=True)
    child.start()
    try:
        if not ready.wait(60):
            print("the PLC process did not start")
            return 1
        link = ModbusLink("127.0.0.1", port, 0.2)
        core = BridgeCore(BridgeConfig(axis_specs(a.crane), cycle_period_s=a.period_s, layout=layouts[0]), link,
                          time.time)
        ok, msg = core.configure(time.time())
        if not ok or not core.activate(time.time())[0]:
            print(f"configure/activate failed: {msg}")
            return 1
        stats = {name: {"rtts": [], "missed": 0, "failed": 0, "slots": 0, "requests": 0, "imu": 0}
                 for name in layouts}
        start = time.monotonic()
        slot = 0
        while time.monotonic() - start < a.duration_s:
            layout = layouts[(slot // a.block) % len(layouts)]
            if core.cfg.layout != layout:
                core.cfg = replace(core.cfg, layout=layout)
            st = stats[layout]
            due = start + slot * a.period_s
            now = time.monotonic()
            if now < due:
                time.sleep(due - now)
            late = time.monotonic() - due
            if late >= a.period_s:
                skipped = int(late / a.period_s)
                st["missed"] += skipped
                st["slots"] += skipped
                slot += skipped
            wall = time.time()
            core.on_cmd(True, {"trolley": 0.3 if (slot // 200) % 2 == 0 else -0.3}, wall, wall)
            n = link.requests
            res = core.cycle(wall)
            st["requests"] += link.requests - n
            if res.ok:
                st["rtts"].append(res.rtt_s)
                st["imu"] += len(res.imu)
            else:
                st["failed"] += 1
            st["slots"] += 1
            slot += 1
        elapsed = time.monotonic() - start
    finally:
        stop.set()
        child.join(5)
        if child.is_alive():
            child.terminate()
    load1 = os.getloadavg()
    print(f"crane {a.crane}: {len(core.axes)} drives + hook IMU, {a.period_s * 1e3:.0f} ms cycle, {elapsed:.1f} s, "
          f"{slot} slots; load average (1/5/15 min) before {load0[0]:.2f}/{load0[1]:.2f}/{load0[2]:.2f}, after "
          f"{load1[0]:.2f}/{load1[1]:.2f}/{load1[2]:.2f}")
    for name, st in stats.items():
        slots = max(1, st["slots"])
        cycles = max(1, st["slots"] - st["missed"])
        print(f"{name:5s}: round trip (write refs + read all) {_figures(st['rtts'])}  (goal p99 <= 5 ms); "
              f"{st['requests'] / cycles:.2f} requests per cycle")
        print(f"       missed cycles: {st['missed']} skipped + {st['failed']} failed of {st['slots']} = "
              f"{100 * (st['missed'] + st['failed']) / slots:.2f} %  (goal < 1 %); IMU samples {st['imu']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
