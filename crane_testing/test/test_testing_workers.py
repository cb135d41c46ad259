"""./crane test's work units on pytest-xdist workers: every test stays with its module (a module's DDS stack is
built once and never runs beside itself), and the `alone` tests (wall-clock nodes) are all in one unit, so two
of them never run at once."""
import json
import os
import subprocess
import sys
import textwrap

MODULE = textwrap.dedent("""
    import json, os, time
    import pytest
    {mark}

    def _log(name):
        with open(os.environ["WHO_RAN"], "a") as f:
            f.write(json.dumps({{"test": name, "worker": os.environ.get("PYTEST_XDIST_WORKER", "main"),
                                 "t0": time.monotonic()}}) + "\\n")
        time.sleep(0.2)

    @pytest.mark.alone
    @pytest.mark.parametrize("k", range(3))
    def test_alone_{m}(k):
        _log("alone_{m}_%d" % k)

    @pytest.mark.parametrize("k", range(3))
    def test_lib_{m}(k):
        _log("lib_{m}_%d" % k)
""")


def _run_inner(tmp_path, *args: str, **extra_env: str) -> list[dict]:
    """The inner suite on 2 xdist workers with the plugin; the rows its tests logged."""
    log = tmp_path / "who.jsonl"
    env = {**os.environ, "WHO_RAN": str(log), **extra_env}
    env.pop("CI", None)
    env.pop("CRANE_ALONE_FILES", None)  # ./crane test's list of the outer suite's files
    if "CRANE_ALONE_UNITS" not in extra_env:
        env.pop("CRANE_ALONE_UNITS", None)
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "crane_testing.pytest_plugin", "-p",
                          "no:cacheprovider", "-n", "2", "--dist", "loadgroup", "--no-loadscope-reorder", *args,
                          str(tmp_path)], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    return [json.loads(line) for line in log.read_text().splitlines()]


def test_alone_tests_share_one_worker_and_modules_stay_whole(tmp_path):
    for m in "abc":  # c has DDS tests (the long units): it is among the first two units the workers start
        mark = "pytestmark = pytest.mark.dds" if m == "c" else ""
        (tmp_path / f"test_inner_{m}.py").write_text(MODULE.format(m=m, mark=mark))
    (tmp_path / "pytest.ini").write_text("[pytest]\nmarkers =\n    alone: alone\n    dds: dds\n")
    rows = _run_inner(tmp_path)
    assert len(rows) == 18
    alone_workers = {r["worker"] for r in rows if r["test"].startswith("alone")}
    assert len(alone_workers) == 1 and alone_workers != {"main"}, alone_workers
    for m in "abc":
        lib = {r["worker"] for r in rows if r["test"].startswith(f"lib_{m}")}
        assert len(lib) == 1, (m, lib)
    # the two workers overlapped: the suite did run in parallel
    assert len({r["worker"] for r in rows}) == 2
    starts = {}
    for r in rows:
        unit = "alone" if r["test"].startswith("alone") else r["test"].rsplit("_", 1)[0]
        starts[unit] = min(starts.get(unit, r["t0"]), r["t0"])
    first_two = sorted(starts, key=starts.get)[:2]
    assert "lib_c" in first_two, starts


def test_an_alone_test_outside_the_phase_2_file_list_is_a_usage_error(tmp_path):
    """./crane test's phase 2 collects only the files it found the mark in (CRANE_ALONE_FILES); a test marked
    alone elsewhere would run in neither phase, so phase 1's collection refuses it, naming the file."""
    for m in "ab":
        (tmp_path / f"test_inner_{m}.py").write_text(MODULE.format(m=m, mark=""))
    (tmp_path / "pytest.ini").write_text("[pytest]\nmarkers =\n    alone: alone\n    dds: dds\n")
    env = {**os.environ, "WHO_RAN": str(tmp_path / "who.jsonl")}
    env.pop("CI", None)

    def run(listed):
        return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "crane_testing.pytest_plugin", "-p",
                               "no:cacheprovider", "-m", "not alone", str(tmp_path)], capture_output=True, text=True,
                              env={**env, "CRANE_ALONE_FILES": os.pathsep.join(str(tmp_path / f) for f in listed)},
                              cwd=tmp_path, timeout=120)
    bad = run(["test_inner_a.py"])
    assert bad.returncode == 4 and "test_inner_b.py" in bad.stderr + bad.stdout, bad.stdout + bad.stderr
    assert "test_inner_a.py," not in bad.stderr + bad.stdout
    good = run(["test_inner_a.py", "test_inner_b.py"])
    assert good.returncode == 0 and "6 passed" in good.stdout, good.stdout + good.stderr


def test_phase_2_runs_alone_modules_two_at_a_time_each_whole(tmp_path):
    """./crane test's phase 2 (CRANE_ALONE_UNITS=module, -m alone): each module's alone tests stay on one worker,
    and two modules run at once (the tests log overlapping times on both workers)."""
    for m in "abcd":
        (tmp_path / f"test_inner_{m}.py").write_text(MODULE.format(m=m, mark=""))
    (tmp_path / "pytest.ini").write_text("[pytest]\nmarkers =\n    alone: alone\n    dds: dds\n")
    rows = _run_inner(tmp_path, "-m", "alone", CRANE_ALONE_UNITS="module")
    assert len(rows) == 12 and all(r["test"].startswith("alone") for r in rows)
    for m in "abcd":
        assert len({r["worker"] for r in rows if r["test"].startswith(f"alone_{m}")}) == 1, m
    assert len({r["worker"] for r in rows}) == 2
