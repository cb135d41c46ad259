"""The method table: one entry per planning method, and everything derived from it.

Like Klipper's shaper table, each :class:`MethodDef` holds the function ``fn(request, crane) -> Plan`` (a
validated single travel-axis request; :func:`crane_planner.api.plan` handles two-axis and hoisting moves around
it), the request options it uses, the option sets ``auto`` tries (none: auto does not consider it), whether it
supports hoisting during travel, its paper reference and a one-line "when to use". The registry
:data:`METHODS`, the ignored-option notes, ``auto``'s candidates, ``--list-methods``, the CLI help and the
README list all come from :data:`METHOD_TABLE`. Adding a method: one module with its function, one row here.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Any, Callable

from crane_description import Crane

from ..plan import Plan
from ..request import PlanRequest
from . import auto, bang_bang, inverse_dynamics, notch, shaped, staircase, time_optimal, trapezoid

MethodFn = Callable[[PlanRequest, Crane], Plan]

_SHAPER_OPTS = ("damping", "design_modes", "refine_nonlinear")
_EI_OPTS = _SHAPER_OPTS + ("vibration_tolerance",)


@dataclass(frozen=True)
class MethodDef:
    name: str
    fn: MethodFn
    options: tuple[str, ...]  #: PlanRequest option fields the method uses (crane_planner.options)
    #: option sets auto tries (empty: not an auto candidate); {"robust": True}: designed once over auto's band
    auto: tuple[dict[str, Any], ...]
    reference: str  #: docs/references.md key and place, or the textbook source
    when: str  #: one line: when to use it
    hoisting: bool = False  #: supports hoisting during travel (time-varying shaper timing)
    zero_residual: bool = True  #: zero linear residual at the design modes


METHOD_TABLE: tuple[MethodDef, ...] = (
    MethodDef("trapezoid", trapezoid.plan_trapezoid, (), ({},), "rigid-body time-optimal profile",
              "the baseline: shortest move, full sway; only when sway does not matter", hoisting=True,
              zero_residual=False),
    MethodDef("staircase", staircase.plan_staircase,
              ("stairs", "constraint", "accel_time", "accel_periods", "reduce_velocity_if_infeasible",
               "design_modes", "refine_nonlinear"),
              ({"stairs": 3, "constraint": "zv"}, {"stairs": 5, "constraint": "zvd"}),
              "[hoang2014] Sec. 3, eqs 14–28",
              "acceleration in N stairs (few drive set-points); ZVD with N >= 5 for rope-length errors"),
    MethodDef("zv", partial(shaped.plan_shaped, shaper_name="zv"), _SHAPER_OPTS, ({},), "Singer & Seering 1990",
              "shortest shaper (+T/2); rope length known within a few %", hoisting=True),
    MethodDef("mzv", partial(shaped.plan_shaped, shaper_name="mzv"), _SHAPER_OPTS, ({},), "Singhose et al. 1996",
              "between ZV and ZVD: +3/4 T, a little more robust than ZV", hoisting=True),
    MethodDef("zvd", partial(shaped.plan_shaped, shaper_name="zvd"), _SHAPER_OPTS, ({},), "Singer & Seering 1990",
              "the robust default (+T): residual <= ~5 % at ±20 % rope", hoisting=True),
    MethodDef("zvdd", partial(shaped.plan_shaped, shaper_name="zvdd"), _SHAPER_OPTS, ({},), "Singhose et al. 1994",
              "very uncertain rope length (+1.5 T)", hoisting=True),
    MethodDef("ei", partial(shaped.plan_shaped, shaper_name="ei"), _EI_OPTS, ({},), "Singhose, Seering & Singer 1994",
              "robust like ZVD but allows V (5 %) at the design: wider band for the same time", hoisting=True,
              zero_residual=False),
    MethodDef("ei2", partial(shaped.plan_shaped, shaper_name="ei2"), _EI_OPTS, ({},), "Singhose et al. 1997",
              "two-hump EI (+1.5 T): very wide rope-length band", hoisting=True),
    MethodDef("ei3", partial(shaped.plan_shaped, shaper_name="ei3"), _EI_OPTS, ({},), "Singhose et al. 1997",
              "three-hump EI (+2 T): the widest band", hoisting=True, zero_residual=False),
    MethodDef("notch", notch.plan_notch, ("notch_frequency", "notch_damping", "design_modes"), ({},),
              "[kress] eq. 17", "a drive that filters its own velocity reference (streaming, no look-ahead)"),
    MethodDef("inverse_dynamics", inverse_dynamics.plan_inverse_dynamics, ("damping",), (),
              "[yusop2006] Ch. 3–4, eqs 3.7–3.15",
              "a smooth (jerk-free) move; slow (~2.7× rigid), small residual", zero_residual=False),
    MethodDef("bang_bang", bang_bang.plan_bang_bang, (), (), "[yusop2006] Sec. 2.5, 5.4.1",
              "the paper's baseline only (full sway)", zero_residual=False),
    MethodDef("time_optimal", time_optimal.plan_time_optimal,
              ("robust_band", "sway_tolerance", "design_modes", "refine_nonlinear"), ({}, {"robust": True}),
              "linear program (project reference)",
              "the shortest swing-free move; with --robust-band the shortest robust one"),
    MethodDef("auto", auto.plan_auto, ("robust_band", "sway_tolerance", "vibration_tolerance", "design_modes"), (),
              "shaper selection as in Klipper's calibration",
              "don't know which: the shortest method within the tolerance over the rope-length band",
              zero_residual=False),
)

BY_NAME: dict[str, MethodDef] = {m.name: m for m in METHOD_TABLE}
METHODS: dict[str, MethodFn] = {m.name: m.fn for m in METHOD_TABLE}
HOIST_METHODS: tuple[str, ...] = tuple(m.name for m in METHOD_TABLE if m.hoisting)


def option_users(option: str) -> tuple[str, ...]:
    """The methods that use request option ``option``."""
    return tuple(m.name for m in METHOD_TABLE if option in m.options)


def auto_candidates() -> list[tuple[str, dict[str, Any]]]:
    """(method, request overrides) pairs ``auto`` tries, in table order."""
    return [(m.name, dict(o)) for m in METHOD_TABLE for o in m.auto]


def listing() -> str:
    """``--list-methods``: name, when to use, reference."""
    width = max(len(m.name) for m in METHOD_TABLE)
    return "\n".join(f"{m.name:{width}s}  {m.when} [{m.reference}]" for m in METHOD_TABLE)


def markdown_table() -> str:
    """The README's method table."""
    lines = ["| method | when to use | options | auto | hoisting | reference |", "|---|---|---|---|---|---|"]
    for m in METHOD_TABLE:
        lines.append(f"| `{m.name}` | {m.when} | {', '.join(f'`{o}`' for o in m.options) or '–'} | "
                     f"{'yes' if m.auto else 'no'} | {'yes' if m.hoisting else 'no'} | {m.reference} |")
    return "\n".join(lines)
