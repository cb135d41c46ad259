"""What the launch file starts (crane_bringup.launch_plan, plain data: tested without ``launch``): the runner's
processes with the runner's parameters, for a planned run, an operator session and a run through the drive
bridge; a wrong run name is named with the runs there are."""
import json

import pytest
import yaml

from crane_bringup import stack
from crane_bringup.launch_plan import processes
from crane_bringup.operator_run import session_end
from crane_bringup.operator_scenario import script_rows
from crane_bringup.scenario import load_scenario


def _spec(scenario, run):
    return next(r for r in load_scenario(scenario).runs if r.name == run)


def test_a_planned_run_starts_the_runners_nodes_with_its_parameters():
    spec = _spec("demo", "zvd+lqr")
    procs = processes("demo", "zvd+lqr", record=True, output="/tmp/launch-plan-bag")
    assert [p.executable for p in procs] == ["sim_node", "planner_node", "estimator_node", "controller_node", "record"]
    by = {p.executable: p.params for p in procs}
    assert by["sim_node"] == stack.sim_params(spec)
    assert by["controller_node"] == stack.controller_params(spec) and by["controller_node"]["control_law"] == "lqr"
    assert by["estimator_node"] == stack.estimator_params(spec)
    assert by["record"]["output"] == "/tmp/launch-plan-bag"
    assert "operator_script" not in by["controller_node"]
    assert [p.executable for p in processes("demo", "zvd")][-1] == "controller_node"  # no recorder unless asked


def test_an_operator_session_gets_its_script_and_the_recorder_its_joy(tmp_path):
    run = "zvd+lqr+gust"
    spec = _spec("operator_hoang", run)
    bag = tmp_path / "bags" / "s"
    procs = processes("operator_hoang", run, record=True, output=str(bag))
    by = {p.executable: p.params for p in procs}
    ctl = by["controller_node"]
    assert ctl["manual_shaper"] == "zvd" and ctl["control_law"] == "lqr"
    script = ctl["operator_script"]
    assert script.endswith("s.operator.yaml") and yaml.safe_load(open(script)) == script_rows(spec.operator, spec.manual)
    assert "/crane/joy" in by["record"]["topics"].split(",")
    info = json.loads(by["record"]["run_info"])
    assert info["method"] == "manual" and info["session_end"] == pytest.approx(session_end(spec))
    assert not bag.exists()  # the recorder wants to create its folder itself


def test_a_modbus_run_starts_vfd_sim_and_the_bridge_in_realtime(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text("name: m\ncrane: industrial_overhead_5t\ncontrol_period: 0.04\nmoves:\n  - {distance: 1.0}\n"
                 "runs:\n  - {method: zvd, controller: partial_state, plant: modbus}\n")
    procs = processes(str(f), "", modbus_port=5099)
    exes = [p.executable for p in procs]
    assert exes[:2] == ["vfd_sim", "drive_bridge"] and "sim_node" not in exes
    assert any(v == 5099 for p in procs[:2] for k, v in p.params.items() if "port" in k)
    by = {p.executable: p.params for p in procs}
    assert by["controller_node"]["mode"] == "realtime" and by["estimator_node"]["mode"] == "realtime"
    # the lqr is designed for the bridge's dead time: tick + bridge cycle + PLC step (issue 18)
    assert by["controller_node"]["command_latency"] == pytest.approx(0.04 + 0.04 + 0.01, abs=0.011)


def test_a_wrong_run_name_lists_the_runs():
    with pytest.raises(ValueError, match=r"run:=zvdx: not in demo \(runs: trapezoid, .*zvd\+lqr"):
        processes("demo", "zvdx")
