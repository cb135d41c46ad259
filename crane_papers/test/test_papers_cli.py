"""The reproduction executables' command-line behaviour: reproduce_controller prints its rows as JSON and exits 1
exactly when a row misses."""
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _run(*args, timeout=300):
    return subprocess.run([str(ROOT / "crane"), "run", "crane_papers", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=str(ROOT))


def test_reproduce_json_rows_and_exit_code():
    # two of the three papers ([hoang2014]'s SMC rows, 6 s of CPU, are checked in test_papers_smc)
    r = _run("reproduce_controller", "--json", "--source", "imu2020,alfares")
    rows = json.loads(r.stdout)
    keys = {"source", "quantity", "paper", "ours", "tolerance", "unit"}
    assert rows and all(keys <= set(row) for row in rows)
    sources = {row["source"].split("]")[0] + "]" for row in rows}
    assert sources == {"[imu2020]", "[alfares]"}, sources
    assert r.returncode == (0 if all(row["ok"] for row in rows) else 1)


def test_reproduce_refuses_an_unknown_source():
    from crane_papers import reproduce_controller

    assert set(reproduce_controller.SOURCES) == {"hoang2014", "imu2020", "alfares"}
    r = _run("reproduce_controller", "--source", "hoang2014,kress")
    assert r.returncode == 2 and "unknown paper 'kress'" in r.stderr and "Traceback" not in r.stderr
    assert "hoang2014, imu2020, alfares" in r.stderr
