"""PNG plots of recorded runs and an animated GIF of one run (matplotlib, Agg backend; ROS-free)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .runs import Run


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _t0(run: Run) -> float:
    return float(run.info.get("move_start", run.truth.t[0]))


def plot_runs(runs: list[Run], out_dir: Path) -> list[Path]:
    """sway.png (sway vs time overlaid), trolley.png (x and v), command.png, estimate.png (estimate vs truth)."""
    plt = _plt()
    out_dir = Path(out_dir)
    files = []

    fig, ax = plt.subplots(figsize=(10, 5))
    for r in runs:
        ax.plot(r.truth.t - _t0(r), np.degrees(r.truth["sway_x"]), lw=1, label=r.name)
    ax.set(xlabel="time from move start [s]", ylabel="sway_x [deg]", title="Sway (ground truth)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    files.append(_save(fig, out_dir / "sway.png"))

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for r in runs:
        a1.plot(r.truth.t - _t0(r), r.truth["trolley"], lw=1, label=r.name)
        a2.plot(r.truth.t - _t0(r), r.truth["trolley_velocity"], lw=1)
    a1.set(ylabel="trolley x [m]", title="Trolley position and velocity")
    a2.set(xlabel="time from move start [s]", ylabel="v [m/s]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.legend(fontsize=7, ncol=2)
    files.append(_save(fig, out_dir / "trolley.png"))

    fig, ax = plt.subplots(figsize=(10, 4))
    for r in runs:
        if r.cmd is not None:
            ax.step(r.cmd.t - _t0(r), r.cmd["trolley"], where="post", lw=1, label=r.name)
    ax.set(xlabel="time from move start [s]", ylabel="trolley command [mode unit]", title="Command")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    files.append(_save(fig, out_dir / "command.png"))

    with_est = [r for r in runs if r.sway is not None and len(r.sway)]
    if with_est:
        fig, ax = plt.subplots(figsize=(10, 4))
        for r in with_est[:4]:
            line, = ax.plot(r.truth.t - _t0(r), np.degrees(r.truth["sway_x"]), lw=1, label=f"{r.name} truth")
            ax.plot(r.sway.t - _t0(r), np.degrees(r.sway["sway_x"]), "--", lw=1, color=line.get_color(),
                    label=f"{r.name} estimate")
        ax.set(xlabel="time from move start [s]", ylabel="sway_x [deg]", title="Estimate vs truth")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        files.append(_save(fig, out_dir / "estimate.png"))
    return files


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    _plt().close(fig)
    return path


def animate_run(run: Run, path: Path, fps: int = 15, max_frames: int = 150) -> Path:
    """An animated GIF of the crane (trolley on its girder, rope, swinging load) from the recorded truth."""
    plt = _plt()
    from matplotlib.animation import FuncAnimation, PillowWriter

    tr = run.truth
    t = tr.t
    frames = np.linspace(t[0], t[-1], min(max_frames, max(2, int((t[-1] - t[0]) * fps))))
    x = np.interp(frames, t, tr["trolley"])
    th = np.interp(frames, t, tr["sway_x"])
    rope = np.interp(frames, t, tr["rope_length"])
    lx, lz = x + rope * np.sin(th), -rope * np.cos(th)
    fig, ax = plt.subplots(figsize=(6, 3))
    lo, hi = min(x.min(), lx.min()) - 0.3, max(x.max(), lx.max()) + 0.3
    ax.set(xlim=(lo, hi), ylim=(-rope.max() * 1.25, 0.25), aspect="equal", xlabel="x [m]")
    ax.plot([lo, hi], [0.05, 0.05], color="0.4", lw=4)
    trolley, = ax.plot([], [], "s", ms=12, color="tab:orange")
    line, = ax.plot([], [], color="k", lw=1.5)
    load_pt, = ax.plot([], [], "s", ms=10, color="tab:blue")
    label = ax.set_title("")

    def draw(i):
        trolley.set_data([x[i]], [0.0])
        line.set_data([x[i], lx[i]], [0.0, lz[i]])
        load_pt.set_data([lx[i]], [lz[i]])
        label.set_text(f"{run.name}   t = {frames[i] - frames[0]:.1f} s   sway {math.degrees(th[i]):+.2f}°")
        return trolley, line, load_pt, label

    anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path
