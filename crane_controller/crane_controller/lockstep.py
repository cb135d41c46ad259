"""Which lockstep state the controller answers, and with which sway estimate (ROS-free, no clock).

The protocol is described once, in docs/architecture.md "Time". The controller's part: the sim publishes the
state of t_k (joint_states) and the estimator answers it with the estimate stamped t_k; the controller answers
with the cmd stamped t_k once it has both — a law that feeds the sway back uses the estimate of t_k, one that
does not (feedforward) the estimate of the previous step, so the estimator works on step k while the plant
integrates it and the sim is never more than one step ahead of the estimator. With ``sync_sway`` off (a stack
without an estimator) a state is answered at once. Only the newest state is answered. If the sim moved on
without an answer (its cmd timeout: the estimator or this node stalled), the newest state is answered at once
with the newest estimate, and waiting resumes when an estimate of that state or a later one arrives.

A sim reset sends the new timeline's first state to the estimator and to this node at once, so the estimator's
answer to it (stamped back in time) can arrive before the state does. Estimates from one estimator come in
order, so a stamp that goes back starts a new timeline: the older estimates are dropped then, and the
:meth:`reset` that follows when the state arrives keeps the new timeline's estimates (before, it cleared them,
and the first state after the reset waited for an answer the estimator had already given: one sim cmd timeout).

The other order also happens: the new timeline's first state comes while estimates of the old one are still on
their way. :class:`LateEstimates` drops those (before, one of them raised the node's newest-estimate stamp, and
every new estimate that came ahead of its own state — the estimator is often faster than this node's state
reader — was then taken for a late one and dropped: one cmd timeout per such step until the estimates turned
valid).
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

EPS = 1e-6  #: s, stamps are integer nanoseconds
HISTORY = 64  #: estimates kept by stamp (the answer needs this step's or the previous one)


def _key(t: float) -> int:
    return int(round(t * 1e9))


@dataclass
class Answer:
    stamp: float  #: the state answered (the cmd's stamp)
    sway: Any  #: the estimate to use (None: none available)
    synced: bool  #: the estimate is the one the protocol asks for


@dataclass
class LockstepSync:
    sync_sway: bool = True  #: wait for the estimator's answer of each step
    lag: bool = False  #: use the previous step's estimate (laws that do not feed the sway back)
    pending: float | None = None  #: the newest state, not answered yet
    answered: float = -math.inf  #: the newest state answered
    unsynced: bool = False  #: the sim moved on without an answer: answer at once until estimates catch up
    late_answers: int = 0  #: answers given without the estimate the protocol asks for
    _estimates: OrderedDict = field(default_factory=OrderedDict)
    _newest: tuple[float, Any] | None = None
    _rewound: bool = False  #: the estimates went back in time since the last reset (a new timeline's)

    def reset(self) -> None:
        """The states went back in time (a sim reset): start afresh, keeping the new timeline's estimates if
        they came first."""
        self.pending, self.answered, self.unsynced = None, -math.inf, False
        if not self._rewound:
            self._estimates.clear()
            self._newest = None
        self._rewound = False

    def on_state(self, t: float) -> None:
        if t <= self.answered + EPS or (self.pending is not None and t <= self.pending + EPS):
            return  # an old or repeated state (a late joiner's transient-local history)
        if self.pending is not None:
            self.unsynced = True  # a newer state while one was unanswered: the sim timed out on us
        self.pending = t

    def on_estimate(self, stamp: float, sway: Any) -> None:
        if self._newest is not None and stamp < self._newest[0] - EPS:
            self._estimates.clear()  # the estimator went back in time: the old timeline's estimates are void
            self._newest = None
            self._rewound = True
        self._estimates[_key(stamp)] = sway
        while len(self._estimates) > HISTORY:
            self._estimates.popitem(last=False)
        if self._newest is None or stamp >= self._newest[0] - EPS:
            self._newest = (stamp, sway)
        if self.unsynced and stamp >= max(self.answered, self.pending or -math.inf) - EPS:
            self.unsynced = False

    def ready(self) -> Answer | None:
        """The answer due now, or None (waiting for the estimator)."""
        if self.pending is None:
            return None
        newest = self._newest[1] if self._newest is not None else None
        if not self.sync_sway:
            return Answer(self.pending, newest, True)
        need = self.answered if self.lag else self.pending
        if self.lag and not math.isfinite(need):
            return Answer(self.pending, None, True)  # the first step: there is no previous estimate
        key = _key(need)
        if key in self._estimates:
            return Answer(self.pending, self._estimates[key], True)
        if self.unsynced:
            return Answer(self.pending, newest, False)
        return None

    def done(self, answer: Answer) -> None:
        self.answered, self.pending = answer.stamp, None
        self._rewound = False  # a state of this timeline answered: the next reset starts from nothing
        if not answer.synced:
            self.late_answers += 1


@dataclass
class LateEstimates:
    """After a reset, which sway estimates are the old timeline's, still on their way (ROS-free).

    One estimator publishes in order, so the old timeline's late estimates all come before the new one's first.
    After :meth:`restart` (the states went back to ``t``) an estimate is taken for a late one while it is
    stamped more than ``lead_s`` ahead of the newest state; the first estimate that is not — or one stamped back
    in time, the new timeline's start — ends the filtering. An estimate of the new timeline that came before
    the restart (stamped back in time then) means nothing old is left to drop.
    """

    lead_s: float  #: how far an estimate may lead the newest state (lockstep: one step; realtime: queueing)
    dropped: int = 0  #: late estimates of an old timeline, dropped
    _filtering: bool = False
    _newest: float | None = None  #: the newest estimate stamp of the current timeline
    _early: float | None = None  #: the stamp of an estimate that went back in time before the states did

    def restart(self, t: float) -> None:
        """The states went back in time, to ``t``: filter unless the new timeline's estimate of ``t`` came first."""
        self._filtering = not (self._early is not None and abs(self._early - t) <= self.lead_s + EPS)
        self._early = None

    def accept(self, stamp: float, newest_state: float) -> bool:
        """Whether to use the estimate stamped ``stamp``; ``newest_state`` is the newest state's stamp."""
        back = self._newest is not None and stamp < self._newest - EPS
        if back:  # the estimator restarted: this is the new timeline's first estimate
            self._early = None if self._filtering else stamp
            self._filtering = False
        elif self._filtering:
            if stamp > newest_state + self.lead_s + EPS:
                self.dropped += 1
                return False
            self._filtering = False
        self._newest = stamp if back or self._newest is None else max(self._newest, stamp)
        return True
