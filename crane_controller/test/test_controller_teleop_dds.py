"""teleop_keyboard in a real terminal (a pseudo-terminal): the keys typed become the Joy it publishes on
/crane/joy at its rate — deadman, deflection steps, microspeed, an anti-sway press — and q publishes the released
stick before it exits 0; without a terminal it exits 2 with the reason."""
import os
import pty
import select
import subprocess
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from sensor_msgs.msg import Joy  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CRANE = ROOT / "crane"
pytestmark = pytest.mark.dds


def _drain(fd) -> bytes:
    """What the teleop wrote to its terminal so far (a terminal is read, as a person's is)."""
    out = b""
    while select.select([fd], [], [], 0.05)[0]:
        try:
            chunk = os.read(fd, 4096)
        except OSError:  # the other side closed
            break
        if not chunk:
            break
        out += chunk
    return out


def _type(fd, data: bytes, ros, pause: float = 0.3) -> bytes:
    os.write(fd, data)
    ros.spin_for(pause)
    return _drain(fd)


def test_keys_become_joy_and_quit_releases(harness, ros):
    joy = ros.collect(Joy, "/crane/joy", 100)
    master, slave = pty.openpty()
    proc = subprocess.Popen([str(CRANE), "run", "crane_controller", "teleop_keyboard", "--ros-args", "-p",
                             "rate_hz:=50.0"], stdin=slave, stdout=slave, stderr=slave, env=harness.env(),
                            cwd=str(ROOT), start_new_session=True)
    os.close(slave)
    out = b""
    try:
        ros.spin_until(lambda: len(joy) >= 5, 60, "the teleop's Joy")
        out += _drain(master)
        first = joy[-1]
        assert list(first.axes) == [0.0, 0.0, 0.0] and list(first.buttons) == [0, 0, 0]
        out += _type(master, b"\x1b[C", ros)  # an arrow before the deadman: nothing moves
        assert joy[-1].axes[0] == 0.0
        out += _type(master, b" \x1b[C\x1b[C\x1b[Am", ros)  # deadman on, trolley +0.5, bridge +0.25, microspeed
        n = len(joy)
        out += _type(master, b"a", ros)  # one press of the anti-sway toggle: exactly one message with the button down
        last = joy[-1]
        assert list(last.axes) == [0.5, 0.25, 0.0] and list(last.buttons) == [1, 1, 0], last
        assert sum(m.buttons[2] for m in joy[n:]) == 1
        stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in joy]
        # the teleop publishes on a 20 ms grid (a tick late by d < one period keeps the grid, so the next gap is
        # period - d; later than that, the grid restarts): any two consecutive gaps add up to >= one period. rate_hz
        # 50 took effect and is never exceeded: the shortest such pair is in [20, 50) ms (the default 20 Hz gives
        # >= 50 ms); a loaded machine makes pairs longer, not shorter - the mean rate is not asserted
        pairs = sorted(b - a for a, b in zip(stamps, stamps[2:]))
        assert 0.9 * 0.02 <= pairs[0] < 0.05, pairs[:5]
        os.write(master, b"q")
        assert proc.wait(timeout=20) == 0
        ros.spin_for(0.3)
        assert list(joy[-1].axes) == [0.0, 0.0, 0.0] and list(joy[-1].buttons) == [0, 0, 0]
        out += _drain(master)
        assert b"press space first" in out and b"DEADMAN ON" in out  # the status line a person sees
        assert b"released, bye" in out, out[-500:]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, 9)
            proc.wait()
        os.close(master)


def test_without_a_terminal_it_exits_2(harness):
    r = subprocess.run([str(CRANE), "run", "crane_controller", "teleop_keyboard"], stdin=subprocess.DEVNULL,
                       capture_output=True, text=True, env=harness.env(), cwd=str(ROOT), timeout=60)
    assert r.returncode == 2 and "stdin is not a terminal" in r.stderr, (r.returncode, r.stderr[-500:])
