"""The disturbance suite of issue 15 item 3, as a list of :class:`~crane_sweep.point.PointSpec` (the one-point
function the robustness-map sweep reuses): every control law × every seed crane at its own control cycle ×
the cases below. ZVD plans (issue 15's library table), the pendulum EKF as the sway source for every law
(what the nodes run), the plan and gains designed for the crane as described.

Cases (``CASES``):

- ``undisturbed`` — rope as designed, nominal payload;
- ``rope+20%`` / ``rope-20%`` — the actual rope 20 % longer / shorter than the plan and the gains assume;
- ``payload+50%`` / ``payload-50%`` — the actual payload (load) mass 1.5× / 0.5× the described one;
- ``swing_3deg`` — a 3° initial rope angle when the move starts;
- ``gust_move`` — a 1 s gust along the travel on the payload, centred on the middle of the plan;
- ``gust_stop`` — the same gust starting when the plan ends (inside the residual window);
- ``imu_faults`` — IMU noise (always on) plus a constant bias (0.02 m/s² on x, 0.2 °/s on y) and 5 % of the
  samples dropped (one 50 ms gap per second);
- ``latency_1`` / ``latency_2`` — the controller gets the sway estimate 1 / 2 control periods late.

The gust force is 0.048 m_payload g: the 0.4 N of issue 15's hoang_lab run (0.85 kg), the same static rope angle
(2.7°) on every crane.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .point import PointSpec

#: seed crane -> (control period s, trolley move m): each crane at its own cycle (issue 15 item 1)
CRANES = {
    "hoang_lab": (0.02, 2.0),
    "yusop_lab": (0.02, 0.8),
    "ornl_overhead": (0.02, 20.0),
    "industrial_overhead_5t": (0.04, 4.0),
    "container_gantry_45t": (0.04, 20.0),
}
GUST_STATIC_ANGLE = 0.048  #: gust force / payload weight (issue 15: 0.4 N on hoang_lab's 0.85 kg)
GUST_DURATION = 1.0  #: s
IMU_BIAS_ACCEL = 0.02  #: m/s²
IMU_BIAS_GYRO = math.radians(0.2)  #: rad/s
IMU_DROPOUT_FRACTION = 0.05

CASES = ("undisturbed", "rope+20%", "rope-20%", "payload+50%", "payload-50%", "swing_3deg", "gust_move",
         "gust_stop", "imu_faults", "latency_1", "latency_2")


@dataclass(frozen=True)
class SuiteCase:
    case: str
    spec: PointSpec


def gust_force(crane_name: str) -> float:
    """N: the suite's gust on ``crane_name``'s payload."""
    from crane_description import load

    c = load(*crane_name.split(":", 1))
    return GUST_STATIC_ANGLE * c.payload.mass * c.gravity


def case_spec(base: PointSpec, case: str) -> PointSpec:
    """``base`` (undisturbed) changed into ``case``."""
    if case == "undisturbed":
        return base
    if case in ("rope+20%", "rope-20%"):
        return replace(base, rope_length_factor=1.2 if case == "rope+20%" else 0.8)
    if case in ("payload+50%", "payload-50%"):
        return replace(base, payload_mass_factor=1.5 if case == "payload+50%" else 0.5)
    if case == "swing_3deg":
        return replace(base, initial_sway_x=math.radians(3.0))
    if case in ("gust_move", "gust_stop"):
        move = case == "gust_move"
        return replace(base, gust_force=gust_force(base.crane), gust_duration=GUST_DURATION,
                       gust_anchor="plan_mid" if move else "plan_end", gust_time=-GUST_DURATION / 2 if move else 0.0)
    if case == "imu_faults":
        return replace(base, imu_bias_accel=IMU_BIAS_ACCEL, imu_bias_gyro=IMU_BIAS_GYRO,
                       imu_dropout_fraction=IMU_DROPOUT_FRACTION)
    if case in ("latency_1", "latency_2"):
        return replace(base, estimator_latency_periods=int(case[-1]))
    raise ValueError(f"case: unknown '{case}'; valid: {', '.join(CASES)}")


def available_laws() -> tuple[str, ...]:
    """crane_controller's laws, read at run time (other laws are being added)."""
    from crane_controller.controller import LAWS

    return tuple(LAWS)


def law_applies(crane_name: str, law: str, control_period: float) -> str:
    """"" if ``law`` can be built for the crane, else the controller's reason (e.g. pole_placement needs a
    force-driven two-axis crane)."""
    from crane_controller.controller import Controller, ControllerConfig
    from crane_description import load

    try:
        Controller(load(*crane_name.split(":", 1)), ControllerConfig(law=law, control_period=control_period))
    except Exception as exc:  # noqa: BLE001 - any refusal (ValueError, a failed design) skips the pair with its reason
        return f"{type(exc).__name__}: {exc}" if not isinstance(exc, ValueError) else str(exc)
    return ""


def build(cranes=None, laws=None, cases=None, method: str = "zvd", estimator: str = "pendulum",
          rope_id: bool = False) -> tuple[list[SuiteCase], list[str]]:
    """The suite's points (crane-major, then law, then case) and the notes on skipped crane × law pairs.
    ``rope_id``: every point of a crane whose rope can be identified (a single pendulum without a hoist joint)
    identifies it from the hook IMU (:attr:`PointSpec.rope_id`); the other cranes run without, with a note."""
    cranes = list(cranes or CRANES)
    laws = list(laws or available_laws())
    cases = list(cases or CASES)
    for name, valid, known in (("crane", cranes, CRANES), ("law", laws, available_laws()), ("case", cases, CASES)):
        bad = [v for v in valid if v not in known]
        if bad:
            raise ValueError(f"{name}: unknown {', '.join(map(repr, bad))}; valid: {', '.join(known)}")
    out, notes = [], []
    for crane in cranes:
        period, distance = CRANES[crane]
        identify = rope_id and _identifiable(crane)
        if rope_id and not identify:
            notes.append(f"{crane}: rope not identified (a hook block or a hoist joint)")
        for law in laws:
            why = law_applies(crane, law, period)
            if why:
                notes.append(f"{crane} × {law}: skipped ({why})")
                continue
            base = PointSpec(crane=crane, distance=distance, method=method, law=law, estimator=estimator,
                             control_period=period, rope_id=identify)
            out += [SuiteCase(case, case_spec(base, case)) for case in cases]
    return out, notes


def _identifiable(crane_name: str) -> bool:
    from crane_description import load
    from crane_estimator.rope_id import identifiable

    return identifiable(load(*crane_name.split(":", 1)))
