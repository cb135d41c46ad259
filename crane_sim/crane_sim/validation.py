"""One validation path for the crane, the plant model and the rope length, shared by every entry point of
crane_sim (``simulate``, :class:`crane_sim.simulator.SimConfig` and so sim_node) — and offered to the other
packages (the planner's CLI and node can call the same functions).

Each function raises ``ValueError("<parameter>: <reason>")``; CLIs turn that into exit 2, nodes into
"invalid parameter" and exit 2.
"""
from __future__ import annotations

from crane_description import Crane, load

from .registry import MODEL_NAMES

AUTO = "auto"  #: model name meaning "the richest model the crane's description supports"


def load_crane(name: str) -> Crane:
    """The crane ``name`` (``name`` or ``name:variant``); ValueError('crane: ...') naming the available ones."""
    try:
        return load(name)
    except ValueError as exc:  # CraneConfigError is a ValueError
        raise ValueError(f"crane: {exc}") from None


def default_model(crane: Crane) -> str:
    """The richest model the crane's description supports."""
    if crane.hook is not None:
        return "double_pendulum"
    if crane.bridge is not None:
        return "gantry_3d"
    if crane.hoist is not None:
        return "planar_hoist"
    return "planar"


def resolve_model(crane: Crane, model: str) -> str:
    """``auto`` (or '') -> :func:`default_model`; otherwise a known model the crane can run."""
    if model in ("", AUTO):
        return default_model(crane)
    if model not in MODEL_NAMES:
        raise ValueError(f"model: unknown '{model}'; valid: {AUTO}, {', '.join(MODEL_NAMES)}")
    if model == "double_pendulum" and crane.hook is None:
        raise ValueError(f"model: double_pendulum needs a crane with a hook block ('{crane.name}' has none)")
    return model


def check_rope_length(crane: Crane, rope_length: float | None) -> float | None:
    """None or 0 -> None (the crane's nominal); else the length, which must lie in the crane's rope range."""
    if rope_length is None or rope_length == 0.0:
        return None
    v = float(rope_length)
    if not crane.rope.contains(v):
        raise ValueError(f"rope_length: {v} m is outside the crane's range "
                         f"[{crane.rope.min_length:g}, {crane.rope.max_length:g}] m")
    return v
