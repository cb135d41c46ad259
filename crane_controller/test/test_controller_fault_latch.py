"""A FAULT is latched until acknowledged: nothing that runs during the watchdog's controlled stop (which ends in
FAULT) or in FAULT clears it - not a later stop (the stop service, a goal's cancel or timeout), not a new goal
(``Controller.start``), not a goal sent with ``preempt`` while a goal of ours runs into that stop."""
from types import SimpleNamespace

import pytest

from crane_controller.controller import FAULT, IDLE, STOPPING, Controller, ControllerConfig
from crane_controller.reference import hold
from crane_controller.types import AxisMeas, StopCause, Sway
from crane_description import load

NO_SWAY = {"x": Sway(), "y": Sway()}


def _moving_core():
    """hoang_lab, feedforward at 20 ms, tracking a hold 1 m away for a few steps, then the watchdog's stop."""
    crane = load("hoang_lab")
    core = Controller(crane, ControllerConfig(law="feedforward", control_period=0.02))
    x0 = crane.axis("trolley").limits.start_position
    meas = {a: AxisMeas(x0 if a == "trolley" else crane.axis(a).limits.start_position, 0.0) for a in core.axes}
    core.update(0.0, meas, NO_SWAY)
    core.start(hold({"trolley": x0 + 1.0}), 0.0)
    for k in range(1, 4):
        core.update(0.02 * k, meas, NO_SWAY)
    assert core.stop(0.08, meas, "watchdog: joint_states older than 1.0 s", fault=True,
                     cause=StopCause.JOINT_STATES_LOST)
    return core, meas


def _run_out(core, meas, t0: float, seconds: float = 10.0) -> float:
    t = t0
    while t < t0 + seconds and core.state == STOPPING:
        t += 0.02
        core.update(t, meas, NO_SWAY)
    return t


def test_a_stop_during_the_watchdogs_stop_keeps_its_fault_and_cause():
    core, meas = _moving_core()
    assert core.fault_pending
    assert core.stop(0.1, meas, "stopped by the stop service", cause=StopCause.STOP_REQUESTED) is False
    assert core.state == STOPPING and core.cause == StopCause.JOINT_STATES_LOST
    assert "joint_states older" in core.message
    _run_out(core, meas, 0.1)
    assert core.state == FAULT and "joint_states older" in core.message


def test_a_stop_in_fault_changes_nothing():
    core, meas = _moving_core()
    t = _run_out(core, meas, 0.08)
    assert core.state == FAULT
    assert core.stop(t, meas, "stopped by the stop service") is False
    core.update(t + 0.02, meas, NO_SWAY)
    assert core.state == FAULT


@pytest.mark.parametrize("when", ["stopping into FAULT", "in FAULT"])
def test_no_move_starts_past_the_fault(when):
    core, meas = _moving_core()
    if when == "in FAULT":
        _run_out(core, meas, 0.08)
        assert core.state == FAULT
    with pytest.raises(RuntimeError, match="acknowledge it first"):
        core.start(hold({"trolley": 0.5}))
    assert core.state in (STOPPING, FAULT)


def test_an_ordinary_stop_is_no_fault_and_a_goal_may_follow():
    crane = load("hoang_lab")
    core = Controller(crane, ControllerConfig(law="feedforward", control_period=0.02))
    meas = {a: AxisMeas(crane.axis(a).limits.start_position, 0.0) for a in core.axes}
    core.update(0.0, meas, NO_SWAY)
    core.start(hold({"trolley": 1.0}), 0.0)
    core.update(0.02, meas, NO_SWAY)
    assert core.stop(0.04, meas, "goal canceled", cause=StopCause.CANCELED)
    assert not core.fault_pending
    _run_out(core, meas, 0.04)
    assert core.state == IDLE
    core.start(hold({"trolley": 1.0}))  # no fault: a new goal starts
    assert core.state != FAULT


def test_preempt_does_not_take_over_the_watchdogs_stop_of_a_running_goal():
    pytest.importorskip("rclpy")
    from crane_controller.goals import GoalRunner

    core, meas = _moving_core()
    runner = GoalRunner(SimpleNamespace(core=core, meas=meas, sway_ready=lambda: True))
    runner.handle = object()  # the goal that was running when the watchdog fired
    why = runner.refusal(SimpleNamespace(preempt=True))
    assert why.startswith("a controlled stop is running") and "joint_states older" in why, why
