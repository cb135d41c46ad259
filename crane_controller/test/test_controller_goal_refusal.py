"""GoalRunner.refusal names what keeps a goal from running: a controlled stop with no goal behind it (the
watchdog's, after stale joint_states) is named as that stop with its cause, not as "a move is active" (a
clean-clone CI run refused a goal so, 52 ms after the watchdog's stop began, and read as a move left running), and
``preempt`` does not replace such a stop."""
from types import SimpleNamespace

import pytest

pytest.importorskip("rclpy")

from crane_controller.controller import STOPPING, Controller, ControllerConfig  # noqa: E402
from crane_controller.goals import GoalRunner  # noqa: E402
from crane_controller.reference import hold  # noqa: E402
from crane_controller.types import AxisMeas, Sway  # noqa: E402
from crane_description import load  # noqa: E402


def _runner():
    crane = load("hoang_lab")
    core = Controller(crane, ControllerConfig(law="feedforward", control_period=0.02))
    meas = {a: AxisMeas(crane.axis(a).limits.start_position, 0.0) for a in core.axes}
    core.update(0.0, meas, {"x": Sway(), "y": Sway()})
    node = SimpleNamespace(core=core, meas=meas, sway_ready=lambda: True)
    return GoalRunner(node), core, meas


def test_a_stop_without_a_goal_is_named_with_its_cause():
    runner, core, meas = _runner()
    core.start(hold({"trolley": 1.0}), 0.0)
    core.update(0.02, meas, {"x": Sway(), "y": Sway()})
    core.stop(0.04, meas, "watchdog: joint_states older than 1.0 s", fault=True)
    assert core.state == STOPPING
    why = runner.refusal(SimpleNamespace(preempt=False))
    assert why.startswith("a controlled stop is running (STOPPING: ") and "joint_states older than 1.0 s" in why, why
    assert "move is active" not in why


def test_preempt_does_not_replace_a_stop():
    """preempt replaces a running goal; a watchdog stop (which ends in FAULT) or the stop service's stop is no goal:
    a goal taken during it would start a move past the fault's acknowledgement."""
    runner, core, meas = _runner()
    core.start(hold({"trolley": 1.0}), 0.0)
    core.update(0.02, meas, {"x": Sway(), "y": Sway()})
    core.stop(0.04, meas, "watchdog: joint_states older than 1.0 s", fault=True)
    why = runner.refusal(SimpleNamespace(preempt=True))
    assert why.startswith("a controlled stop is running") and "not a stop" in why, why


def test_a_running_goal_is_still_a_move_is_active():
    runner, core, meas = _runner()
    core.start(hold({"trolley": 1.0}), 0.0)
    runner.handle = object()  # a goal of ours runs
    assert runner.refusal(SimpleNamespace(preempt=False)).startswith("a move is active")
    assert runner.refusal(SimpleNamespace(preempt=True)) == ""
