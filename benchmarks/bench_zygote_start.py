"""CPU of one node process start, executed (a new interpreter, what `./crane run` and `ros2 run` do) against forked
from the test harness's fork server (crane_testing.zygote, `./crane test`'s default): each start runs the node
until its first log line ("... ready" or its start-up line), then stops it with SIGINT, as the harness does.

Run: ./crane shell -c "python benchmarks/bench_zygote_start.py [--node crane_planner/planner_node] [--starts 8]"
The two ways alternate start by start, one node at a time on a ROS_DOMAIN_ID of the benchmark's own (LOCALHOST
discovery), so both see the same load. CPU: crane_testing.suite_cpu.children_cpu_s (RUSAGE_CHILDREN, plus the
server's wait4 account of this process for a forked one). Prints figures; never fails on timing.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"


class StartFailed(Exception):
    """The node did not come up (a wrong name, a bad parameter): no figure to give."""


def one_start(harness, package: str, executable: str, params: dict, forked: bool) -> tuple[float, float]:
    """(CPU s, wall s to the first log line) of one start and stop."""
    from crane_testing.suite_cpu import children_cpu_s

    os.environ["CRANE_ZYGOTE"] = "1" if forked else "0"
    c0, w0 = children_cpu_s(), time.monotonic()
    proc = harness.start(package, executable, params=params)
    deadline = time.monotonic() + 60
    while "[INFO]" not in proc.log() and proc.alive() and time.monotonic() < deadline:
        time.sleep(0.01)
    wall = time.monotonic() - w0
    if "[INFO]" not in proc.log():
        harness.stop(proc)
        raise StartFailed(f"{package}/{executable} logged no line (exit {proc.popen.poll()}): {proc.tail(5)!r}")
    harness.stop(proc)
    deadline = time.monotonic() + 2  # the server writes the account right after the exit status
    while forked and children_cpu_s() == c0 and time.monotonic() < deadline:
        time.sleep(0.01)
    return children_cpu_s() - c0, wall


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--node", default="crane_planner/planner_node", help="PACKAGE/EXECUTABLE")
    ap.add_argument("--param", action="append", default=["crane=hoang_lab"], help="NAME=VALUE (repeatable)")
    ap.add_argument("--starts", type=int, default=8, help="starts of each way")
    args = ap.parse_args()
    if args.starts < 1 or "/" not in args.node:
        print("bench_zygote_start: --starts >= 1 and --node PACKAGE/EXECUTABLE", file=sys.stderr)
        return 2
    from crane_testing.harness import Harness, domain_for, release_domain

    package, executable = args.node.split("/", 1)
    params = dict(p.split("=", 1) for p in args.param)
    domain = domain_for("bench_zygote_start")
    harness = Harness(domain_id=domain, log_dir=Path(tempfile.mkdtemp(prefix="bench-zygote-")))
    got: dict[str, list[tuple[float, float]]] = {"executed": [], "forked": []}
    try:
        one_start(harness, package, executable, params, forked=True)  # the server imports the node's modules once
        for _ in range(args.starts):
            for way in ("executed", "forked"):
                got[way].append(one_start(harness, package, executable, params, forked=way == "forked"))
    except StartFailed as exc:
        print(f"bench_zygote_start: {exc}", file=sys.stderr)
        return 2
    finally:
        harness.stop_all()
        release_domain(domain)
    print(f"{args.node}, {args.starts} starts each (alternating), load {os.getloadavg()[0]:.1f}")
    for way, rows in got.items():
        cpu, wall = [r[0] for r in rows], [r[1] for r in rows]
        print(f"  {way:9s} CPU per start median {statistics.median(cpu):.3f} s (min {min(cpu):.3f}), "
              f"to the first log line {statistics.median(wall):.2f} s")
    ratio = statistics.median(r[0] for r in got["executed"]) / max(statistics.median(r[0] for r in got["forked"]),
                                                                   1e-9)
    print(f"  executed / forked CPU: {ratio:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
