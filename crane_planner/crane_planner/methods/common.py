"""Turning a method's result into the uniform :class:`~crane_planner.plan.Plan` (shared by groups A and B).

- :func:`plan_from_steps` — for methods whose acceleration is piecewise constant (exact predictions).
- :func:`plan_from_samples` — for methods that produce a sampled acceleration (zero-order hold between samples);
  predictions come from :func:`crane_planner.pendulum.sway_response` and the residual-vs-ratio curve from the
  Fourier transform of the sampled acceleration.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from .. import modal, pendulum
from ..plan import AxisTrajectory, Plan
from ..profiles import StepProfile, convolve, rigid_body_time, sample_grid
from ..request import Move1D
from ..shapers import build_shaper


def cover_extra_modes(profile: StepProfile, move: Move1D, shaper: str = "zv",
                      damping: float = 0.0, tolerance: float = 0.05) -> tuple[StepProfile, list[dict]]:
    """Convolve ``profile`` (designed for the first mode) with ``shaper`` at every further mode of ``move``
    (hook block + load: the second double-pendulum mode). The amplitudes are positive and sum to 1, so limits
    and distance hold; the residual of mode i is multiplied by that shaper's V(ω_i) (zero at its design)."""
    added = []
    for w in move.extra_modes:
        seq = build_shaper(shaper, w, damping, tolerance)
        profile = convolve(profile, seq.amplitudes, seq.times)
        added.append({"shaper": shaper, "frequency": w, **seq.to_dict()})
    return profile, added


def linear_predictions(move: Move1D, profile: StepProfile, damping: float = 0.0) -> dict[str, Any]:
    """Plan fields with the linear predictions of ``profile`` (exact steps): single pendulum with damping ζ,
    or the hook block + load double pendulum (:mod:`crane_planner.modal`, hook and load)."""
    w = move.omega
    if move.hook is None:
        return dict(predicted_max_sway=pendulum.max_sway(profile, w, move.gravity, damping),
                    predicted_residual_sway=float(pendulum.residual_amplitude(profile, w, move.gravity,
                                                                              damping)[0]),
                    residual_vs_ratio=pendulum.residual_vs_ratio(profile, w, move.gravity, damping),
                    modes=(w,))
    model = modal.model_for(move.rope_length, move.gravity, move.hook)
    res, mx = modal.residuals(model, profile), modal.max_sway(model, profile)

    def rvr(ratio):
        r = np.asarray(ratio, dtype=float)
        out = [float(np.max(np.abs(model.shapes) @ modal.mode_amplitudes(model, profile, float(x))))
               for x in r.ravel()]
        return np.array(out).reshape(r.shape)

    def rvl(lengths):
        ls = np.asarray(lengths, dtype=float)
        out = [float(np.max(modal.residuals(modal.model_for(float(x), move.gravity, move.hook), profile)))
               for x in ls.ravel()]
        return np.array(out).reshape(ls.shape)

    return dict(predicted_max_sway=float(mx[0]), predicted_residual_sway=float(res[0]),
                predicted_load_max_sway=float(mx[1]), predicted_load_residual_sway=float(res[1]),
                residual_vs_ratio=rvr, residual_vs_length=rvl, modes=tuple(float(x) for x in model.omegas))


def held_acceleration(profile: StepProfile, t: np.ndarray) -> np.ndarray:
    """m/s²: the acceleration to hold over each sample interval [t_k, t_k+1): the interval average
    (v(t_k+1) − v(t_k))/dt, so a zero-order-hold drive reproduces the exact velocity at every sample (a point
    sample would shift each off-grid step to the next sample and drift the position). 0 after the end."""
    v = profile.velocity(t)
    a = np.zeros_like(t)
    a[:-1] = np.diff(v) / np.diff(t)
    return a


def axis_from_steps(profile: StepProfile, start: float, dt: float, duration: float,
                    exact: dict[str, Any] | None = None) -> AxisTrajectory:
    """Samples of a step profile; ``acceleration`` is :func:`held_acceleration` (equal to the exact value on
    every interval without a step)."""
    t = sample_grid(duration, dt)
    return AxisTrajectory(t=t, position=start + profile.position(t), velocity=profile.velocity(t),
                          acceleration=held_acceleration(profile, t), exact=dict(exact or {}))


def plan_from_steps(method: str, move: Move1D, profile: StepProfile, dt: float, *,
                    damping: float = 0.0, parameters: dict[str, Any] | None = None,
                    messages: Sequence[str] = (), exact: dict[str, Any] | None = None,
                    extra_mode_shaper: str | None = "zv", vibration_tolerance: float = 0.05) -> Plan:
    """A :class:`Plan` for one travel axis with acceleration ``profile`` (piecewise constant, exact).

    ``profile`` is designed for the first mode; on a hook block + load crane it is convolved with
    ``extra_mode_shaper`` at the second mode (None: left as is, e.g. the unshaped baselines or a method that
    constrains both modes itself). ``exact`` defaults to the final profile's steps {"times", "increments",
    "levels"}; predictions use the linear model at the design rope length (:func:`linear_predictions`).
    """
    params = dict(parameters or {})
    msgs = tuple(messages)
    if move.extra_modes and extra_mode_shaper is not None:
        profile, added = cover_extra_modes(profile, move, extra_mode_shaper, damping, vibration_tolerance)
        params["extra_mode_shapers"] = added
        msgs += tuple(f"second mode {a['frequency']:.4g} rad/s covered by a {a['shaper']} shaper "
                      f"(+{a['times'][-1]:.3f} s)" for a in added)
    duration = profile.duration
    info = profile.to_dict()
    info.update(exact or {})
    axis = axis_from_steps(profile, move.start, dt, duration, info)
    return Plan(method=method, axes={move.axis: axis}, duration=duration,
                rigid_body_time=rigid_body_time(move.distance, move.v_max, move.a_max),
                design_frequency=move.omega, rope_length=move.rope_length,
                parameters=params, messages=msgs, **linear_predictions(move, profile, damping))


def sampled_residual_vs_ratio(t: np.ndarray, accel: np.ndarray, omega_design: float,
                              gravity: float) -> Callable[[np.ndarray], np.ndarray]:
    """r ↦ undamped residual amplitude (ω/g)|∫ a(s) e^{jωs} ds| at ω = r ω_design for a zero-order-hold
    sampled acceleration that ends at zero (exact per hold interval)."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(accel, dtype=float)
    steps = np.diff(np.concatenate(([0.0], a)))  # ZOH signal = steps at the sample times
    nz = np.abs(steps) > 0.0
    prof = StepProfile(t[nz], steps[nz])
    return pendulum.residual_vs_ratio(prof, omega_design, gravity)


def plan_from_samples(method: str, move: Move1D, t: np.ndarray, position: np.ndarray, velocity: np.ndarray,
                      acceleration: np.ndarray, *, parameters: dict[str, Any] | None = None,
                      messages: Sequence[str] = (), exact: dict[str, Any] | None = None) -> Plan:
    """A :class:`Plan` for one travel axis from uniformly sampled signals (``position`` is a displacement
    from the start). The acceleration is taken as held between samples for the predictions."""
    w = move.omega
    axis = AxisTrajectory(t=np.asarray(t, float), position=move.start + np.asarray(position, float),
                          velocity=np.asarray(velocity, float), acceleration=np.asarray(acceleration, float),
                          exact=dict(exact or {}))
    return Plan(method=method, axes={move.axis: axis}, duration=float(t[-1]),
                rigid_body_time=rigid_body_time(move.distance, move.v_max, move.a_max),
                design_frequency=w, rope_length=move.rope_length,
                parameters=dict(parameters or {}), messages=tuple(messages),
                **sampled_predictions(move, t, acceleration))


def sampled_predictions(move: Move1D, t: np.ndarray, acceleration: np.ndarray) -> dict[str, Any]:
    """Linear predictions (Plan fields) for a zero-order-hold sampled acceleration."""
    if move.hook is None:
        theta, _ = pendulum.sway_response(t, acceleration, move.omega, move.gravity)
        rvr = sampled_residual_vs_ratio(t, acceleration, move.omega, move.gravity)
        return dict(predicted_max_sway=float(np.max(np.abs(theta))),
                    predicted_residual_sway=float(rvr(np.array([1.0]))[0]), residual_vs_ratio=rvr,
                    modes=(move.omega,))
    return linear_predictions(move, modal.profile_from_samples(t, acceleration))
