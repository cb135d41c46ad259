"""Inverse-dynamics shaped input with a third-order exponential motion ([yusop2006], Ch. 3–4).

Desired motion ([yusop2006] eqs 3.7–3.11, 4.21–4.26), normalised time u = αt:

    x(t) = X_E (1 − e^{−u³}),   X(u) = 1 − e^{−u³},
    X'(u)  = 3u² e^{−u³}                      (max 1.1754 at u = (2/3)^{1/3} = 0.874),
    X''(u) = (6u − 9u⁴) e^{−u³}               (max 2.1524 at u = 0.491),

so x'(t) = α X_E X'(u) and x''(t) = α² X_E X''(u).  Limits give α ([yusop2006] eqs 3.12–3.13):

    α_v = v_max / (1.1754 X_E),     α_a = sqrt(a_max / (2.1524 X_E)),     α = min(α_v, α_a).

[yusop2006] prints eq 3.13 without the square root, α = a_max/(2.15 X_E); that is dimensionally wrong (1/s² vs 1/s),
the square root follows from x'' = α² X_E X''.  Shaped input for a 2nd-order system x'' + 2ζω x' + ω² x = ω² f
([yusop2006] eqs 3.14–3.15), β = ω/α:

    F(u) = X(u) + [(6u − 9u⁴)/β² + 6ζu²/β] e^{−u³} = X + X''/β² + 2ζ X'/β          (exact)
    F(u) = X(u)                                                                    (simplified, eq 5.1)

β rule ([yusop2006] Sec. 5.3, Fig. 3.2): the simplified input is enough for β > 8.

On the crane (trolley acceleration is the plan's input, ideal drive) the pendulum is exactly such a system:
the load position x_L = x + l sinθ obeys, linearised, x_L'' + ω² x_L = ω² x (ζ = 0).  *Simplified*: the
trolley follows x(t) ([yusop2006] eq 4.30 drives the trolley with f = (M+m) x''); the residual sway is whatever x''
leaves at ω.  *Exact*: the load follows x(t) and the trolley follows X_E F(u) with ζ = 0.  F'(0) = 6/β² ≠ 0:
the exact input needs a trolley velocity step v₀ = 6 X_E α/β² at t = 0 [reconstructed, not in [yusop2006] — its F is a
force, which may have a slope at t = 0]; we realise it as a short constant-acceleration pulse of height
``pulse_fraction`` a_max centred on t = 0 of the smooth part (delayed by half the pulse), which leaves a
residual of order v₀ (ωτ)²/24 · ω/g.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np
from crane_description import Crane

from ..plan import Plan, PlanningError
from ..request import PlanRequest, resolve_move
from .common import plan_from_samples

#: u where X' peaks, and the peak ([yusop2006] Table 3.1: "1.18")
U_PEAK_VELOCITY = (2.0 / 3.0) ** (1.0 / 3.0)
PEAK_VELOCITY = 3.0 * U_PEAK_VELOCITY**2 * math.exp(-2.0 / 3.0)
#: u where X'' peaks: X''' = (6 − 54u³ + 27u⁶) e^{−u³} = 0, smaller root ([yusop2006] Table 3.1: "2.15")
U_PEAK_ACCELERATION = ((54.0 - math.sqrt(54.0**2 - 4 * 27 * 6)) / 54.0) ** (1.0 / 3.0)
PEAK_ACCELERATION = (6 * U_PEAK_ACCELERATION - 9 * U_PEAK_ACCELERATION**4) * math.exp(-U_PEAK_ACCELERATION**3)
#: β above which the simplified input suffices ([yusop2006] Sec. 5.3)
BETA_SIMPLIFIED = 8.0


def normalized_motion(u: np.ndarray, order: int = 0) -> np.ndarray:
    """X(u) and its derivatives d^k X/du^k, k = 0..4 ([yusop2006] eqs 3.9–3.11; k = 3, 4 derived for the exact input)."""
    u = np.asarray(u, dtype=float)
    e = np.exp(-u**3)
    if order == 0:
        return 1.0 - e
    if order == 1:
        return 3 * u**2 * e
    if order == 2:
        return (6 * u - 9 * u**4) * e
    if order == 3:
        return (6 - 54 * u**3 + 27 * u**6) * e
    if order == 4:
        return (-180 * u**2 + 324 * u**5 - 81 * u**8) * e
    raise ValueError(f"order must be 0..4, got {order}")


def alpha_max(distance: float, v_max: float, a_max: float) -> tuple[float, str]:
    """1/s: the largest α the limits allow ([yusop2006] eqs 3.12 and 3.13, the latter with its square root), and which
    limit binds ("velocity" or "acceleration")."""
    d = abs(distance)
    if d == 0.0:
        raise PlanningError("distance: must be non-zero for the exponential profile")
    alpha_v = v_max / (PEAK_VELOCITY * d)
    alpha_a = math.sqrt(a_max / (PEAK_ACCELERATION * d))
    return (alpha_v, "velocity") if alpha_v <= alpha_a else (alpha_a, "acceleration")


def alpha_max_misprinted(distance: float, a_max: float) -> float:
    """[yusop2006] eq 3.13 as printed, α = a_max/(2.15 X_E) — kept only to document the misprint; do not plan with it."""
    return a_max / (2.15 * abs(distance))


def shaped_input(u: np.ndarray, beta: float, damping_ratio: float = 0.0, exact: bool = True) -> np.ndarray:
    """Normalised input F(u) of a 2nd-order system whose output must follow X(u) ([yusop2006] eq 3.15, or eq 5.1 when
    ``exact`` is False)."""
    x = normalized_motion(u, 0)
    if not exact:
        return x
    return x + normalized_motion(u, 2) / beta**2 + 2.0 * damping_ratio * normalized_motion(u, 1) / beta


def tail_u(tail_fraction: float) -> float:
    """u at which the remaining distance e^{−u³} has fallen to ``tail_fraction`` (where the move is cut)."""
    return (-math.log(tail_fraction)) ** (1.0 / 3.0)


@dataclass(frozen=True)
class ExponentialDesign:
    """The designed move: α, β, which input, and the exact-input velocity pulse (zero for simplified)."""

    distance: float  #: m (signed)
    alpha: float  #: 1/s
    beta: float  #: ω/α
    exact: bool
    binding_limit: str  #: "velocity", "acceleration" or "user" (α given)
    u_end: float  #: normalised time at which the tail is cut
    pulse_acceleration: float  #: m/s² (signed), 0 for the simplified input
    pulse_time: float  #: s, duration of the velocity-step pulse

    @property
    def velocity_step(self) -> float:
        """m/s: the trolley velocity step the exact input asks for at t = 0 (6 X_E α/β²)."""
        return 6.0 * self.distance * self.alpha / self.beta**2 if self.exact else 0.0

    @property
    def delay(self) -> float:
        """s: the smooth part starts half a pulse after t = 0."""
        return 0.5 * self.pulse_time

    @property
    def duration(self) -> float:
        return self.delay + self.u_end / self.alpha

    def smooth_acceleration(self, t: np.ndarray) -> np.ndarray:
        """m/s²: α² X_E [X'' + X''''/β²] (exact) or α² X_E X'' (simplified), delayed by :attr:`delay`."""
        ts = np.asarray(t, dtype=float) - self.delay
        u = np.clip(ts * self.alpha, 0.0, self.u_end)
        inside = (ts >= 0.0) & (ts * self.alpha <= self.u_end)
        acc = normalized_motion(u, 2)
        if self.exact:
            acc = acc + normalized_motion(u, 4) / self.beta**2
        return np.where(inside, self.distance * self.alpha**2 * acc, 0.0)

    def pulse(self, t: np.ndarray) -> np.ndarray:
        """m/s²: the exact input's velocity-step pulse on [0, pulse_time)."""
        t = np.asarray(t, dtype=float)
        return np.where((t >= 0.0) & (t < self.pulse_time), self.pulse_acceleration, 0.0)

    def acceleration(self, t: np.ndarray) -> np.ndarray:
        """Trolley acceleration (m/s²): the smooth part plus the pulse."""
        return self.smooth_acceleration(t) + self.pulse(t)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Trolley velocity (m/s), closed form (pulse ramp + α X_E [X' + X'''/β² − X'''(0)/β²])."""
        t = np.asarray(t, dtype=float)
        u = np.clip((t - self.delay) * self.alpha, 0.0, self.u_end)
        vel = normalized_motion(u, 1)
        if self.exact:
            vel = vel + (normalized_motion(u, 3) - 6.0) / self.beta**2
        vel = self.distance * self.alpha * vel
        if self.exact:
            vel = vel + self.pulse_acceleration * np.clip(t, 0.0, self.pulse_time)
        return vel

    def position(self, t: np.ndarray) -> np.ndarray:
        """Trolley displacement (m), closed form."""
        t = np.asarray(t, dtype=float)
        ts = np.clip(t - self.delay, 0.0, self.u_end / self.alpha)
        u = ts * self.alpha
        pos = normalized_motion(u, 0)
        if self.exact:
            pos = pos + (normalized_motion(u, 2) - 6.0 * u) / self.beta**2
        pos = self.distance * pos
        if self.exact:
            tp = np.clip(t, 0.0, self.pulse_time)
            ramp = 0.5 * self.pulse_acceleration * tp**2 + self.pulse_acceleration * self.pulse_time \
                * np.clip(t - self.pulse_time, 0.0, None)
            pos = pos + ramp
        return pos


def _profile_peaks(beta: float, exact: bool, u_end: float, n: int = 600) -> tuple[float, float]:
    """Peak |trolley velocity|/(α X_E) and |trolley acceleration|/(α² X_E) of the normalised input."""
    if not exact:
        return PEAK_VELOCITY, PEAK_ACCELERATION
    u = np.linspace(0.0, u_end, n)
    vel = normalized_motion(u, 1) + normalized_motion(u, 3) / beta**2
    acc = normalized_motion(u, 2) + normalized_motion(u, 4) / beta**2
    return float(np.max(np.abs(vel))), float(np.max(np.abs(acc)))


def design(distance: float, v_max: float, a_max: float, omega: float, *, input_kind: str = "auto",
           alpha: float | None = None, tail_fraction: float = 1e-6, pulse_fraction: float = 0.5) -> ExponentialDesign:
    """Choose α and the input ([yusop2006] eqs 3.12–3.13, β rule of Sec. 5.3) for a move of ``distance`` under the limits.

    ``input_kind``: "simplified" (eq 5.1/4.30), "exact" (eq 3.15 with ζ = 0) or "auto" (simplified when β > 8).
    For the exact input α is lowered (bisection) until the trolley's own path, which overshoots the motion's
    peaks by the X''/β² term, respects both limits.
    """
    if input_kind not in ("auto", "exact", "simplified"):
        raise PlanningError(f"input: must be 'auto', 'exact' or 'simplified', got {input_kind!r}")
    if not 0.0 < tail_fraction < 1.0:
        raise PlanningError(f"tail_fraction: must be in (0, 1), got {tail_fraction}")
    if not 0.0 < pulse_fraction <= 1.0:
        raise PlanningError(f"pulse_fraction: must be in (0, 1], got {pulse_fraction}")
    if alpha is None:
        a0, binding = alpha_max(distance, v_max, a_max)
    else:
        if not alpha > 0:
            raise PlanningError(f"alpha: must be > 0 1/s, got {alpha}")
        a0, binding = float(alpha), "user"
    exact = input_kind == "exact" or (input_kind == "auto" and omega / a0 <= BETA_SIMPLIFIED)
    u_end = tail_u(tail_fraction)
    d = abs(distance)

    def fits(al: float) -> bool:
        pv, pa = _profile_peaks(omega / al, exact, u_end)
        return d * al * pv <= v_max * (1 + 1e-9) and d * al**2 * pa <= a_max * (1 + 1e-9)

    if exact and alpha is None and not fits(a0):
        lo, hi = 0.0, a0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if fits(mid) else (lo, mid)
        a0, binding = lo, binding + "+exact-overshoot"
    elif alpha is not None and not fits(a0):
        pv, pa = _profile_peaks(omega / a0, exact, u_end)
        raise PlanningError(f"alpha: {a0:g} 1/s exceeds the limits (peak velocity {d * a0 * pv:.4g} m/s, peak "
                            f"acceleration {d * a0**2 * pa:.4g} m/s²); largest allowed is "
                            f"{alpha_max(distance, v_max, a_max)[0]:.4g} 1/s for the simplified input")
    beta = omega / a0
    pulse_a = pulse_t = 0.0
    if exact:
        v0 = 6.0 * d * a0 / beta**2
        pulse_a = math.copysign(pulse_fraction * a_max, distance)
        pulse_t = v0 / (pulse_fraction * a_max)
    return ExponentialDesign(distance, a0, beta, exact, binding, u_end, pulse_a, pulse_t)


def _option(options: Mapping[str, Any], name: str, default: Any, kind: type) -> Any:
    value = options.get(name, default)
    if value is None:
        return None
    try:
        return kind(value)
    except (TypeError, ValueError):
        raise PlanningError(f"options.{name}: must be {kind.__name__}, got {value!r}") from None


def on_grid(d: ExponentialDesign, dt: float) -> ExponentialDesign:
    """The same design with the exact-input pulse lasting a whole number of sample periods (same velocity step,
    slightly lower pulse height), so the zero-order-hold plan the plant executes contains it exactly."""
    if not d.exact or d.pulse_time == 0.0:
        return d
    n = max(1, math.ceil(d.pulse_time / dt - 1e-9))
    return replace(d, pulse_time=n * dt, pulse_acceleration=d.velocity_step / (n * dt))


def _integrate(acc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and displacement at the samples of an acceleration held over each sample interval (exact)."""
    vel = np.concatenate(([0.0], np.cumsum(acc[:-1]) * dt))
    pos = np.concatenate(([0.0], np.cumsum(vel[:-1] * dt + 0.5 * acc[:-1] * dt * dt)))
    return vel, pos


def close_at_rest(acc: np.ndarray, dt: float, distance: float, window: float) -> np.ndarray:
    """Add c₁ + c₂ s (s: 0 → 1 over the last ``window`` seconds) to the held acceleration so the move ends exactly
    at ``distance`` with zero velocity (removes the cut tail's leftover, ~1e-5 of the peaks)."""
    n = len(acc)
    k = int(min(n - 1, max(2, round(window / dt))))
    basis = np.zeros((2, n))
    basis[0, n - 1 - k:n - 1] = 1.0
    basis[1, n - 1 - k:n - 1] = np.linspace(0.0, 1.0, k)
    vel, pos = _integrate(acc, dt)
    m = np.array([[_integrate(b, dt)[i][-1] for b in basis] for i in (0, 1)])
    c = np.linalg.solve(m, [-vel[-1], distance - pos[-1]])
    return acc + c @ basis


def sampled(d: ExponentialDesign, dt: float, window: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, displacement, velocity, acceleration) on the grid k·dt. The acceleration is held over each sample
    interval (what the drive executes) at its mid-interval value (midpoint rule: the held signal's velocity and
    position match the closed form to O(dt²); the on-grid pulse is exact), closed at rest on the goal by
    :func:`close_at_rest`; velocity and position are the exact integrals of the held signal."""
    n = int(math.ceil(d.duration / dt - 1e-9)) + 1
    t = np.arange(n) * dt
    acc = d.acceleration(t + 0.5 * dt)
    acc[-1] = 0.0
    acc = close_at_rest(acc, dt, d.distance, window)
    vel, pos = _integrate(acc, dt)
    return t, pos, vel, acc


def plan_inverse_dynamics(request: PlanRequest, crane: Crane) -> Plan:
    """[yusop2006]'s inverse-dynamics move (eqs 3.7–3.15, 4.21–4.30). ``request.options``: ``input`` ("auto" | "exact" |
    "simplified"), ``alpha`` (1/s, default from the limits), ``tail_fraction`` (remaining distance fraction where
    the exponential is cut, default 1e-6), ``pulse_fraction`` (exact input's pulse height / a_max, default 0.5)."""
    move = resolve_move(request, crane)
    opts = request.options
    margin = 1.0 - 1e-4  # the held, mid-interval samples may exceed the closed form's peaks by O(dt²)
    d = design(move.distance, move.v_max * margin, move.a_max * margin, move.omega,
               input_kind=_option(opts, "input", "auto", str), alpha=_option(opts, "alpha", None, float),
               tail_fraction=_option(opts, "tail_fraction", 1e-6, float),
               pulse_fraction=_option(opts, "pulse_fraction", 0.5, float))
    d = on_grid(d, request.dt)
    t, pos, vel, acc = sampled(d, request.dt, window=0.25 * move.period)
    params = {"alpha": d.alpha, "beta": d.beta, "input": "exact" if d.exact else "simplified",
              "binding_limit": d.binding_limit, "u_end": d.u_end, "tail_fraction": math.exp(-d.u_end**3),
              "velocity_step": d.velocity_step, "pulse_time": d.pulse_time,
              "pulse_acceleration": d.pulse_acceleration, "v_max": move.v_max, "a_max": move.a_max,
              "alpha_misprinted_eq_3_13": alpha_max_misprinted(move.distance, move.a_max)}
    msgs = []
    if d.exact:
        msgs.append(f"exact input (eq 3.15, beta {d.beta:.3g}): trolley velocity step {d.velocity_step:.4g} m/s "
                    f"realised as a {d.pulse_time:.4g} s pulse")
    elif d.beta <= BETA_SIMPLIFIED:
        msgs.append(f"simplified input at beta {d.beta:.3g} <= {BETA_SIMPLIFIED:g}: [yusop2006] Sec. 5.3 expects sway")
    exact = {"profile": "third_order_exponential", "distance": move.distance, "alpha": d.alpha, "beta": d.beta,
             "exact_input": d.exact, "delay": d.delay, "u_end": d.u_end,
             "pulse": {"acceleration": d.pulse_acceleration, "duration": d.pulse_time}}
    return plan_from_samples("inverse_dynamics", move, t, pos, vel, acc, parameters=params, messages=msgs,
                             exact=exact)

