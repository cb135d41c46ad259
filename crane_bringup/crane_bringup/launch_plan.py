"""What ``launch/scenario_run.launch.py`` starts for one scenario run, as plain data (no ``launch`` import, so it
is tested on the wheel-only install): the processes :func:`crane_bringup.runner.run_one` starts, with the same
parameters (crane_bringup.stack), in start order.

A planned run starts the plant, the planner, the estimator (unless ``estimator: none``) and the controller;
the user sends the goal. An operator session (a run with ``operator`` rows) also needs no goal: its script is
written beside the bag (``<bag>.operator.yaml``) and controller_node plays it itself in lockstep, as in
``run_scenario`` (crane_bringup.operator_run). ``plant: modbus`` starts vfd_sim and drive_bridge on
``modbus_port`` instead of sim_node.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from . import stack
from .scenario import RunSpec, load_scenario


@dataclass(frozen=True)
class Process:
    package: str
    executable: str
    params: dict
    name: str


def pick_run(scenario: str, run: str) -> tuple[str, RunSpec]:
    """(scenario name, the run named ``run``, or the first run when ``run`` is empty); a clear error otherwise."""
    sc = load_scenario(scenario)
    spec = next((r for r in sc.runs if r.name == run), None) if run else sc.runs[0]
    if spec is None:
        raise ValueError(f"run:={run}: not in {sc.name} (runs: {', '.join(r.name for r in sc.runs)})")
    return sc.name, spec


def processes(scenario: str, run: str = "", record: bool = False, output: str = "",
              modbus_port: int = 5020) -> list[Process]:
    """The processes of one run, in start order (see the module docstring). ``output``: the bag directory
    ('' = ``bags/<scenario>/<run>``); an operator session's script is written beside it even without
    ``record``, since the controller reads it at start-up."""
    name, spec = pick_run(scenario, run)
    bag = output or f"bags/{name}/{spec.name}"
    procs = [Process(*p) for p in stack.plant_processes(spec, modbus_port)]
    procs.append(Process("crane_planner", "planner_node", stack.planner_params(spec), "planner_node"))
    if spec.estimator != "none":
        procs.append(Process("crane_estimator", "estimator_node", stack.estimator_params(spec), "estimator_node"))
    if spec.operator:
        from .operator_run import controller_params, recorder_params, session_end, write_script

        rows, script = write_script(spec, bag)
        t_end = session_end(spec)
        controller = controller_params(spec, Path(script).resolve())
        recorder = recorder_params(spec, bag, rows, t_end)
    else:
        controller, recorder = stack.controller_params(spec), stack.recorder_params(spec, bag)
    procs.append(Process("crane_controller", "controller_node", controller, "controller_node"))
    if record:
        procs.append(Process("crane_bringup", "record", recorder, "record"))
    return procs
