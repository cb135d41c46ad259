"""The one option schema: every planner option once, with its PlanRequest field, CLI flag and PlanMove field.

From :data:`OPTIONS` come the CLI arguments of ``plan`` and ``plan_move`` (:func:`add_option_arguments`), the
PlanMove ↔ :class:`~crane_planner.request.PlanRequest` mapping (:func:`request_kwargs_from_msg`,
:func:`msg_fields_from_args`), the "ignored by this method" notes (the users of an option are read from the
method table, :data:`crane_planner.methods.METHOD_TABLE`) and the field names in error messages
(:func:`rename_error`: a planner error starts with the PlanRequest field; the service and the CLI show their own
name for it). ROS-free.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any, Callable, Mapping

#: the rope-length band of ``auto`` when none is given: ±20 % of the design rope length
DEFAULT_AUTO_BAND = 0.2


@dataclass(frozen=True)
class OptionDef:
    """One option. ``field``: PlanRequest attribute; ``cli``: flag without dashes (None: not on the CLI);
    ``srv``: PlanMove request field (None: offline only); ``kind``: float, int, str, bool."""

    field: str
    cli: str | None
    srv: str | None
    kind: type
    help: str
    unit: str = "-"
    choices: tuple[str, ...] = ()
    #: PlanMove sends 0 / "" / False for "not given"
    method_option: bool = True  #: False for the move description (limits, rope length, sampling)

    @property
    def flag(self) -> str | None:
        return None if self.cli is None else "--" + self.cli


OPTIONS: tuple[OptionDef, ...] = (
    # the move
    OptionDef("rope_length", "rope-length", "rope_length", float,
              "design rope length (default: the measured/start rope length or the crane's nominal)", "m",
              method_option=False),
    OptionDef("v_max", "max-velocity", "max_velocity", float, "travel speed limit (default: the crane's)", "m/s",
              method_option=False),
    OptionDef("a_max", "max-acceleration", "max_acceleration", float,
              "travel acceleration limit (default: the crane's)", "m/s^2", method_option=False),
    OptionDef("dt", "dt", "sample_period", float, "sample period of the output trajectory (default 0.01)", "s",
              method_option=False),
    # method options
    OptionDef("stairs", "stairs", "stairs", int, "staircase: number of stairs N (default 3)"),
    OptionDef("constraint", "constraint", "constraint", str, "staircase: zv or zvd (default zv)",
              choices=("zv", "zvd")),
    OptionDef("accel_time", "accel-time", "accel_time", float,
              "staircase: acceleration time tau_N (default 1.5 T for N >= 3; k T for N = 1, 2; within 0.1 %% of "
              "a whole number of periods it is snapped to k T)", "s"),
    OptionDef("accel_periods", "accel-periods", None, float,
              "staircase: tau_N as a number of periods k (N = 1, 2: integer)"),
    OptionDef("damping", "damping", "damping_ratio", float, "pendulum damping ratio the shapers design for"),
    OptionDef("vibration_tolerance", "vibration-tolerance", "vibration_tolerance", float,
              "EI shapers' V (default 0.05); service: also auto's tolerance as a fraction of the unshaped residual"),
    OptionDef("robust_band", "robust-band", "robust_band", float,
              "rope-length uncertainty: +-B relative rope length, e.g. 0.25 for +-25 %% rope (auto default 0.2); "
              "clipped to the crane's rope range"),
    OptionDef("sway_tolerance", "sway-tolerance", None, float,
              "auto / robust time_optimal: residual tolerance over the band (default: auto 5 %%, time_optimal 1 %% "
              "of the unshaped residual)", "rad"),
    OptionDef("notch_frequency", "notch-frequency", None, float, "notch: frequency (default the pendulum's)",
              "rad/s"),
    OptionDef("notch_damping", "notch-damping", None, float, "notch: denominator damping (default 0.5)"),
    OptionDef("design_modes", "design-modes", "design_modes", str,
              "double-pendulum cranes: shape 'all' modes (default) or only the 'first'",
              choices=("all", "first")),
    OptionDef("refine_nonlinear", "refine-nonlinear", "refine_nonlinear", bool,
              "refine the timing on the crane's nonlinear model so its residual meets the tolerance"),
    OptionDef("reduce_velocity_if_infeasible", "reduce-velocity", "reduce_velocity_if_infeasible", bool,
              "staircase: lower v_max instead of failing"),
)

BY_FIELD: dict[str, OptionDef] = {o.field: o for o in OPTIONS}

#: positions: PlanRequest field path -> (PlanMove field, CLI flag)
POSITION_NAMES: dict[str, tuple[str, str]] = {
    "goal.trolley": ("goal_trolley", "--distance (goal trolley position)"),
    "goal.bridge": ("goal_bridge", "--bridge-distance (goal bridge position)"),
    "goal.hoist": ("goal_rope_length", "--hoist-to"), "start.trolley": ("start_trolley", "--start"),
    "start.bridge": ("start_bridge", "--start"), "start.hoist": ("rope_length", "--rope-length"),
    "rope_length_band": ("robust_band", "--robust-band"),
}


def add_option_arguments(parser: argparse.ArgumentParser, *, service: bool = False) -> None:
    """One argparse option per :data:`OPTIONS` row (for ``service``: only rows PlanMove carries)."""
    for o in OPTIONS:
        if o.cli is None or (service and o.srv is None):
            continue
        unit = "" if o.unit == "-" else f"[{o.unit}] "
        if o.kind is bool:
            parser.add_argument(o.flag, dest=o.field, action="store_true", help=unit + o.help)
        else:
            parser.add_argument(o.flag, dest=o.field, type=o.kind, default=None, choices=o.choices or None,
                                help=unit + o.help)


def given_options(args: argparse.Namespace) -> dict[str, Any]:
    """{field: value} for every schema option set on the command line."""
    out = {}
    for o in OPTIONS:
        value = getattr(args, o.field, None)
        if value not in (None, False):
            out[o.field] = value
    return out


def request_kwargs_from_msg(req: Any, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """PlanRequest keyword arguments from a PlanMove request (0 / "" / false = not given; a field the message
    definition does not have yet is not given)."""
    out = {}
    for o in OPTIONS:
        if o.srv is None or o.field in skip or not hasattr(req, o.srv):
            continue
        value = getattr(req, o.srv)
        if o.kind is bool:
            if value:
                out[o.field] = True
        elif o.kind is str:
            if value:
                out[o.field] = str(value)
        elif value != 0:
            out[o.field] = o.kind(value)
    return out


def msg_fields_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """PlanMove field -> value for every service option given on the command line."""
    return {o.srv: value for o in OPTIONS if o.srv is not None
            for value in [getattr(args, o.field, None)] if value not in (None, False)}


def ignored_options(method: str, given: Mapping[str, Any], users: Callable[[str], tuple[str, ...]]) -> list[str]:
    """Notes for the method options in ``given`` (field -> value; 0, "", False, None = not given) that
    ``method`` does not use, e.g. "stairs is ignored by zv (used by staircase)"; ``users(field)`` names the
    methods that use an option (from the method table)."""
    notes = []
    for name, value in given.items():
        o = BY_FIELD.get(name)
        if o is None or not o.method_option or value in (None, 0, 0.0, "", False):
            continue
        who = users(name)
        if who and method not in who:
            notes.append(f"{name} is ignored by {method} (used by {', '.join(who)})")
    return notes


def rename_error(message: str, where: str) -> str:
    """Rewrite the leading ``field:`` of a planner error to the ``where`` name ("srv" or "cli")."""
    head, sep, rest = message.partition(":")
    if not sep:
        return message
    key = head.removeprefix("options.")
    if key in POSITION_NAMES:
        srv, cli = POSITION_NAMES[key]
        return f"{srv if where == 'srv' else cli}:{rest}"
    o = BY_FIELD.get(key)
    if o is None:
        return message
    name = o.srv if where == "srv" else o.flag
    return f"{name}:{rest}" if name else message
