"""crane_testing.suite_cpu: the per-test CPU lines of a pytest run, summed by module."""
import json
import subprocess
import sys

from crane_testing import suite_cpu


def test_a_run_with_the_plugin_writes_each_tests_cpu_and_main_sums_by_module(tmp_path, capsys):
    tests = tmp_path / "test_burn.py"
    tests.write_text("import subprocess, sys, time\n"
                     "def test_burns():\n    t = time.process_time()\n    while time.process_time() - t < 0.3: pass\n"
                     "def test_child():\n    subprocess.run([sys.executable, '-c', "
                     "'import time\\nt = time.process_time()\\nwhile time.process_time() - t < 0.3: pass'])\n")
    out = tmp_path / "cpu.jsonl"
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "crane_testing.suite_cpu", "-p", "no:cacheprovider",
                        str(tests)], env={**__import__("os").environ, "CRANE_TEST_CPU_OUT": str(out)},
                       capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = {json.loads(line)["id"].split("::")[1]: json.loads(line) for line in out.read_text().splitlines()}
    assert rows["test_burns"]["self"] >= 0.29 and rows["test_burns"]["children"] < 0.05
    assert rows["test_child"]["children"] >= 0.29  # the reaped child's CPU is the test's
    assert suite_cpu.main([str(out)]) == 0
    assert "2 tests" in capsys.readouterr().out
    assert suite_cpu.main([str(tmp_path / "missing.jsonl")]) == 2
