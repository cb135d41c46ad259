"""crane_testing.cpu_split (``./crane test`` runs its two phases at once with it): the CPU list parser, ``pin``
runs a command on exactly those CPUs, ``run`` pins its command and afterwards widens a whole process tree
(grandchildren included) back to every CPU, passes the exit code on, and refuses bad arguments with exit 2."""
import os
import subprocess
import sys
import time

import pytest

from crane_testing import cpu_split

# every online CPU, not this process's affinity: `./crane test` runs this module pinned to one CPU while its
# wall-clock phase has the other, and a pinned process may still give its children other CPUs
CPUS = sorted(cpu_split.online_cpus())
AFFINITY = "import os; print(sorted(os.sched_getaffinity(0)))"


def _unpinned() -> None:
    os.sched_setaffinity(0, set(CPUS))


def _tool(*args: str) -> subprocess.CompletedProcess:
    """The tool started on every CPU (as ./crane test starts it), whatever this test process is pinned to."""
    return subprocess.run([sys.executable, "-m", "crane_testing.cpu_split", *args], capture_output=True, text=True,
                          timeout=60, preexec_fn=_unpinned)


def test_parse_cpus_lists_and_ranges_and_names_the_bad_part():
    first = CPUS[0]
    assert cpu_split.parse_cpus(f"{first}") == {first}
    assert cpu_split.parse_cpus(",".join(map(str, CPUS))) == set(CPUS)
    assert cpu_split.parse_cpu_list("0-2,5") == {0, 1, 2, 5}
    if CPUS == list(range(CPUS[0], CPUS[-1] + 1)):
        assert cpu_split.parse_cpus(f"{CPUS[0]}-{CPUS[-1]}") == set(CPUS)
    for bad, says in [("a", "'a' is not N or N-M"), ("1-", "'1-' is not N or N-M"), ("3-1", "runs backwards"),
                      ("9999", "not online")]:
        with pytest.raises(ValueError, match=says):
            cpu_split.parse_cpus(bad)


def test_pin_runs_the_command_on_exactly_those_cpus():
    out = _tool("pin", str(CPUS[-1]), "--", sys.executable, "-c", AFFINITY)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == str([CPUS[-1]])


@pytest.mark.skipif(len(CPUS) < 2, reason="needs two CPUs to pin a tree to one and widen it")
def test_run_pins_the_command_then_widens_the_tree_and_passes_its_exit_code(tmp_path):
    # a pinned tree (a child with a grandchild) stands for phase 1; `run` stands for phase 2 and exits 3
    flag = tmp_path / "go"
    tree = subprocess.Popen([sys.executable, "-m", "crane_testing.cpu_split", "pin", str(CPUS[0]), "--",
                             sys.executable, "-c",
                             "import subprocess, sys, time; "
                             "subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)']); time.sleep(60)"])
    try:
        deadline = time.monotonic() + 30
        while len(cpu_split.descendants(tree.pid)) < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        family = [tree.pid, *cpu_split.descendants(tree.pid)]
        assert len(family) == 2 and all(os.sched_getaffinity(p) == {CPUS[0]} for p in family)
        out = _tool("run", str(CPUS[-1]), "--widen-tree", str(tree.pid), "--", sys.executable, "-c",
                    f"{AFFINITY}; open({str(flag)!r}, 'w').close(); raise SystemExit(3)")
        assert out.returncode == 3, out.stderr
        assert out.stdout.strip() == str([CPUS[-1]]) and flag.exists()
        assert all(os.sched_getaffinity(p) == set(CPUS) for p in family)
    finally:
        for pid in [*cpu_split.descendants(tree.pid), tree.pid]:
            try:
                os.kill(pid, 9)
            except ProcessLookupError:
                pass
        tree.wait(10)


def test_bad_arguments_exit_2_with_the_reason():
    for args, says in [((), "usage"), (("pin", "0"), "usage"), (("jump", "0", "--", "true"), "usage"),
                       (("pin", "0", "--"), "no command after --"), (("pin", "x", "--", "true"), "not N or N-M"),
                       (("run", "0", "--", "true"), "usage"), (("run", "0", "--widen-tree", "me", "--", "true"), "usage"),
                       (("pin", "0", "--", "/no/such/program"), "cannot run /no/such/program")]:
        out = _tool(*args)
        assert out.returncode == 2 and says in out.stderr and "Traceback" not in out.stderr, (args, out.stderr)
