"""The harness's fork server (crane_testing.zygote, CRANE_ZYGOTE=1): a forked node is the process an executed
one would be — its own session, its log, the request's environment (it talks on the harness's domain), its exit
status (a code, or minus the signal that killed it) — and a program that is not a console script of this
interpreter is executed as before."""
import os
import signal
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from crane_testing import zygote  # noqa: E402
from crane_testing.harness import ROOT  # noqa: E402

pytestmark = pytest.mark.dds


def _stat(pid: int) -> list[str]:
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def _forked_by_the_server(pid: int) -> bool:
    parent = int(_stat(pid)[1])
    return b"crane_testing.zygote" in Path(f"/proc/{parent}/cmdline").read_bytes()


def test_entry_point_of_an_installed_script():
    script = ROOT / "install" / "crane_bringup" / "lib" / "crane_bringup" / "topic_echo"
    assert zygote.entry_point(str(script)) == "crane_bringup.topic_tools:echo_main"
    assert zygote.entry_point(str(ROOT / "crane")) is None  # a bash script: executed
    assert zygote.entry_point(str(ROOT / "no-such-program")) is None


def test_a_forked_node_talks_on_the_domain_exits_with_its_code_and_dies_by_signal(harness, monkeypatch):
    monkeypatch.setenv("CRANE_ZYGOTE", "1")
    echo = harness.start("crane_bringup", "topic_echo", "/zygote/state", "crane_msgs/msg/CraneState",
                         "--count", "1", "--json", "--timeout-s", "30")
    pub = harness.start("crane_bringup", "topic_pub", "/zygote/state", "crane_msgs/msg/CraneState",
                        "{trolley: 0.75}", "--rate", "20")
    for proc in (echo, pub):
        assert _forked_by_the_server(proc.pid), proc.pid
        comm = Path(f"/proc/{proc.pid}/comm")
        deadline = time.monotonic() + 10  # the child names itself and calls setsid() first thing after the fork
        while (int(_stat(proc.pid)[3]) != proc.pid or comm.read_text().strip() != proc.name[:15]) and \
                time.monotonic() < deadline:
            time.sleep(0.01)
        assert int(_stat(proc.pid)[3]) == proc.pid  # its own session (stopped with a signal to its group)
        assert comm.read_text().strip() == proc.name[:15]  # named in ps and top
    assert harness.wait_exit(echo, timeout_s=40) == 0, echo.tail()  # it heard pub: same domain, same range
    assert '"trolley": 0.75' in echo.log()
    os.killpg(pub.pid, signal.SIGKILL)
    assert harness.wait_exit(pub, timeout_s=10) == -signal.SIGKILL
    bad = harness.start("crane_bringup", "topic_echo", "/zygote/state", "no_such/msg/Type", "--count", "1")
    assert harness.wait_exit(bad, timeout_s=30) == 2, bad.tail()  # a usage error: exit 2, the reason in its log
    assert "no_such" in bad.log()


def test_without_the_switch_or_for_another_program_processes_are_executed(harness, monkeypatch):
    monkeypatch.setenv("CRANE_ZYGOTE", "0")
    proc = harness.start("crane_bringup", "topic_echo", "/zygote/none", "crane_msgs/msg/CraneState",
                         "--count", "1", "--timeout-s", "0.5")
    assert not _forked_by_the_server(proc.pid)
    harness.wait_exit(proc, timeout_s=30)
    monkeypatch.setenv("CRANE_ZYGOTE", "1")
    assert zygote.client() is not None
    assert zygote.client().spawn(["/bin/true"], dict(os.environ), str(ROOT), str(harness.log_dir / "t.log")) is None


def test_a_forked_process_cpu_goes_to_the_account_of_its_requester(harness, monkeypatch):
    """A forked node is the server's child, not the test's: its CPU (wait4's, at least what /proc showed just
    before it was killed) is kept in the requester's account, which crane_testing.suite_cpu reads, and in no
    other account."""
    monkeypatch.setenv("CRANE_ZYGOTE", "1")
    own = zygote.account()  # the pytest plugin's: this worker's PID
    monkeypatch.setenv("CRANE_ZYGOTE_ACCOUNT", f"zygote-test-{os.getpid()}")
    before, before_own = zygote.account_cpu_s(), zygote.account_cpu_s(own)
    pub = harness.start("crane_bringup", "topic_pub", "/zygote/cpu", "crane_msgs/msg/CraneState", "{trolley: 1.0}",
                        "--rate", "200")
    assert _forked_by_the_server(pub.pid)
    tick = os.sysconf("SC_CLK_TCK")

    def cpu() -> float:
        f = _stat(pub.pid)
        return (int(f[11]) + int(f[12])) / tick
    deadline = time.monotonic() + 30
    while cpu() < 0.1 and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(pub.pid, signal.SIGSTOP)  # no CPU between this reading and the kill
    seen = cpu()
    assert seen >= 0.1, seen
    os.killpg(pub.pid, signal.SIGKILL)
    assert harness.wait_exit(pub, timeout_s=10) == -signal.SIGKILL
    status = Path(zygote.client().status_dir) / str(pub.pid)
    assert float(status.read_text().split()[1]) >= seen - 0.011  # /proc's and wait4's clocks: one tick apart
    deadline = time.monotonic() + 2  # the account is written right after the status
    while zygote.account_cpu_s() - before < seen - 0.011 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert zygote.account_cpu_s() - before >= seen - 0.011
    assert zygote.account_cpu_s(own) == before_own
