"""The launch files load on a full ROS 2 install and start the same nodes with the same parameters as a
scenario run (crane_bringup.stack); skipped where ``launch`` is not importable (the wheel-only install)."""
import importlib.util
from pathlib import Path

import pytest

LAUNCH_DIR = Path(__file__).resolve().parents[1] / "launch"

launch = pytest.importorskip("launch", reason="the ROS 2 'launch' package is not installed (wheel-only setup)")
pytest.importorskip("launch_ros", reason="the ROS 2 'launch_ros' package is not installed")


def _module(name):
    spec = importlib.util.spec_from_file_location(name, LAUNCH_DIR / f"{name}.launch.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_scenario_run_launch_has_the_runners_nodes_and_parameters():
    from crane_bringup import stack
    from crane_bringup.scenario import load_scenario

    mod = _module("scenario_run")
    assert isinstance(mod.generate_launch_description(), launch.LaunchDescription)
    spec = next(r for r in load_scenario("demo").runs if r.rope_factor == 1.2)
    nodes = mod.nodes_for("demo", spec.name, True, "/tmp/x")
    exes = [n.node_executable for n in nodes]
    assert exes == ["sim_node", "planner_node", "estimator_node", "controller_node", "record"]
    assert nodes[0]._Node__parameters == [stack.sim_params(spec)]
