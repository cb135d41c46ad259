"""One point of a robustness map: one closed loop in the library (no DDS) — crane_sim's simulator as the plant,
crane_estimator's filter (or the truth) as the sway source, crane_controller's controller following a
crane_planner plan — exactly the code the nodes wrap (:func:`crane_testing.closed_loop.run`).

The plan and the controller are designed for the crane as described (design rope length, nominal payload); the
simulated crane is the perturbed one (``rope_length_factor``, ``payload_mass_factor``, drive time constant,
disturbances, sensor faults). Disturbance names follow the scenario files (crane_bringup/scenario.py):
``rope_length_factors`` → :attr:`PointSpec.rope_length_factor`, ``disturbances.wind_gusts`` →
:attr:`PointSpec.wind_gusts`, ``disturbances.wind_force``, ``disturbances.wind_turbulence_std``,
``sensors.imu_noise``; ``initial_sway_x`` as in crane_sim's SimConfig.

Metrics are the project's one definitions (:mod:`crane_sim.metrics`, and crane_bringup's ``command_metrics`` for
peak command / effort), as :mod:`crane_bringup.run_metrics` applies them to a bag: residual sway = max |sway|
over the 3 pendulum periods (at the actual rope; the lower hook–load mode on double-pendulum cranes) after the
plan ends; max sway = max |sway| during the plan; move time = settle time of the trolley into its position
tolerance from the move's start; settle time = time after the plan's end until the *load* stays within
``settle_tolerance`` of the goal (issue 15: ±10 mm).

A point is deterministic: its seed is :attr:`PointSpec.seed`, or when that is None a hash of all its inputs
(:func:`derived_seed`), never its position in a batch. :func:`run_point` never raises for a bad point: the
result carries the error.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from collections import deque
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

ESTIMATORS = ("truth", "pendulum", "quaternion")
GUST_ANCHORS = ("start", "plan_mid", "plan_end")
RESIDUAL_PERIODS = 3.0  #: the project's residual window (docs/architecture.md "Metrics")


@dataclass(frozen=True)
class PointSpec:
    """Every input of one closed-loop run (SI units; angles in rad)."""

    crane: str = "hoang_lab"  #: crane_description name (name or name:variant)
    distance: float = 2.0  #: m, trolley move
    start: float | None = None  #: m, trolley start (None: where the simulated crane starts)
    method: str = "zvd"  #: crane_planner method
    law: str = "feedforward"  #: crane_controller law (ControllerConfig.law)
    estimator: str = "pendulum"  #: truth | pendulum | quaternion (the sway the controller is given)
    control_period: float = 0.02  #: s
    physics_dt: float = 1e-3  #: s
    rope_length_factor: float = 1.0  #: actual rope / design rope (scenario ``rope_length_factors``)
    payload_mass_factor: float = 1.0  #: actual payload (load) mass / described
    initial_sway_x: float = 0.0  #: rad, initial rope angle (SimConfig.initial_sway_x)
    wind_force: tuple[float, float, float] = (0.0, 0.0, 0.0)  #: N, steady (``disturbances.wind_force``)
    wind_gusts: tuple[tuple[float, float, float, float, float], ...] = ()  #: (t0 s, dur s, Fx, Fy, Fz N)
    wind_turbulence_std: float = 0.0  #: N (``disturbances.wind_turbulence_std``)
    gust_force: float = 0.0  #: N along x: one more gust of ``gust_duration`` at ``gust_time`` after the anchor
    gust_time: float = 0.0  #: s after ``gust_anchor`` (negative: before it)
    gust_duration: float = 1.0  #: s
    gust_anchor: str = "start"  #: start | plan_mid | plan_end: what ``gust_time`` counts from
    imu_noise: bool = True  #: the IMU class's white noise + bias random walk (``sensors.imu_noise``)
    seed: int | None = None  #: noise seed (None: derived from every other input)
    imu_bias_accel: float = 0.0  #: m/s², constant bias added to the IMU's x specific force
    imu_bias_gyro: float = 0.0  #: rad/s, constant bias added to the IMU's y rate (the x-z sway rate)
    imu_dropout_fraction: float = 0.0  #: fraction of the run without IMU samples (one window per second)
    estimator_latency_periods: int = 0  #: the controller gets the sway of this many control periods ago
    drive_time_constant: float | None = None  #: s, velocity-drive lag of the travel axes (None: the crane's)
    duration: float = 0.0  #: s, run length (0: plan + 3 periods at the actual rope + 1 s)
    settle_tolerance: float = 0.01  #: m, the load's band around the goal for settle_time
    position_tolerance: float = 0.005  #: m, the trolley's band for move_time (the goal tolerance)
    rope_id: bool = False  #: identify the rope from the hook IMU (crane_testing.estimated.RopeIdSway: the
    #: nodes' identify_rope + use_identified_rope); pendulum estimator, single pendulum without a hoist only

    def canonical(self) -> dict:
        """The inputs as plain JSON values (tuples as lists), key order fixed. Fields added since the first maps
        (``LATER_FIELDS``) are left out at their defaults, so earlier points keep their ids and derived seeds."""
        d = dataclasses.asdict(self)
        for name, default in LATER_FIELDS.items():
            if d[name] == default:
                del d[name]
        return json.loads(json.dumps(d, sort_keys=True))

    @property
    def point_id(self) -> str:
        """16 hex digits identifying the inputs (stable across processes and runs; --resume keys on it)."""
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


#: PointSpec fields added after maps were recorded -> their defaults (left out of ``canonical`` at them)
LATER_FIELDS = {"rope_id": False}


def derived_seed(spec: PointSpec) -> int:
    """A 31-bit seed from the point's inputs (``seed`` None), so a point's noise never depends on the batch;
    ``rope_id`` (what the controller does with the IMU, not the crane or its noise) is not one of them, so a point
    with and without the identification sees the same noise."""
    return int(dataclasses.replace(spec, rope_id=False).point_id[:8], 16) & 0x7FFFFFFF


@dataclass
class PointResult:
    """What one closed loop measured (angles in degrees, as the compare tables print them)."""

    spec: PointSpec
    seed: int = 0
    residual_sway_deg: float = math.nan  #: hook
    residual_sway_load_deg: float = math.nan  #: load below the hook block (double pendulum; else = hook)
    max_sway_deg: float = math.nan
    final_position_error_m: float = math.nan  #: trolley at the end − goal
    settle_time_s: float = math.nan  #: after the plan's end, load within settle_tolerance (nan: never)
    move_time_s: float = math.nan  #: from the start, trolley within position_tolerance (nan: never)
    plan_duration_s: float = math.nan
    peak_command: float = math.nan  #: max |u| of the trolley command (N or m/s: ``command_unit``)
    effort: float = math.nan  #: ∫ u² dt of the trolley command
    command_unit: str = ""
    error: str = ""  #: why the point failed ("" = it ran)

    @property
    def ok(self) -> bool:
        return not self.error

    def row(self) -> dict:
        """One flat row: point_id, every input (tuples as JSON text), the seed used and the results."""
        row = {"point_id": self.spec.point_id}
        for k, v in dataclasses.asdict(self.spec).items():
            row[k] = json.dumps(v) if isinstance(v, (list, tuple)) else v
        row["start"] = math.nan if self.spec.start is None else float(self.spec.start)
        row["drive_time_constant"] = (math.nan if self.spec.drive_time_constant is None
                                      else float(self.spec.drive_time_constant))
        row["seed"] = self.seed if self.spec.seed is None else self.spec.seed
        row["seed_given"] = self.spec.seed is not None
        for f in dataclasses.fields(self):
            if f.name not in ("spec", "seed"):
                row[f.name] = getattr(self, f.name)
        return row


class _SwaySource:
    """The sway the controller sees: the truth or the estimator on the (biased) IMU stream, delayed by
    ``latency`` control periods."""

    def __init__(self, crane, spec: PointSpec, controller=None) -> None:
        from crane_testing.closed_loop import truth_sway
        from crane_testing.estimated import EstimatorSway, RopeIdSway

        self.truth_sway = truth_sway
        self.inner = (None if spec.estimator == "truth" else RopeIdSway(crane, controller, spec.estimator)
                      if spec.rope_id else EstimatorSway(crane, spec.estimator))
        self.bias = (spec.imu_bias_accel, spec.imu_bias_gyro)
        self.history: deque = deque(maxlen=spec.estimator_latency_periods + 1)

    def __call__(self, sim, imu, joints):
        if self.inner is None:
            sway = self.truth_sway(sim)
        else:
            if any(self.bias):
                ba = np.array([self.bias[0], 0.0, 0.0])
                bg = np.array([0.0, self.bias[1], 0.0])
                imu = tuple(dataclasses.replace(s, accel=np.asarray(s.accel) + ba, gyro=np.asarray(s.gyro) + bg)
                            for s in imu)
            sway = self.inner(sim, imu, joints)
        self.history.append(sway)
        return self.history[0]


def check(spec: PointSpec) -> None:
    """ValueError naming the first bad field (the crane, plan and controller check the rest when run)."""
    from crane_controller.controller import LAWS

    if spec.estimator not in ESTIMATORS:
        raise ValueError(f"estimator: unknown '{spec.estimator}'; valid: {', '.join(ESTIMATORS)}")
    if spec.law not in LAWS:
        raise ValueError(f"law: unknown '{spec.law}'; valid: {', '.join(LAWS)}")
    if spec.gust_anchor not in GUST_ANCHORS:
        raise ValueError(f"gust_anchor: unknown '{spec.gust_anchor}'; valid: {', '.join(GUST_ANCHORS)}")
    for name in ("rope_length_factor", "payload_mass_factor", "control_period", "physics_dt", "gust_duration",
                 "settle_tolerance", "position_tolerance"):
        v = getattr(spec, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
    if not isinstance(spec.rope_id, bool):
        raise ValueError(f"rope_id: true or false, got {spec.rope_id!r}")
    if spec.rope_id and spec.estimator != "pendulum":  # the crane's side: RopeIdSway, with the same rule's reason
        from crane_estimator.rope_id import refusal

        raise ValueError(f"rope_id: {refusal(_load_crane(spec.crane), spec.estimator)}")
    if not 0.0 <= spec.imu_dropout_fraction < 1.0:
        raise ValueError(f"imu_dropout_fraction: must be in [0, 1), got {spec.imu_dropout_fraction!r}")
    if int(spec.estimator_latency_periods) != spec.estimator_latency_periods or spec.estimator_latency_periods < 0:
        raise ValueError(f"estimator_latency_periods: must be an integer >= 0, got {spec.estimator_latency_periods!r}")
    if spec.drive_time_constant is not None and not spec.drive_time_constant >= 0:
        raise ValueError(f"drive_time_constant: must be >= 0 s, got {spec.drive_time_constant!r}")
    if spec.distance == 0 or not math.isfinite(spec.distance):
        raise ValueError(f"distance: must be a finite non-zero number (m), got {spec.distance!r}")


def dropout_windows(fraction: float, duration: float, seed: int) -> tuple[tuple[float, float], ...]:
    """One window of ``fraction`` s in each second of the run, at a seeded offset (so exactly that fraction of
    the IMU samples is lost, in bursts as a flaky link loses them)."""
    if fraction <= 0:
        return ()
    rng = np.random.default_rng(seed + 7919)
    out = []
    for k in range(int(math.ceil(duration))):
        t0 = k + float(rng.uniform(0.0, 1.0 - fraction))
        out.append((t0, t0 + fraction))
    return tuple(out)


def _perturbed_crane(crane, spec: PointSpec):
    """The simulated crane: payload mass scaled, velocity-drive lag replaced."""
    c = crane
    if spec.payload_mass_factor != 1.0:
        c = dataclasses.replace(c, payload=dataclasses.replace(c.payload, mass=c.payload.mass * spec.payload_mass_factor))
    if spec.drive_time_constant is not None:
        axes = {}
        for name in ("trolley", "bridge"):
            ax = getattr(c, name)
            if ax is None:
                continue
            if ax.drive.kind != "velocity":
                raise ValueError(f"drive_time_constant: crane {crane.name}'s {name} has a '{ax.drive.kind}' drive "
                                 f"(only velocity drives have a lag)")
            axes[name] = dataclasses.replace(ax, drive=dataclasses.replace(ax.drive,
                                                                           time_constant=spec.drive_time_constant))
        c = dataclasses.replace(c, **axes)
    return c


def residual_period(crane, rope_length: float, load_mass: float) -> float:
    """s: the period the residual window counts in (as crane_bringup.run_metrics.residual_period)."""
    from crane_description.physics import double_pendulum_modes, pendulum_period

    if crane.hook is not None:
        w1, _ = double_pendulum_modes(crane.hook.mass, load_mass, rope_length, crane.hook.sling_length,
                                      crane.gravity)
        return 2.0 * math.pi / w1
    return pendulum_period(rope_length, crane.gravity)


@functools.lru_cache(maxsize=16)
def _load_crane(name: str):
    """crane_sim's ``load_crane``, parsed once per process (a description is frozen; a batch of points on one
    crane would parse its YAML for each, ~5 ms)."""
    from crane_sim.validation import load_crane

    return load_crane(name)


def _simulate(spec: PointSpec) -> PointResult:
    from crane_controller import reference
    from crane_testing import closed_loop
    from crane_controller.controller import Controller, ControllerConfig
    from crane_planner.api import plan
    from crane_planner.request import PlanRequest
    from crane_sim.simulator import CraneSimulator, SimConfig
    check(spec)
    crane = _load_crane(spec.crane)
    seed = derived_seed(spec) if spec.seed is None else int(spec.seed)
    design = crane.rope.length
    actual = design * spec.rope_length_factor
    cfg = SimConfig(crane=spec.crane, physics_dt=spec.physics_dt, control_period=spec.control_period,
                    rope_length=actual, imu_noise=bool(spec.imu_noise), seed=seed,
                    initial_sway_x=spec.initial_sway_x, wind_force=tuple(float(v) for v in spec.wind_force),
                    wind_turbulence_std=spec.wind_turbulence_std)
    sim = CraneSimulator(cfg, crane)
    start = float(sim.truth()["trolley"]) if spec.start is None else float(spec.start)
    goal = start + spec.distance
    p = plan(PlanRequest(method=spec.method, goal={"trolley": goal}, start={"trolley": start}, rope_length=design,
                         predict_nonlinear=False), crane)
    sim_crane = _perturbed_crane(crane, spec)
    period = residual_period(crane, actual, sim_crane.payload.mass)
    duration = spec.duration or (p.duration + RESIDUAL_PERIODS * period + 1.0)
    gusts = tuple(tuple(float(v) for v in g) for g in spec.wind_gusts)
    if spec.gust_force:
        anchor = {"start": 0.0, "plan_mid": 0.5 * p.duration, "plan_end": p.duration}[spec.gust_anchor]
        gusts += ((anchor + spec.gust_time, spec.gust_duration, float(spec.gust_force), 0.0, 0.0),)
    changes = {"wind_gusts": gusts, "imu_dropout": dropout_windows(spec.imu_dropout_fraction, duration, seed)}
    if any(changes.values()) or sim_crane is not crane or spec.start is not None:
        sim.config = dataclasses.replace(cfg, **changes)
        sim.config.validate(crane)
        sim.crane = sim_crane
        sim.reset({"trolley": start} if spec.start is not None else None)
    ctl = Controller(crane, ControllerConfig(law=spec.law, control_period=spec.control_period, rope_length=design))
    record = ("load_sway_x",) if crane.hook is not None else ()
    tr = closed_loop.run(sim, ctl, duration, reference.from_plan(p, crane), sway_source=_SwaySource(crane, spec, ctl),
                         record=record)
    load_sway = tr.truth.get("load_sway_x", np.zeros(0))
    return _measure(spec, seed, crane, tr, p.duration, goal, actual, period, load_sway, ctl.mode)


def _measure(spec, seed, crane, tr, plan_end, goal, rope, period, load_sway, mode) -> PointResult:
    from crane_bringup.run_metrics import command_metrics
    from crane_sim.metrics import max_in_window, residual_window, settle_time, sway_series

    t = tr.t
    axis = "both" if np.any(tr.sway_y) else "x"
    sway = sway_series(tr.sway_x, tr.sway_y, axis)
    window = residual_window(plan_end, period, RESIDUAL_PERIODS, float(t[-1]))
    res = PointResult(spec=spec, seed=seed, plan_duration_s=float(plan_end))
    res.residual_sway_deg = math.degrees(float(max_in_window(t, sway, *window)))
    hook_x = tr.trolley + rope * np.sin(tr.sway_x)
    if crane.hook is not None:
        res.residual_sway_load_deg = math.degrees(float(max_in_window(t, np.abs(load_sway), *window)))
        load_x = hook_x + crane.hook.sling_length * np.sin(load_sway)
    else:
        res.residual_sway_load_deg = res.residual_sway_deg
        load_x = hook_x
    res.max_sway_deg = math.degrees(float(max_in_window(t, sway, 0.0, plan_end)))
    res.final_position_error_m = float(tr.trolley[-1] - goal)
    res.move_time_s = settle_time(t, tr.trolley, goal, spec.position_tolerance, 0.0)
    res.settle_time_s = settle_time(t, load_x, goal, spec.settle_tolerance, plan_end)
    cmd = SimpleNamespace(cmd=_Series(t, tr.command_trolley))
    m = command_metrics(cmd, None)
    res.peak_command, res.effort = float(m["peak_command"]), float(m["effort"])
    res.command_unit = "N" if mode == "force" else "m/s"
    return res


class _Series:
    """The slice of crane_bringup's topic table that ``command_metrics`` reads (``.t`` and ``["trolley"]``)."""

    def __init__(self, t: np.ndarray, trolley: np.ndarray) -> None:
        self.t, self._u = t, trolley

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, key: str) -> np.ndarray:
        return {"trolley": self._u}[key]


def run_point(spec: PointSpec) -> PointResult:
    """One closed loop; any exception (bad input, a plan the method refuses, a diverging filter) becomes the
    result's ``error`` ("Type: message") instead of propagating. KeyboardInterrupt still propagates."""
    try:
        return _simulate(spec)
    except Exception as exc:  # noqa: BLE001 - a point that fails is a row, not a crashed sweep
        seed = derived_seed(spec) if spec.seed is None else spec.seed if isinstance(spec.seed, int) else 0
        return PointResult(spec=spec, seed=seed, error=f"{type(exc).__name__}: {exc}")


def run_points(specs: list[PointSpec]) -> list[dict]:
    """A batch (one Dask task): the rows of :func:`run_point`, in order."""
    return [run_point(s).row() for s in specs]

