"""The planner's reproduce rows (crane_description.reproduce framework) are within tolerance, and the CLI's JSON
carries provenance and the reason for each tolerance."""
import json

import pytest
from crane_description.reproduce import PRINTED

from crane_planner import repro_yusop2006, reproduce


@pytest.mark.parametrize("fn", [reproduce.rows_hoang2014_table1, reproduce.rows_hoang2014_length_error, reproduce.rows_shapers,
                                reproduce.rows_kress_notch], ids=lambda f: f.__name__)
def test_rows_within_tolerance(fn):
    rows = fn()
    assert rows and all(r.ok for r in rows), [r for r in rows if not r.ok]
    assert all(r.why for r in rows)
    assert all((r.paper is not None) == (r.provenance == PRINTED) for r in rows)


def test_settling_time_rows_are_marked_not_discriminating():
    rows = [r for r in repro_yusop2006.rows(include_plant=False) if r.source.endswith("Table 5.3")]
    assert len(rows) == 5 and not any(r.discriminating for r in rows)
    spread = max(r.paper for r in rows) - min(r.paper for r in rows)
    assert spread < rows[0].tolerance  # why they are marked: the band is wider than the effect


def test_json_and_exit_status(capsys, monkeypatch):
    monkeypatch.setattr(reproduce, "ROW_FUNCTIONS", [reproduce.rows_shapers])
    assert reproduce.main(["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data and all(d["ok"] for d in data)
    assert {"source", "quantity", "paper", "expected", "ours", "tolerance", "provenance", "why"} <= set(data[0])
    bad = reproduce.rows_shapers()[:1]
    bad[0].ours = bad[0].expected + 2 * bad[0].tolerance + 1.0
    monkeypatch.setattr(reproduce, "ROW_FUNCTIONS", [lambda: bad])
    assert reproduce.main([]) == 1
