"""One axis of the operator's shaped speed reference (ROS-free, causal, one call per control step).

The operator's speed request passes the axis' drive limits first — a rate-limited speed u (|u̇| ≤ max_acceleration,
|u| ≤ max_velocity) integrated to the unshaped position x_u — and then an impulse shaper, applied as a causal
convolution of the past (Sorensen & Singhose, "Command-induced vibration analysis using input shaping
principles", Automatica 44, 2008: any operator command shaped this way leaves the shaper's residual vibration):

    v_s(t) = Σ Aᵢ u(t − tᵢ),   x_s(t) = Σ Aᵢ x_u(t − tᵢ)

with the impulses (Aᵢ, tᵢ) of the *current* rope (:mod:`crane_description.shapers`; the delays follow the hoist,
Singhose, Porter, Kenison & Kriikku, "Effects of hoisting on the input shaping control of gantry cranes", Control
Eng. Pract. 8(10), 2000). Since Σ Aᵢ = 1 the shaped position comes to rest exactly where the unshaped one does.

Limits of the shaped reference: a positive shaper's output is a convex combination of past u, so |v_s| ≤ v_max
and |v̇_s| ≤ a_max follow from u's limits. A unity-magnitude shaper (+1, −1, +1, …) keeps a single step of u
inside [0, u], but not an arbitrary input: a reversal released inside its window sums +u, −(−u), … up to 2 u
(1.57 × rated measured on ornl_overhead's UM-ZVD) and 3 a_max — Singhose's negative shapers are valid only for
inputs whose steps keep the shaped sum in range. So for a shaper with negative impulses each step of u is
*limited* (:meth:`ShapedAxis._admissible`): the shaped speed the history has already committed to, with u held
from now on, plus the new step's shaped step response, must stay within ±v_max and change by at most a_max·dt at
every sample of the shaper's window; the largest fraction λ ∈ [0, 1] of the step that keeps it there is taken
(λ = 0 always is admissible: what was committed was checked when it was committed). The reference stays the
shaped signal of u — sway-free, and at rest where u's integral is — only u lags the stick while the window
would overshoot (at most one shaper window: once u has been held that long the output equals u again).

Goals: ``goto(x, speed)`` drives u along the discrete braking curve to stop x_u at x (inching, return to the
release point); walls (soft approach): the unshaped speed is capped by the braking curve to the wall, so the
shaped motion — which ends where the unshaped one does — stops before it, sway-free.
"""
from __future__ import annotations

import math

import numpy as np
from crane_description.shapers import ImpulseSequence

from .hoist_phase import PhaseHistory


def braking_speed(distance: float, max_acceleration: float, dt: float, speed_now: float = 0.0) -> float:
    """m/s: the largest next speed w ≥ 0 from which the rate-limited ramp (steps of a·dt, positions integrated by
    the trapezoid) still stops within ``distance`` after this step: x + (u + w)dt/2 + w²/2a ≤ x + distance."""
    a, h = max_acceleration, 0.5 * max_acceleration * dt
    d = distance - 0.5 * speed_now * dt
    if d <= 0:
        return 0.0
    return math.sqrt(h * h + 2.0 * a * d) - h


class ShapedAxis:
    """The rate-limited unshaped speed of one axis, its history, and the shaped reference sampled from it."""

    def __init__(self, max_velocity: float, max_acceleration: float, dt: float, position: float,
                 history_s: float) -> None:
        self.v_max, self.a_max, self.dt = float(max_velocity), float(max_acceleration), float(dt)
        n = int(math.ceil(history_s / dt)) + 4
        self.u_hist = np.zeros(n)
        self.x_hist = np.full(n, float(position))
        self.k = 0  #: ring index of the newest sample
        self.u, self.x = 0.0, float(position)
        self.goal: float | None = None
        self.goal_speed = 0.0
        self.last_moving_t = -math.inf  #: s, the last step with u ≠ 0 (or a goal pending)
        self.xs, self.vs = float(position), 0.0
        self.limited_steps = 0  #: steps of u limited so the unity-magnitude shaped speed stays in range
        self._window: tuple | None = None  #: (seq, samples, indices, fractions, unit step) of _admissible
        self.phase: PhaseHistory | None = None  #: the pendulum's phase (a hoisting crane: ``omega`` given to step)
        self.x_offset = 0.0  #: m, x_s − Σ Aᵢ x_u(t − τᵢ): the shaped position is ∫ v_s while the delays change
        self._warp_window = 0.0  #: s, the longest phase-true delay of the last step (0: the sequence's own times)
        self._rested = True  #: at rest after the last step (:meth:`at_rest`)
        self._delays: np.ndarray | None = None  #: s, the last step's phase-true delays (None: the sequence's times)

    @property
    def history_s(self) -> float:
        return (len(self.u_hist) - 3) * self.dt

    def goto(self, position: float, speed: float) -> None:
        """Stop the unshaped motion at ``position`` (m), at most ``speed`` (m/s) on the way."""
        self.goal, self.goal_speed = float(position), min(abs(float(speed)), self.v_max)

    def cancel_goal(self) -> None:
        self.goal = None

    def stop_point(self) -> float:
        """m: where the unshaped (and so the shaped) position comes to rest if u ramps to zero now."""
        return self.x + self.u * abs(self.u) / (2.0 * self.a_max) if self.u else self.x

    def _sample(self, delays: np.ndarray, hist: np.ndarray) -> np.ndarray:
        n = len(hist)
        f = np.minimum(delays / self.dt, n - 3)
        i0 = np.floor(f).astype(int)
        frac = f - i0
        a = hist[(self.k - i0) % n]
        b = hist[(self.k - i0 - 1) % n]
        return (1.0 - frac) * a + frac * b

    def step(self, t_next: float, speed_request: float | None, seq: ImpulseSequence,
             walls: tuple[float, float] = (-math.inf, math.inf), omega: float | None = None) -> tuple[float, float]:
        """Advance one control period: ``speed_request`` (m/s; None = follow the goal, or stop) → u, x_u at
        t_next, and the shaped (x_s, v_s) there. ``walls`` (lo, hi): the shaped position stops inside them.
        ``omega`` (rad/s, the sway mode ``seq`` is built at; a hoisting crane): the delays follow the pendulum's
        phase over the window (:mod:`crane_controller.hoist_phase`) while the rope changes; then the shaped
        position is the integral of the shaped speed (a changing delay would move Σ Aᵢ x_u(t − τᵢ) by more than
        v_s: 0.3 m on container_gantry_45t hoisting 7 m while travelling), its offset from Σ Aᵢ x_u kept."""
        a, dt = self.a_max, self.dt
        if self.goal is not None and speed_request is None:
            e = self.goal - self.x
            if abs(e) <= a * dt * dt and abs(self.u) <= a * dt:  # arrived: land exactly on the goal
                snap_to, self.goal = self.goal, None
                target, snap = 0.0, True
            else:
                toward = self.u * math.copysign(1.0, e)
                w = braking_speed(abs(e), a, dt, toward)
                target, snap = math.copysign(min(self.goal_speed, w), e), False
        else:
            target, snap = (speed_request or 0.0), False
        target = max(-self.v_max, min(self.v_max, target))
        lo, hi = walls[0] - self.x_offset, walls[1] - self.x_offset  # the shaped motion ends at x_u + offset
        if target > 0:
            target = min(target, braking_speed(hi - self.x, a, dt, self.u))
        elif target < 0:
            target = max(target, -braking_speed(self.x - lo, a, dt, -self.u))
        u_new = max(self.u - a * dt, min(self.u + a * dt, target))
        if u_new != self.u and np.any(seq.amplitudes < 0):
            lam = self._admissible(u_new - self.u, seq)
            if lam < 1.0:
                u_new, snap = self.u + lam * (u_new - self.u), False
                self.limited_steps += 1
        x_new = self.x + 0.5 * (self.u + u_new) * dt
        if snap:
            x_new, u_new = snap_to, 0.0
        self.u, self.x = u_new, x_new
        self.k = (self.k + 1) % len(self.u_hist)
        self.u_hist[self.k], self.x_hist[self.k] = u_new, x_new
        if u_new != 0.0 or self.goal is not None:
            self.last_moving_t = t_next
        delays = None
        if omega is not None:
            if self.phase is None:
                self.phase = PhaseHistory(len(self.u_hist), dt)
            if self._rested:  # at rest until now: the past's phase does not matter (a rope changed at the press)
                self.phase.forget()
            self.phase.push(self.k, omega)
            delays = self.phase.delays(self.k, seq.times, seq.duration)
        taps = seq.times if delays is None else delays
        vs = float(seq.amplitudes @ self._sample(taps, self.u_hist))
        xs = float(seq.amplitudes @ self._sample(taps, self.x_hist))
        self._delays = delays
        if delays is None:
            self._warp_window = 0.0
            xs += self.x_offset  # exactly 0 on a crane whose rope never changed
        else:
            self._warp_window = float(delays[-1])
            integrated = self.xs + 0.5 * (self.vs + vs) * dt
            xs, self.x_offset = integrated, integrated - xs
        self.xs, self.vs = xs, vs
        self._rested = self.at_rest(t_next, seq)
        return self.xs, self.vs

    def _admissible(self, du: float, seq: ImpulseSequence) -> float:
        """The largest λ ∈ [0, 1] such that the step λ·du of u now keeps the shaped speed within ±v_max and its
        change within a_max·dt per step over the shaper's window, u held after it (see the module docstring)."""
        dt, n = self.dt, len(self.u_hist)
        times = seq.times if self._delays is None else self._delays  # the last step's phase-true delays, held
        if self._window is None or self._window[0] is not seq or self._delays is not None:
            m = int(math.ceil(float(times[-1]) / dt)) + 2
            f = np.minimum(times / dt, n - 3)
            idx = n + np.arange(m)[:, None] - f[None, :]  # future sample j, impulse i → index in [history | held]
            i0 = np.floor(idx).astype(int)
            fr = idx - i0
            self._window = (seq, m, i0, fr, np.clip(idx - (n - 1), 0.0, 1.0) @ seq.amplitudes)
        _, m, i0, fr, unit = self._window
        held = np.concatenate([self.u_hist[(self.k + 1 + np.arange(n)) % n], np.full(m + 1, self.u)])
        committed = ((1.0 - fr) * held[i0] + fr * held[i0 + 1]) @ seq.amplitudes
        step = unit * du  # the step du at t_next, shaped
        c = np.concatenate([committed, np.diff(np.r_[self.vs, committed])])
        d = np.concatenate([step, np.diff(np.r_[0.0, step])])
        bound = np.concatenate([np.full(m, self.v_max), np.full(m, self.a_max * dt)]) * (1.0 + 1e-9) + 1e-12
        hi, lo = np.inf, 0.0  # c + λ d ∈ [−bound, bound]
        pos, neg = d > 1e-15, d < -1e-15
        if pos.any():
            hi = min(hi, float(np.min((bound[pos] - c[pos]) / d[pos])))
            lo = max(lo, float(np.max((-bound[pos] - c[pos]) / d[pos])))
        if neg.any():
            hi = min(hi, float(np.min((-bound[neg] - c[neg]) / d[neg])))
            lo = max(lo, float(np.max((bound[neg] - c[neg]) / d[neg])))
        if hi >= lo and hi >= 0.0:
            return max(0.0, min(1.0, hi))
        # the committed output itself is out of range (the rope, so the shaper, changed under it): the λ of 0
        # and 1 that violates less
        over = [float(np.max(np.abs(c + x * d) - bound)) for x in (0.0, 1.0)]
        return 0.0 if over[0] < over[1] else 1.0

    def at_rest(self, t: float, seq: ImpulseSequence) -> bool:
        """No unshaped motion pending and the shaper's whole window has seen it at rest."""
        window = max(seq.duration, self._warp_window)
        return self.goal is None and self.u == 0.0 and t - self.last_moving_t > window + 1.5 * self.dt
