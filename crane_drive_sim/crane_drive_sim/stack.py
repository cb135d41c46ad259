"""The processes of a run through the bridge (``plant: modbus``), as data for a scenario runner.

Planner, estimator and controller (realtime: their own wall-clock timers, no ``/clock``), ``drive_bridge`` and
``vfd_sim`` (the plant in real time behind Modbus TCP on 127.0.0.1:``port``). Each entry is what
``./crane run PACKAGE EXECUTABLE --ros-args -p k:=v ...`` (or crane_bringup's ``Harness.start``) takes. The plant's
own parameters (crane_sim's, e.g. ``initial_sway_x``, ``wind_force``, ``seed``) go to vfd_sim through
``plant_params``; ``state_truth`` comes from vfd_sim, stamped on the wall clock like every other topic.
"""
from __future__ import annotations

import socket
from dataclasses import dataclass, field
from typing import Any, Mapping

#: the processes of the plant side of a run through the bridge (what replaces sim_node), in start order
PLANT_NODES = ("vfd_sim", "drive_bridge")


@dataclass(frozen=True)
class Process:
    package: str
    executable: str
    params: dict[str, Any] = field(default_factory=dict)

    def argv(self, crane_tool: str = "./crane") -> list[str]:
        """``./crane run ...`` with the parameters (booleans and lists in ROS's text form)."""
        def text(v: Any) -> str:
            if isinstance(v, bool):
                return "true" if v else "false"
            if isinstance(v, (list, tuple)):
                return "[" + ",".join(text(x) for x in v) + "]"
            return str(v)

        out = [crane_tool, "run", self.package, self.executable]
        if self.params:
            out.append("--ros-args")
            for k, v in self.params.items():
                out += ["-p", f"{k}:={text(v)}"]
        return out


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the OS's pick; a parallel run gets another one)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def plant_params_of(sim_node_params: Mapping[str, Any]) -> dict[str, Any]:
    """vfd_sim's plant parameters from a sim_node parameter set: sim_node's node-only ones (mode, pacing,
    cmd_timeout_s, visualization) go, and so does ``control_period`` — vfd_sim steps its plant at its own
    (default 0.01 s) whatever the controller's period, as a drive does; ValueError for a name vfd_sim lacks."""
    from crane_sim.params import NODE_ONLY

    from .params import PARAMS

    out = {k: v for k, v in sim_node_params.items() if k not in NODE_ONLY and k != "control_period"}
    unknown = sorted(k for k in out if k not in PARAMS.names)
    if unknown:
        raise ValueError(f"vfd_sim has no parameter {', '.join(unknown)}")
    return out


def refusal(crane: str) -> str:
    """Why a run through the bridge cannot drive ``crane`` ('' when it can): drive_bridge writes speed
    references, so a crane with force-controlled drives (hoang_lab) is refused — here, before anything starts."""
    from crane_drive.core import axis_specs

    try:
        axis_specs(crane)
    except ValueError as exc:
        return str(exc).removeprefix("crane: ")
    return ""


def plant_processes(crane: str, port: int = 5020, cycle_period_s: float = 0.04,
                    plant_params: Mapping[str, Any] | None = None,
                    bridge_params: Mapping[str, Any] | None = None) -> list[Process]:
    """vfd_sim (the plant behind Modbus TCP) and drive_bridge: what stands in for sim_node."""
    return [
        Process("crane_drive_sim", "vfd_sim", {"crane": crane, "port": port, **dict(plant_params or {})}),
        Process("crane_drive", "drive_bridge", {"crane": crane, "port": port, "cycle_period_s": cycle_period_s,
                                                **dict(bridge_params or {})}),
    ]


#: s, the PLC's plant step (vfd_sim steps its plant every 10 ms; a real PLC scan is of that order)
PLC_SCAN_S = 0.01


def loop_dead_time(control_period: float = 0.02, cycle_period_s: float = 0.04) -> float:
    """s from the stamp of a state to the drive acting on the command that answers it, worst case: the state
    waits up to one controller tick (realtime: the newest state at each tick), the command up to one bridge cycle
    before it is written, and the PLC applies it at its next plant step. This is the ``command_latency`` a
    discrete law (lqr) must be designed for through the bridge; on sim_node (lockstep) it is 0. Measured on
    industrial_overhead_5t (bench_drive_cycles --log, load 5): 60 ms from cmd stamp to speed beyond the drive's
    lag. Designed for 0 s, the lqr is unstable from 60 ms of dead time on (a pole at 23 rad/s); designed for
    0.07 s it stays stable for 0-0.27 s of actual dead time (linear closed loop of the LQG, issue 18)."""
    return round(control_period + cycle_period_s + PLC_SCAN_S, 6)


def bridge_stack(crane: str, port: int = 5020, control_period: float = 0.02, cycle_period_s: float = 0.04,
                 plant_params: Mapping[str, Any] | None = None, controller_params: Mapping[str, Any] | None = None,
                 estimator_params: Mapping[str, Any] | None = None,
                 bridge_params: Mapping[str, Any] | None = None) -> list[Process]:
    """Start order: the plant (its server must listen before the bridge's first configure — the bridge retries
    anyway), the bridge, then estimator, planner, controller (its ``command_latency``: :func:`loop_dead_time`)."""
    return [
        *plant_processes(crane, port, cycle_period_s, plant_params, bridge_params),
        Process("crane_estimator", "estimator_node", {"crane": crane, "mode": "realtime",
                                                      **dict(estimator_params or {})}),
        Process("crane_planner", "planner_node", {"crane": crane}),
        Process("crane_controller", "controller_node", {"crane": crane, "mode": "realtime",
                                                        "control_period": control_period,
                                                        "command_latency": loop_dead_time(control_period,
                                                                                          cycle_period_s),
                                                        **dict(controller_params or {})}),
    ]
