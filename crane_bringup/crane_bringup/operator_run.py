"""One scripted operator session through the real nodes (issue 17 item 5), called by
:func:`crane_bringup.runner.run_one` for a run with ``operator`` rows: the same nodes as a planned move, no plan
and no goal — controller_node plays the script itself in lockstep (parameter ``operator_script``: a YAML file
written next to the run's bag, ``<bag>.operator.yaml``), with the run's ``manual_shaper``,
``return_to_release`` and ``inching_distance``; the recorder runs until the sim time of
:func:`crane_bringup.operator_metrics.record_until` (the last row + the ramp + the shaper + 3.5 pendulum
periods), so the last release's residual window is in the bag. The verdict is the truth's (operator_metrics.run_outcome)."""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from . import stack
from .operator_metrics import record_until, setup_for
from .operator_scenario import script_rows
from .scenario import Move, RunSpec


def script_path(bag_dir: str) -> Path:
    """Where a run's operator script is written: beside its bag (the recorder wants an empty bag folder)."""
    bag = Path(bag_dir)
    return bag.with_name(bag.name + ".operator.yaml")


def write_script(spec: RunSpec, bag_dir: str) -> tuple[list[dict], Path]:
    """Write a session's operator script (the rows the controller plays) beside its bag: (rows, path)."""
    rows = script_rows(spec.operator, spec.manual)
    script = script_path(bag_dir)
    script.parent.mkdir(parents=True, exist_ok=True)
    script.write_text(yaml.safe_dump(rows, sort_keys=False))
    return rows, script


def controller_params(spec: RunSpec, script: Path) -> dict:
    """The controller's parameters of a session: the run's law and the manual-mode settings."""
    m = spec.manual
    return {**stack.controller_params(spec), "operator_script": str(script), "manual_shaper": m["manual_shaper"],
            "return_to_release": bool(m["return_to_release"]), "inching_distance": float(m["inching_distance"]),
            "use_identified_rope": bool(m.get("rope_id", False))}


def run_info(spec: RunSpec, rows: list[dict], t_end: float) -> dict:
    """The run information of a session: the common part (stack.run_info) without a move, plus the script,
    the manual settings and the bounds operator_metrics judges by."""
    info = stack.run_info(replace(spec, move=Move()))
    info.pop("distance", None)
    info.update({"method": "manual", "operator": rows, "manual": dict(spec.manual), "bounds": dict(spec.bounds),
                 "move_start": rows[0]["t"], "session_end": t_end})
    return info


def recorder_params(spec: RunSpec, bag: str, rows: list[dict], t_end: float) -> dict:
    """The recorder's parameters of a session: a run's topics and ``joy`` (what the operator did)."""
    p = stack.recorder_params(replace(spec, move=Move()), bag)
    p["topics"] += ",/crane/joy"
    p["run_info"] = json.dumps(run_info(spec, rows, t_end))
    return p


def session_end(spec: RunSpec) -> float:
    """s of sim time the session is recorded to (``duration`` > 0: that long after the last row)."""
    from crane_description import load
    from crane_description.shapers import build_shaper

    crane = load(*spec.crane.split(":", 1))
    _, actual = stack.rope_length(spec)
    if spec.duration:
        return spec.operator[-1]["t"] + spec.duration
    setup = setup_for(crane)
    shaper = build_shaper(spec.manual["manual_shaper"], 2 * math.pi / setup.period(actual)).duration
    return record_until(spec.operator, setup, actual, shaper)


@dataclass
class Session:
    """What a session needs before any node starts: the script's rows and file, its end, the recorder's
    parameters."""

    rows: list[dict]
    script: Path
    t_end: float
    recorder: dict


def prepare(spec: RunSpec, bag_dir: str) -> Session:
    """Write the session's script beside its bag and work out the recorder's parameters."""
    t_end = session_end(spec)
    rows, script = write_script(spec, bag_dir)
    return Session(rows, script, t_end, recorder_params(spec, bag_dir, rows, t_end))


def execute(spec: RunSpec, harness, ros, res, startup_timeout_s: float, session: Session) -> None:
    """Start controller_node with the script (the recorder runs already: :func:`prepare`), wait for the
    session's end in sim time; fills ``res``."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from crane_msgs.msg import ControllerStatus

    from .runner import (END_TOLERANCE_S, NodeFailure, _check, _stamp_s, _wait, newest_joint_states, recording,
                         set_sim_end, wait_recorder)

    # the newest joint_states only, taken by looks (runner._look): a runner that took every state as it came fell
    # behind a loaded machine's loop, which ran on meanwhile
    taken = [0]  # callbacks of the subscriptions below (runner._look)
    joints = newest_joint_states(ros, taken)
    states: dict[int, tuple[float, str]] = {}  # controller state -> (first sim time, its message)

    newest = [-1.0]  # sim time of the newest status taken

    def on_status(msg) -> None:
        states.setdefault(int(msg.state), (_stamp_s(msg), msg.message))
        newest[0] = max(newest[0], _stamp_s(msg))
        taken[0] += 1
    # the controller's status history (transient local, 500 deep): the states from its first step, however late
    # this subscription matches (the lockstep loop runs as soon as the controller answers)
    history = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros.node.create_subscription(ControllerStatus, "/crane/controller/status", on_status, history)
    _wait(ros, harness, lambda: bool(joints), startup_timeout_s, "joint_states", "sim_node")
    if spec.estimator != "none":
        _wait(ros, harness, lambda: ros.node.count_publishers("/crane/sway") > 0, startup_timeout_s,
              "its sway publisher", "estimator_node")
    rows, script, t_end = session.rows, session.script, session.t_end
    rec = wait_recorder(ros, harness, spec, startup_timeout_s)
    res.plan = {"operator_rows": len(rows), "script": str(script), "session_end": t_end}
    set_sim_end(ros, harness, spec, t_end, startup_timeout_s)  # (the sim holds t = 0 until the controller answers)
    harness.start("crane_controller", "controller_node", params=controller_params(spec, script),
                  name="controller_node")
    _wait(ros, harness, lambda: recording(ros, ["/crane/cmd", "/crane/controller/status", "/crane/joy"]),
          startup_timeout_s, "its cmd, controller/status and joy subscriptions", "record")
    t_start = time.monotonic()
    sim0 = _stamp_s(joints[-1])
    _wait(ros, harness, lambda: _stamp_s(joints[-1]) >= t_end - END_TOLERANCE_S, 60.0 + 10.0 * t_end,
          f"sim time {t_end:.1f} s (the script's end and the last release's residual window)", "sim_node", taken)
    res.loop_wall_s = time.monotonic() - t_start
    res.sim_s = _stamp_s(joints[-1]) - sim0
    # the statuses come on their own topic: the ones up to the end may still be queued here (a clean-clone CI run
    # judged "never entered MANUAL" while they were); judged once they are taken
    _wait(ros, harness, lambda: newest[0] >= t_end - 2.5 * spec.control_period, 30.0,
          f"the controller's statuses up to t = {t_end:.1f} s", "controller_node", taken)
    fault = states.get(ControllerStatus.STATE_FAULT)
    manual = states.get(ControllerStatus.STATE_MANUAL)
    if fault is not None:
        status, msg = "aborted", f"controller in FAULT at t = {fault[0]:.2f} s: {fault[1]}"
    elif manual is None:
        status, msg = "aborted", "the controller never entered MANUAL: the script was not played"
    else:
        status, msg = "completed", (f"operator script of {len(rows)} rows played from t = {rows[0]['t']:g} s "
                                    f"(MANUAL from {manual[0]:.2f} s), recorded to {t_end:.1f} s")
    res.action = {"status": status, "success": status == "completed", "message": msg}
    res.ok, res.message = True, msg
    _check(harness)
    ros.spin_for(0.3)  # the last messages reach the recorder
    if not rec.alive():
        raise NodeFailure("record", f"exited with code {rec.popen.returncode}", rec.tail(30))
