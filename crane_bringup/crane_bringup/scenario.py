"""Scenario files (YAML, ``crane_bringup/scenarios/``): what to run and compare, validated (ROS-free).

    name: demo
    crane: hoang_lab            # crane_description name (name or name:variant)
    model: ""                   # plant model ('' = the crane's richest)
    control_period: 0.04        # s, lockstep state/command period
    seed: 0
    duration: 0                 # s after the planned move (0 = 3 pendulum periods at the run's rope + 1 s)
    moves:                      # one or more; per axis, with optional hoisting during travel
      - {distance: 2.0}         # or goal: 2.0 (absolute, m); bridge_distance:, hoist_to: (rope length, m)
    rope_length_factors: [1.0, 1.2]  # actual rope / design rope (rope-length error); each run is done per factor
    runs:                       # the runs to compare
      - {method: zv, controller: feedforward, estimator: pendulum, options: {damping_ratio: 0.0}}
    disturbances: {wind_force: [0, 0, 0], wind_gusts: [], payload_mass_change: {time: 5.0, mass: 1.2}}
    sensors: {imu_noise: true, imu_dropout: [], imu_nan_burst: [], encoder_freeze: []}

Every error names the file and the key (:class:`ScenarioError`); the CLI turns it into exit code 2.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"
TOP_KEYS = {"name", "description", "crane", "model", "control_period", "seed", "duration", "moves",
            "rope_length_factors", "runs", "disturbances", "sensors", "include"}
MOVE_KEYS = {"distance", "goal", "bridge_distance", "hoist_to", "max_velocity", "max_acceleration",
             "position_tolerance"}
RUN_KEYS = {"method", "controller", "estimator", "options", "label", "crane", "model"}
DISTURBANCE_KEYS = {"wind_force", "wind_gusts", "wind_turbulence_std", "payload_mass_change"}
SENSOR_KEYS = {"imu_noise", "imu_dropout", "imu_nan_burst", "encoder_freeze", "imu_rate"}
#: PlanMove option fields a run may set
PLAN_OPTIONS = {"stairs": int, "constraint": str, "accel_time": float, "damping_ratio": float,
                "vibration_tolerance": float, "robust_band": float, "reduce_velocity_if_infeasible": bool}
CONTROLLERS = ("feedforward", "partial_state", "smc", "pole_placement")
ESTIMATORS = ("pendulum", "quaternion", "none")


class ScenarioError(ValueError):
    """A bad scenario file: ``file: key: reason``."""


@dataclass(frozen=True)
class Move:
    distance: float | None = None
    goal: float | None = None
    bridge_distance: float | None = None
    hoist_to: float | None = None
    max_velocity: float = 0.0
    max_acceleration: float = 0.0
    position_tolerance: float = 0.005


@dataclass(frozen=True)
class RunSpec:
    """One run: one method on one crane, one move, one rope-length factor."""

    scenario: str
    name: str
    crane: str
    model: str
    method: str
    controller: str
    estimator: str
    options: dict
    move: Move
    rope_factor: float
    control_period: float
    seed: int
    duration: float
    disturbances: dict = field(default_factory=dict)
    sensors: dict = field(default_factory=dict)


@dataclass
class Scenario:
    name: str
    path: Path
    runs: list[RunSpec]
    description: str = ""


def _err(path, key: str, why: str) -> ScenarioError:
    return ScenarioError(f"{path}: {key}: {why}")


def _number(path, key, value, *, positive=False, nonneg=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(path, key, f"must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise _err(path, key, f"must be > 0, got {value}")
    if nonneg and value < 0:
        raise _err(path, key, f"must be >= 0, got {value}")
    return float(value)


def _unknown(path, where: str, got: dict, allowed: set) -> None:
    import difflib

    for k in got:
        if k not in allowed:
            near = difflib.get_close_matches(str(k), sorted(allowed), n=1)
            raise _err(path, f"{where}{k}", "unknown key" + (f" (did you mean {near[0]}?)" if near else "") +
                       f"; allowed: {', '.join(sorted(allowed))}")


def scenario_dirs() -> list[Path]:
    """The source folder (symlink install) and the installed share/crane_bringup/scenarios."""
    dirs = [SCENARIO_DIR]
    try:
        from ament_index_python.packages import get_package_share_directory

        dirs.append(Path(get_package_share_directory("crane_bringup")) / "scenarios")
    except Exception:  # noqa: BLE001 - not installed through ament: the source folder only
        pass
    return [d for d in dirs if d.is_dir()]


def find(name_or_path: str | os.PathLike) -> Path:
    """A scenario file by path, or by name in the package's scenarios/ folder (``demo`` -> scenarios/demo.yaml)."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    for d in scenario_dirs():
        for cand in (d / f"{name_or_path}.yaml", d / str(name_or_path)):
            if cand.is_file():
                return cand
    known = sorted({f.stem for d in scenario_dirs() for f in d.glob("*.yaml")})
    raise ScenarioError(f"{name_or_path}: no such scenario file (known: {', '.join(known)})")


def scenario_or_exit(name_or_path: str | os.PathLike, prog: str) -> Scenario:
    """:func:`load_scenario` for a command line: a bad scenario exits 2 with every problem named."""
    from crane_description.cliutil import fail

    try:
        return load_scenario(name_or_path)
    except ScenarioError as exc:
        fail(str(exc), prog)


def load_scenario(name_or_path: str | os.PathLike) -> Scenario:
    path = find(name_or_path)
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(raw, dict):
        raise ScenarioError(f"{path}: expected a mapping of scenario keys")
    _unknown(path, "", raw, TOP_KEYS)
    runs: list[RunSpec] = []
    for inc in raw.get("include", []) or []:
        sub = load_scenario(path.parent / (f"{inc}.yaml" if not str(inc).endswith(".yaml") else inc))
        runs += [replace(r, name=f"{sub.name}/{r.name}") for r in sub.runs]
    if "moves" not in raw and not runs:
        raise _err(path, "moves", "missing: at least one move is required")
    name = str(raw.get("name") or path.stem)
    if "moves" in raw or "runs" in raw:
        runs += _runs(path, name, raw)
    names = [r.name for r in runs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise _err(path, "runs", f"duplicate run names {dup}: give them a label")
    return Scenario(name, path, runs, str(raw.get("description", "")))


def _runs(path, name: str, raw: dict) -> list[RunSpec]:
    from crane_description import CraneConfigError, load

    crane = raw.get("crane")
    if not isinstance(crane, str) or not crane:
        raise _err(path, "crane", "missing: a crane_description name is required")
    try:
        crane_obj = load(*crane.split(":", 1))
    except (CraneConfigError, FileNotFoundError, KeyError, ValueError) as exc:
        raise _err(path, "crane", f"unknown crane {crane!r}: {exc}") from None
    period = _number(path, "control_period", raw.get("control_period", 0.02), positive=True)
    duration = _number(path, "duration", raw.get("duration", 0.0), nonneg=True)
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err(path, "seed", f"must be an integer >= 0, got {seed!r}")
    moves = raw.get("moves")
    if not isinstance(moves, list) or not moves:
        raise _err(path, "moves", "missing: at least one move is required")
    parsed_moves = [_move(path, i, m, crane_obj) for i, m in enumerate(moves)]
    factors = raw.get("rope_length_factors", [1.0])
    if not isinstance(factors, list) or not factors:
        raise _err(path, "rope_length_factors", "must be a non-empty list of numbers")
    factors = [_number(path, f"rope_length_factors[{i}]", f, positive=True) for i, f in enumerate(factors)]
    for i, f in enumerate(factors):
        rope = crane_obj.rope.length * f
        if not crane_obj.rope.min_length - 1e-9 <= rope <= crane_obj.rope.max_length + 1e-9:
            raise _err(path, f"rope_length_factors[{i}]", f"{f} gives a {rope:.3f} m rope, outside the crane's "
                       f"{crane_obj.rope.min_length}..{crane_obj.rope.max_length} m")
    dist = raw.get("disturbances") or {}
    if not isinstance(dist, dict):
        raise _err(path, "disturbances", "must be a mapping")
    _unknown(path, "disturbances.", dist, DISTURBANCE_KEYS)
    sensors = raw.get("sensors") or {}
    if not isinstance(sensors, dict):
        raise _err(path, "sensors", "must be a mapping")
    _unknown(path, "sensors.", sensors, SENSOR_KEYS)
    run_list = raw.get("runs")
    if not isinstance(run_list, list) or not run_list:
        raise _err(path, "runs", "missing: at least one run (method, controller, estimator) is required")
    out = []
    for i, r in enumerate(run_list):
        spec = _run(path, i, r)
        for j, move in enumerate(parsed_moves):
            for f in factors:
                label = spec["label"] + (f"-move{j + 1}" if len(parsed_moves) > 1 else "") + \
                    ("" if f == 1.0 else f"-rope{f:g}x")
                out.append(RunSpec(scenario=name, name=label, crane=spec.get("crane", crane),
                                   model=spec.get("model", str(raw.get("model", ""))), method=spec["method"],
                                   controller=spec["controller"], estimator=spec["estimator"],
                                   options=spec["options"], move=move, rope_factor=f, control_period=period,
                                   seed=seed, duration=duration, disturbances=dict(dist), sensors=dict(sensors)))
    return out


def _move(path, i: int, m: Any, crane) -> Move:
    key = f"moves[{i}]"
    if not isinstance(m, dict):
        raise _err(path, key, "must be a mapping like {distance: 2.0}")
    _unknown(path, f"{key}.", m, MOVE_KEYS)
    if ("distance" in m) == ("goal" in m):
        raise _err(path, key, "give exactly one of distance (relative, m) or goal (absolute, m)")
    vals = {k: _number(path, f"{key}.{k}", v) for k, v in m.items()}
    for k in ("max_velocity", "max_acceleration", "position_tolerance"):
        if k in vals and vals[k] < 0:
            raise _err(path, f"{key}.{k}", f"must be >= 0, got {vals[k]}")
    if "distance" in vals and vals["distance"] == 0:
        raise _err(path, f"{key}.distance", "must not be 0")
    if "hoist_to" in vals and not crane.rope.min_length <= vals["hoist_to"] <= crane.rope.max_length:
        raise _err(path, f"{key}.hoist_to", f"{vals['hoist_to']} m is outside the rope range "
                   f"{crane.rope.min_length}..{crane.rope.max_length} m")
    if "bridge_distance" in vals and crane.bridge is None:
        raise _err(path, f"{key}.bridge_distance", f"crane {crane.name} has no bridge axis")
    return Move(**vals)


def _run(path, i: int, r: Any) -> dict:
    from crane_planner.api import available_methods

    key = f"runs[{i}]"
    if isinstance(r, str):
        r = {"method": r}
    if not isinstance(r, dict):
        raise _err(path, key, "must be a mapping like {method: zv, controller: feedforward}")
    _unknown(path, f"{key}.", r, RUN_KEYS)
    method = r.get("method")
    methods = available_methods()
    if method not in methods:
        raise _err(path, f"{key}.method", f"unknown method {method!r}; known: {', '.join(methods)}")
    controller = r.get("controller", "feedforward")
    if controller not in CONTROLLERS:
        raise _err(path, f"{key}.controller", f"unknown controller {controller!r}; known: {', '.join(CONTROLLERS)}")
    estimator = r.get("estimator", "pendulum")
    if estimator not in ESTIMATORS:
        raise _err(path, f"{key}.estimator", f"unknown estimator {estimator!r}; known: {', '.join(ESTIMATORS)}")
    opts = r.get("options") or {}
    if not isinstance(opts, dict):
        raise _err(path, f"{key}.options", "must be a mapping of PlanMove option fields")
    _unknown(path, f"{key}.options.", opts, set(PLAN_OPTIONS))
    for k, v in opts.items():
        typ = PLAN_OPTIONS[k]
        if typ is float:
            _number(path, f"{key}.options.{k}", v, nonneg=True)
        elif not isinstance(v, typ) or (typ is int and isinstance(v, bool)):
            raise _err(path, f"{key}.options.{k}", f"must be {typ.__name__}, got {v!r}")
    label = str(r.get("label") or (method if controller == "feedforward" else f"{method}+{controller}"))
    out = {"method": method, "controller": controller, "estimator": estimator, "options": dict(opts),
           "label": label}
    if "crane" in r:
        out["crane"] = str(r["crane"])
    if "model" in r:
        out["model"] = str(r["model"])
    return out
