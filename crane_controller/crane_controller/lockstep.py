"""When the controller answers a state in lockstep (ROS-free; wall times are ``time.monotonic()`` seconds).

The lockstep protocol (docs/methods.md, "Lockstep protocol of controller_node"): sim_node publishes the IMU
samples of step k, then joint_states(t_k), and holds until a cmd stamped t_k arrives. :class:`LockstepGate`
decides, for the controller node, *when* that answer is sent:

- each stamp is answered once; older stamps (the transient-local history a late joiner receives) never;
- while an estimator publishes ``sway`` (or the law needs it), the answer waits for the estimate of the step —
  the one stamped with the newest IMU grid point ≤ t_k, floor(t_k·rate)/rate — so the estimator never falls
  more than a step behind the plant and a run is the same however the CPU is loaded. A law that does not feed
  the sway back (feedforward: the sway only goes to the status and the move's result) waits for the previous
  step's estimate instead (``lag``), so the estimator works on step k while the plant integrates it — and
  answers with exactly that estimate, whatever has arrived since, so the result stays load-independent. The wait is bounded by
  ``sway_wait_s`` of wall clock; after a wait runs out the gate is *stalled* and answers without waiting
  until a new estimate arrives (a dead estimator costs one wait, not one per step, and the law's sway
  watchdog, in sim time, takes over). While the sway subscription is not yet matched to the estimator DDS
  reports, or before its first estimate, the wait is up to ``match_wait_s`` instead (a stall there would let
  the plant run ahead of a starting estimator) — for the state at t = 0 too, so the sim waits for its first
  answer quietly instead of timing out on the next steps. Once matched, t = 0 is not waited for: the sim
  publishes no IMU sample at or before it;
- an answer is repeated every ``resend_period_s`` while no newer state comes: the cmd is volatile, so an answer
  published while the sim's subscription was not yet matched (another subscriber, e.g. the recorder, already
  was) is lost, and the sim holds for ever. Repeats carry the same stamp, which the sim treats as idempotent;
  the period doubles after each repeat up to 8 × ``resend_period_s`` (a stopped sim is not flooded).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class LockstepGate:
    imu_rate: float  #: IMU sample rate (Hz): the grid the estimates are stamped on
    sway_wait_s: float  #: longest wall-clock wait for the step's estimate
    resend_period_s: float = 0.25  #: repeat the last answer this often while the sim has not moved on
    match_wait_s: float = 5.0  #: longest wait while the sway subscription is not matched yet
    pending: float | None = None  #: the state stamp waiting for an answer
    answered: float = -math.inf  #: the newest stamp answered
    stalled: bool = False  #: a sway wait ran out; answers do not wait until a new estimate arrives
    late_answers: int = 0  #: answers sent without the step's estimate (wait ran out)
    resends: int = 0  #: repeated answers
    _pending_wall: float = 0.0
    _answer_wall: float = field(default=-math.inf)
    _last_resend_wall: float = field(default=-math.inf)
    _repeats: int = 0  #: repeats of the current answer
    _sway_seen: float = field(default=-math.inf)  #: newest estimate stamp seen by on_sway

    def needed_sway_stamp(self, t: float) -> float:
        """The stamp the step-``t`` estimate carries at least: the IMU grid point at or before ``t``."""
        return math.floor(t * self.imu_rate + 1e-6) / self.imu_rate - 1e-6

    def on_state(self, t: float, wall: float) -> bool:
        """A state stamped ``t`` arrived; False for a stamp already answered (not to be answered again)."""
        if t <= self.answered or (self.pending is not None and t <= self.pending):
            return False
        if self.pending is None:  # a state superseding an unanswered one (the sim timed out) keeps the wait's start
            self._pending_wall = wall
        self.pending = t
        return True

    def on_sway(self, sway_t: float) -> None:
        """An estimate arrived (``sway_t``: newest estimate stamp): a new one ends a stall."""
        if sway_t > self._sway_seen:
            self._sway_seen, self.stalled = sway_t, False

    def sway_stamp_for(self, t: float, lag: bool) -> float:
        """The estimate stamp step ``t`` is answered with: the step's own, or with ``lag`` the previous answered
        step's (a law that does not feed the sway back: the estimator then runs in parallel with the plant, at
        most one step behind)."""
        if lag:
            return self.needed_sway_stamp(self.answered) if math.isfinite(self.answered) else -math.inf
        return self.needed_sway_stamp(t)

    def ready(self, sway_t: float, wait_for_sway: bool, wall: float, matched: bool = True,
              lag: bool = False) -> float | None:
        """The stamp to answer now, or None (nothing pending, or its estimate is still awaited). ``matched``:
        the sway subscription is matched to a publisher; ``lag``: see :meth:`sway_stamp_for`."""
        t = self.pending
        if t is None:
            return None
        needed = self.sway_stamp_for(t, lag)
        # not matched yet: even t = 0 waits, so the plant does not start (and time out) before the estimates flow
        current = (needed < 0.0 or sway_t >= needed) and (matched or not wait_for_sway)
        if wait_for_sway and not current:
            if not self.stalled:
                # before the subscription matches, or before the first estimate (a starting estimator's first
                # sample can take a while): the long wait, so the plant does not run ahead unpaced
                short = matched and math.isfinite(sway_t)
                limit = self.sway_wait_s if short else max(self.sway_wait_s, self.match_wait_s)
                if wall - self._pending_wall < limit:
                    return None
                self.stalled = True
            self.late_answers += 1
        self.pending = None
        self.answered = max(self.answered, t)
        self._answer_wall, self._repeats = wall, 0
        return t

    def resend_due(self, wall: float) -> bool:
        """True when the last answer should be repeated (nothing newer pending, ``resend_period_s`` passed)."""
        if self.pending is not None or not math.isfinite(self.answered):
            return False
        period = self.resend_period_s * 2 ** min(self._repeats, 3)
        if wall - max(self._answer_wall, self._last_resend_wall) < period:
            return False
        self._last_resend_wall, self._repeats = wall, self._repeats + 1
        self.resends += 1
        return True
