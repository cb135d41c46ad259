"""Scenario files with an operator session (issue 17 item 5): the shipped operator_hoang file expands as
documented, the script a run gives controller_node carries its antisway switch, and bad sessions are refused
with the file and the key named (run_scenario exits 2)."""
import subprocess
import sys

import pytest
import yaml

from crane_bringup.operator_metrics import DEFAULT_BOUNDS
from crane_bringup.operator_scenario import script_rows
from crane_bringup.scenario import ScenarioError, load_scenario

GOOD = """
name: t
crane: hoang_lab
control_period: 0.02
operator:
  - {t: 1.0, trolley: 1.0}
  - {t: 6.0, trolley: 0.0}
bounds: {residual_sway_deg: 0.5}
runs:
  - {manual_shaper: none, label: unshaped}
  - {manual_shaper: zvd, controller: lqr, bounds: {overtravel_m: 0.7}}
  - {manual_shaper: zvd, antisway: false, return_to_release: true, inching_distance: 0.05}
"""


def load_text(tmp_path, text):
    f = tmp_path / "s.yaml"
    f.write_text(text)
    return f, load_scenario(f)


def test_operator_hoang_is_the_issue_example():
    sc = load_scenario("operator_hoang")
    assert [r.name for r in sc.runs] == ["unshaped", "zvd", "umzvd", "zvd+partial_state", "zvd+lqr",
                                         "zvd+lqr-rope1.2x", "zvd+lqr+gust"]
    rows = sc.runs[0].operator
    assert [(r["t"], r["trolley"], r["microspeed"]) for r in rows] == [
        (1.0, 1.0, False), (6.0, 0.0, False), (12.0, -0.3, True), (15.0, 0.0, False)]
    assert all(r.move is None and r.crane == "hoang_lab" for r in sc.runs)
    assert {r.name: r.expect for r in sc.runs} == {"unshaped": "report", "zvd": "report", "umzvd": "report",
                                                   "zvd+partial_state": "reach", "zvd+lqr": "reach",
                                                   "zvd+lqr-rope1.2x": "reach", "zvd+lqr+gust": "reach"}
    assert sc.runs[5].rope_factor == 1.2 and sc.runs[6].disturbances["wind_gusts"] == [[3.0, 1.0, 0.4, 0.0, 0.0]]
    assert sc.runs[0].manual["manual_shaper"] == "none" and sc.runs[1].manual["manual_shaper"] == "zvd"
    assert [r.manual["rope_id"] for r in sc.runs] == [False] * 4 + [True, True, False]  # the rope-error row


def test_run_keys_bounds_and_defaults(tmp_path):
    _, sc = load_text(tmp_path, GOOD)
    unshaped, lqr, off = sc.runs
    assert lqr.name == "zvd+lqr" and off.name == "zvd-antisway-off"
    assert unshaped.bounds["residual_sway_deg"] == 0.5 and unshaped.bounds["at_rest"] is DEFAULT_BOUNDS.at_rest
    assert lqr.bounds["overtravel_m"] == 0.7 and lqr.bounds["residual_sway_deg"] == 0.5
    assert off.manual == {"manual_shaper": "zvd", "antisway": False, "return_to_release": True,
                          "inching_distance": 0.05, "rope_id": False}
    assert (lqr.expect, off.expect) == ("reach", "report")  # anti-sway off: reported
    # the script controller_node plays: the run's antisway where a row does not set it
    assert [r["antisway"] for r in script_rows(off.operator, off.manual)] == [False, False]
    assert [r["antisway"] for r in script_rows(lqr.operator, lqr.manual)] == [True, True]
    assert set(script_rows(lqr.operator, lqr.manual)[0]) == {"t", "trolley", "bridge", "hoist", "microspeed",
                                                             "deadman", "antisway"}
    yaml.safe_dump(script_rows(lqr.operator, lqr.manual))  # plain data for the YAML file


@pytest.mark.parametrize("change, key, words", [
    (("bounds: {residual_sway_deg: 0.5}", "bounds: {residual_sway_deg: 0.5}\nmoves: [{distance: 1.0}]"),
     "moves, operator", "give one"),
    (("{t: 6.0, trolley: 0.0}", "{t: 0.5, trolley: 0.0}"), "operator[1].t", "increase strictly"),
    (("{t: 1.0, trolley: 1.0}", "{t: 1.0, trolley: 1.5}"), "operator[0].trolley", "[-1, 1]"),
    (("{t: 1.0, trolley: 1.0}", "{t: 1.0, trolly: 1.0}"), "operator[0].trolly", "did you mean 'trolley'"),
    (("{t: 1.0, trolley: 1.0}", "{t: 1.0, bridge: 1.0}"), "operator[0].bridge", "no bridge axis"),
    (("{t: 6.0, trolley: 0.0}", "{t: 6.0, trolley: 0.5}"), "operator[1]", "the last row holds trolley"),
    (("{t: 1.0, trolley: 1.0}\n  - {t: 6.0, trolley: 0.0}", "{t: 1.0, trolley: 0.0}\n  - {t: 6.0}"),
     "operator", "never releases a travel axis"),
    (("{t: 6.0, trolley: 0.0}", "{t: 14.0, trolley: 0.0}"), "operator[1]", "outside the rails"),
    (("manual_shaper: none,", "manual_shaper: zdv,"), "runs[0].manual_shaper", "unknown shaper 'zdv'"),
    (("antisway: false", "antisway: 0"), "runs[2].antisway", "true or false"),
    (("antisway: false", "antisway: false, rope_id: yes please"), "runs[2].rope_id", "true or false"),
    (("inching_distance: 0.05", "inching_distance: -0.05"), "runs[2].inching_distance", ">= 0"),
    (("{manual_shaper: none,", "{method: zvd, manual_shaper: none,"), "runs[0].method", "not planned"),
    (("return_to_release: true", "return_to_releas: true"), "runs[2].return_to_releas",
     "did you mean return_to_release"),
    (("bounds: {residual_sway_deg: 0.5}", "bounds: {residual_sway: 0.5}"), "bounds.residual_sway",
     "did you mean residual_sway_deg"),
    (("bounds: {overtravel_m: 0.7}", "bounds: {at_rest: 1}"), "runs[1].bounds.at_rest", "true or false"),
    (("controller: lqr,", "controller: lqr, plant: modbus,"), "runs[1].plant", "plant: sim"),
])
def test_bad_sessions_name_the_key(tmp_path, change, key, words):
    f = tmp_path / "bad.yaml"
    assert change[0] in GOOD
    f.write_text(GOOD.replace(*change))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(f)
    assert str(exc.value).startswith(f"{f}: {key}"), str(exc.value)
    assert words in str(exc.value)


@pytest.mark.parametrize("key", ["manual_shaper: zvd", "bounds: {at_rest: true}"])
def test_manual_keys_in_a_move_scenario_are_refused(tmp_path, key):
    f = tmp_path / "bad.yaml"
    text = "name: t\ncrane: hoang_lab\nmoves: [{distance: 1.0}]\nruns:\n  - {method: zv, " + key + "}\n"
    f.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(f)
    assert f"runs[0].{key.split(':')[0]}: only in an operator session" in str(exc.value)
    f.write_text(f"name: t\ncrane: hoang_lab\nmoves: [{{distance: 1.0}}]\n{key}\nruns: [zv]\n")
    if key.startswith("bounds"):
        with pytest.raises(ScenarioError, match="bounds: only in an operator session"):
            load_scenario(f)


def test_run_scenario_exits_2_naming_the_row(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(GOOD.replace("{t: 1.0, trolley: 1.0}", "{t: 1.0, trolley: 1.5}"))
    out = subprocess.run([sys.executable, "-c", "import sys; from crane_bringup.run_scenario import main; "
                          "sys.exit(main())", str(f), "--out", str(tmp_path / "bags")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "operator[0].trolley" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("value, words", [("demo", "is not an operator session"),
                                          ("no_such_session", "no such scenario file")])
def test_demo_operator_option_names_a_bad_session(tmp_path, value, words):
    out = subprocess.run([sys.executable, "-c", "import sys; from crane_bringup.demo import main; sys.exit(main())",
                          "--operator", value, "--out", str(tmp_path / "bags")], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2 and words in out.stderr and "Traceback" not in out.stderr, out.stderr
    assert not (tmp_path / "bags").exists()
