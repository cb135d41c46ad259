"""The node parameters of a run (ROS-free): the one place the runner and the launch files take them from.

``plant: sim`` runs sim_node in lockstep; ``plant: modbus`` replaces it by crane_drive_sim's vfd_sim and
crane_drive's drive_bridge (:func:`plant_processes`, the list crane_drive_sim.stack keeps) and runs estimator and
controller in realtime mode (wall clock, no ``/clock``), as ``crane_drive_sim.stack.bridge_stack`` does."""
from __future__ import annotations

import json

from .scenario import RunSpec

#: topics every run bag holds (relative to the /crane namespace; /diagnostics is global)
RECORDED = ("joint_states", "hook/imu", "state_truth", "sway", "cmd", "reference", "controller/status")


def rope_length(spec: RunSpec) -> tuple[float, float]:
    """(design rope length the plan and gains use, actual rope length of the simulated crane)."""
    from crane_description import load

    crane = load(*spec.crane.split(":", 1))
    return crane.rope.length, crane.rope.length * spec.rope_factor


def _flat(windows) -> list[float]:
    vals = [float(v) for w in (windows or []) for v in (w if isinstance(w, (list, tuple)) else [w])]
    return vals or [0.0]


def sim_params(spec: RunSpec) -> dict:
    _, actual = rope_length(spec)
    d, s = spec.disturbances, spec.sensors
    p = {"crane": spec.crane, "mode": "lockstep", "control_period": spec.control_period, "rope_length": actual,
         "seed": spec.seed, "cmd_timeout_s": 30.0, "publish_visualization": False,
         "imu_noise": bool(s.get("imu_noise", True)), "real_time_factor": float(spec.real_time_factor)}
    if spec.model:
        p["model"] = spec.model
    if s.get("imu_rate"):
        p["imu_rate"] = float(s["imu_rate"])
    for key in ("imu_dropout", "imu_nan_burst", "encoder_freeze"):
        if s.get(key):
            p[key] = _flat(s[key])
    if d.get("wind_force"):
        p["wind_force"] = [float(v) for v in d["wind_force"]]
    if d.get("wind_gusts"):
        p["wind_gusts"] = _flat(d["wind_gusts"])
    if d.get("wind_turbulence_std"):
        p["wind_turbulence_std"] = float(d["wind_turbulence_std"])
    if d.get("payload_mass_change"):
        p["payload_mass_change_time"] = float(d["payload_mass_change"]["time"])
        p["payload_mass_change"] = float(d["payload_mass_change"]["mass"])
    return p


#: the timeouts of a ``plant: modbus`` run, per process. A shared test machine is no real-time controller: a
#: process stalls for 0.1-0.5 s under load, and with a real crane's timeouts (the defaults: Modbus answer 0.1 s,
#: drive comm loss 0.2 s, cmd age 0.3 s, IMU silence 0.2 s, sway age 0.3 s, joint_states 0.5 s) one stall trips a
#: drive or stops the move, which says nothing about the control law the run compares. A run therefore allows
#: 0.5-1 s; the defaults and what they trip are tested by crane_drive_sim's fault tests.
MODBUS_RUN_TIMEOUTS: dict[str, dict[str, float]] = {
    "vfd_sim": {"comm_loss_timeout_s": 1.0},
    "drive_bridge": {"modbus_timeout_s": 0.5, "cmd_timeout_s": 1.0},
    "estimator_node": {"imu_timeout_s": 0.6},
    "controller_node": {"sway_timeout_s": 1.0, "state_timeout_s": 1.0},
}


#: the processes of a ``plant: modbus`` run's plant (:func:`plant_processes`): they run on the wall clock
MODBUS_PLANT = ("vfd_sim", "drive_bridge")


def plant_processes(spec: RunSpec, port: int) -> list[tuple[str, str, dict, str]]:
    """(package, executable, parameters, process name) of the plant side of a run, in start order: sim_node, or
    vfd_sim (the plant parameters of :func:`sim_params`, Modbus TCP on 127.0.0.1:``port``) and drive_bridge."""
    if spec.plant != "modbus":
        return [("crane_sim", "sim_node", sim_params(spec), "sim_node")]
    from crane_drive_sim.stack import plant_params_of
    from crane_drive_sim.stack import plant_processes as bridge_plant

    procs = bridge_plant(spec.crane, port, plant_params=plant_params_of(sim_params(spec)))
    assert tuple(p.executable for p in procs) == MODBUS_PLANT
    return [(p.package, p.executable, {**p.params, **MODBUS_RUN_TIMEOUTS[p.executable]}, p.executable)
            for p in procs]


def realtime(spec: RunSpec) -> bool:
    """Estimator and controller on their own wall-clock timers (a plant that publishes no /clock)."""
    return spec.plant == "modbus"


def planner_params(spec: RunSpec) -> dict:
    return {"crane": spec.crane}


def estimator_params(spec: RunSpec) -> dict:
    p = {"crane": spec.crane, "method": spec.estimator}
    if spec.manual.get("rope_id"):  # an operator session's rope_id: the rope from the hook IMU
        p["identify_rope"] = True
    if realtime(spec):
        p["mode"] = "realtime"  # each joint_states step answered at once with the newest estimate
        p.update(MODBUS_RUN_TIMEOUTS["estimator_node"])
    return p


def controller_params(spec: RunSpec) -> dict:
    design, _ = rope_length(spec)
    p = {"crane": spec.crane, "control_law": spec.controller, "mode": "realtime" if realtime(spec) else "lockstep",
         "control_period": spec.control_period, "rope_length": design}
    if realtime(spec):
        p.update(MODBUS_RUN_TIMEOUTS["controller_node"])
    if spec.plant == "modbus":
        from crane_drive_sim.stack import loop_dead_time

        # what a discrete law (lqr) must be designed for through the bridge (tick + bridge cycle + PLC step)
        p["command_latency"] = loop_dead_time(spec.control_period)
    return p


def run_info(spec: RunSpec) -> dict:
    design, actual = rope_length(spec)
    m = spec.move
    info = {"scenario": spec.scenario, "run": spec.name, "crane": spec.crane, "model": spec.model,
            "method": spec.method, "controller": spec.controller, "estimator": spec.estimator,
            "options": spec.options, "design_rope_length": design, "rope_length": actual,
            "rope_factor": spec.rope_factor, "control_period": spec.control_period, "seed": spec.seed,
            "position_tolerance": m.position_tolerance, "expect": spec.expect,
            "real_time_factor": spec.real_time_factor, "plant": spec.plant}
    if spec.disturbances:
        info["disturbances"] = spec.disturbances
    if m.bridge_distance is not None:
        info["bridge_distance"] = m.bridge_distance
    if m.goal is not None:
        info["goal"] = m.goal
    else:
        info["distance"] = m.distance
    if m.max_velocity:
        info["v_max"] = m.max_velocity
    if m.max_acceleration:
        info["a_max"] = m.max_acceleration
    return info


def recorder_params(spec: RunSpec, output: str) -> dict:
    topics = ",".join(f"/crane/{t}" for t in RECORDED) + ",/diagnostics"
    return {"output": output, "topics": topics, "run_info": json.dumps(run_info(spec)),
            "durability": "auto"}
