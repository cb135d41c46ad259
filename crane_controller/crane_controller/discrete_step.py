"""Parts of :class:`crane_controller.controller.Controller` (mixins, ROS-free): the discrete laws' step (lqr,
antisway_smc: the nominal follows the reference, one axis's command is the plan's feedforward over the held period
plus the correction from the deviation estimate, :mod:`crane_controller.lqg`, :mod:`crane_controller.antisway_smc`)
and the stop supervision (acknowledge, the estimated residual after a stop)."""
from __future__ import annotations

import math

from . import linear_models, supervisor
from .reference import hold
from .types import SWAY_OF, VELOCITY, AxisMeas, AxisRef, StopCause, Sway

#: rad: retune_rope mid-motion in MANUAL only while the moving shaper's error on the identified rope is below
#: this (about twice the lqr + EKF loop's standstill floor, 0.0096–0.0111° on the seed cranes)
MIDMOVE_RETUNE_SWING = math.radians(0.02)
IDLE, TRACKING, STOPPING, FAULT, MANUAL = 0, 1, 2, 3, 4  # crane_msgs/ControllerStatus STATE_* (as controller.py)
STATE_NAMES = {IDLE: "idle", TRACKING: "tracking", STOPPING: "stopping", FAULT: "fault", MANUAL: "manual"}


class StopSupervision:
    """Mixin of :class:`Controller`: FAULT acknowledge, stop frequencies, the residual watch after a stop."""

    def acknowledge(self, persisting: str = "") -> tuple[bool, str]:
        """Clear a FAULT (hold where the axis is, IDLE). Refused with the reason while the cause persists: the
        sway estimate still missing (the last update's watchdog verdict), or ``persisting`` (what the caller
        knows still holds, e.g. stale joint_states)."""
        if self.state != FAULT:
            return False, f"not in fault (state {STATE_NAMES[self.state]})"
        if persisting:
            return False, f"the fault persists: {persisting}"
        if self.cause == StopCause.SWAY_ESTIMATE_LOST and self.needs_sway and not self._last_sway_ok:
            return False, f"the fault persists: {self._last_why_not or 'sway estimate missing'}"
        was = self.message
        hold_at = self._fault_hold
        self.state, self.message, self.cause = IDLE, f"acknowledged: {was}", StopCause.NONE
        if hold_at is not None:
            self.reference, self._start_at_next_update = hold(dict(hold_at)), True
        return True, f"fault cleared: {was}"

    def frequency_at(self, rope_length: float) -> float:
        """rad/s, the first sway mode at ``rope_length`` (the stop shaper's frequency)."""
        if rope_length == self.rope_length:
            return self.model_frequency
        m = linear_models.for_crane(self.crane, rope_length)
        return float(linear_models.modes(m)[0][0]) if m.A.shape[0] == 5 else math.sqrt(-m.A[1, 0])

    def _second_mode(self, rope_length: float) -> float:
        """rad/s, a double pendulum's second mode at ``rope_length`` (0 for a single pendulum)."""
        m = linear_models.for_crane(self.crane, rope_length)
        return float(linear_models.modes(m)[0][1]) if m.A.shape[0] == 5 else 0.0

    @property
    def stop_residual(self) -> tuple[float | None, bool]:
        """(max |sway| estimated over the 3 periods after the last stop ended, rad — None without a valid estimate
        in that window; whether the window is complete). The controller never reads the truth."""
        w = self._stop_watch
        if w is None:
            return None, False
        return (w[2] if w[3] else None), w[4]

    def _watch_stop(self, t: float, sway: dict[str, Sway] | None) -> None:
        w = self._stop_watch
        if w is None or w[4]:
            return
        if t > w[0] + w[1] + 1e-9:
            w[4] = True
            return
        if sway:
            w[2] = max([w[2]] + [abs(v.angle) for v in sway.values() if math.isfinite(v.angle)])
            w[3] = True


class DiscreteLawStep:
    """Mixin of :class:`Controller`: uses its lqg, asmc, limits, mode, dt, v_prev/v_int, state, reference,
    rope_now, _limit, _force_for, _feedforward_force."""

    def retune_rope(self, rope_length: float) -> bool:
        """lqr on a crane whose rope the hoist joint does not measure: redesign on an identified ``rope_length``
        (the estimator's, :mod:`crane_estimator.rope_id`), mid-motion with the nominal replayed
        (:meth:`crane_controller.lqg.LqgAxis.retune`); a change within the gain schedule's step
        (``LqgAxis.reschedule``, 2 %) is ignored. A shaper keeps the rope it started with (a shaper switched
        inside its window throws the load: operator mode's shaper takes the rope at the next press from rest,
        :meth:`crane_controller.manual.ManualReference.set_rope_scale`). In MANUAL mid-motion the redesign waits
        for the rest when the moving shaper's error on the identified rope (``ManualReference.followed_error``)
        is above ``MIDMOVE_RETUNE_SWING``: the lqr on the true rope follows that swing as its nominal instead of
        damping it (hoang_lab, the rope 20 % long, full-speed first releases: 0.13 → 0.34°), while on a
        microspeed move its own model error costs more (0.025 → 0.005°). In a planned move (TRACKING, STOPPING)
        the redesign waits for the reference's end, where the nominal is put at rest (:meth:`_rebase_nominal`):
        redesigned mid-move, the replayed nominal carries the plan's own error on the true rope and the feedback
        follows it (hoang_lab, 2 m ZVD, rope 20 % long: 0.095° without the rope, 0.221° redesigned mid-move,
        0.080° at the plan's end; crane_sweep/test/test_sweep_point.py). True when the design changed."""
        if not (math.isfinite(rope_length) and self.crane.rope.contains(rope_length)):
            return False
        self.rope_identified = float(rope_length)  # operator mode's shaper takes it between moves
        if self.cfg.law != "lqr":
            return False
        if self.state in (TRACKING, STOPPING) and self.reference is not None and not self._nominal_at_rest:
            self._retune_pending = float(rope_length)  # at the reference's end (_rebase_nominal)
            return False
        m = getattr(self, "_manual", None)
        if (self.state == MANUAL and m is not None and not all(m.rested.values())
                and (self._retune_pending is not None  # deferred once: until this motion's rest
                     or m.followed_error(self.frequency_at(rope_length)) > MIDMOVE_RETUNE_SWING)):
            self._retune_pending = float(rope_length)  # at the rest (ManualMode._manual_step)
            return False
        self._retune_pending = None
        changed = False
        for L in self.lqg.values():
            if abs(rope_length / L.d.rope_length - 1.0) > L.reschedule and L.retune(rope_length):
                changed = True
        return changed

    def _rebase_nominal(self, tau: float, refs: dict[str, AxisRef], meas: dict[str, AxisMeas]) -> None:
        """The LQG nominal follows the reference: a new move starts it at rest at the plan's start; once the
        reference is over (plan end, stop end, hold) it is put at rest at the reference's end, so the feedback
        removes whatever swing is left instead of tracking the model's."""
        if self.reference is not self._nominal_ref:
            self._nominal_ref, self._nominal_at_rest = self.reference, False
            if self.state == TRACKING:
                for a, L in self.lqg.items():
                    L.rebase(refs[a].position if a in refs else meas[a].position, 0.0)
        if not self._nominal_at_rest and tau >= self.reference.duration:
            for a, L in self.lqg.items():
                L.rebase(refs[a].position if a in refs else meas[a].position, 0.0)
            self._nominal_at_rest = True
            if self._retune_pending is not None:  # a rope identified during the planned move (retune_rope)
                rope, self._retune_pending = self._retune_pending, None
                self.retune_rope(rope)

    def _discrete_axis(self, a: str, ref: AxisRef, nxt: AxisRef, m: AxisMeas, s: Sway | None) -> tuple[float, bool]:
        """lqr / antisway_smc: feedforward of the plan over this period + δu from the deviation estimate."""
        L, lim = self.lqg[a], self.limits[a]
        if self.mode == VELOCITY:
            u_ff = 0.5 * (ref.velocity + nxt.velocity)  # the plan's mean speed over the held period
        else:
            u_ff = (nxt.velocity - ref.velocity) / self.dt  # the plan's mean acceleration over it
        z = L.correct(m.position, m.velocity, (s.angle, s.rate) if s is not None else None)
        if self.state == STOPPING and s is None:  # no estimate: the shaped stop open loop (it needs none)
            if self.mode == VELOCITY:
                v, sat = supervisor.limit_velocity(u_ff, self.v_prev[a], m.position, self.dt, lim)
                self.v_prev[a] = self.v_int[a] = v
                L.advance(u_ff, v - u_ff)
                return v, sat
            L.advance(u_ff, 0.0)
            return self._limit(a, self._feedforward_force(a, _interval_average(ref, nxt, self.dt)), m)
        du = self.asmc[a].command(L.d, z) if a in self.asmc else L.feedback()
        if self.mode == VELOCITY:
            v, sat = supervisor.limit_velocity(u_ff + du, self.v_prev[a], m.position, self.dt, lim)
            self.v_prev[a] = self.v_int[a] = v
            L.advance(u_ff, v - u_ff)
            return v, sat
        acc = u_ff + du
        acc_c = max(-lim.max_acceleration, min(lim.max_acceleration, acc))
        # the force is held over the period the drive applies it in (after the latency): the inverse dynamics use
        # the sway and speed predicted for the middle of that period (2nd-order Taylor of the linear pendulum)
        th, thd = L.total_sway()
        s_ = self.cfg.command_latency + 0.5 * self.dt
        thdd = -(self.crane.gravity * th + acc_c) / self.rope_now
        mid = Sway(th + thd * s_ + 0.5 * thdd * s_ * s_, thd + thdd * s_)
        m_mid = AxisMeas(m.position + m.velocity * s_, m.velocity + acc_c * 0.5 * self.dt)
        u, sat = self._limit(a, self._force_for(a, acc_c, m_mid, {SWAY_OF[a]: mid}, 0.0), m)
        L.advance(u_ff, acc_c - u_ff)
        return u, sat or acc_c != acc


def _interval_average(now: AxisRef, ahead: AxisRef, dt: float) -> AxisRef:
    """The reference over [t_k, t_k + dt] for a command held that long: the acceleration is the exact interval
    average (v(t_k + dt) − v(t_k))/dt (the plan's velocity is piecewise linear, so this holds on any plan
    sample grid, also one finer than the control period or with off-grid steps); position, velocity and sway
    are the trapezoidal means."""
    mid = lambda x, y: 0.5 * (x + y)  # noqa: E731
    return AxisRef(mid(now.position, ahead.position), mid(now.velocity, ahead.velocity),
                   (ahead.velocity - now.velocity) / dt, mid(now.sway, ahead.sway), mid(now.sway_rate, ahead.sway_rate))
