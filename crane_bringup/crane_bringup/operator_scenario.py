"""Scripted operator sessions in scenario files (issue 17 item 5; ROS-free): the ``operator:`` key, the run keys
of manual operation and the bounds a session is judged by. :mod:`crane_bringup.scenario` calls it.

    operator:                       # stick deflections from time t (s of sim time), held until the next row
      - {t: 1.0, trolley: 1.0}      # rows as crane_controller.operator_script (t, trolley, bridge, hoist,
      - {t: 6.0, trolley: 0.0}      #   microspeed, deadman, antisway), checked by its parse_rows
    bounds: {residual_sway_deg: 0.3, at_rest: true}   # what every release must meet (operator_metrics.Bounds)
    runs:
      - {manual_shaper: none, label: unshaped}
      - {manual_shaper: zvd, controller: partial_state, antisway: true, return_to_release: false,
         inching_distance: 0.0, bounds: {overtravel_m: 0.6}}

A session replaces ``moves`` (the two exclude each other). Its last row must release every axis (a stick held at
the end would drive the crane into the rail end), and it must release a travel axis at least once (a release is
what is measured); the commanded travel (the rows' speeds, unshaped) must stay inside the rails less the
controller's soft-limit margin. ``antisway: false`` on a run switches anti-sway off for every row that does not
set it. ``rope_id: true`` identifies the rope from the hook IMU (estimator_node ``identify_rope``) and
redesigns the law on it (controller_node ``use_identified_rope``). ``bounds`` on a run replace the scenario's key by key; without any, the issue's goals
(:data:`crane_bringup.operator_metrics.DEFAULT_BOUNDS`: residual ≤ 0.3°, the load at rest within ±10 mm of the
stop point within one period) — judged for every run, failing only runs that ``expect: reach`` (the default
for feedback laws with anti-sway on; ``report`` for the open-loop ``feedforward`` law or anti-sway off).
"""
from __future__ import annotations

from dataclasses import asdict, fields

from .operator_metrics import BOUND_KEYS, DEFAULT_BOUNDS, commanded_speed, release_rows, setup_for

#: run keys of an operator session (with the scenario's common run keys)
MANUAL_KEYS = {"manual_shaper", "antisway", "return_to_release", "inching_distance", "bounds", "rope_id"}
#: the common run keys a move run has and a session has not
MOVE_ONLY_RUN_KEYS = {"method", "options"}


def shaper_names() -> tuple[str, ...]:
    """The shapers a manual run may name: crane_description.shapers' table (one list for the project)."""
    from crane_description.shapers import SHAPER_NAMES

    return tuple(SHAPER_NAMES)


def parse_rows(path, raw, crane) -> tuple[dict, ...]:
    """The ``operator:`` rows, checked (crane_controller.operator_script.parse_rows, then against the crane);
    plain dicts with every field, and ``antisway_given`` where the row set it."""
    from crane_controller.operator_script import parse_rows as parse

    from .scenario import _err, ScenarioError

    try:
        rows = parse(raw, where="operator")
    except ValueError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    out = []
    for i, (r, src) in enumerate(zip(rows, raw)):
        for axis in ("bridge", "hoist"):
            if getattr(r, axis) != 0.0 and getattr(crane, axis) is None:
                raise _err(path, f"operator[{i}].{axis}", f"crane {crane.name} has no {axis} axis")
        out.append({**asdict(r), "antisway_given": "antisway" in src})
    last = rows[-1]
    moving = [a for a in ("trolley", "bridge", "hoist") if getattr(last, a) != 0.0 and last.deadman]
    if moving:
        raise _err(path, f"operator[{len(rows) - 1}]", f"the last row holds {', '.join(moving)} deflected: the "
                   f"stick would stay there after the script; end with every axis at 0 (or deadman: false)")
    setup = setup_for(crane)
    if not release_rows(out, setup):
        raise _err(path, "operator", "the script never releases a travel axis (a row with the stick back to 0 "
                   "after one that moves it): a session is measured per release")
    _check_travel(path, out, crane, setup)
    return tuple(out)


def _check_travel(path, rows, crane, setup) -> None:
    """The commanded travel (unshaped) from the crane's start stays inside the rails less the soft margin."""
    from .scenario import _err, soft_limit_margin

    margin = soft_limit_margin()
    for axis in ("trolley", "bridge"):
        if getattr(crane, axis) is None:
            continue
        lim = crane.axis(axis).limits
        x = lim.start_position
        for i in range(len(rows) - 1):
            x += commanded_speed(rows[i], axis, setup) * (rows[i + 1]["t"] - rows[i]["t"])
            if not lim.position_min + margin <= x <= lim.position_max - margin:
                raise _err(path, f"operator[{i + 1}]", f"the commanded {axis} travel reaches {x:.3f} m by t = "
                           f"{rows[i + 1]['t']:g} s (from the start at {lim.start_position:g} m), outside the rails "
                           f"less the controller's soft-limit margin [{lim.position_min + margin:g}, "
                           f"{lim.position_max - margin:g}] m")


def parse_bounds(path, key: str, raw) -> dict:
    """A ``bounds`` mapping (operator_metrics.Bounds keys), checked."""
    from .scenario import _err, _number, _unknown

    raw = raw or {}
    if not isinstance(raw, dict):
        raise _err(path, key, f"must be a mapping of {', '.join(BOUND_KEYS)}")
    _unknown(path, f"{key}.", raw, set(BOUND_KEYS))
    out = {}
    for k, v in raw.items():
        if k == "at_rest":
            if not isinstance(v, bool):
                raise _err(path, f"{key}.{k}", f"must be true or false, got {v!r}")
            out[k] = v
        elif v is None:
            out[k] = None
        else:
            out[k] = _number(path, f"{key}.{k}", v, positive=k == "rest_band_m")
            if k != "overtravel_m" and out[k] < 0:
                raise _err(path, f"{key}.{k}", f"must be >= 0, got {out[k]}")
    return out


def manual_run(path, key: str, r: dict, scenario_bounds: dict) -> dict:
    """A session run's manual settings: ``manual`` (node parameters and the antisway switch) and ``bounds``."""
    from .scenario import _err, _number

    for k in MOVE_ONLY_RUN_KEYS & set(r):
        raise _err(path, f"{key}.{k}", "an operator session is not planned: runs take manual_shaper (and "
                   "controller, antisway, ...), not method or options")
    shaper = r.get("manual_shaper", "zvd")
    names = shaper_names()
    if shaper not in names:
        raise _err(path, f"{key}.manual_shaper", f"unknown shaper {shaper!r}; known: {', '.join(names)}")
    manual = {"manual_shaper": shaper}
    for k in ("antisway", "return_to_release", "rope_id"):  # rope_id: estimator identify_rope + controller
        v = r.get(k, k == "antisway")                        # use_identified_rope
        if not isinstance(v, bool):
            raise _err(path, f"{key}.{k}", f"must be true or false, got {v!r}")
        manual[k] = v
    manual["inching_distance"] = _number(path, f"{key}.inching_distance", r.get("inching_distance", 0.0),
                                         nonneg=True)
    bounds = {**asdict(DEFAULT_BOUNDS), **scenario_bounds, **parse_bounds(path, f"{key}.bounds", r.get("bounds"))}
    return {"manual": manual, "bounds": bounds}


def default_label(controller: str, manual: dict) -> str:
    label = manual["manual_shaper"] + ("" if controller == "feedforward" else f"+{controller}")
    return label + ("" if manual["antisway"] else "-antisway-off")


def default_expect(controller: str, manual: dict) -> str:
    """``reach`` for a feedback law with anti-sway on, else ``report``."""
    from .scenario import OPEN_LOOP_LAWS

    return "report" if controller in OPEN_LOOP_LAWS or not manual["antisway"] else "reach"


def script_rows(rows: tuple[dict, ...], manual: dict) -> list[dict]:
    """The rows controller_node plays for a run (operator_script's fields): the run's ``antisway`` where the
    row does not set it."""
    keep = {f.name for f in _row_fields()}
    return [{k: (manual["antisway"] if k == "antisway" and not r.get("antisway_given") else v)
             for k, v in r.items() if k in keep} for r in rows]


def _row_fields():
    from crane_controller.operator_script import OperatorRow

    return fields(OperatorRow)
