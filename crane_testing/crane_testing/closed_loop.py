"""Closed loop through the library: a :class:`Controller` driving crane_sim's :class:`CraneSimulator`, the sway
taken from the simulator's truth or from a sway estimator callback (no ROS). Used by the tests, the
reproduction and the benchmarks; the controller sees only encoder readings and the sway it is given.

Operator sessions (MANUAL, issue 17): ``operator(t)`` returns the stick in force at sim time t as
``(StickInput | None, antisway)`` — called before each update, the controller enters MANUAL at the first step
(:meth:`Controller.enter_manual` with ``manual``); the trace then also holds the load's position and the rope."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from crane_controller.controller import Controller
from crane_controller.reference import Reference
from crane_controller.types import AxisMeas, Sway


@dataclass
class Trace:
    t: np.ndarray
    trolley: np.ndarray
    bridge: np.ndarray
    sway_x: np.ndarray
    sway_y: np.ndarray
    command_trolley: np.ndarray
    command_bridge: np.ndarray
    state: np.ndarray
    saturated: np.ndarray
    move_end: float
    load_x: np.ndarray | None = field(default=None)  #: m, the load's world position (operator sessions)
    load_y: np.ndarray | None = field(default=None)
    rope: np.ndarray | None = field(default=None)  #: m, the rope length
    truth: dict[str, np.ndarray] = field(default_factory=dict)  #: the ``record`` fields of the truth per step

    def window(self, t0: float, t1: float) -> np.ndarray:
        return (self.t >= t0 - 1e-9) & (self.t <= t1 + 1e-9)


def truth_sway(sim) -> dict[str, Sway]:
    s = sim.truth()
    return {"x": Sway(s["sway_x"], s["sway_x_rate"]), "y": Sway(s.get("sway_y", 0.0), s.get("sway_y_rate", 0.0))}


def run(sim, controller: Controller, duration: float, reference: Reference | None = None,
        sway_source: Callable | None = None, on_step: Callable | None = None, operator: Callable | None = None,
        manual=None, record: tuple[str, ...] = ()) -> Trace:
    """Step ``sim`` for ``duration`` s; start ``reference`` at t = 0. ``sway_source(sim, imu_samples, joints)``
    returns the sway dict (default: the simulator's truth) or None (no valid estimate this step); the hoist joint,
    when the model has one, is passed as the rope length. ``operator(t)`` → (StickInput | None, antisway): an
    operator session in MANUAL (``manual``: its :class:`crane_controller.manual.ManualConfig`); a refused
    entry raises RuntimeError with the controller's reason. ``record``: more fields of ``sim.truth()`` to keep per
    step (``Trace.truth``; e.g. ``load_sway_x``), read from the truth the trace takes anyway."""
    dt = sim.config.control_period
    n = int(round(duration / dt))
    rec, extra = [], []
    geo = np.zeros((n, 3)) if operator is not None else None
    if reference is not None:
        controller.start(reference, sim.t)
    if operator is not None:
        why = controller.enter_manual(sim.t, manual)
        if why:
            raise RuntimeError(f"enter_manual refused: {why}")
    imu = sim.take_imu()
    for k in range(n):
        if operator is not None:
            stick, antisway = operator(sim.t)
            controller.set_stick(stick, antisway)
        joints = sim.joints()
        meas = {a: AxisMeas(joints[a].position, joints[a].velocity) for a in controller.axes}
        sway = sway_source(sim, imu, joints) if sway_source else truth_sway(sim)
        hoist = joints.get("hoist")  # the rope length the discrete laws schedule their gains on
        out = controller.update(sim.t, meas, sway, rope_length=hoist.position if hoist is not None else None)
        if on_step:
            on_step(sim, controller, out)
        s = sim.truth()
        if record:
            extra.append(tuple(s[f] for f in record))
        rec.append((sim.t, s["trolley"], s.get("bridge", 0.0), s["sway_x"], s.get("sway_y", 0.0),
                    out.values.get("trolley", 0.0), out.values.get("bridge", 0.0), out.state + 10 * out.saturated))
        if geo is not None:
            g = sim.geometry()
            g = g.get("load", g["hook"])  # a single pendulum: the payload is the hook point
            geo[k] = (g[0], g[1], s.get("rope_length", hoist.position if hoist is not None else 0.0))
        sim.command(out.mode, out.values)
        imu = sim.step().imu
    rec = np.array(rec, dtype=float).reshape(n, 8)
    st = rec[:, 7]
    more = {} if geo is None else {"load_x": geo[:, 0], "load_y": geo[:, 1], "rope": geo[:, 2]}
    kept = np.array(extra, dtype=float).reshape(n, len(record))
    return Trace(rec[:, 0], rec[:, 1], rec[:, 2], rec[:, 3], rec[:, 4], rec[:, 5], rec[:, 6], st % 10, st >= 10,
                 reference.duration if reference is not None else 0.0, **more,
                 truth={f: kept[:, i] for i, f in enumerate(record)})
