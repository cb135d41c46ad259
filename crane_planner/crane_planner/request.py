"""What a caller asks the planner for: :class:`PlanRequest`, its validation, and the resolved 1-D move.

Positions are absolute and SI: travel axes (``trolley``, ``bridge``) in metres along their rails, the ``hoist``
as a rope length in metres. Validation raises :class:`~crane_planner.plan.PlanningError` whose message starts
with the offending field name, e.g. ``"goal.trolley: 7.0 m is outside the rail [-0.5, 5.0] m"``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Mapping

from crane_description import Crane, double_pendulum_modes

from .plan import AXES, PlanningError

TRAVEL_AXES = ("trolley", "bridge")
CONSTRAINTS = ("zv", "zvd")
DESIGN_MODES = ("all", "first")


@dataclass(frozen=True)
class PlanRequest:
    """A move request. Unset limits default to the crane's; unset start positions to 0 (travel) or the rope
    length (hoist)."""

    method: str = "trapezoid"
    goal: Mapping[str, float] = field(default_factory=dict)  #: m, absolute per axis (hoist: rope length)
    start: Mapping[str, float] = field(default_factory=dict)  #: m, absolute per axis
    rope_length: float | None = None  #: m, design rope length at the start (default: start hoist or nominal)
    v_max: float | None = None  #: m/s, travel speed limit (default: the crane axis limit)
    a_max: float | None = None  #: m/s², travel acceleration limit (default: the crane axis limit)
    # staircase ([hoang2014])
    stairs: int = 3  #: N, number of acceleration steps after the first ([hoang2014] eq. 14)
    constraint: str = "zv"  #: "zv" (eqs 19–21) or "zvd" (adds eqs 25–26)
    accel_time: float | None = None  #: s, τ_N (N >= 3; default 1.5 T)
    accel_periods: float | None = None  #: k with τ_N = k T (N = 1, 2 must be an integer; default 1)
    # impulse shapers
    damping: float = 0.0  #: pendulum damping ratio ζ the shaper is designed for (and predictions use)
    vibration_tolerance: float = 0.05  #: V of the EI family (fraction of unshaped vibration)
    # notch prefilter ([kress] eq. 17)
    notch_damping: float = 0.5  #: ζ of the notch denominator
    notch_frequency: float | None = None  #: rad/s (default: the pendulum frequency at the design length)
    # robustness to the rope length (auto, time_optimal)
    robust_band: float | None = None  #: ±B relative rope length the plan must tolerate (e.g. 0.25 = ±25 % rope)
    rope_length_band: tuple[float, float] | None = None  #: m, (l_min, l_max) explicitly (overrides robust_band)
    sway_tolerance: float | None = None  #: rad, max residual sway over the band
    # double pendulum (hook block + load) and the nonlinear model
    design_modes: str = "all"  #: "all": shape every pendulum mode of the crane; "first": the first mode only
    refine_nonlinear: bool = False  #: refine the timing on the crane's nonlinear model (crane_sim)
    predict_nonlinear: bool = True  #: also predict max/residual sway on the nonlinear model (Plan.nonlinear)
    # output
    dt: float = 0.01  #: s, sampling period of the returned trajectory
    reduce_velocity_if_infeasible: bool = False  #: lower v_max instead of failing (the plan says so)
    options: Mapping[str, Any] = field(default_factory=dict)  #: method-specific extras (documented per method)

    @classmethod
    def move(cls, distance: float, axis: str = "trolley", start: float = 0.0, **kw: Any) -> "PlanRequest":
        """Convenience: a single-axis move of ``distance`` m from ``start``."""
        return cls(goal={axis: start + distance}, start={axis: start}, **kw)

    def with_changes(self, **kw: Any) -> "PlanRequest":
        return replace(self, **kw)


@dataclass(frozen=True)
class Move1D:
    """A validated single-axis move with every default resolved (what a method's core works on)."""

    axis: str
    start: float  #: m
    distance: float  #: m (signed)
    v_max: float  #: m/s
    a_max: float  #: m/s²
    rope_length: float  #: m
    gravity: float  #: m/s²
    #: rad/s, the pendulum modes the plan is designed for (one for a single pendulum; two for a hook block +
    #: load when design_modes is "all"); the first is :attr:`omega`
    modes: tuple[float, ...] = ()
    #: linear double-pendulum data (hook mass, load mass, sling length) when the crane has a hook block
    hook: tuple[float, float, float] | None = None

    @property
    def omega(self) -> float:
        """rad/s: the first mode; sqrt(g/l) for a single pendulum ([hoang2014] eq. 4)."""
        return self.modes[0] if self.modes else math.sqrt(self.gravity / self.rope_length)

    @property
    def extra_modes(self) -> tuple[float, ...]:
        """rad/s: the modes after the first that the plan must also cancel."""
        return tuple(self.modes[1:])

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega


def _finite(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise PlanningError(f"{name}: must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise PlanningError(f"{name}: must be finite, got {value!r}")
    return v


def _positive(name: str, value: Any) -> float:
    v = _finite(name, value)
    if v <= 0.0:
        raise PlanningError(f"{name}: must be > 0, got {value!r}")
    return v


def start_position(request: PlanRequest, crane: Crane, axis: str) -> float:
    if axis in request.start:
        return float(request.start[axis])
    if axis == "hoist":
        return float(request.rope_length if request.rope_length is not None else crane.rope.length)
    return 0.0


def design_rope_length(request: PlanRequest, crane: Crane) -> float:
    if request.rope_length is not None:
        return float(request.rope_length)
    if "hoist" in request.start:
        return float(request.start["hoist"])
    return float(crane.rope.length)


def validate(request: PlanRequest, crane: Crane, methods: Iterable[str]) -> None:
    """Raise :class:`PlanningError` naming the first invalid field."""
    methods = tuple(methods)
    if request.method not in methods:
        raise PlanningError(f"method: unknown '{request.method}'; valid: {', '.join(sorted(methods))}")
    if not request.goal:
        raise PlanningError("goal: empty; give at least one axis goal, e.g. {'trolley': 4.0}")
    for where in ("goal", "start"):
        for axis, value in getattr(request, where).items():
            if axis not in AXES:
                raise PlanningError(f"{where}.{axis}: unknown axis; valid: {', '.join(AXES)}")
            v = _finite(f"{where}.{axis}", value)
            if axis == "hoist":
                if crane.hoist is None and where == "goal" and v != crane.rope.length:
                    raise PlanningError(f"{where}.hoist: crane '{crane.name}' has no hoist axis")
                if not crane.rope.contains(v):
                    raise PlanningError(f"{where}.hoist: rope length {v} m is outside the crane's range "
                                        f"[{crane.rope.min_length}, {crane.rope.max_length}] m")
                continue
            try:
                ax = crane.axis(axis)
            except KeyError as e:
                raise PlanningError(f"{where}.{axis}: {e.args[0]}") from None
            if not ax.limits.contains(v):
                raise PlanningError(f"{where}.{axis}: {v} m is outside the rail "
                                    f"[{ax.limits.position_min}, {ax.limits.position_max}] m")
    if request.rope_length is not None:
        length = _positive("rope_length", request.rope_length)
        if not crane.rope.contains(length):
            raise PlanningError(f"rope_length: {length} m is outside the crane's range "
                                f"[{crane.rope.min_length}, {crane.rope.max_length}] m")
    for name in ("v_max", "a_max", "accel_time", "accel_periods", "notch_frequency", "sway_tolerance"):
        value = getattr(request, name)
        if value is not None:
            _positive(name, value)
    _positive("dt", request.dt)
    _positive("notch_damping", request.notch_damping)
    if isinstance(request.stairs, bool) or int(request.stairs) != request.stairs or request.stairs < 1:
        raise PlanningError(f"stairs: must be an integer >= 1, got {request.stairs!r}")
    if request.constraint not in CONSTRAINTS:
        raise PlanningError(f"constraint: unknown '{request.constraint}'; valid: {', '.join(CONSTRAINTS)}")
    d = _finite("damping", request.damping)
    if not 0.0 <= d < 1.0:
        raise PlanningError(f"damping: must be in [0, 1), got {request.damping!r}")
    v = _finite("vibration_tolerance", request.vibration_tolerance)
    if not 0.0 < v < 1.0:
        raise PlanningError(f"vibration_tolerance: must be in (0, 1), got {request.vibration_tolerance!r}")
    if request.robust_band is not None:
        b = _finite("robust_band", request.robust_band)
        if not 0.0 <= b < 1.0:
            raise PlanningError(f"robust_band: must be in [0, 1) (relative rope length, e.g. 0.25 for ±25 %), "
                                f"got {request.robust_band!r}")
    if request.design_modes not in DESIGN_MODES:
        raise PlanningError(f"design_modes: unknown '{request.design_modes}'; valid: {', '.join(DESIGN_MODES)}")
    if request.rope_length_band is not None:
        band = tuple(request.rope_length_band)
        if len(band) != 2:
            raise PlanningError("rope_length_band: must be (l_min, l_max)")
        lo, hi = (_positive("rope_length_band", b) for b in band)
        if lo > hi:
            raise PlanningError(f"rope_length_band: l_min {lo} > l_max {hi}")
    for axis in request.goal:
        if axis in TRAVEL_AXES:
            ax = crane.axis(axis)
            for name, lim in (("v_max", ax.limits.max_velocity), ("a_max", ax.limits.max_acceleration)):
                value = getattr(request, name)
                if value is not None and value > lim * (1 + 1e-12):
                    raise PlanningError(f"{name}: {value} exceeds the crane's {axis} limit {lim}")
    moved = [a for a in request.goal if abs(float(request.goal[a]) - start_position(request, crane, a)) > 0.0]
    if not moved:
        raise PlanningError("goal: equals the start on every axis; nothing to plan")


def moved_axes(request: PlanRequest, crane: Crane) -> list[str]:
    return [a for a in AXES if a in request.goal
            and abs(float(request.goal[a]) - start_position(request, crane, a)) > 0.0]


def resolve_move(request: PlanRequest, crane: Crane) -> Move1D:
    """The single travel-axis move of a (validated) request, with defaults from the crane."""
    axes = [a for a in moved_axes(request, crane) if a in TRAVEL_AXES]
    if len(axes) != 1:
        raise PlanningError(f"goal: a single travel axis is needed here, got {axes or 'none'}")
    axis = axes[0]
    lim = crane.axis(axis).limits
    start = start_position(request, crane, axis)
    length = design_rope_length(request, crane)
    modes, hook = crane_modes(crane, length, request.design_modes)
    scale = frequency_scale(request)
    if scale != 1.0:
        modes = tuple(w * scale for w in modes)
    return Move1D(axis=axis, start=start, distance=float(request.goal[axis]) - start,
                  v_max=float(request.v_max if request.v_max is not None else lim.max_velocity),
                  a_max=float(request.a_max if request.a_max is not None else lim.max_acceleration),
                  rope_length=length, gravity=crane.gravity, modes=modes, hook=hook)


def frequency_scale(request: PlanRequest) -> float:
    """options["frequency_scale"] s: design for s × the crane's modes (set by the nonlinear refinement)."""
    s = _finite("options.frequency_scale", request.options.get("frequency_scale", 1.0))
    if not 0.5 <= s <= 2.0:
        raise PlanningError(f"options.frequency_scale: must be in [0.5, 2], got {s}")
    return s


def crane_modes(crane: Crane, rope_length: float, design_modes: str = "all"
                ) -> tuple[tuple[float, ...], tuple[float, float, float] | None]:
    """(modes rad/s, hook data) at ``rope_length``: sqrt(g/l) for a single pendulum ([hoang2014] eq. 4); the two
    double-pendulum modes of a hook block + load ([imu2020] eqs 10–13, crane_description.double_pendulum_modes),
    of which ``design_modes`` "first" keeps the first."""
    if crane.hook is None:
        return (math.sqrt(crane.gravity / rope_length),), None
    hook = (float(crane.hook.mass), float(crane.payload.mass), float(crane.hook.sling_length))
    w = double_pendulum_modes(hook[0], hook[1], rope_length, hook[2], crane.gravity)
    return (w if design_modes == "all" else w[:1]), hook


def rope_band(request: PlanRequest, crane: Crane, default: float | None = None
              ) -> tuple[tuple[float, float] | None, list[str]]:
    """((l_min, l_max) m or None, notes): ``rope_length_band`` as given, else ±``robust_band`` (or
    ``default``) relative rope length around the design length, clipped to the crane's rope range with a note."""
    if request.rope_length_band is not None:
        lo, hi = (float(b) for b in request.rope_length_band)
        band_name = "rope_length_band"
    else:
        b = request.robust_band if request.robust_band else default
        if not b:
            return None, []
        length = design_rope_length(request, crane)
        lo, hi = length * (1.0 - b), length * (1.0 + b)
        band_name = f"robust_band ±{b:g}"
    notes = []
    clo, chi = max(lo, crane.rope.min_length), min(hi, crane.rope.max_length)
    if (clo, chi) != (lo, hi):
        notes.append(f"{band_name}: [{lo:.4g}, {hi:.4g}] m clipped to the crane's rope range "
                     f"[{clo:.4g}, {chi:.4g}] m")
    if clo > chi:
        raise PlanningError(f"{band_name.split()[0]}: [{lo:.4g}, {hi:.4g}] m lies outside the crane's rope range "
                            f"[{crane.rope.min_length}, {crane.rope.max_length}] m")
    return (clo, chi), notes
