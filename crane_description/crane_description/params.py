"""Node parameter tables — one declaration per node, ROS-free.

A node lists its parameters once as a :class:`ParamTable` of :class:`Param` (name, default, description, unit,
range or choices). From that one table come:

- the ROS parameter descriptors (ranges, read-only) and the start-up validation (:mod:`crane_description.ros_params`),
- the ``--help`` text of the executable (:meth:`ParamTable.help_text`),
- the README's parameter table (:meth:`ParamTable.markdown`, kept in step by a test),
- the check of command-line overrides: unknown names are refused with the close matches (:meth:`ParamTable.unknown`).

This module imports nothing from ROS so documentation tools and tests can read the tables without rclpy.
"""
from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

#: a number in exponent form without a dot (1e-07): YAML 1.1, and so a ROS `-p name:=1e-07`, reads it as a string
_EXPONENT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+")

ParamValue = bool | int | float | str | list


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "string"
    if isinstance(value, (list, tuple)):
        inner = {_type_name(v) for v in value} or {"float"}
        return f"{inner.pop() if len(inner) == 1 else 'mixed'}[]"
    raise TypeError(f"unsupported parameter default {value!r}")


@dataclass(frozen=True)
class Param:
    """One node parameter.

    ``default`` fixes the type (bool, int, float, str, or a list of float/int/str; an int given for a float
    parameter is accepted). ``min``/``max`` bound numbers (and every element of a number list);
    ``min_inclusive=False`` makes the lower bound strict (``> min``). ``choices`` restricts strings.
    ``read_only``: the node reads the value at start-up only, so ``ros2 param set`` is refused instead of
    "succeeding" without effect.
    """

    name: str
    default: ParamValue
    description: str
    unit: str = ""
    min: float | None = None
    max: float | None = None
    min_inclusive: bool = True
    choices: tuple[str, ...] = ()
    read_only: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.default, tuple):
            object.__setattr__(self, "default", list(self.default))
        _type_name(self.default)  # raises on unsupported types
        problem = self.check(self.default)
        if problem:
            raise ValueError(f"Param {self.name}: default {self.default!r} is invalid: {problem}")

    @property
    def type_name(self) -> str:
        return _type_name(self.default)

    @property
    def range_text(self) -> str:
        if self.choices:
            return " | ".join(self.choices)
        lo = "" if self.min is None else f"{'≥' if self.min_inclusive else '>'} {_num(self.min)}"
        hi = "" if self.max is None else f"≤ {_num(self.max)}"
        return ", ".join(x for x in (lo, hi) if x)

    def coerce(self, value: Any) -> Any:
        """The value in this parameter's type (int → float where the default is a float), or ValueError."""
        t = self.type_name
        if t == "float" and isinstance(value, int) and not isinstance(value, bool):
            return float(value)
        if t == "float" and isinstance(value, str) and _EXPONENT.fullmatch(value.strip()):
            return float(value)  # `-p physics_dt:=1e-07`: ROS's YAML 1.1 reads an exponent without a dot as text
        if t == "float[]" and isinstance(value, (list, tuple)):
            value = [float(v) if isinstance(v, str) and _EXPONENT.fullmatch(v.strip()) else v for v in value]
            if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                return [float(v) for v in value]
        if isinstance(value, tuple):
            value = list(value)
        got = _type_name(value) if isinstance(value, (bool, int, float, str, list)) else type(value).__name__
        if got != t and not (t.endswith("[]") and value == []):
            raise ValueError(f"{self.name}: expected {t}, got {got} {value!r}")
        return value

    def check(self, value: Any) -> str:
        """'' when ``value`` (already of the right type) is in range, else the reason."""
        if self.choices and value not in self.choices:
            return f"must be one of {', '.join(self.choices)}; got {value!r}"
        numbers = value if isinstance(value, list) else [value]
        for v in numbers:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                continue
            if isinstance(v, float) and not math.isfinite(v):
                return f"must be finite; got {v}"
            if self.min is not None and (v < self.min or (not self.min_inclusive and v == self.min)):
                return f"must be {'≥' if self.min_inclusive else '>'} {_num(self.min)}{_u(self.unit)}; got {v}"
            if self.max is not None and v > self.max:
                return f"must be ≤ {_num(self.max)}{_u(self.unit)}; got {v}"
        return ""


def _num(x: float) -> str:
    return f"{x:g}"


def _u(unit: str) -> str:
    return f" {unit}" if unit else ""


def _default_text(value: ParamValue) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, list):
        return "[" + ", ".join(_default_text(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class ParamTable:
    """The parameters of one node (or tool), in declaration order."""

    node: str
    summary: str
    params: Sequence[Param] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        names = [p.name for p in self.params]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"ParamTable {self.node}: duplicate parameters {sorted(dup)}")
        object.__setattr__(self, "params", tuple(self.params))

    def __iter__(self):
        return iter(self.params)

    def __getitem__(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.params]

    def defaults(self) -> dict[str, ParamValue]:
        return {p.name: p.default for p in self.params}

    def close_matches(self, name: str) -> list[str]:
        return difflib.get_close_matches(name, self.names, n=3, cutoff=0.6)

    def unknown(self, names: Iterable[str]) -> list[str]:
        """One message per name that is not a parameter of this node, with the close matches."""
        out = []
        for n in names:
            if n in self.names or n == "use_sim_time":
                continue
            near = self.close_matches(n)
            out.append(f"unknown parameter '{n}'" + (f" (did you mean {', '.join(near)}?)" if near else ""))
        return out

    def validate(self, values: dict[str, Any]) -> dict[str, Any]:
        """Type-coerce and range-check every value; ValueError('name: reason') on the first bad one."""
        out = {}
        for p in self.params:
            v = p.coerce(values.get(p.name, p.default))
            problem = p.check(v)
            if problem:
                raise ValueError(f"{p.name}: {problem}")
            out[p.name] = v
        return out

    def help_text(self) -> str:
        rows = [(p.name, p.type_name, _default_text(p.default), p.unit or "-", p.range_text or "-", p.description)
                for p in self.params]
        head = ("parameter", "type", "default", "unit", "range", "description")
        widths = [max(len(r[i]) for r in [head, *rows]) for i in range(5)]
        lines = [f"{self.node} — {self.summary}", "",
                 f"usage: {self.node} [--help] [--ros-args -p NAME:=VALUE ... --params-file FILE -r FROM:=TO]",
                 "", "parameters (read at start-up; an unknown name or a bad value exits with code 2):"]
        for r in [head, *rows]:
            lines.append("  " + "  ".join(r[i].ljust(widths[i]) for i in range(5)) + "  " + r[5])
        return "\n".join(lines)

    def markdown(self) -> str:
        """The README table: | parameter | type | default | unit | range | description |."""
        lines = ["| parameter | type | default | unit | range | description |", "|---|---|---|---|---|---|"]
        for p in self.params:
            cells = (f"`{p.name}`", p.type_name, f"`{_default_text(p.default)}`", p.unit or "–",
                     p.range_text or "–", p.description)
            lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        return "\n".join(lines)
