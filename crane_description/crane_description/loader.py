"""Load and validate crane parameter sets from ``config/cranes/<name>.yaml``.

>>> from crane_description import load, available
>>> crane = load("hoang_lab")
>>> crane.rope.length
1.2

Every problem raises :class:`CraneConfigError` with a message naming the crane, the file, the dotted field and
the problem, e.g. ``crane 'x' (x.yaml): field 'payload.mass': must be > 0, got -1.0``.

Search path: the directories in ``$CRANE_DESCRIPTION_PATH`` (os.pathsep-separated, for your own cranes), then the
package's own ``config/cranes``.
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import math
import os
import typing
from pathlib import Path
from typing import Any

import yaml

from .model import (DRIVE_KINDS, IMU_SENSOR_CLASSES, Axis, AxisLimits, Crane, Drive, Friction, Hook, ImuMount, InductionMotor,
                    Payload, Rope)


class CraneConfigError(ValueError):
    """A crane YAML is missing, malformed or physically invalid. ``errors`` lists every problem found (the
    message joins them, one per line)."""

    def __init__(self, message: str, errors: list[str] | None = None):
        super().__init__(message)
        self.errors = errors or [message]


class _FieldError(Exception):
    """One field's problem while building (collected, then raised together as CraneConfigError)."""


def _package_config_dirs() -> list[Path]:
    here = Path(__file__).resolve().parent.parent / "config" / "cranes"  # source tree / symlink install
    return [here, *_installed_config_dirs(os.environ.get("AMENT_PREFIX_PATH", ""))]


@functools.lru_cache(maxsize=8)
def _installed_config_dirs(ament_prefix_path: str) -> tuple[Path, ...]:
    """The installed share folder's cranes, looked up once per AMENT_PREFIX_PATH (the ament index is files)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return (Path(get_package_share_directory("crane_description")) / "config" / "cranes",)
    except Exception:  # noqa: BLE001 - no ament index (plain pytest on the source tree)
        return ()


@functools.lru_cache(maxsize=None)
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def search_path() -> list[Path]:
    extra = [Path(p) for p in os.environ.get("CRANE_DESCRIPTION_PATH", "").split(os.pathsep) if p]
    seen, out = set(), []
    for d in extra + _package_config_dirs():
        key = str(d.resolve()) if d.exists() else str(d)
        if d.is_dir() and key not in seen:
            seen.add(key)
            out.append(d)
    return out


def _candidates() -> dict[str, Path]:
    """name -> file of every crane YAML on the search path (the first directory that has a name wins)."""
    out: dict[str, Path] = {}
    for d in search_path():
        for f in sorted(d.glob("*.yaml")):
            out.setdefault(f.stem, f)
    return out


def problems() -> dict[str, str]:
    """Crane YAMLs on the search path that do not load: file path -> the reason (every problem, one a line)."""
    out = {}
    for _, f in _candidates().items():
        try:
            load_file(f)
        except CraneConfigError as exc:
            out[str(f)] = str(exc)
    return out


def available() -> list[str]:
    """Names of every crane on the search path that loads, and ``name:variant`` for each declared variant.
    Files that do not load are not listed (see :func:`problems`)."""
    names: set[str] = set()
    for name, f in _candidates().items():
        try:
            load_file(f)
        except CraneConfigError:
            continue
        names.add(name)
        raw = _read_yaml(f) or {}
        for v in (raw.get("variants") or {}):
            names.add(f"{name}:{v}")
    return sorted(names)


def _find(name: str) -> Path:
    for d in search_path():
        f = d / f"{name}.yaml"
        if f.is_file():
            return f
    bases = sorted(_candidates())
    raise CraneConfigError(f"unknown crane '{name}'; available: {', '.join(bases)}")


def load(name: str, variant: str | None = None) -> Crane:
    """Load crane ``name`` (optionally ``name:variant`` or ``variant=...``), validated."""
    if not isinstance(name, str) or not name:
        raise CraneConfigError(f"crane name must be a non-empty string, got {name!r}")
    if ":" in name:
        if variant:
            raise CraneConfigError(f"crane '{name}': give the variant either in the name or as variant=, not both")
        name, variant = name.split(":", 1)
    return load_file(_find(name), variant=variant)


#: libyaml's parser where PyYAML has it (the same documents, ~10x faster than the pure-Python one)
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
#: resolved path -> (text, parsed document): each version of a crane file is parsed once per process
_PARSED: dict[str, tuple[str, Any]] = {}


def _read_yaml(path: Path) -> Any:
    """The parsed file (a deep copy: callers may change it), parsed again only when its text changed (the text is
    read each time: a few kB, where an mtime can stay the same over a quick rewrite). planner_node loads the crane
    of every plan_move request, and the pure-Python parse took ~11 ms of each."""
    text = path.read_text()
    key = str(path.resolve())
    cached = _PARSED.get(key)
    if cached is None or cached[0] != text:
        cached = (text, yaml.load(text, Loader=_YAML_LOADER))
        _PARSED[key] = cached
    return copy.deepcopy(cached[1])


def load_file(path: str | os.PathLike, variant: str | None = None) -> Crane:
    path = Path(path)
    label = f"crane '{path.stem}' ({path.name})"
    try:
        raw = _read_yaml(path)
    except FileNotFoundError:
        raise CraneConfigError(f"{label}: file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise CraneConfigError(f"{label}: not valid YAML: {exc}") from None
    return from_dict(raw, label=label, variant=variant, path=str(path), file_name=path.stem)


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def from_dict(raw: Any, *, label: str = "crane", variant: str | None = None, path: str = "",
              file_name: str | None = None) -> Crane:
    """Build a validated :class:`Crane` from a parsed YAML mapping. Every field problem is reported at once;
    the physical cross-checks (rope range, limits, masses) run, and are reported together, once every field
    is valid."""
    if not isinstance(raw, dict):
        raise CraneConfigError(f"{label}: top level must be a mapping, got {type(raw).__name__}")
    raw = dict(raw)
    variants = raw.pop("variants", None) or {}
    if variant:
        if variant not in variants:
            raise CraneConfigError(f"{label}: unknown variant '{variant}'; available: {', '.join(sorted(variants)) or 'none'}")
        raw = _merge(raw, variants[variant])
    raw.pop("notes", None)
    errors: list[str] = []
    if file_name is not None and isinstance(raw.get("name"), str) and raw["name"] != file_name:
        errors.append(f"{label}: field 'name': must match the file name '{file_name}', got '{raw['name']}'")
    crane = _build(Crane, raw, "", label, errors, extra={"variant": variant or "", "path": path})
    if crane is not None:
        _check_physics(crane, label, errors)
        _check_assumed(crane, raw, label, errors)
    if errors:
        head = errors[0] if len(errors) == 1 else f"{label}: {len(errors)} problems:\n  " + "\n  ".join(errors)
        raise CraneConfigError(head, errors)
    return crane


# ---------------------------------------------------------------------------------------------------------------
# generic dataclass construction with field-named errors

_NESTED = {"trolley": Axis, "bridge": Axis, "hoist": Axis, "rope": Rope, "payload": Payload, "imu": ImuMount,
           "hook": Hook, "limits": AxisLimits, "friction": Friction, "drive": Drive, "motor": InductionMotor}
_POSITIVE = {"gravity", "length", "min_length", "max_length", "max_velocity", "max_acceleration",
             "max_force", "rate", "sling_length", "count", "rated_power", "rated_voltage", "rated_frequency",
             "pole_pairs", "rated_speed", "stator_resistance", "rotor_resistance", "stator_leakage_inductance",
             "rotor_leakage_inductance", "magnetizing_inductance", "rotor_inertia", "gear_ratio", "wheel_radius"}
_NON_NEGATIVE = {"mass", "viscous", "coulomb", "stiction", "twist_stiffness", "inertia_axial", "inertia_transverse",
                 "time_constant", "speed_steps"}


def _msg(label: str, where: str, msg: str) -> str:
    return f"{label}: field '{where}': {msg}"


def _fail(label: str, where: str, msg: str) -> typing.NoReturn:
    raise _FieldError(_msg(label, where, msg))


def _number(value: Any, where: str, label: str, integer: bool = False) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(label, where, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        _fail(label, where, f"must be finite, got {value!r}")
    if integer:
        if int(value) != value:
            _fail(label, where, f"must be an integer, got {value!r}")
        return int(value)
    return float(value)


def _build(cls: type, raw: Any, prefix: str, label: str, errors: list[str], extra: dict | None = None):
    """The dataclass ``cls`` from ``raw``, or None; every field's problem is appended to ``errors``."""
    if not isinstance(raw, dict):
        errors.append(_msg(label, prefix.rstrip(".") or "<top>", f"must be a mapping, got {raw!r}"))
        return None
    hints = _hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    extra = extra or {}
    n_errors = len(errors)
    for name in sorted(set(raw) - set(fields)):
        errors.append(_msg(label, prefix + name, f"unknown field (valid: {', '.join(sorted(set(fields) - set(extra)))})"))
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        where = prefix + name
        if name in extra:
            kwargs[name] = extra[name]
            continue
        if name not in raw or raw[name] is None:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:  # type: ignore[misc]
                errors.append(_msg(label, where, "missing (required)"))
            continue
        try:
            kwargs[name] = _field_value(name, str(hints[name]), raw[name], where, label, errors)
        except _Skip:
            pass
        except _FieldError as exc:
            errors.append(str(exc))
    if len(errors) > n_errors:
        return None
    return cls(**kwargs)


def _field_value(name: str, hint: str, value: Any, where: str, label: str, errors: list[str]) -> Any:
    if name in _NESTED:
        built = _build(_NESTED[name], value, where + ".", label, errors)
        if built is None:
            raise _Skip()
        return built
    if "tuple" in hint:
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            _fail(label, where, f"must be a list of 3 numbers, got {value!r}")
        return tuple(_number(v, f"{where}[{i}]", label) for i, v in enumerate(value))
    if "float" in hint or "int" in hint:
        num = _number(value, where, label, integer="int" in hint and "float" not in hint)
        if name in _POSITIVE and not num > 0:
            _fail(label, where, f"must be > 0, got {num}")
        if name in _NON_NEGATIVE and num < 0:
            _fail(label, where, f"must be >= 0, got {num}")
        return num
    if "dict" in hint:
        if not isinstance(value, dict) or not all(isinstance(v, str) for v in value.values()):
            _fail(label, where, "must be a mapping of field -> reason (text)")
        return dict(value)
    if not isinstance(value, str) or not value.strip():
        _fail(label, where, f"must be a non-empty string, got {value!r}")
    if name == "sensor_class" and value not in IMU_SENSOR_CLASSES:
        _fail(label, where, f"unknown IMU class '{value}' (known: {', '.join(IMU_SENSOR_CLASSES)})")
    return value


class _Skip(_FieldError):
    """A nested mapping whose own fields were already reported."""


def _check_physics(c: Crane, label: str, errors: list[str]) -> None:
    def fail(where: str, msg: str) -> None:
        errors.append(_msg(label, where, msg))

    r = c.rope
    if not r.min_length <= r.max_length:
        fail("rope.min_length", f"must be <= rope.max_length ({r.max_length}), got {r.min_length}")
    if not r.contains(r.length):
        fail("rope.length", f"{r.length} m is outside the rope length range [{r.min_length}, {r.max_length}] m")
    for axis_field in ("trolley", "bridge", "hoist"):
        axis: Axis | None = getattr(c, axis_field)
        if axis is None:
            continue
        if axis.name != axis_field:
            fail(f"{axis_field}.name", f"must be '{axis_field}', got '{axis.name}'")
        lim = axis.limits
        if not lim.position_min < lim.position_max:
            fail(f"{axis_field}.limits.position_min",
                  f"must be < position_max ({lim.position_max}), got {lim.position_min}")
        if lim.start is not None and axis_field == "hoist":
            fail("hoist.limits.start", "the hoist starts at rope.length; remove limits.start")
        elif axis_field != "hoist" and not lim.position_min <= lim.start_position <= lim.position_max:
            fail(f"{axis_field}.limits.start", f"{lim.start_position} m is outside the rails "
                  f"[{lim.position_min}, {lim.position_max}] m")
        if axis_field == "hoist" and (lim.position_min > r.min_length or lim.position_max < r.max_length):
            fail("hoist.limits", f"hoist travel [{lim.position_min}, {lim.position_max}] m must cover "
                  f"the rope length range [{r.min_length}, {r.max_length}] m")
        fr = axis.friction
        if fr.stiction and fr.stiction < fr.coulomb:
            fail(f"{axis_field}.friction.stiction", f"must be >= coulomb ({fr.coulomb} N) or 0, got {fr.stiction}")
        d = axis.drive
        if d.kind not in DRIVE_KINDS:
            fail(f"{axis_field}.drive.kind", f"unknown drive '{d.kind}' (valid: {', '.join(DRIVE_KINDS)})")
        if d.kind == "induction_motor" and d.motor is None:
            fail(f"{axis_field}.drive.motor", "missing (required for an induction_motor drive)")
        if d.speed_steps == 1:
            fail(f"{axis_field}.drive.speed_steps", "must be 0 (continuous) or >= 2")
    for where, mass in (("payload.mass", c.payload.mass), ("trolley.mass", c.trolley.mass),
                        ("bridge.mass", c.bridge.mass if c.bridge else 1.0),
                        ("hook.mass", c.hook.mass if c.hook else 1.0)):
        if not mass > 0:
            fail(where, f"must be > 0 kg, got {mass}")


def _has_field(raw: dict, dotted: str) -> bool:
    node: Any = raw
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def _check_assumed(c: Crane, raw: dict, label: str, errors: list[str]) -> None:
    def fail(where: str, msg: str) -> None:
        errors.append(_msg(label, where, msg))

    for dotted, reason in c.assumed.items():
        if not _has_field(raw, dotted):
            fail(f"assumed.{dotted}", "names a field that the file does not set")
        if not reason.strip():
            fail(f"assumed.{dotted}", "needs a reason")
