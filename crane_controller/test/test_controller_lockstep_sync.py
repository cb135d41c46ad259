"""LockstepSync (ROS-free): which lockstep state controller_node answers, and with which estimate
(docs/architecture.md "Time")."""
from __future__ import annotations

from crane_controller.lockstep import LockstepSync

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
