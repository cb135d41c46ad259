"""Sweep specs (YAML) → the list of points. Names follow the scenario files (crane_bringup/scenario.py):

    name: hoang_map
    crane: hoang_lab
    control_period: 0.02          # s (a factor may sweep it)
    moves: [{distance: 2.0}]      # trolley moves (distance, optional start), m
    methods: [zv, zvd, ei]        # crane_planner methods
    laws: [feedforward, partial_state]   # crane_controller laws
    estimator: pendulum           # truth | pendulum | quaternion
    seed: null                    # null: every point seeded from its own inputs; an integer: that seed
    duration: 0                   # s per run (0: plan + 3 pendulum periods + 1 s)
    disturbances: {wind_force: [0, 0, 0], wind_gusts: [[2.0, 1.0, 0.4, 0, 0]], wind_turbulence_std: 0}
    sensors: {imu_noise: true, imu_bias_accel: 0, imu_bias_gyro: 0, imu_dropout_fraction: 0}
    estimator_latency_periods: 0
    rope_id: false                # identify the rope from the hook IMU (PointSpec.rope_id; pendulum estimator)
    sample: grid                  # grid (every combination) | lhs (seeded Latin hypercube)
    samples: 200                  # lhs: points per method × law × move
    sample_seed: 0                # lhs
    batch_size: 8                 # points per Dask task
    factors:                      # grid: a list, or {min, max, num}; lhs: {min, max} (or a list: its values)
      rope_length_factors: {min: 0.7, max: 1.3, num: 13}
      payload_mass_factor: [0.5, 1.0, 1.5]

Factors (``FACTORS``) are PointSpec fields; ``rope_length_factors`` is the scenario files' name of
``rope_length_factor``, ``imu_noise_seed`` the noise ``seed``, ``initial_sway_x_deg`` an initial swing in
degrees. Every error names the key (:class:`SpecError`); the CLI exits 2 with it.
"""
from __future__ import annotations

import difflib
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .point import ESTIMATORS, GUST_ANCHORS, PointSpec

TOP_KEYS = {"name", "description", "crane", "control_period", "physics_dt", "moves", "methods", "laws",
            "estimator", "seed", "duration", "disturbances", "sensors", "estimator_latency_periods",
            "drive_time_constant", "sample", "samples", "sample_seed", "batch_size", "factors", "gust",
            "settle_tolerance", "position_tolerance", "rope_id"}
MOVE_KEYS = {"distance", "start"}
DISTURBANCE_KEYS = {"wind_force", "wind_gusts", "wind_turbulence_std"}
SENSOR_KEYS = {"imu_noise", "imu_bias_accel", "imu_bias_gyro", "imu_dropout_fraction"}
GUST_KEYS = {"force", "time", "duration", "anchor"}
#: factor name -> (PointSpec field, kind) with kind float | int
FACTORS = {
    "rope_length_factors": ("rope_length_factor", float), "rope_length_factor": ("rope_length_factor", float),
    "payload_mass_factor": ("payload_mass_factor", float), "gust_force": ("gust_force", float),
    "gust_time": ("gust_time", float), "gust_duration": ("gust_duration", float),
    "imu_noise_seed": ("seed", int), "seed": ("seed", int), "drive_time_constant": ("drive_time_constant", float),
    "control_period": ("control_period", float), "initial_sway_x": ("initial_sway_x", float),
    "initial_sway_x_deg": ("initial_sway_x", float), "imu_bias_accel": ("imu_bias_accel", float),
    "imu_bias_gyro": ("imu_bias_gyro", float), "imu_dropout_fraction": ("imu_dropout_fraction", float),
    "estimator_latency_periods": ("estimator_latency_periods", int),
    "wind_turbulence_std": ("wind_turbulence_std", float),
}
SAMPLES = ("grid", "lhs")


class SpecError(ValueError):
    """A bad sweep spec: ``file: key: reason``."""


@dataclass
class Sweep:
    name: str
    path: Path
    points: list[PointSpec]
    factors: dict[str, str]  #: factor name in the spec -> PointSpec field
    batch_size: int
    raw: dict


def _err(path, key: str, why: str) -> SpecError:
    return SpecError(f"{path}: {key}: {why}")


def _unknown(path, where: str, got: dict, allowed) -> None:
    for k in got:
        if k not in allowed:
            near = difflib.get_close_matches(str(k), sorted(allowed), n=1)
            raise _err(path, f"{where}{k}", "unknown key" + (f" (did you mean {near[0]}?)" if near else "") +
                       f"; allowed: {', '.join(sorted(allowed))}")


def _num(path, key, v, *, positive=False, nonneg=False, integer=False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _err(path, key, f"must be a finite number, got {v!r}")
    if integer and int(v) != v:
        raise _err(path, key, f"must be an integer, got {v!r}")
    if positive and not v > 0:
        raise _err(path, key, f"must be > 0, got {v}")
    if nonneg and v < 0:
        raise _err(path, key, f"must be >= 0, got {v}")
    return int(v) if integer else float(v)


def _names(path, key, v, known) -> list[str]:
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, list) or not v or not all(isinstance(x, str) for x in v):
        raise _err(path, key, f"must be a non-empty list of names; known: {', '.join(known)}")
    for i, x in enumerate(v):
        if x not in known:
            raise _err(path, f"{key}[{i}]", f"unknown {x!r}; known: {', '.join(known)}")
    return list(dict.fromkeys(v))


def _factor_values(path, key: str, v: Any, kind, sample: str) -> Any:
    """grid: the list of values; lhs: ('range', lo, hi) or ('list', values)."""
    integer = kind is int
    if isinstance(v, list):
        if not v:
            raise _err(path, key, "must not be empty")
        vals = [_num(path, f"{key}[{i}]", x, integer=integer) for i, x in enumerate(v)]
        return vals if sample == "grid" else ("list", vals)
    if isinstance(v, dict):
        _unknown(path, f"{key}.", v, {"min", "max", "num"})
        for k in ("min", "max"):
            if k not in v:
                raise _err(path, f"{key}.{k}", "missing")
        lo, hi = _num(path, f"{key}.min", v["min"]), _num(path, f"{key}.max", v["max"])
        if hi < lo:
            raise _err(path, f"{key}.max", f"must be >= min ({lo}), got {hi}")
        if sample == "lhs":
            if "num" in v:
                raise _err(path, f"{key}.num", "not used by sample: lhs (give samples: N)")
            return ("range", lo, hi)
        if "num" not in v:
            raise _err(path, f"{key}.num", "missing: a grid range needs num (number of values)")
        n = _num(path, f"{key}.num", v["num"], positive=True, integer=True)
        vals = [float(x) for x in np.linspace(lo, hi, n)]
        return [int(round(x)) for x in vals] if integer else vals
    raise _err(path, key, f"must be a list of values or {{min, max{', num' if sample == 'grid' else ''}}}, "
               f"got {v!r}")


def lhs_unit(n: int, d: int, seed: int) -> np.ndarray:
    """A Latin hypercube in [0, 1)^d: each column one sample in each of n strata, strata permuted (seeded)."""
    rng = np.random.default_rng(seed)
    u = (np.arange(n)[:, None] + rng.random((n, d))) / n
    for j in range(d):
        u[:, j] = u[rng.permutation(n), j]
    return u


def _field_value(name: str, field: str, kind, x):
    if name == "initial_sway_x_deg":
        return math.radians(x)
    return int(x) if kind is int else float(x)


def load_sweep(path_or_text: str | Path, text: str | None = None) -> Sweep:
    """Parse and expand a spec file (or ``text`` with ``path_or_text`` as its name)."""
    path = Path(path_or_text)
    try:
        raw = yaml.safe_load(text if text is not None else path.read_text())
    except FileNotFoundError:
        raise SpecError(f"{path}: no such spec file") from None
    except yaml.YAMLError as exc:
        raise SpecError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(raw, dict):
        raise SpecError(f"{path}: expected a mapping of sweep keys")
    return expand(path, raw)


def expand(path, raw: dict) -> Sweep:
    from crane_controller.controller import LAWS
    from crane_planner.api import available_methods
    from crane_sim.validation import load_crane

    _unknown(path, "", raw, TOP_KEYS)
    crane = raw.get("crane")
    if not isinstance(crane, str) or not crane:
        raise _err(path, "crane", "missing: a crane_description name is required")
    try:
        crane_obj = load_crane(crane)
    except ValueError as exc:
        raise _err(path, "crane", str(exc)) from None
    base: dict[str, Any] = {"crane": crane}
    for key in ("control_period", "physics_dt", "settle_tolerance", "position_tolerance"):
        if key in raw:
            base[key] = _num(path, key, raw[key], positive=True)
    if "duration" in raw:
        base["duration"] = _num(path, "duration", raw["duration"], nonneg=True)
    if "drive_time_constant" in raw and raw["drive_time_constant"] is not None:
        base["drive_time_constant"] = _num(path, "drive_time_constant", raw["drive_time_constant"], nonneg=True)
    if "estimator_latency_periods" in raw:
        base["estimator_latency_periods"] = _num(path, "estimator_latency_periods", raw["estimator_latency_periods"],
                                                 nonneg=True, integer=True)
    seed = raw.get("seed")
    if seed is not None:
        base["seed"] = _num(path, "seed", seed, nonneg=True, integer=True)
    est = raw.get("estimator", "pendulum")
    if est not in ESTIMATORS:
        raise _err(path, "estimator", f"unknown {est!r}; known: {', '.join(ESTIMATORS)}")
    if "rope_id" in raw:
        from crane_estimator.rope_id import refusal

        if not isinstance(raw["rope_id"], bool):
            raise _err(path, "rope_id", f"true or false, got {raw['rope_id']!r}")
        why = refusal(crane_obj, est) if raw["rope_id"] else ""
        if why:
            raise _err(path, "rope_id", why)
        base["rope_id"] = raw["rope_id"]
    base["estimator"] = est
    for section, keys in (("disturbances", DISTURBANCE_KEYS), ("sensors", SENSOR_KEYS), ("gust", GUST_KEYS)):
        sec = raw.get(section) or {}
        if not isinstance(sec, dict):
            raise _err(path, section, "must be a mapping")
        _unknown(path, f"{section}.", sec, keys)
        for k, v in sec.items():
            key = f"{section}.{k}"
            if k == "wind_force":
                if not isinstance(v, list) or len(v) != 3:
                    raise _err(path, key, f"must be [Fx, Fy, Fz] in N, got {v!r}")
                base[k] = tuple(_num(path, f"{key}[{i}]", x) for i, x in enumerate(v))
            elif k == "wind_gusts":
                if not isinstance(v, list):
                    raise _err(path, key, "must be a list of [t0, duration, Fx, Fy, Fz] (s, s, N, N, N)")
                gusts = []
                for i, g in enumerate(v):
                    if not isinstance(g, list) or len(g) != 5:
                        raise _err(path, f"{key}[{i}]", f"must be [t0, duration, Fx, Fy, Fz], got {g!r}")
                    vals = tuple(_num(path, f"{key}[{i}][{j}]", x) for j, x in enumerate(g))
                    if not vals[1] > 0:
                        raise _err(path, f"{key}[{i}][1]", f"duration must be > 0, got {vals[1]}")
                    gusts.append(vals)
                base[k] = tuple(gusts)
            elif k == "imu_noise":
                if not isinstance(v, bool):
                    raise _err(path, key, f"must be true or false, got {v!r}")
                base[k] = v
            elif section == "gust":
                if k == "anchor":
                    if v not in GUST_ANCHORS:
                        raise _err(path, key, f"unknown {v!r}; known: {', '.join(GUST_ANCHORS)}")
                    base["gust_anchor"] = v
                else:
                    base[f"gust_{k}"] = _num(path, key, v, positive=(k == "duration"))
            elif k == "imu_dropout_fraction":
                x = _num(path, key, v, nonneg=True)
                if x >= 1:
                    raise _err(path, key, f"must be < 1, got {x}")
                base[k] = x
            else:
                base[k] = _num(path, key, v, nonneg=(k == "wind_turbulence_std"))
    methods = _names(path, "methods", raw.get("methods"), available_methods())
    laws = _names(path, "laws", raw.get("laws", ["feedforward"]), LAWS)
    moves_raw = raw.get("moves")
    if not isinstance(moves_raw, list) or not moves_raw:
        raise _err(path, "moves", "missing: at least one move like {distance: 2.0} is required")
    moves = []
    lim = crane_obj.trolley.limits
    for i, m in enumerate(moves_raw):
        if not isinstance(m, dict):
            raise _err(path, f"moves[{i}]", "must be a mapping like {distance: 2.0}")
        _unknown(path, f"moves[{i}].", m, MOVE_KEYS)
        if "distance" not in m:
            raise _err(path, f"moves[{i}].distance", "missing")
        d = _num(path, f"moves[{i}].distance", m["distance"])
        if d == 0:
            raise _err(path, f"moves[{i}].distance", "must not be 0")
        mv = {"distance": d}
        if m.get("start") is not None:
            s = _num(path, f"moves[{i}].start", m["start"])
            if not lim.position_min <= s <= lim.position_max:
                raise _err(path, f"moves[{i}].start", f"{s} m is outside the rails "
                           f"[{lim.position_min}, {lim.position_max}] m")
            mv["start"] = s
        moves.append(mv)
    sample = raw.get("sample", "grid")
    if sample not in SAMPLES:
        raise _err(path, "sample", f"unknown {sample!r}; known: {', '.join(SAMPLES)}")
    batch = _num(path, "batch_size", raw.get("batch_size", 4), positive=True, integer=True)
    facs = raw.get("factors") or {}
    if not isinstance(facs, dict):
        raise _err(path, "factors", "must be a mapping of factor name -> values")
    _unknown(path, "factors.", facs, FACTORS)
    targets = [FACTORS[k][0] for k in facs]
    dup = sorted({t for t in targets if targets.count(t) > 1})
    if dup:
        raise _err(path, "factors", f"two factors set the same input {dup}")
    values = {k: _factor_values(path, f"factors.{k}", v, FACTORS[k][1], sample) for k, v in facs.items()}
    _check_ranges(path, values, crane_obj)
    names = list(values)
    if sample == "grid":
        if "samples" in raw or "sample_seed" in raw:
            raise _err(path, "samples" if "samples" in raw else "sample_seed", "only used by sample: lhs")
        combos = list(itertools.product(*(values[k] for k in names))) if names else [()]
    else:
        n = _num(path, "samples", raw.get("samples"), positive=True, integer=True) if "samples" in raw else None
        if n is None:
            raise _err(path, "samples", "missing: sample: lhs needs samples: N")
        sseed = _num(path, "sample_seed", raw.get("sample_seed", 0), nonneg=True, integer=True)
        u = lhs_unit(n, len(names), sseed)
        combos = []
        for row in u:
            c = []
            for j, k in enumerate(names):
                v = values[k]
                if v[0] == "range":
                    x = v[1] + row[j] * (v[2] - v[1])
                    c.append(math.floor(x) if FACTORS[k][1] is int else x)
                else:
                    c.append(v[1][min(int(row[j] * len(v[1])), len(v[1]) - 1)])
            combos.append(tuple(c))
    points, seen = [], set()
    for method in methods:
        for law in laws:
            for mv in moves:
                for combo in combos:
                    kw = dict(base, method=method, law=law, **mv)
                    for k, x in zip(names, combo):
                        fld, kind = FACTORS[k]
                        kw[fld] = _field_value(k, fld, kind, x)
                    p = PointSpec(**kw)
                    if p.point_id not in seen:
                        seen.add(p.point_id)
                        points.append(p)
    return Sweep(str(raw.get("name") or path.stem), path, points, {k: FACTORS[k][0] for k in names}, batch, raw)


def _check_ranges(path, values: dict, crane) -> None:
    """Values a point would refuse anyway, named here before any point runs."""
    def all_values(v):
        return v if isinstance(v, list) else (list(v[1]) if v[0] == "list" else [v[1], v[2]])

    for k, v in values.items():
        vals = all_values(v)
        fld = FACTORS[k][0]
        for x in vals:
            if fld in ("rope_length_factor", "payload_mass_factor", "control_period", "gust_duration") and not x > 0:
                raise _err(path, f"factors.{k}", f"values must be > 0, got {x}")
            if fld == "rope_length_factor":
                rope = crane.rope.length * x
                if not crane.rope.min_length - 1e-9 <= rope <= crane.rope.max_length + 1e-9:
                    raise _err(path, f"factors.{k}", f"{x} gives a {rope:.3f} m rope, outside the crane's "
                               f"{crane.rope.min_length}..{crane.rope.max_length} m")
            if fld in ("seed", "estimator_latency_periods", "drive_time_constant", "imu_dropout_fraction",
                       "wind_turbulence_std") and x < 0:
                raise _err(path, f"factors.{k}", f"values must be >= 0, got {x}")
            if fld == "imu_dropout_fraction" and x >= 1:
                raise _err(path, f"factors.{k}", f"values must be < 1, got {x}")

