"""LockstepGate (ROS-free): when controller_node answers a held lockstep state."""
import pytest

from crane_controller.lockstep import LockstepGate

RATE = 200.0  # Hz IMU: estimates on a 5 ms grid


def gate(**kw) -> LockstepGate:
    return LockstepGate(imu_rate=RATE, sway_wait_s=0.5, **kw)


def test_each_stamp_is_answered_once_and_older_stamps_never():
    g = gate()
    assert g.on_state(0.02, wall=0.0)
    assert g.ready(sway_t=0.02, wait_for_sway=True, wall=0.0) == 0.02
    assert not g.on_state(0.02, wall=0.1)  # the same stamp again (a repeated delivery)
    assert not g.on_state(0.0, wall=0.1)  # the transient-local history of a late joiner
    assert g.ready(sway_t=0.02, wait_for_sway=True, wall=0.1) is None


def test_answer_waits_for_the_estimate_of_the_steps_imu_grid_point():
    g = gate()
    g.on_state(0.04, wall=0.0)
    # the step's newest IMU sample is stamped 0.040: the estimate of 0.035 is not enough
    assert g.ready(sway_t=0.035, wait_for_sway=True, wall=0.1) is None
    assert g.ready(sway_t=0.040, wait_for_sway=True, wall=0.1) == 0.04
    assert g.late_answers == 0
    # off-grid state stamp (t = 0.0425): the grid point before it (0.040) is what is needed
    g.on_state(0.0425, wall=0.2)
    assert g.ready(sway_t=0.040, wait_for_sway=True, wall=0.2) == 0.0425


def test_without_a_sway_source_the_answer_is_immediate():
    g = gate()
    g.on_state(0.02, wall=0.0)
    assert g.ready(sway_t=float("-inf"), wait_for_sway=False, wall=0.0) == 0.02
    assert g.late_answers == 0


def test_a_dead_estimator_costs_one_wait_then_answers_flow_until_a_new_estimate():
    g = gate()
    g.on_sway(0.0)
    g.on_state(0.02, wall=0.0)
    assert g.ready(0.0, True, wall=0.49) is None
    assert g.ready(0.0, True, wall=0.5) == 0.02  # the wait ran out: answered late, gate stalled
    assert g.stalled and g.late_answers == 1
    for k in range(2, 6):  # later steps: no waiting while stalled, each counted late
        g.on_state(0.02 * k, wall=0.5)
        assert g.ready(0.0, True, wall=0.5) == pytest.approx(0.02 * k)
    assert g.late_answers == 5
    g.on_sway(0.0)  # the same estimate again: still stalled
    assert g.stalled
    g.on_sway(0.04)  # a new estimate (even an old step's): the stall ends, and the next step waits again
    assert not g.stalled
    g.on_state(0.12, wall=0.6)
    assert g.ready(0.04, True, wall=0.7) is None
    assert g.ready(0.12, True, wall=0.7) == 0.12


def test_an_unmatched_sway_subscription_waits_longer_before_stalling():
    g = gate(match_wait_s=5.0)
    g.on_sway(0.0)
    g.on_state(0.02, wall=0.0)
    assert g.ready(0.0, True, wall=4.9, matched=False) is None  # the estimator exists but is not matched yet
    assert g.ready(0.0, True, wall=5.0, matched=False) == 0.02
    assert g.stalled and g.late_answers == 1


def test_a_sim_that_times_out_and_moves_on_does_not_restart_the_wait():
    g = gate()
    g.on_sway(0.0)
    g.on_state(0.02, wall=0.0)
    g.on_state(0.03, wall=0.3)  # the sim's cmd_timeout_s ran out: it stepped holding the last command
    assert g.ready(0.0, True, wall=0.45) is None
    assert g.ready(0.0, True, wall=0.5) == 0.03  # 0.5 s after the first unanswered state, not after the newest
    assert g.stalled


def test_with_lag_the_answer_waits_for_the_previous_steps_estimate_only():
    g = gate()
    g.on_state(0.0, wall=0.0)
    assert g.ready(float("-inf"), True, wall=0.0, lag=True) == 0.0  # no previous step
    g.on_state(0.02, wall=0.0)
    assert g.sway_stamp_for(0.02, lag=True) == pytest.approx(0.0, abs=2e-6)  # the estimate of step 0 ...
    assert g.ready(float("-inf"), True, wall=0.1, lag=True) == 0.02  # ... which does not exist: t = 0 has none
    g.on_state(0.04, wall=0.2)
    assert g.ready(0.015, True, wall=0.2, lag=True) is None  # step 1's estimate (0.020) has not arrived
    assert g.ready(0.020, True, wall=0.2, lag=True) == 0.04  # step 2's own (0.040) is not needed
    assert g.late_answers == 0


def test_before_the_sway_subscription_matches_even_t0_waits():
    g = gate(match_wait_s=5.0)
    g.on_state(0.0, wall=0.0)
    assert g.ready(float("-inf"), True, wall=1.0, matched=False) is None  # the sim keeps waiting for its first cmd
    assert g.ready(float("-inf"), True, wall=1.1, matched=True) == 0.0  # matched: t = 0 needs no estimate
    g2 = gate(match_wait_s=5.0)
    g2.on_state(0.0, wall=0.0)
    assert g2.ready(float("-inf"), False, wall=0.0, matched=False) == 0.0  # no estimator to wait for


def test_the_first_estimate_gets_the_long_wait():
    g = gate(match_wait_s=5.0)
    g.on_state(0.0, wall=0.0)
    assert g.ready(float("-inf"), True, wall=0.0) == 0.0  # matched; t = 0 needs no estimate
    g.on_state(0.02, wall=0.0)
    assert g.ready(float("-inf"), True, wall=4.9) is None  # a starting estimator: its first sample is slow
    assert g.ready(0.02, True, wall=4.9) == 0.02
    g.on_state(0.04, wall=5.0)
    assert g.ready(0.02, True, wall=5.5) == 0.04  # from then on the short wait (0.5 s)
    assert g.stalled


def test_only_the_state_at_t0_is_answered_without_an_estimate():
    g = gate()
    g.on_state(0.0, wall=0.0)  # the sim publishes no IMU sample at or before t = 0: nothing to wait for
    assert g.ready(float("-inf"), True, wall=0.0) == 0.0
    g.on_state(0.02, wall=0.0)  # from the first step on, the estimator paces the plant, its first estimate too
    assert g.ready(float("-inf"), True, wall=0.1) is None
    assert g.ready(0.02, True, wall=0.1) == 0.02
    assert g.late_answers == 0 and not g.stalled


def test_the_last_answer_is_repeated_with_backoff_while_no_newer_state_comes():
    g = gate(resend_period_s=0.25)
    assert not g.resend_due(10.0)  # nothing answered yet: nothing to repeat
    g.on_state(0.0, wall=0.0)
    g.ready(0.0, False, wall=0.0)
    assert not g.resend_due(0.2)
    times = [w / 100 for w in range(0, 1000) if g.resend_due(w / 100)]
    # 0.25, then +0.5, +1.0, +2.0, +2.0 ... (period doubles up to 8 x 0.25 s)
    assert times[:5] == pytest.approx([0.25, 0.75, 1.75, 3.75, 5.75])
    assert g.resends == len(times)
    g.on_state(0.02, wall=9.9)  # a newer state is pending: no repeat of the old answer
    assert not g.resend_due(10.0)
    g.ready(0.0, False, wall=10.0)
    assert not g.resend_due(10.1) and g.resend_due(10.25)  # a new answer restarts the schedule
