"""``plan --plot``: every moved axis, the rope length, and the sway on the crane's real model (varying rope
length, both modes of a hook block + load) over the move and three periods after it, next to the unshaped
trapezoid. :func:`plot_data` computes what is drawn (a test reads it back); :func:`write_plot` draws it and
stores the same data as ``<file>.json`` next to the image."""
from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
from crane_description import Crane

from .plan import Plan


def _sway_series(plans: list[Plan], crane: Crane) -> list[dict[str, np.ndarray]]:
    """The nonlinear sway time series of ``plans`` (crane_sim, same model as Plan.nonlinear)."""
    from crane_sim.offline import run_acceleration_profile  # noqa: PLC0415

    from .nonlinear import PHYSICS_DT, sim_model  # noqa: PLC0415

    out = []
    for p in plans:
        dt = p.dt
        t = next(iter(p.axes.values())).t
        acc = {a: ax.acceleration for a, ax in p.axes.items()}
        l_end = float(p.axes["hoist"].position[-1]) if "hoist" in p.axes else p.rope_length
        w = min(p.modes) if p.modes and "hoist" not in p.axes else math.sqrt(crane.gravity / l_end)
        step = dt / max(1, round(dt / PHYSICS_DT))
        res = run_acceleration_profile(crane, t, acc, model=sim_model(p, crane), rope_length=p.rope_length,
                                       physics_dt=step, interpolation="zoh",
                                       extra_time=3.0 * 2.0 * math.pi / w)
        row = {"t": res.t, "sway_x": np.degrees(res.sway_x), "sway_y": np.degrees(res.sway_y),
               "sway": np.degrees(res.sway()), "rope_length": res.rope_length}
        if res.has_load_pendulum:
            row["load_sway_x"], row["load_sway_y"] = np.degrees(res.load_sway_x), np.degrees(res.load_sway_y)
            row["load_sway"] = np.degrees(res.sway(load=True))
        out.append(row)
    return out


def plot_data(plan: Plan, crane: Crane, baseline: Plan | None, title: str) -> dict[str, Any]:
    """Everything the figure shows, as plain lists: per axis t/position/velocity/acceleration, the simulated
    rope length and sway (deg) of the plan and of the unshaped ``baseline``, and the residual-vs-ratio curve."""
    axes = {name: {"t": ax.t.tolist(), "position": ax.position.tolist(), "velocity": ax.velocity.tolist(),
                   "acceleration": ax.acceleration.tolist()} for name, ax in plan.axes.items()}
    plans = [plan] + ([baseline] if baseline is not None else [])
    series = _sway_series(plans, crane)
    data: dict[str, Any] = {"title": title, "method": plan.method, "duration": plan.duration, "axes": axes,
                            "sway": {k: np.asarray(v).tolist() for k, v in series[0].items()}}
    if baseline is not None:
        data["baseline"] = {"method": baseline.method, "duration": baseline.duration,
                            **{k: np.asarray(v).tolist() for k, v in series[1].items()}}
    if plan.residual_vs_ratio is not None:
        r = np.linspace(0.5, 1.5, 201)
        data["residual_vs_ratio"] = {"ratio": r.tolist(), "residual_deg": np.degrees(plan.residual_vs_ratio(r)).tolist()}
    return data


def write_plot(plan: Plan, crane: Crane, path: str, baseline: Plan | None = None, title: str = "") -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = plot_data(plan, crane, baseline, title)
    fig, axs = plt.subplots(5, 1, figsize=(9, 13), constrained_layout=True)
    for name, ax in data["axes"].items():
        if name == "hoist":
            continue
        axs[0].plot(ax["t"], ax["position"], label=f"{name} position [m]")
        axs[1].plot(ax["t"], ax["velocity"], label=f"{name} [m/s]")
        axs[1].plot(ax["t"], ax["acceleration"], "--", label=f"{name} [m/s²]")
    axs[0].set_ylabel("position [m]")
    axs[1].set_ylabel("velocity, acceleration")
    s = data["sway"]
    axs[2].plot(s["t"], s["rope_length"], label=plan.method)
    axs[2].set_ylabel("rope length [m]")
    # signed angles, one line per swinging plane (sway_x: x–z plane, + toward +x; sway_y: y–z plane)
    planes = [k for k in ("x", "y") if k == "x" or any(n != "trolley" and n != "hoist" for n in data["axes"])]
    for k in planes:
        hook = "hook " if "load_sway_x" in s else ""
        axs[3].plot(s["t"], s[f"sway_{k}"], label=f"{plan.method}: {hook}sway_{k}")
        if "load_sway_x" in s:
            axs[3].plot(s["t"], s[f"load_sway_{k}"], label=f"{plan.method}: load sway_{k}")
        if "baseline" in data:
            b = data["baseline"]
            axs[3].plot(b["t"], b[f"sway_{k}"], ":", label=f"unshaped {b['method']}: sway_{k}")
    axs[3].axvline(plan.duration, color="k", lw=0.6)
    axs[3].set_ylabel("sway angle (nonlinear model) [deg]")
    axs[3].set_xlabel("t [s]")
    if "residual_vs_ratio" in data:
        axs[4].plot(data["residual_vs_ratio"]["ratio"], data["residual_vs_ratio"]["residual_deg"])
    axs[4].set_xlabel("frequency ratio ω/ω_design")
    axs[4].set_ylabel("linear residual [deg]")
    for a in axs:
        a.grid(True)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
    fig.suptitle(title)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    with open(str(path) + ".json", "w") as f:
        json.dump(data, f)
    return data
