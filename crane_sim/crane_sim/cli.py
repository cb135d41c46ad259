"""``./crane run crane_sim simulate …``: run a simple rest-to-rest move offline; print metrics or write CSV.

The move is the rigid-body minimum-time trapezoid (or triangle) of ``--distance`` with the axis' velocity and
acceleration limits (or ``--velocity`` / ``--acceleration``), run as a prescribed acceleration through
``--model``; metrics per docs/architecture.md (max sway during the move, residual sway over 3 periods after it).
Bad arguments exit with status 2 and the reason.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys

import numpy as np
from crane_description.cliutil import ensure_parent, guard_pipe

from .offline import SimResult, run_acceleration_profile
from .params import MODEL_CHOICES
from .validation import check_rope_length, load_crane, resolve_model


def trapezoid(distance: float, v_max: float, a_max: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Rigid-body minimum-time acceleration profile (bang–coast–bang; triangular when v_max is not reached),
    with the switching times rounded up to the sample grid and the levels lowered so the move is exact."""
    d = abs(distance)
    sgn = 1.0 if distance >= 0 else -1.0
    ta = min(v_max / a_max, math.sqrt(d / a_max))
    tc = max(0.0, (d - a_max * ta ** 2) / v_max) if ta == v_max / a_max else 0.0
    ta, tc = math.ceil(ta / dt - 1e-9) * dt, math.ceil(tc / dt - 1e-9) * dt
    a_max = d / (ta * (ta + tc)) if ta > 0 else 0.0  # d = a ta (ta + tc)
    tf = 2 * ta + tc
    n = max(2, int(math.ceil(tf / dt)) + 1)
    t = np.arange(n) * dt
    e = 1e-9 * dt
    acc = np.where(t < ta - e, a_max, np.where(t < ta + tc - e, 0.0, np.where(t < tf - e, -a_max, 0.0)))
    return t, sgn * acc


def _positive(kind):
    def conv(s: str) -> float:
        v = float(s)
        if not (math.isfinite(v) and v > 0):
            raise argparse.ArgumentTypeError(f"{kind} must be a positive number, got {s}")
        return v
    return conv


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="simulate", description=__doc__.splitlines()[0])
    ap.add_argument("--crane", default="hoang_lab", help="crane parameter set (crane_description)")
    ap.add_argument("--model", default="auto", choices=MODEL_CHOICES,
                    help="plant model (default auto: the richest the crane supports, as sim_node)")
    ap.add_argument("--axis", default="trolley", choices=("trolley", "bridge"))
    ap.add_argument("--distance", type=float, default=1.0, help="m, signed move distance")
    ap.add_argument("--velocity", type=_positive("velocity"), help="m/s (default: axis limit)")
    ap.add_argument("--acceleration", type=_positive("acceleration"), help="m/s² (default: axis limit)")
    ap.add_argument("--rope-length", type=_positive("rope length"), help="m (default: crane's)")
    ap.add_argument("--physics-dt", type=_positive("physics step"), default=1e-3, help="s")
    ap.add_argument("--sample-dt", type=_positive("sample step"), default=0.01,
                    help="s, profile and output (CSV) grid; a multiple of --physics-dt")
    ap.add_argument("--periods", type=_positive("periods"), default=3.0, help="residual window, pendulum periods")
    ap.add_argument("--json", action="store_true", help="print the metrics as JSON")
    ap.add_argument("--csv", metavar="FILE", help="write the time series to FILE")
    return ap


def metrics(r: SimResult, axis: str) -> dict:
    pos = getattr(r, axis)
    return {"model": r.model, "move_time": r.move_end, "final_position": float(pos[-1]),
            "max_sway_deg": math.degrees(float(r.max_sway())),
            "residual_sway_deg": math.degrees(float(r.residual_sway())),
            "period": r.period, "peak_force": float(np.abs(r.axis_forces[axis]).max())}


def write_csv(path: str, r: SimResult) -> None:
    cols = r.as_dict()
    with open(ensure_parent(path, "simulate"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(list(cols))
        for row in zip(*(np.asarray(v).ravel() for v in cols.values())):
            w.writerow([f"{x:.9g}" for x in row])


def simulate_main(argv: list[str] | None = None) -> int:
    ap = parser()
    a = ap.parse_args(argv)
    try:  # the validation sim_node uses (crane_sim.validation): crane, model, rope length
        crane = load_crane(a.crane)
        model = resolve_model(crane, a.model)
        rope = check_rope_length(crane, a.rope_length)
        ax = crane.axis(a.axis)
    except (ValueError, KeyError) as e:
        ap.error(str(e).strip("'\""))
    if model in ("planar", "planar_hoist") and a.axis != "trolley":
        ap.error(f"model '{model}' has only the trolley axis")
    ratio = a.sample_dt / a.physics_dt
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * ratio:
        ap.error(f"--sample-dt {a.sample_dt} s must be a multiple of --physics-dt {a.physics_dt} s")
    if not math.isfinite(a.distance) or a.distance == 0.0:
        ap.error(f"--distance must be a finite, non-zero number of metres, got {a.distance}")
    if not ax.limits.contains(a.distance):  # the move starts at 0 on the rail
        ap.error(f"--distance {a.distance} m: the goal is outside the {a.axis} rail "
                 f"[{ax.limits.position_min}, {ax.limits.position_max}] m")
    v = a.velocity or ax.limits.max_velocity
    acc = a.acceleration or ax.limits.max_acceleration
    t, prof = trapezoid(a.distance, v, acc, a.sample_dt)
    try:
        r0 = run_acceleration_profile(crane, t, {a.axis: prof}, model=model, rope_length=rope,
                                      physics_dt=a.physics_dt, interpolation="zoh")
        # rest after the move: whole output samples, so the run keeps the --sample-dt grid
        extra = math.ceil((a.periods * r0.period + a.sample_dt) / a.sample_dt) * a.sample_dt
        r = run_acceleration_profile(crane, t, {a.axis: prof}, model=model, rope_length=rope,
                                     physics_dt=a.physics_dt, interpolation="zoh", extra_time=extra)
    except ValueError as e:
        ap.error(str(e))
    m = metrics(r, a.axis)
    if a.csv:
        write_csv(a.csv, r)
    with guard_pipe():
        if a.json:
            print(json.dumps(m))
        elif not a.csv:
            for k, val in m.items():
                print(f"{k:18s} {val}")
    return 0


if __name__ == "__main__":
    sys.exit(simulate_main())
