"""The reproduction framework: provenance rules, pass/miss, exit code, JSON fields, closed pipe."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from crane_description.reproduce import DERIVED, PRINTED, RECONSTRUCTED, Row, reproduce_main


def test_provenance_rules():
    with pytest.raises(ValueError, match="printed row needs"):
        Row("[x]", "q", 1.0, "m", 0.1, PRINTED)
    with pytest.raises(ValueError, match="printed numbers only"):
        Row("[x]", "q", 1.0, "m", 0.1, DERIVED, paper=1.0)
    with pytest.raises(ValueError, match="needs 'expected'"):
        Row("[x]", "q", 1.0, "m", 0.1, RECONSTRUCTED)
    r = Row("[x]", "q", 1.05, "m", 0.1, PRINTED, paper=1.0)
    assert r.expected == 1.0 and r.ok and abs(r.deviation - 0.05) < 1e-12
    assert not Row("[x]", "q", 1.2, "m", 0.1, PRINTED, paper=1.0).ok
    assert not Row("[x]", "q", float("nan"), "m", 0.1, PRINTED, paper=1.0).ok
    assert not Row("[x]", "q", None, "m", 0.1, DERIVED, expected=1.0).ok


def _rows(miss: bool):
    return lambda: [Row("[hoang2014] Table 1", "a0", 0.11377, "m/s^2", 6e-5, PRINTED, paper=0.1138, why="4 dp"),
                    Row("[kress] R(LF)", "R at 0.8", 0.5 if miss else 0.218, "-", 0.01, DERIVED, expected=0.218)]


def test_exit_code_and_json(capsys):
    assert reproduce_main(_rows(False), "t", ["--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {"source", "quantity", "paper", "ours", "tolerance", "unit", "provenance", "ok"} <= set(rows[0])
    assert rows[1]["paper"] is None and rows[1]["expected"] == 0.218
    assert reproduce_main(_rows(True), "t", []) == 1
    out = capsys.readouterr().out
    assert "MISS" in out and "1 of 2 rows within tolerance, 1 MISS" in out


def test_closed_pipe_gives_no_traceback():
    code = ("from crane_description.reproduce import Row, PRINTED, reproduce_main\n"
            "rows=lambda: [Row('[x]', f'q{i}', 1.0, 'm', 0.1, PRINTED, paper=1.0) for i in range(20000)]\n"
            "raise SystemExit(reproduce_main(rows, 't', []))")
    p = subprocess.run(f"{sys.executable} -c \"{code}\" | head -1", shell=True, capture_output=True, text=True,
                       timeout=60)
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr, p.stderr
    assert p.stdout.startswith("source")
