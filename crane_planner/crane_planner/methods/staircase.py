"""``staircase`` — trolley acceleration shaping by N stairs ([hoang2014], Sec. 3).

Acceleration phase (eq. 14): x''(t) = Σ_{i=0..N} a_i σ(t − τ_i), increments a_i, levels A_j = Σ_{i<=j} a_i.
Constraints on the increments (linear in a for fixed τ):
  (19) Σ a_i = 0                                  — acceleration back to zero at τ_N
  (20) Σ a_i cos ωτ_i = 0,  Σ a_i sin ωτ_i = 0    — zero residual sway (ZV)
  (21) Σ_{i<N} a_i (τ_N − τ_i) = v_max            — reach v_max at τ_N
  (25–26) Σ a_i τ_i sin ωτ_i = 0, Σ a_i τ_i cos ωτ_i = 0 — zero derivative w.r.t. ω (ZVD, N >= 5)
Minimum-norm solution by SVD (numpy lstsq): N = 3 at τ_N = 1.5 T is rank deficient (its solution ∝ [1, 1, −1, −1]
satisfies ZVD too). Timing: N = 1, 2 need τ_N = kT (k integer); N >= 3 takes a free τ_N > T (default 1.5 T),
equal spacing τ_i = i τ_N / N. Cruise (eq. 28): τ_c = (p_d − 2 x(τ_N))/v_max with x(τ_N) = Σ a_i (τ_N − τ_i)²/2;
T_f = 2 τ_N + τ_c. Deceleration mirrors the acceleration: x''(t) = −x''(T_f − t).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from crane_description import Crane

from ..plan import Plan, PlanningError
from ..profiles import StepProfile, step_profile
from ..request import PlanRequest, resolve_move
from .common import plan_from_steps

#: relative tolerance on the constraint residuals of a consistent design
_CONSISTENT = 1e-9


@dataclass(frozen=True)
class StairDesign:
    """The acceleration phase of a staircase: increments ``amplitudes`` (m/s²) at ``times`` (s)."""

    amplitudes: np.ndarray
    times: np.ndarray
    omega: float
    v_max: float
    constraint: str
    residuals: dict[str, float] = field(default_factory=dict)

    @property
    def accel_time(self) -> float:
        return float(self.times[-1])

    @property
    def levels(self) -> np.ndarray:
        return np.cumsum(self.amplitudes)

    @property
    def accel_distance(self) -> float:
        """m: x(τ_N) = Σ a_i (τ_N − τ_i)²/2 ([hoang2014] eq. 28)."""
        return float(np.sum(self.amplitudes * (self.accel_time - self.times) ** 2) / 2.0)


@dataclass(frozen=True)
class StaircaseMove:
    """A full rest-to-rest staircase move: acceleration stairs, cruise τ_c, mirrored deceleration."""

    stairs: StairDesign
    distance: float  #: m (signed)
    cruise_time: float  #: s, τ_c (eq. 28)
    messages: tuple[str, ...] = ()

    @property
    def total_time(self) -> float:
        """s: T_f = 2 τ_N + τ_c."""
        return 2.0 * self.stairs.accel_time + self.cruise_time

    def profile(self) -> StepProfile:
        """Acceleration and mirrored deceleration (x''(t) = −x''(T_f − t)) as one step profile."""
        s = math.copysign(1.0, self.distance)
        a, tau, tf = self.stairs.amplitudes * s, self.stairs.times, self.total_time
        return step_profile(np.concatenate((tau, tf - tau)), np.concatenate((a, a)))


#: relative distance from a whole number of periods within which τ_N of N = 1, 2 is snapped to k T
SNAP_TOLERANCE = 1e-3


def snap_accel_time(stairs: int, period: float, accel_time: float | None, accel_periods: float | None
                    ) -> tuple[float | None, float | None, list[str]]:
    """N = 1, 2 need τ_N = kT ([hoang2014] Sec. 3): a τ_N (or k) within 0.1 % of a whole kT — e.g. the paper's rounded
    2.1975 s for T = 2.19754 s — is snapped to kT with a note. Returns (accel_time, accel_periods, notes)."""
    if int(stairs) > 2:
        return accel_time, accel_periods, []
    k = accel_periods if accel_periods is not None else (accel_time / period if accel_time else None)
    if k is None:
        return accel_time, accel_periods, []
    kr = round(k)
    if kr >= 1 and k != kr and abs(k - kr) <= SNAP_TOLERANCE * kr:
        given = f"accel_time {accel_time:.6g} s" if accel_periods is None else f"accel_periods {k:.6g}"
        return None, float(kr), [f"{given} snapped to {kr} T = {kr * period:.6g} s (N = {stairs} needs a whole "
                                 f"number of periods)"]
    return accel_time, accel_periods, []


def stair_times(stairs: int, period: float, accel_time: float | None = None,
                accel_periods: float | None = None) -> np.ndarray:
    """Equally spaced τ_i = i τ_N / N with [hoang2014]'s timing rules (see module docstring)."""
    n = int(stairs)
    if n < 1:
        raise PlanningError(f"stairs: must be >= 1, got {stairs}")
    if n <= 2:
        k = accel_periods if accel_periods is not None else (accel_time / period if accel_time else 1.0)
        if abs(k - round(k)) > 1e-6 or round(k) < 1:
            raise PlanningError(f"accel_time: N = {n} stairs need τ_N = kT with integer k >= 1 "
                                f"(T = {period:.4f} s), got k = {k:.6g} ([hoang2014] Sec. 3); give accel_periods k")
        tau_n = round(k) * period
    else:
        if accel_time is not None:
            tau_n = accel_time
        elif accel_periods is not None:
            tau_n = accel_periods * period
        else:
            tau_n = 1.5 * period
        if tau_n <= period:
            raise PlanningError(f"accel_time: τ_N = {tau_n:.4f} s must exceed the period T = {period:.4f} s "
                                f"for N >= 3 stairs ([hoang2014] Sec. 3)")
    return np.arange(n + 1) * tau_n / n


def constraint_matrix(times: np.ndarray, omega: float, constraint: str) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Rows of eqs (19), (20), (21) [and (25–26) for ZVD] for unit v_max: M a = b."""
    tau_n = times[-1]
    wt = omega * times
    rows = [np.ones_like(times), np.cos(wt), np.sin(wt), np.where(times < tau_n, tau_n - times, 0.0)]
    names = ["sum", "cos", "sin", "velocity"]
    if constraint == "zvd":
        rows += [times * np.sin(wt), times * np.cos(wt)]
        names += ["d_sin", "d_cos"]
    elif constraint != "zv":
        raise PlanningError(f"constraint: unknown '{constraint}'; valid: zv, zvd")
    b = np.zeros(len(rows))
    b[3] = 1.0
    return np.vstack(rows), b, names


def design_stairs(omega: float, v_max: float, stairs: int, constraint: str = "zv",
                  accel_time: float | None = None, accel_periods: float | None = None) -> StairDesign:
    """Minimum-norm stair increments for the acceleration phase ([hoang2014] eqs 19–21, 25–26), solved by SVD."""
    period = 2.0 * math.pi / omega
    times = stair_times(stairs, period, accel_time, accel_periods)
    M, b, names = constraint_matrix(times, omega, constraint)
    a_unit, *_ = np.linalg.lstsq(M, b, rcond=1e-12)
    res = M @ a_unit - b
    scale = max(1.0, float(np.max(np.abs(M))) * float(np.max(np.abs(a_unit))))
    if np.max(np.abs(res)) > _CONSISTENT * scale:
        worst = names[int(np.argmax(np.abs(res)))]
        hint = " (ZVD needs N >= 5 stairs, or N = 3 at τ_N = 1.5 T)" if constraint == "zvd" else ""
        raise PlanningError(f"stairs: N = {stairs} {constraint.upper()} with τ_N = {times[-1]:.4f} s has no exact "
                            f"solution (constraint '{worst}' residual {res.max():.3g}){hint}")
    a = a_unit * v_max
    residuals = {n: float(r) for n, r in zip(names, M @ a - b * v_max)}
    return StairDesign(amplitudes=a, times=times, omega=omega, v_max=v_max, constraint=constraint,
                       residuals=residuals)


def staircase_move(distance: float, omega: float, v_max: float, a_max: float, stairs: int = 3,
                   constraint: str = "zv", accel_time: float | None = None, accel_periods: float | None = None,
                   reduce_velocity: bool = False) -> StaircaseMove:
    """A rest-to-rest staircase move over ``distance`` ([hoang2014] Sec. 3, eq. 28).

    Infeasible combinations — τ_c < 0 (v_max > p_d / (2 x(τ_N)/v_max), i.e. p_d/τ_N for symmetric stairs) or a
    level |A_j| > a_max — either lower v_max (the amplitudes scale with v_max; a message says so) when
    ``reduce_velocity`` or raise :class:`PlanningError` stating the feasible v_max.
    """
    d = abs(distance)
    messages: list[str] = []
    design = design_stairs(omega, v_max, stairs, constraint, accel_time, accel_periods)
    label = f"N = {stairs} {constraint.upper()}"
    peak = float(np.max(np.abs(design.levels)))
    v_acc = v_max * a_max / peak if peak > a_max * (1 + 1e-12) else v_max
    x_unit = design.accel_distance / v_max  # x(τ_N) per unit v_max
    v_dist = d / (2.0 * x_unit) if x_unit > 0 else math.inf
    v_ok = min(v_max, v_acc, v_dist)
    if v_ok < v_max * (1 - 1e-12):
        why = []
        if v_acc < v_max:
            why.append(f"max stair level {peak:.4g} m/s² > a_max {a_max:g} m/s² needs v_max <= {v_acc:.5f} m/s")
        if v_dist < v_max:
            why.append(f"τ_c = {(d - 2 * design.accel_distance) / v_max:.4f} s < 0 over {d:g} m needs "
                       f"v_max <= {v_dist:.5f} m/s")
        if not reduce_velocity:
            raise PlanningError(f"v_max: {v_max:g} m/s is infeasible for {label}: {'; '.join(why)} "
                                f"(set reduce_velocity_if_infeasible to lower it)")
        messages.append(f"v_max reduced from {v_max:g} to {v_ok:.5f} m/s: {'; '.join(why)}")
        design = design_stairs(omega, v_ok, stairs, constraint, accel_time, accel_periods)
    cruise = max(0.0, (d - 2.0 * design.accel_distance) / design.v_max)
    return StaircaseMove(stairs=design, distance=distance, cruise_time=cruise, messages=tuple(messages))


def plan_staircase(request: PlanRequest, crane: Crane) -> Plan:
    """``staircase``: options stairs, constraint, accel_time (τ_N) or accel_periods (k),
    reduce_velocity_if_infeasible."""
    move = resolve_move(request, crane)
    accel_time, accel_periods, notes = snap_accel_time(request.stairs, move.period, request.accel_time,
                                                       request.accel_periods)
    sm = staircase_move(move.distance, move.omega, move.v_max, move.a_max, request.stairs, request.constraint,
                        accel_time, accel_periods, request.reduce_velocity_if_infeasible)
    sm = replace(sm, messages=tuple(notes) + sm.messages)
    st = sm.stairs
    exact = {"amplitudes": st.amplitudes.tolist(), "stair_times": st.times.tolist(),
             "levels_accel": st.levels.tolist(), "constraint_residuals": st.residuals}
    params = {"stairs": request.stairs, "constraint": request.constraint, "accel_time": st.accel_time,
              "cruise_time": sm.cruise_time, "total_time": sm.total_time, "v_max": st.v_max, "a_max": move.a_max,
              "accel_distance": st.accel_distance}
    return plan_from_steps("staircase", move, sm.profile(), request.dt, parameters=params, messages=sm.messages,
                           exact=exact, extra_mode_shaper=request.constraint)

