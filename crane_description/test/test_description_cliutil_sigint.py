"""cliutil's Ctrl-C helpers: count_sigint keeps Ctrl-C a KeyboardInterrupt and counts it (also where the shell
left SIGINT ignored), and interrupted_in_binding takes the RuntimeError/TypeError that a KeyboardInterrupt
becomes inside rclpy's pybind11 code for a Ctrl-C only after one was counted, and so does interrupt_exits_130."""
import subprocess
import sys

SCRIPT = """
import os, signal
from crane_description.cliutil import count_sigint, interrupt_exits_130, interrupted_in_binding

@interrupt_exits_130("tool", message=None)
def tool(argv):
    raise RuntimeError("Unable to convert call argument")

signal.signal(signal.SIGINT, signal.SIG_IGN)  # a background job's inherited 'ignore'
assert not interrupted_in_binding(RuntimeError("Unable to convert call argument"))
try:
    tool(None)
    raise SystemExit("a RuntimeError without a Ctrl-C was taken as one")
except RuntimeError:
    pass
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
assert tool(None) == 130  # after a counted Ctrl-C, the disguise exits 130
print("ok")
"""


def test_ctrl_c_is_counted_and_recognised_in_disguise():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stdout + out.stderr
