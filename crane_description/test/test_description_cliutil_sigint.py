"""cliutil's Ctrl-C helpers: count_sigint keeps Ctrl-C a KeyboardInterrupt and counts it (also where the shell
left SIGINT ignored), and interrupted_in_binding takes the RuntimeError/TypeError that a KeyboardInterrupt
becomes inside rclpy's pybind11 code for a Ctrl-C only after one was counted."""
import subprocess
import sys

SCRIPT = """
import os, signal
from crane_description.cliutil import count_sigint, interrupted_in_binding
signal.signal(signal.SIGINT, signal.SIG_IGN)  # a background job's inherited 'ignore'
assert not interrupted_in_binding(RuntimeError("Unable to convert call argument"))
count_sigint()
try:
    os.kill(os.getpid(), signal.SIGINT)
    signal.pause() if hasattr(signal, "pause") else None
    raise SystemExit("no KeyboardInterrupt")
except KeyboardInterrupt:
    pass
assert interrupted_in_binding(RuntimeError("Unable to convert call argument"))
assert interrupted_in_binding(TypeError("x"))
assert not interrupted_in_binding(ValueError("x"))
print("ok")
"""


def test_ctrl_c_is_counted_and_recognised_in_disguise():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stdout + out.stderr
