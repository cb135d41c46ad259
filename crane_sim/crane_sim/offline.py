"""Offline API: run acceleration profiles or command sequences through any plant model, no ROS.

Input samples are given on a uniform grid ``t``; between samples they are LINEARLY INTERPOLATED by default
(``interpolation="linear"``: exact for piecewise-linear profiles, best for smooth planned profiles) or held
(``"zoh"``: sample-and-hold, what a digital drive does with a staircase). The physics runs at ``physics_dt``
(RK4, default 1 ms). Results are sampled on the input grid spacing when it is a multiple of ``physics_dt``,
otherwise every physics step; ``extra_time`` appends rest (zero acceleration / last command) after the profile.

Batches: parameters in ``overrides`` and input arrays may carry a leading scenario axis (B, K); every result
array is then (B, K) (time last). Used by the other packages' tests and the comparison tools.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Mapping, Union

import numpy as np
from crane_description import Crane, double_pendulum_modes, pendulum_period

from .integrate import simulate
from .metrics import max_in_window, residual_window, sway_series
from .numeric_model import CraneModel
from .registry import make_model

STATE_KEYS = ("trolley", "trolley_velocity", "bridge", "bridge_velocity", "rope_length", "rope_rate", "hoist",
              "hoist_velocity", "sway_x", "sway_x_rate", "sway_y", "sway_y_rate", "load_sway_x", "load_sway_x_rate",
              "load_sway_y", "load_sway_y_rate", "theta1", "theta2", "twist")


@dataclass(frozen=True)
class SimResult:
    """Time series of one run (arrays (K,)) or a batch (B, K). Keys as crane_msgs/CraneState."""

    t: np.ndarray
    trolley: np.ndarray
    trolley_velocity: np.ndarray
    bridge: np.ndarray
    bridge_velocity: np.ndarray
    rope_length: np.ndarray
    rope_rate: np.ndarray
    hoist: np.ndarray
    hoist_velocity: np.ndarray
    sway_x: np.ndarray
    sway_x_rate: np.ndarray
    sway_y: np.ndarray
    sway_y_rate: np.ndarray
    load_sway_x: np.ndarray  #: zeros for single pendulums (see has_load_pendulum)
    load_sway_x_rate: np.ndarray
    load_sway_y: np.ndarray
    load_sway_y_rate: np.ndarray
    theta1: np.ndarray  #: [alfares]'s polar sway angle of the rope (rad)
    theta2: np.ndarray  #: [alfares]'s azimuth (rad; meaningless at zero sway)
    twist: np.ndarray
    trolley_acceleration: np.ndarray
    bridge_acceleration: np.ndarray
    rope_acceleration: np.ndarray
    axis_forces: dict[str, np.ndarray]  #: N: commanded force, or the holding force realising a prescribed accel.
    q: np.ndarray  #: (..., K, n) generalized coordinates
    qd: np.ndarray
    model: str
    coordinate_names: tuple[str, ...]
    move_end: float  #: s, end of the commanded profile (start of extra_time)
    period: float  #: s, pendulum period used by the residual-sway metric
    has_load_pendulum: bool = False
    gravity: float = 9.81
    meta: dict = field(default_factory=dict)

    def as_dict(self) -> dict[str, np.ndarray]:
        """t and every state series (the CSV/JSON columns)."""
        return {"t": self.t, **{k: getattr(self, k) for k in STATE_KEYS},
                "trolley_acceleration": self.trolley_acceleration, "bridge_acceleration": self.bridge_acceleration,
                "rope_acceleration": self.rope_acceleration}

    def sway(self, axis: str = "both", load: bool = False) -> np.ndarray:
        pre = "load_" if load else ""
        return sway_series(getattr(self, pre + "sway_x"), getattr(self, pre + "sway_y"), axis)

    def max_sway(self, axis: str = "both", *, load: bool = False, during_move: bool = True) -> np.ndarray:
        """rad: max |sway| during the move (t <= move_end), or over the whole run."""
        t1 = self.move_end if during_move else float(self.t[-1])
        return max_in_window(self.t, self.sway(axis, load), float(self.t[0]), t1)

    def residual_sway(self, axis: str = "both", *, load: bool = False, periods: float = 3.0,
                      period: float | None = None) -> np.ndarray:
        """rad: max |sway| over ``periods`` pendulum periods after the move ends (needs enough extra_time)."""
        t0, t1 = residual_window(self.move_end, self.period if period is None else period, periods,
                                 float(self.t[-1]))
        return max_in_window(self.t, self.sway(axis, load), t0, t1)

    def max_load_swing(self) -> np.ndarray:
        """m: max horizontal displacement of the rope end from below the trolley, l·sin(theta1)."""
        return (self.rope_length * np.sin(self.theta1)).max(axis=-1)


ProfileSpec = Union[np.ndarray, Mapping[str, np.ndarray]]


def _model(crane: Union[str, Crane, CraneModel], model: Union[str, CraneModel], rope_length, overrides,
           options) -> CraneModel:
    if isinstance(model, CraneModel):
        return model.with_params(**overrides) if overrides else model
    if isinstance(crane, CraneModel):
        return crane.with_params(**overrides) if overrides else crane
    return make_model(crane, model, rope_length=rope_length, overrides=overrides, **(options or {}))


def _uniform_dt(t: np.ndarray) -> float:
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("t must be a 1-D time grid with at least 2 samples")
    d = np.diff(t)
    if not np.all(d > 0) or np.ptp(d) > 1e-9 * max(1.0, abs(float(t[-1]))) + 1e-12:
        raise ValueError("t must be a uniform, increasing time grid")
    return float(d.mean())


def _period(m: CraneModel, rope_length: float) -> float:
    g = float(m.params["g"])
    if m.name == "double_pendulum":
        w1, _ = double_pendulum_modes(float(m.params["m_k"]), float(m.params["m_p"]), rope_length,
                                      float(m.params["l2"]), g)
        return 2.0 * math.pi / w1
    return pendulum_period(rope_length, g)


def _initial(m: CraneModel, initial, rope_length, batch: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    q, qd = m.rest_state(rope_length)
    if isinstance(initial, tuple):
        q, qd = np.asarray(initial[0], float), np.asarray(initial[1], float)
    q, qd = np.broadcast_to(q, batch + (m.n,)).copy(), np.broadcast_to(qd, batch + (m.n,)).copy()
    if isinstance(initial, Mapping):
        for k, v in dict(initial).items():
            if k in m.coordinate_names:
                q[..., m.index(k)] = v
            elif k.endswith("_rate") and k[:-5] in m.coordinate_names:
                qd[..., m.index(k[:-5])] = v
            else:
                raise KeyError(f"initial: '{k}' is not a coordinate of model '{m.name}' "
                               f"({', '.join(m.coordinate_names)}, each also with _rate)")
    elif initial is not None and not isinstance(initial, tuple):
        raise TypeError("initial must be None, a (q, qd) tuple or a dict coordinate -> value")
    return q, qd


def _resample(values: np.ndarray, t: np.ndarray, grid: np.ndarray, interpolation: str, after: str) -> np.ndarray:
    """(…, K) samples on t -> (len(grid), …) on the physics grid; beyond t[-1]: 0 ("zero") or last ("hold")."""
    v = np.asarray(values, float)
    if v.shape[-1] != t.size:
        raise ValueError(f"input has {v.shape[-1]} samples but t has {t.size}")
    rel = (grid - t[0]) / (t[1] - t[0])
    if interpolation == "zoh":
        idx = np.clip(np.floor(rel + 1e-9).astype(int), 0, t.size - 1)
        out = v[..., idx]
    else:
        flat = v.reshape(-1, t.size)
        out = np.stack([np.interp(grid, t, row) for row in flat]).reshape(v.shape[:-1] + grid.shape)
    if after == "zero":
        out = np.where(grid > t[-1] + 1e-12, 0.0, out)
    return np.moveaxis(out, -1, 0)


def _run(m: CraneModel, t, inputs: Mapping[str, tuple[str, np.ndarray]], physics_dt, initial, rope_length,
         extra_time, interpolation, time_constants=None) -> SimResult:
    t = np.asarray(t, float)
    dt_in = _uniform_dt(t)
    if not physics_dt > 0:
        raise ValueError("physics_dt must be > 0")
    if extra_time < 0:
        raise ValueError("extra_time must be >= 0")
    steps = int(round((t[-1] - t[0] + extra_time) / physics_dt))
    grid = t[0] + np.arange(steps + 1) * physics_dt
    # after the samples: accelerations return to zero, force and velocity commands are held
    vals = {a: _resample(v, t, grid, interpolation, "zero" if md == "acceleration" else "hold")
            for a, (md, v) in inputs.items()}
    pbatch = np.broadcast_shapes(*(np.shape(p) for p in m.pvec))
    batch = np.broadcast_shapes(pbatch, *(v.shape[1:] for v in vals.values()))
    vals = {a: np.broadcast_to(v.reshape(v.shape + (1,) * (len(batch) - v.ndim + 1)), (steps + 1,) + batch)
            for a, v in vals.items()}
    l_nominal = rope_length if rope_length is not None else (m.fixed_rope_length or float(m.params.get("l0", 1.0)))
    q0, qd0 = _initial(m, initial, l_nominal, batch)
    ratio = dt_in / physics_dt
    stride = int(round(ratio)) if ratio >= 1 and abs(ratio - round(ratio)) < 1e-6 else 1
    if steps % stride:
        stride = 1
    traj = simulate(m, q0, qd0, physics_dt, steps, {a: md for a, (md, _) in inputs.items()}, vals,
                    interpolation=interpolation, time_constants=time_constants, record_every=stride)
    sl = slice(None)
    Q, QD, QDD = traj.q, traj.qd, traj.qdd
    st = m.crane_state(Q, QD)
    last = lambda a: np.moveaxis(a, 0, -1)  # (K, ...) -> (..., K)  # noqa: E731
    tt = t[0] + traj.t[sl]
    zeros = np.zeros(QDD.shape[:-1])
    acc = {a: (QDD[..., m.axis_index(a)] if a in m.axes else zeros) for a in ("trolley", "bridge", "hoist")}
    series = {k: last(np.broadcast_to(st.get(k, zeros), zeros.shape)) for k in STATE_KEYS}
    l_end = float(np.mean(series["rope_length"][..., -1])) if series["rope_length"].size else l_nominal
    return SimResult(t=tt, **series, trolley_acceleration=last(acc["trolley"]),
                     bridge_acceleration=last(acc["bridge"]), rope_acceleration=last(acc["hoist"]),
                     axis_forces={a: last(f[sl]) for a, f in traj.axis_forces.items()},
                     q=np.moveaxis(Q, 0, -2), qd=np.moveaxis(QD, 0, -2), model=m.name,
                     coordinate_names=m.coordinate_names, move_end=float(t[-1]), period=_period(m, l_end),
                     has_load_pendulum="load_swing_x" in m.coordinate_names, gravity=float(m.params["g"]),
                     meta={"physics_dt": physics_dt, "interpolation": interpolation})


def run_acceleration_profile(crane: Union[str, Crane, CraneModel], t, accel: ProfileSpec, *,
                             model: Union[str, CraneModel] = "planar", rope_length: float | None = None,
                             physics_dt: float = 1e-3, initial=None, extra_time: float = 0.0,
                             interpolation: str = "linear", overrides: dict | None = None,
                             model_options: dict | None = None) -> SimResult:
    """Run prescribed axis accelerations (m/s², kinematic input) through ``model``.

    accel: an array (trolley) or a dict axis -> array ("trolley", "bridge", "hoist"), shape (K,) or (B, K)
    on the uniform grid ``t`` (K,). Axes not given are free (force 0) except the hoist, which is held (brake).
    After the profile (``extra_time``) the accelerations are 0. initial: None (rest), (q, q') arrays, or a dict
    coordinate -> value (and "<coordinate>_rate"). overrides: model parameters by symbol (arrays batch).
    """
    prof = {"trolley": accel} if not isinstance(accel, Mapping) else dict(accel)
    m = _model(crane, model, rope_length, overrides, model_options)
    inputs = {a: ("acceleration", np.asarray(v, float)) for a, v in prof.items()}
    if "hoist" in m.axes and "hoist" not in inputs:
        inputs["hoist"] = ("acceleration", np.zeros(len(t)))
    return _run(m, t, inputs, physics_dt, initial, rope_length, extra_time, interpolation)


def run_commands(crane: Union[str, Crane, CraneModel], t, commands: Mapping[str, tuple[str, np.ndarray]], *,
                 model: Union[str, CraneModel] = "planar", rope_length: float | None = None,
                 physics_dt: float = 1e-3, initial=None, extra_time: float = 0.0, interpolation: str = "zoh",
                 time_constants: Mapping[str, float] | None = None, overrides: dict | None = None,
                 model_options: dict | None = None) -> SimResult:
    """Run command sequences: commands axis -> (mode, samples) with mode "force" (N), "acceleration" (m/s²)
    or "velocity" (m/s). A velocity axis follows the command through a first-order lag with the axis'
    ``drive.time_constant`` (or ``time_constants[axis]``); with time constant 0 (ideal drive) the interpolated
    command is differentiated. After the samples the last command is held. Default interpolation: "zoh"."""
    m = _model(crane, model, rope_length, overrides, model_options)
    c = crane if isinstance(crane, Crane) else None
    inputs, taus = {}, {}
    for a, (mode, v) in commands.items():
        v = np.asarray(v, float)
        if mode == "velocity":
            tau = (time_constants or {}).get(a)
            if tau is None:
                tau = c.axis(a).drive.time_constant if c is not None and a in [x.name for x in c.axes] else 0.0
            if tau > 0:
                taus[a] = float(tau)
                inputs[a] = ("velocity", v)
            else:  # ideal velocity drive: the acceleration of the (interpolated) velocity command
                dt_in = _uniform_dt(np.asarray(t, float))
                acc = np.zeros_like(v)
                acc[..., :-1] = np.diff(v, axis=-1) / dt_in
                inputs[a] = ("acceleration", acc)
                if interpolation == "linear":
                    raise ValueError("an ideal (time constant 0) velocity drive needs interpolation='zoh'")
        elif mode in ("force", "acceleration"):
            inputs[a] = (mode, v)
        else:
            raise ValueError(f"command mode for '{a}' must be force, acceleration or velocity, got {mode!r}")
    if "hoist" in m.axes and "hoist" not in inputs:
        inputs["hoist"] = ("acceleration", np.zeros(len(t)))
    return _run(m, t, inputs, physics_dt, initial, rope_length, extra_time, interpolation, taus)


def result_fields() -> tuple[str, ...]:
    return tuple(f.name for f in fields(SimResult))
