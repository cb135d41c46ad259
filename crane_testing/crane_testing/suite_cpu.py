"""pytest plugin: the CPU each test costs — its own process plus the children it reaped (the nodes it started
and stopped, executed or forked by ./crane test's fork server) — one JSON line per test, for the suite's time
budget (docs/performance.md "Test suite and start-up"). CPU is far less load-dependent than wall time on a
shared machine.

    CRANE_TEST_CPU_OUT=/tmp/cpu.jsonl ./crane test -p crane_testing.suite_cpu

A module-scoped stack is reaped in the module's last test, so sum by module (``python -m
crane_testing.suite_cpu /tmp/cpu.jsonl`` prints the totals and the costliest modules).
"""
from __future__ import annotations

import collections
import json
import os
import resource
import sys
import time

import pytest


def children_cpu_s() -> float:
    """CPU s of this process's ended children so far, the node processes the fork server forked for it and the
    tools it ran included (crane_testing.zygote, "CPU accounting")."""
    from .zygote import account_cpu_s

    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return kids.ru_utime + kids.ru_stime + account_cpu_s()


def _cpu() -> tuple[float, float]:
    """(own, children) CPU s so far."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    return own.ru_utime + own.ru_stime, children_cpu_s()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    out = os.environ.get("CRANE_TEST_CPU_OUT")
    s0, c0 = _cpu()
    w0 = time.monotonic()
    yield
    if out:
        s1, c1 = _cpu()
        with open(out, "a") as f:
            f.write(json.dumps({"id": item.nodeid, "self": s1 - s0, "children": c1 - c0,
                                "wall": time.monotonic() - w0, "end": time.time(),
                                "worker": os.environ.get("PYTEST_XDIST_WORKER", "main")}) + "\n")


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m crane_testing.suite_cpu FILE.jsonl", file=sys.stderr)
        return 2
    try:
        rows = [json.loads(line) for line in open(argv[0]) if line.strip()]
    except (OSError, ValueError) as exc:
        print(f"suite_cpu: cannot read {argv[0]}: {exc}", file=sys.stderr)
        return 2
    by_module: dict[str, float] = collections.Counter()
    for r in rows:
        by_module[r["id"].split("::")[0]] += r["self"] + r["children"]
    print(f"{len(rows)} tests: {sum(r['self'] for r in rows):.0f} s own + {sum(r['children'] for r in rows):.0f} s "
          f"children = {sum(by_module.values()):.0f} s CPU")
    for mod, cpu in sorted(by_module.items(), key=lambda kv: -kv[1])[:25]:
        print(f"{cpu:8.1f} s  {mod}")
    _print_workers(rows)
    return 0


def _print_workers(rows: list[dict]) -> None:
    """Per xdist worker: busy (wall summed over its tests), its span, and when it ran out of work before the
    phase's last test ended (the packing's idle tail)."""
    rows = [r for r in rows if "end" in r]
    if not rows:
        return
    workers: dict[str, list[dict]] = collections.defaultdict(list)
    for r in rows:
        workers[r.get("worker", "main")].append(r)
    t_end = max(r["end"] for r in rows)
    for w, rs in sorted(workers.items()):
        start = min(r["end"] - r["wall"] for r in rs)
        last = max(r["end"] for r in rs)
        busy = sum(r["wall"] for r in rs)
        print(f"worker {w}: {len(rs)} tests, busy {busy:.0f} s of its {last - start:.0f} s span, done "
              f"{t_end - last:.0f} s before the last test ended")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
