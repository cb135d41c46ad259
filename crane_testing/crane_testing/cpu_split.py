"""CPU placement for ``./crane test``'s two phases run at once: a command pinned to some CPUs, and a command
pinned to others that, when it ends, gives a whole process tree every CPU back.

On a machine with two or more CPUs ``./crane test`` runs the wall-clock tests (phase 2, ``-m alone``) pinned to
the last CPU, with nothing beside them there, and every other test (phase 1) pinned to the other CPUs; when
phase 2 ends, phase 1's processes (its pytest-xdist workers and every node they started) are widened to all
CPUs. Phase 2 keeps the CPU its wall-clock bounds need, and its ~100 s no longer come after phase 1's
(docs/performance.md, "Test suite").

    python -m crane_testing.cpu_split pin CPUS -- CMD [ARGS...]
        exec CMD pinned to CPUS (e.g. ``0``, ``0-2``, ``0,3``)
    python -m crane_testing.cpu_split run CPUS --widen-tree PID -- CMD [ARGS...]
        run CMD pinned to CPUS with SIGINT at its default (a background job of a script has it ignored, and
        pytest must see a Ctrl-C to stop its nodes); when it ends, give PID and every descendant of it the CPUs
        this tool started with; exit with CMD's exit code

Exit 2 with the reason for bad arguments. Linux only (``os.sched_setaffinity``, ``/proc``).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

USAGE = ("usage: python -m crane_testing.cpu_split pin CPUS -- CMD [ARGS...]\n"
         "       python -m crane_testing.cpu_split run CPUS --widen-tree PID -- CMD [ARGS...]")


def online_cpus() -> set[int]:
    """The CPUs the machine has online (``/sys/devices/system/cpu/online``, e.g. ``0-1``); every CPU up to
    ``os.cpu_count()`` where that file is missing."""
    try:
        return parse_cpu_list(Path("/sys/devices/system/cpu/online").read_text().strip())
    except (OSError, ValueError):
        return set(range(os.cpu_count() or 1))


def parse_cpus(text: str) -> set[int]:
    """:func:`parse_cpu_list`, and a ValueError for CPUs the machine does not have online. (Not checked against
    this process's own affinity: a pinned process may pin its children to other CPUs.)"""
    cpus = parse_cpu_list(text)
    missing = cpus - online_cpus()
    if missing:
        raise ValueError(f"CPU list '{text}': CPUs {sorted(missing)} are not online "
                         f"(this machine has {sorted(online_cpus())})")
    return cpus


def parse_cpu_list(text: str) -> set[int]:
    """``"0-2,5"`` → {0, 1, 2, 5} (the kernel's CPU list format); ValueError naming the bad part."""
    cpus: set[int] = set()
    for part in text.split(","):
        lo, sep, hi = part.strip().partition("-")
        if not lo.isdigit() or (sep and not hi.isdigit()):
            raise ValueError(f"CPU list '{text}': '{part}' is not N or N-M")
        first, last = int(lo), int(hi) if sep else int(lo)
        if last < first:
            raise ValueError(f"CPU list '{text}': range '{part}' runs backwards")
        cpus.update(range(first, last + 1))
    return cpus


def descendants(root: int) -> list[int]:
    """Every living descendant of ``root``, parents before their children, read from /proc."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:  # the process ended while we looked
            continue
        ppid = int(text.rsplit(")", 1)[1].split()[1])
        children.setdefault(ppid, []).append(int(stat.parent.name))
    out, todo = [], list(children.get(root, []))
    while todo:
        pid = todo.pop(0)
        out.append(pid)
        todo.extend(children.get(pid, []))
    return out


def widen(root: int, cpus: set[int]) -> int:
    """Give ``root`` and every descendant ``cpus``; twice, for the processes forked during the first walk from a
    parent that still had the old set. Returns how many processes were changed."""
    changed: set[int] = set()
    for _ in range(2):
        for pid in [root, *descendants(root)]:
            try:
                if os.sched_getaffinity(pid) != cpus:
                    os.sched_setaffinity(pid, cpus)
                    changed.add(pid)
            except OSError:  # ended meanwhile, or not ours to change
                pass
    return len(changed)


def _exec(cmd: list[str]) -> int:
    try:
        os.execvp(cmd[0], cmd)
    except OSError as exc:
        print(f"cpu_split: cannot run {cmd[0]}: {exc}", file=sys.stderr)
    return 2


def main(argv: list[str]) -> int:
    if "--" not in argv or argv[0] not in ("pin", "run"):
        print(USAGE, file=sys.stderr)
        return 2
    split = argv.index("--")
    opts, cmd = argv[:split], argv[split + 1:]
    if not cmd:
        print(f"cpu_split: no command after --\n{USAGE}", file=sys.stderr)
        return 2
    want = {"pin": 2, "run": 4}[opts[0]]
    if len(opts) != want or (opts[0] == "run" and (opts[2] != "--widen-tree" or not opts[3].isdigit())):
        print(USAGE, file=sys.stderr)
        return 2
    all_cpus = os.sched_getaffinity(0)
    try:
        cpus = parse_cpus(opts[1])
    except ValueError as exc:
        print(f"cpu_split: {exc}", file=sys.stderr)
        return 2
    if opts[0] == "pin":
        try:
            os.sched_setaffinity(0, cpus)
        except OSError as exc:  # e.g. CPUs a cgroup's cpuset does not give this process
            print(f"cpu_split: cannot pin to CPUs {sorted(cpus)}: {exc}", file=sys.stderr)
            return 2
        return _exec(cmd)
    root = int(opts[3])

    def child_setup() -> None:
        os.sched_setaffinity(0, cpus)
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    # this process waits for CMD whatever happens: a Ctrl-C reaches CMD (same process group) and ends it
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        rc = subprocess.call(cmd, preexec_fn=child_setup)
    except OSError as exc:
        print(f"cpu_split: cannot run {cmd[0]}: {exc}", file=sys.stderr)
        rc = 2
    widen(root, all_cpus)
    return rc if rc >= 0 else 128 - rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
