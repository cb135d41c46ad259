"""The process harness: two processes exchange a crane_msgs message over DDS on loopback."""
import json
import os
import time

import pytest

pytest.importorskip("rclpy")


def _environ(pid: int, timeout_s: float = 10.0) -> dict:
    """The environment the process was exec'd with (waits until the harness's fork has exec'd)."""
    deadline = time.monotonic() + timeout_s
    while True:
        raw = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
        env = dict(kv.decode(errors="replace").split("=", 1) for kv in raw if b"=" in kv)
        if "ROS_DOMAIN_ID" in env or time.monotonic() > deadline:
            return env
        time.sleep(0.05)


def test_two_processes_exchange_crane_state(harness, monkeypatch):
    # executed, not forked by the zygote (crane_testing.zygote): /proc/<pid>/environ shows the environment of an
    # exec, and a forked process's is the fork server's
    monkeypatch.setenv("CRANE_ZYGOTE", "0")
    echo = harness.start("crane_bringup", "topic_echo", "/smoke/state", "crane_msgs/msg/CraneState",
                         "--count", "1", "--json", "--timeout-s", "30")
    pub = harness.start("crane_bringup", "topic_pub", "/smoke/state", "crane_msgs/msg/CraneState",
                        "{trolley: 1.25, sway_x: -0.0123, has_load_pendulum: true, header: {frame_id: girder}}",
                        "--rate", "20")
    # both run with the loopback-only discovery range and the module's own domain
    for proc in (echo, pub):
        env = _environ(proc.pid)
        assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
        assert env["ROS_DOMAIN_ID"] == str(harness.domain_id)
    assert harness.wait_exit(echo, timeout_s=40) == 0, echo.tail()
    harness.stop(pub)
    line = [ln for ln in echo.log().splitlines() if ln.startswith("{")][0]
    msg = json.loads(line)
    assert msg["trolley"] == 1.25
    assert msg["sway_x"] == -0.0123
    assert msg["has_load_pendulum"] is True
    assert msg["header"]["frame_id"] == "girder"


def test_probe_receives_from_a_process(harness, ros):
    from crane_msgs.msg import AxisCommand

    pub = harness.start("crane_bringup", "topic_pub", "/smoke/cmd", "crane_msgs/msg/AxisCommand",
                        "{mode: 2, trolley: 3.5}", "--rate", "20")
    msg = ros.wait_for_message(AxisCommand, "/smoke/cmd", timeout_s=20)
    assert msg.mode == AxisCommand.MODE_FORCE and msg.trolley == 3.5
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    harness.stop(pub)
    assert not pub.alive()


def test_bad_message_text_exits_2(harness):
    proc = harness.start("crane_bringup", "topic_pub", "/x", "crane_msgs/msg/CraneState", "{no_such_field: 1}")
    assert harness.wait_exit(proc, timeout_s=30) == 2
    assert "no field 'no_such_field'" in proc.log()
    proc = harness.start("crane_bringup", "topic_echo", "/x", "crane_msgs/msg/Nope")
    assert harness.wait_exit(proc, timeout_s=30) == 2
    assert "unknown interface type" in proc.log()


def test_dead_process_log_tail_is_reported(harness):
    proc = harness.start("crane_bringup", "topic_echo", "/x", "not-a-type")
    harness.wait_exit(proc, timeout_s=30)
    assert proc in harness.died()
    assert "bad interface type" in harness.report()


def test_consecutive_domains_skip_a_held_one_and_lock_each(tmp_path, monkeypatch):
    """run_scenario --jobs n takes CRANE_DOMAIN_BASE and uses base + 0..n-1: all n must be free and held. (Lock
    files in a folder of this test's own and IDs above the suite's 10..99, so nothing else can interfere.)"""
    import fcntl
    import tempfile

    from crane_testing.harness import consecutive_domains, domain_for, release_domain

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    held = domain_for("test_consecutive_domains/held", low=201, high=201)
    try:
        base = consecutive_domains("test_consecutive_domains", 3, low=200, high=204)
        assert base == 202  # 200..202 and 201..203 contain the held 201
        for d in range(base, base + 3):  # another process cannot take them while they are held
            with open(tmp_path / f"crane-ros-domain-{d}.lock", "w") as f:
                with pytest.raises(OSError):
                    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(RuntimeError, match="no 3 consecutive free"):
            consecutive_domains("test_consecutive_domains/2", 3, low=200, high=204)
        for d in range(base, base + 3):
            release_domain(d)
        assert consecutive_domains("test_consecutive_domains/3", 3, low=202, high=204) == 202  # given back
        for d in range(202, 205):
            release_domain(d)
    finally:
        release_domain(held)
