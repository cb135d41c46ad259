"""StepSync (ROS-free, injected wall clock): when estimator_node processes a sample and answers a step."""
from __future__ import annotations

from crane_estimator.sync import StepSync

P = 0.005  # 200 Hz IMU
DT = 0.02  # control period
LAT = 0.005


def make(**kw) -> StepSync:
    args = dict(latency_s=LAT, hold_limit_s=0.5, step_wait_s=0.1, nominal_period_s=P)
    args.update(kw)
    return StepSync(**args)


def test_samples_wait_for_their_joint_readings_whatever_the_delivery_order():
    s = make()
    r = s.joints(0.0, now=0.0)
    assert r.steps == [0.0] and r.steps_without_samples == 0  # t = 0: no IMU output can exist yet
    assert not s.silent
    for k in range(1, 5):  # the samples of step 1 (0.005 .. 0.02) before its joint_states
        r = s.imu(k * P, f"s{k}", now=0.3)
        assert r.samples == ([f"s{k}"] if k * P - LAT <= 0.0 + 1e-9 else [])
    r = s.joints(DT, now=0.3)
    assert r.samples == ["s2", "s3", "s4"] and r.steps == [DT] and r.steps_without_samples == 0


def test_joints_first_then_samples_answer_the_step_at_its_last_sample():
    s = make()
    s.joints(0.0, now=0.0)
    s.poll(now=1.0)
    r = s.joints(DT, now=1.0)
    assert r.steps == []  # the step's samples are not in yet
    done = []
    for k in range(1, 4):
        r = s.imu(k * P, k, now=1.0)
        assert r.steps == []
        done += r.samples
    r = s.imu(4 * P, 4, now=1.0)
    assert done + r.samples == [1, 2, 3, 4] and r.steps == [DT]  # answered with its last sample


def test_a_step_without_samples_is_answered_after_step_wait_s_and_steps_stay_in_order():
    s = make()
    s.imu(P, 1, now=0.0)
    s.joints(0.0, now=0.0)
    r = s.joints(DT, now=0.0)  # samples 2..4 never come (a dropout)
    r2 = s.joints(2 * DT, now=0.05)
    assert r.steps == [] and r2.steps == []
    r = s.poll(now=0.11)
    # the first has waited long enough; the IMU is silent now, so the next one goes at once
    assert r.steps == [DT, 2 * DT] and r.steps_without_samples == 2 and s.silent
    assert s.joints(3 * DT, now=0.12).steps == [3 * DT]  # still silent: no wait
    s.imu(3 * DT + P, 5, now=0.13)  # a sample again: waiting resumes
    assert not s.silent and s.joints(5 * DT, now=0.13).steps == []


def test_held_sample_released_without_joints_only_by_sample_time():
    s = make(hold_limit_s=0.1)
    s.joints(0.0, now=0.0)
    s.imu(0.05, "a", now=0.0)
    assert s.poll(now=100.0).samples == []  # wall time alone never releases it
    r = s.imu(0.16, "b", now=100.0)
    assert r.samples == ["a"] and r.without_joints == 1


def test_period_is_learned_from_the_stamps():
    s = make(nominal_period_s=0.01)
    s.imu(0.001, 1, now=0.0)
    s.imu(0.002, 2, now=0.0)
    assert abs(s.period_s - 0.001) < 1e-12


def test_steps_between_imu_stamps_are_answered_with_the_last_periods_sample():
    """A drive bridge stamps IMU samples and joint readings apart (wall-clock reads): a sample within one period
    before the step completes it."""
    s = make(hold_for_joints=False, nominal_period_s=0.01)
    s.joints(0.0, now=0.0)
    s.imu(0.0031, 1, now=0.0)
    s.imu(0.0131, 2, now=0.0)
    assert s.joints(0.0240, now=0.0).steps == []  # 0.0131 is more than a period before 0.0240
    r = s.imu(0.0231, 3, now=0.0)
    assert r.steps == [0.0240] and r.steps_without_samples == 0


def test_without_hold_samples_go_at_once():
    s = make(hold_for_joints=False)
    assert s.imu(0.3, "x", now=0.0).samples == ["x"]


def test_reset():
    s = make()
    s.joints(5.0, now=0.0)
    s.reset()
    assert s.joint_stamp is None and not s.waiting()


def test_a_step_is_answered_before_samples_after_it():
    """Feedforward lets the sim run one step ahead: samples after t_k may be released together with step t_k's;
    the step's answer must come after its own samples and before the later ones (its estimate is of t_k)."""
    s = make()
    s.joints(0.0, now=0.0)
    for k in range(1, 7):  # samples up to 0.03 s (one step and a half)
        s.imu(k * P, k, now=0.0)
    r = s.joints(DT, now=0.0)  # covers measurement times up to 0.02, i.e. samples stamped up to 0.025
    assert r.events == [("sample", 2), ("sample", 3), ("sample", 4), ("step", DT), ("sample", 5)]


def test_realtime_answers_each_step_at_once_with_the_samples_in_so_far():
    s = make(wait=False)
    s.imu(P, 1, now=0.0)
    r = s.joints(0.037, now=0.0)  # the IMU lags the joint read (a PLC's FIFO): no wait in realtime
    assert r.events == [("sample", 1), ("step", 0.037)] and r.steps_without_samples == 0


def _run_timeline(s: StepSync, t_end: float, now: float) -> list:
    """Lockstep order: each step's samples, then its joint_states; returns every released sample."""
    out = []
    steps = round(t_end / DT)
    for k in range(steps + 1):
        t = k * DT
        for j in range(1, 5):
            if k:
                out += s.imu(t - DT + j * P, ("imu", t - DT + j * P), now=now).samples
        out += s.joints(t, now=now).samples
    return out


def test_after_a_reset_the_old_timelines_late_samples_are_dropped_and_the_new_ones_flow():
    """A sim reset at t = 1.6 s: the last old IMU samples (other topic) arrive after the new timeline's first
    joint_states. Held, they blocked every new sample until the new joints passed 1.6 s (the estimator stayed
    'converging' for 1.6 s; CI saw it); dropped, the new samples are processed in their own step."""
    s = make()
    _run_timeline(s, 1.58, now=0.0)
    s.reset()  # the node saw joint_states t = 0 after t = 1.58
    r = s.joints(0.0, now=1.0)
    late = [s.imu(1.58 + j * P, ("old", j), now=1.0) for j in range(1, 5)]
    assert sum(x.stale_timeline for x in late) == 4 and not any(x.samples for x in late)
    new = []
    for j in range(1, 5):
        new += s.imu(j * P, ("imu", j * P), now=1.0).samples
    r = s.joints(DT, now=1.0)
    new += r.samples
    assert new == [("imu", j * P) for j in range(1, 5)] and r.steps == [DT]
    assert r.steps_without_samples == 0
    # the new timeline runs on past the old one's end, every sample released in its step, none dropped
    more = []
    for k in range(2, 100):
        t = k * DT
        rs = [s.imu(t - DT + j * P, ("imu", t - DT + j * P), now=1.0) for j in range(1, 5)]
        assert not any(x.stale_timeline for x in rs)
        more += [p for x in rs for p in x.samples] + s.joints(t, now=1.0).samples
    assert len(more) == 98 * 4


def test_a_reset_keeps_new_samples_that_lead_the_joints_by_a_step():
    """The new timeline's samples of step k come before its joint_states (they lead by up to one step): kept."""
    s = make()
    _run_timeline(s, 0.3, now=0.0)
    s.reset()
    s.joints(0.0, now=1.0)
    rs = [s.imu(j * P, j, now=1.0) for j in range(1, 5)]
    assert not any(x.stale_timeline for x in rs)
    assert [p for x in rs for p in x.samples] + s.joints(DT, now=1.0).samples == [1, 2, 3, 4]
