"""A recorded run as numpy arrays (ROS-free): ground truth, estimates, commands, reference and the run
information the runner stored in the bag (:data:`crane_bringup.bagio.RUN_INFO`)."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import bagio, msgdefs

TRUTH_FIELDS = ("trolley", "trolley_velocity", "bridge", "bridge_velocity", "rope_length", "rope_rate",
                "sway_x", "sway_y", "sway_x_rate", "sway_y_rate", "load_sway_x", "load_sway_y")
SWAY_FIELDS = ("sway_x", "sway_y", "sway_x_rate", "sway_y_rate")
CMD_FIELDS = ("trolley", "bridge", "hoist")


def _t(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


@dataclass
class Series:
    """Samples of one topic: ``t`` (header stamp, s) and one array per field."""

    t: np.ndarray
    values: dict[str, np.ndarray] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]

    def __len__(self) -> int:
        return int(self.t.size)


def _series(rows: list[tuple[float, dict]], names) -> Series:
    rows.sort(key=lambda r: r[0])
    t = np.array([r[0] for r in rows], float)
    return Series(t, {n: np.array([r[1][n] for r in rows], float) for n in names})


@dataclass
class Run:
    path: Path
    info: dict
    truth: Series
    sway: Series | None = None          # estimator output
    cmd: Series | None = None
    cmd_mode: int | None = None
    reference: dict | None = None       # method, duration, rope_length, design_frequency, goal, start_time
    has_load: bool = False
    counts: dict[str, int] = field(default_factory=dict)
    complete: bool = True

    @property
    def name(self) -> str:
        return str(self.info.get("run") or self.path.name)


def topic(info: dict, name: str) -> str:
    ns = info.get("namespace", "/crane").rstrip("/")
    return f"{ns}/{name}"


def load_run(path: str | os.PathLike) -> Run:
    """Read a run's bag (ValueError naming the bag when it has no ground truth)."""
    path = Path(path)
    meta = bagio.bag_info(path)
    info = dict(meta.run_info)
    names = {k: topic(info, k) for k in ("state_truth", "sway", "cmd", "reference", "controller/status")}
    truth, sway, cmd, ref, mode, has_load = [], [], [], None, None, False
    tracking: list[float] = []
    for m in bagio.iter_messages(path, set(names.values())):
        msg = msgdefs.deserialize(m.data, m.msgtype, m.schema)
        if m.topic == names["state_truth"]:
            truth.append((_t(msg.header.stamp), {f: getattr(msg, f) for f in TRUTH_FIELDS}))
            has_load = has_load or bool(msg.has_load_pendulum)
        elif m.topic == names["sway"]:
            row = {f: getattr(msg, f) for f in SWAY_FIELDS}
            row["valid"] = float(msg.valid)
            sway.append((_t(msg.header.stamp), row))
        elif m.topic == names["cmd"]:
            cmd.append((_t(msg.header.stamp), {f: getattr(msg, f) for f in CMD_FIELDS}))
            mode = int(msg.mode)
        elif m.topic == names["controller/status"]:
            if msg.state == msg.STATE_TRACKING:  # the move runs (the bag's schema carries the constants)
                tracking.append(_t(msg.header.stamp))
        elif m.topic == names["reference"]:
            pts = msg.trajectory.points
            ref = {"method": msg.method, "duration": msg.duration, "rope_length": msg.rope_length,
                   "design_frequency": msg.design_frequency, "start_time": _t(msg.header.stamp),
                   "goal": float(pts[-1].positions[0]) if pts else None}
    if not truth:
        raise ValueError(f"{path}: no {names['state_truth']} messages (is it a run bag?)")
    # a lockstep state can be recorded twice (latched history): keep one per stamp
    truth_s = _series(truth, TRUTH_FIELDS)
    keep = np.concatenate([[True], np.diff(truth_s.t) > 0])
    truth_s = Series(truth_s.t[keep], {k: v[keep] for k, v in truth_s.values.items()})
    if tracking and "session_end" not in info:
        # the plan's t = 0 is the controller's first TRACKING step, taken from the bag's statuses (recorded
        # without loss) over the run info's: run_scenario writes there what its own probe saw, and a starved probe
        # drops statuses (a clean-clone CI verdict judged a container_gantry move from a first TRACKING 0.76 s
        # late, at another phase of its sway: MISSED at -8.4 mm, where the right time gives -2.0 mm). Operator
        # sessions keep their script start
        first = min(tracking)
        if "move_start" in info and abs(info["move_start"] - first) > 1e-9:
            info["move_start_probe"] = info["move_start"]
        info["move_start"] = first
    return Run(path, info, truth_s, _series(sway, SWAY_FIELDS + ("valid",)) if sway else None,
               _series(cmd, CMD_FIELDS) if cmd else None, mode, ref, has_load, meta.counts, meta.complete)
