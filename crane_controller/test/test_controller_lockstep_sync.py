"""LockstepSync (ROS-free): which lockstep state controller_node answers, and with which estimate
(docs/architecture.md "Time")."""
from __future__ import annotations

import math

import pytest

from crane_controller.lockstep import LateEstimates, LockstepSync

DT = 0.02


def test_feedback_waits_for_the_estimate_of_its_own_step_and_uses_exactly_it():
    s = LockstepSync(sync_sway=True, lag=False)
    s.on_state(0.0)
    assert s.ready() is None  # nothing from the estimator yet
    s.on_estimate(0.0, "e0")
    a = s.ready()
    assert (a.stamp, a.sway, a.synced) == (0.0, "e0", True)
    s.done(a)
    s.on_state(DT)
    s.on_estimate(DT - 0.005, "sample")  # an older stamp is not the step's estimate
    assert s.ready() is None
    s.on_estimate(DT, "e1")
    s.on_estimate(DT + 0.001, "later")  # arrives before we look: the answer still uses the step's own
    a = s.ready()
    assert (a.stamp, a.sway) == (DT, "e1")


def test_estimate_before_state_is_kept():
    s = LockstepSync()
    s.on_estimate(0.0, "e0")
    s.on_state(0.0)
    assert s.ready().sway == "e0"


def test_feedforward_uses_the_previous_steps_estimate_so_the_estimator_runs_in_parallel():
    s = LockstepSync(sync_sway=True, lag=True)
    s.on_state(0.0)
    a = s.ready()  # the first step has no previous estimate: answered at once
    assert (a.stamp, a.sway, a.synced) == (0.0, None, True)
    s.done(a)
    s.on_state(DT)
    assert s.ready() is None  # the estimate of t = 0 is not in yet: the sim stays one step ahead at most
    s.on_estimate(DT, "e1")  # even a newer one does not replace the one asked for
    assert s.ready() is None
    s.on_estimate(0.0, "e0")
    a = s.ready()
    assert (a.stamp, a.sway) == (DT, "e0")


def test_without_sync_every_state_is_answered_at_once_with_the_newest_estimate():
    s = LockstepSync(sync_sway=False)
    s.on_state(0.0)
    assert s.ready().sway is None
    s.on_estimate(0.0, "e0")
    assert s.ready().sway == "e0"


def test_only_the_newest_state_is_answered_and_old_history_never():
    s = LockstepSync(sync_sway=False)
    s.on_state(0.04)
    a = s.ready()
    s.done(a)
    s.on_state(0.02)  # a transient-local history delivered late
    s.on_state(0.04)  # a repeat
    assert s.ready() is None


def test_a_sim_that_moved_on_is_answered_at_once_until_estimates_catch_up():
    """The sim's cmd timeout stepped without our answer (a dead estimator): the newest state is answered at once
    with the newest estimate (counted late), and waiting resumes when the estimator answers again."""
    s = LockstepSync()
    s.on_estimate(0.0, "e0")
    s.on_state(0.0)
    s.done(s.ready())
    s.on_state(DT)
    assert s.ready() is None  # waiting for e(DT), which never comes
    s.on_state(2 * DT)  # the sim timed out and stepped
    a = s.ready()
    assert (a.stamp, a.sway, a.synced) == (2 * DT, "e0", False)
    s.done(a)
    assert s.late_answers == 1
    s.on_state(3 * DT)
    a = s.ready()
    assert a is not None and not a.synced  # still unsynced: no new estimate
    s.done(a)
    s.on_estimate(3 * DT, "e3")  # the estimator is back
    s.on_state(4 * DT)
    assert s.ready() is None  # waits again for its own step
    s.on_estimate(4 * DT, "e4")
    assert s.ready().sway == "e4"


def test_reset_forgets_the_old_timeline():
    s = LockstepSync()
    s.on_estimate(5.0, "old")
    s.on_state(5.0)
    s.done(s.ready())
    s.reset()
    s.on_state(0.0)
    assert s.ready() is None
    s.on_estimate(0.0, "new")
    assert s.ready().sway == "new"


def test_a_reset_keeps_the_new_timelines_estimate_that_came_before_its_state():
    """The estimator answers the reset's first state before that state reaches the controller (one sim cmd
    timeout in a clean-clone CI run before this was kept)."""
    s = LockstepSync()
    for k in range(1, 76):
        s.on_state(k * DT)
        s.on_estimate(k * DT, f"old{k}")
        s.done(s.ready())
    s.on_estimate(0.0, "new0")  # the estimator restarted first
    s.reset()  # then the controller sees the state of t = 0
    s.on_state(0.0)
    assert s.ready().sway == "new0"
    s.done(s.ready())
    s.on_state(DT)  # the old timeline's estimate of 0.02 is gone: the new one is waited for
    assert s.ready() is None
    s.on_estimate(DT, "new1")
    assert s.ready().sway == "new1"
    s.reset()  # a second reset without a rewound estimate forgets everything again
    s.on_state(0.0)
    assert s.ready() is None


def _loop_after_reset(late_old: list[float], estimate_first: bool, steps: int = 60):
    """The controller node's handling of one reset (LateEstimates in front of LockstepSync): ``late_old`` are
    estimates of the old timeline that arrive after the new timeline's first state; then each new step's
    estimate arrives before (``estimate_first``) or after its state. Returns the answers' estimates."""
    late, sync = LateEstimates(lead_s=2 * DT), LockstepSync()
    newest_state = -math.inf

    def estimate(t: float, sway: str) -> None:
        if late.accept(t, newest_state):
            sync.on_estimate(t, sway)

    for k in range(1, 151):  # the old timeline, to t = 3.0 s
        newest_state = k * DT
        sync.on_state(k * DT)
        estimate(k * DT, f"old{k}")
        sync.done(sync.ready())
    newest_state = 151 * DT
    sync.on_state(newest_state)  # the sim's last state before the reset, not answered yet
    sync.reset()  # the state of t = 0 arrives first
    late.restart(0.0)
    newest_state = 0.0
    sync.on_state(0.0)
    for t in late_old:
        estimate(t, "late")
    answers = []
    for k in range(steps):
        if estimate_first and k > 0:
            estimate(k * DT, f"new{k}")
        if k > 0:
            newest_state = k * DT
            sync.on_state(k * DT)
        if not estimate_first or k == 0:
            estimate(k * DT, f"new{k}")
        a = sync.ready()
        answers.append(None if a is None else a.sway)
        if a is not None:
            sync.done(a)
    return answers, late


@pytest.mark.parametrize("estimate_first", [False, True])
def test_late_estimates_of_the_old_timeline_are_dropped_and_every_new_step_is_answered(estimate_first):
    """A clean-clone CI run: after a reset, an old estimate (t = 3.02 s) came after the new t = 0 state; the node
    then took every new estimate that arrived ahead of its own state for a late one (one sim cmd timeout each)."""
    answers, late = _loop_after_reset([151 * DT], estimate_first)
    assert answers == [f"new{k}" for k in range(len(answers))]  # each step with its own estimate, at once
    assert late.dropped == 1


def test_late_estimates_keeps_a_new_estimate_that_came_before_the_restart():
    late = LateEstimates(lead_s=2 * DT)
    for k in range(1, 100):
        assert late.accept(k * DT, k * DT)
    assert late.accept(0.0, 99 * DT)  # the estimator restarted first: stamped back in time, the new timeline
    late.restart(0.0)  # then the controller's state of t = 0
    assert late.accept(DT, 0.0)  # one step ahead of the state: allowed in lockstep
    assert late.accept(3 * DT, DT)  # and nothing is filtered any more (no old estimate can follow a new one)
    assert late.dropped == 0


def test_late_estimates_without_a_reset_filters_nothing():
    late = LateEstimates(lead_s=2 * DT)
    assert all(late.accept(k * DT, 0.0) for k in range(50))  # far ahead of the state, but no reset: kept


def test_a_rewind_in_the_middle_of_a_timeline_does_not_keep_old_estimates_through_the_next_reset():
    s = LockstepSync()
    for k in range(1, 10):
        s.on_state(k * DT)
        s.on_estimate(k * DT, f"a{k}")
        s.done(s.ready())
    s.on_estimate(0.0, "b0")  # an estimator restart the states did not follow (a second estimator, a replay)
    s.on_estimate(10 * DT, "a10")
    s.on_state(10 * DT)
    s.done(s.ready())  # a state of this timeline answered: the rewind is over
    s.reset()  # a real reset now: nothing of before is kept
    s.on_state(0.0)
    assert s.ready() is None  # "b0", an estimate from before the reset, is not taken for the new t = 0
