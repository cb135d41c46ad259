"""sim_node's parameter table — the one declaration of the simulator's settings (ROS-free).

Every :class:`crane_sim.simulator.SimConfig` field is a parameter of the same name here (a test checks that
:func:`config_from_params` of the defaults is ``SimConfig()``); the node adds its own (mode, timeouts,
publishing). The ROS descriptors, the start-up validation, ``sim_node --help`` and the README table all come
from :data:`PARAMS` (:mod:`crane_description.params`).

List parameters that may be empty use ``[0.0]`` for "none" (a ROS parameter cannot be declared as an empty list).
"""
from __future__ import annotations

from typing import Any, Mapping

from crane_description.params import Param, ParamTable

from .registry import MODEL_NAMES
from .simulator import SimConfig

MODEL_CHOICES = ("auto",) + MODEL_NAMES

PARAMS = ParamTable("sim_node", "the simulated crane: plant, drives, hook IMU, encoders, faults, over DDS", [
    Param("crane", "hoang_lab", "crane description (name or name:variant)"),
    Param("model", "auto", "plant model; auto = the richest the crane supports", choices=MODEL_CHOICES),
    Param("mode", "lockstep", "lockstep: wait for the cmd answering each state; realtime: wall-clock timer",
          choices=("lockstep", "realtime")),
    Param("physics_dt", 1e-3, "fixed inner integration step (RK4)", unit="s", min=0.0, min_inclusive=False,
          max=0.1),
    Param("control_period", 0.01, "one step: state/cmd exchange period (a multiple of physics_dt)", unit="s",
          min=0.0, min_inclusive=False, max=10.0),
    Param("real_time_factor", 1.0, "lockstep pacing: sim time per wall time (1.0 = as fast as a real crane; "
          "0 = as fast as the loop answers, what scenario runs and tests use)", min=0.0, max=1000.0),
    Param("cmd_timeout_s", 1.0, "lockstep, after the first cmd: wait this long for the answering cmd, then hold "
          "the last command, count a timeout and step", unit="s", min=0.0, min_inclusive=False),
    Param("rope_length", 0.0, "initial rope length (0 = the crane's nominal; else within the crane's rope range)",
          unit="m", min=0.0),
    Param("imu_rate", 0.0, "hook IMU output rate (0 = the crane's imu.rate)", unit="Hz", min=0.0, max=10000.0),
    Param("imu_noise", True, "add the IMU class's white noise and bias random walk"),
    Param("imu_latency_samples", 1, "IMU output delay in samples", min=0, max=1000),
    Param("seed", 0, "random seed of all noise", min=0),
    Param("encoder_resolution", 1e-4, "joint encoder resolution", unit="m/count", min=0.0, min_inclusive=False),
    Param("initial_sway_x", 0.0, "initial rope angle in x-z (positive toward +x)", unit="rad", min=-1.5, max=1.5),
    Param("initial_sway_y", 0.0, "initial rope angle in y-z", unit="rad", min=-1.5, max=1.5),
    Param("imu_dropout", [0.0], "IMU dropout windows, flat start1,end1,start2,end2 ([0.0] = none)", unit="s"),
    Param("imu_nan_burst", [0.0], "windows of NaN IMU samples, flat start,end list ([0.0] = none)", unit="s"),
    Param("encoder_freeze", [0.0], "start,end during which the encoders repeat their value ([0.0] = none)",
          unit="s"),
    Param("quantizer_mode", "round", "[kress] speed quantizer of velocity drives", choices=("round", "floor")),
    Param("wind_force", [0.0, 0.0, 0.0], "steady wind force on the payload, world x,y,z", unit="N"),
    Param("wind_turbulence_std", 0.0, "std of the Gauss-Markov turbulence force per axis", unit="N", min=0.0),
    Param("wind_correlation_time", 5.0, "turbulence correlation time", unit="s", min=0.0, min_inclusive=False),
    Param("wind_gusts", [0.0], "gusts, flat t0,duration,Fx,Fy,Fz,... [s, s, N, N, N] ([0.0] = none)"),
    Param("payload_mass_change_time", 0.0, "when the payload mass changes", unit="s", min=0.0),
    Param("payload_mass_change", 0.0, "new payload mass at payload_mass_change_time (0 = no change)", unit="kg",
          min=0.0),
    Param("command_latency", 0.0, "dead time from a command to the drives acting on it (a multiple of "
          "physics_dt; exact also within a control period)", unit="s", min=0.0, max=1.0),
    Param("publish_visualization", True, "publish the MarkerArray on visualization"),
    Param("visualization_period_s", 0.1, "sim time between two MarkerArray messages (0 = every step)", unit="s",
          min=0.0),
    Param("world_frame", "world", "frame_id of the markers and state_truth"),
    Param("max_steps", 0, "stop stepping after this many steps (0 = no limit)", min=0),
    Param("end_time_s", 0.0, "sim time at which stepping ends and the state is held until a reset (0 = never); "
          "settable while running (the node's set_parameters service): a run tool sets the end of its window, "
          "so the run ends there however late the tool looks", unit="s", min=0.0, read_only=False),
    Param("realtime_warn_factor", 0.95, "realtime mode: /diagnostics WARN when sim time advances slower than "
          "this fraction of wall time", min=0.0, max=1.0),
])

#: sim_node parameters that are not SimConfig fields
NODE_ONLY = ("mode", "real_time_factor", "cmd_timeout_s", "publish_visualization", "visualization_period_s", "world_frame",
             "max_steps", "end_time_s", "realtime_warn_factor")


def _windows(values: list[float], name: str) -> tuple[tuple[float, float], ...]:
    vals = [float(v) for v in values]
    if vals in ([], [0.0]):
        return ()
    if len(vals) % 2:
        raise ValueError(f"{name}: needs an even number of values (start,end pairs), got {vals}")
    return tuple((vals[i], vals[i + 1]) for i in range(0, len(vals), 2))


def config_from_params(values: Mapping[str, Any]) -> SimConfig:
    """The SimConfig of validated parameter values (flat ROS lists -> tuples; ValueError 'name: why')."""
    p = dict(values)
    freeze = _windows(p["encoder_freeze"], "encoder_freeze")
    if len(freeze) > 1:
        raise ValueError("encoder_freeze: one start,end pair")
    gusts = [float(v) for v in p["wind_gusts"]]
    if gusts in ([], [0.0]):
        gusts = []
    if len(gusts) % 5:
        raise ValueError(f"wind_gusts: needs groups of 5 values t0,duration,Fx,Fy,Fz; got {gusts}")
    if len(p["wind_force"]) != 3:
        raise ValueError(f"wind_force: needs 3 values x,y,z; got {list(p['wind_force'])}")
    special = ("imu_dropout", "imu_nan_burst", "encoder_freeze", "wind_force", "wind_gusts")
    cfg = {k: v for k, v in p.items() if k not in NODE_ONLY and k not in special}
    return SimConfig(**cfg, wind_force=tuple(float(v) for v in p["wind_force"]),
                     wind_gusts=tuple(tuple(gusts[i:i + 5]) for i in range(0, len(gusts), 5)),
                     imu_dropout=_windows(p["imu_dropout"], "imu_dropout"),
                     imu_nan_burst=_windows(p["imu_nan_burst"], "imu_nan_burst"),
                     encoder_freeze=freeze[0] if freeze else None)
