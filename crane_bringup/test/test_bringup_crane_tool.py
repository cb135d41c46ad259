"""The ./crane workspace tool's contract: run errors exit 2 with the valid choices."""
import os
import subprocess

from crane_testing.harness import CRANE, run_tool


def _run(*args):
    return subprocess.run([str(CRANE), *args], capture_output=True, text=True, timeout=60)


def test_unknown_package_lists_packages():
    r = _run("run", "no_such_pkg", "x")
    assert r.returncode == 2
    assert "unknown package 'no_such_pkg'" in r.stderr
    assert "crane_bringup:" in r.stderr and "topic_echo" in r.stderr


def test_unknown_executable_lists_executables():
    r = _run("run", "crane_bringup", "no_such_exe")
    assert r.returncode == 2
    assert "has no executable 'no_such_exe'" in r.stderr
    assert "topic_pub" in r.stderr


def test_run_without_arguments_is_usage_error():
    r = _run("run")
    assert r.returncode == 2 and "usage" in r.stderr


def test_tool_exports_localhost_discovery():
    r = _run("shell", "-c", "echo $ROS_AUTOMATIC_DISCOVERY_RANGE")
    assert r.returncode == 0 and r.stdout.strip().splitlines()[-1] == "LOCALHOST"


def test_a_bad_worker_count_exits_2_before_anything_runs():
    # run_tool: if the check ever went missing, the timeout would stop the nested suite with SIGINT, not orphan it
    r = run_tool([str(CRANE), "test"], timeout_s=60, env={**os.environ, "CRANE_TEST_WORKERS": "two"})
    assert r.returncode == 2 and "CRANE_TEST_WORKERS must be a whole number of workers, got 'two'" in r.stderr, \
        r.stderr[-2000:]
