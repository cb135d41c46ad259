"""crane_testing.harness.run_tool, the test suite's way to run a tool that starts nodes of its own: the result
of subprocess.run, and on a timeout the tool gets SIGINT and time to clean up (stop its nodes) before it is
killed; one that ignores SIGINT is killed after stop_wait_s. The exception goes on either way."""
import subprocess
import sys
import time

import pytest

from crane_testing.harness import run_tool

CLEANS_UP = """
import signal, sys, time
def stop(*_):
    time.sleep(0.3)  # stopping its nodes
    open(sys.argv[1], "w").write("stopped")
    sys.exit(130)
signal.signal(signal.SIGINT, stop)
print("running", flush=True)
time.sleep(60)
"""


def test_the_result_is_subprocess_runs():
    out = run_tool([sys.executable, "-c", "import sys; print('out'); print('err', file=sys.stderr); sys.exit(3)"],
                   timeout_s=30)
    assert (out.returncode, out.stdout, out.stderr) == (3, "out\n", "err\n")


def test_a_timeout_gives_the_tool_sigint_and_time_to_clean_up(tmp_path):
    marker = tmp_path / "marker"
    t0 = time.monotonic()
    with pytest.raises(subprocess.TimeoutExpired):
        run_tool([sys.executable, "-c", CLEANS_UP, str(marker)], timeout_s=2.0)
    assert marker.read_text() == "stopped"  # its handler ran to the end: it was not killed
    assert time.monotonic() - t0 < 30


def test_a_tool_that_ignores_sigint_is_killed_after_stop_wait_s():
    t0 = time.monotonic()
    with pytest.raises(subprocess.TimeoutExpired):
        run_tool([sys.executable, "-c", "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                  "time.sleep(60)"], timeout_s=1.0, stop_wait_s=1.0)
    assert time.monotonic() - t0 < 20
