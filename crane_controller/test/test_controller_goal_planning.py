"""GoalRunner while a goal is being planned (accepted, waiting for plan_move): the goal is active from its
acceptance, not from its plan's arrival. Before, a second goal sent while the planner answered was taken as if
nothing ran (both planned; the later plan overwrote the first goal's handle and that goal never ended), and the
stop service pressed during planning was forgotten: the crane started the move once the plan came.

The coroutine ``execute`` is stepped by hand; the planner is a future the test completes."""
from types import SimpleNamespace

import pytest

pytest.importorskip("rclpy")

from rclpy.task import Future  # noqa: E402

from crane_controller.controller import IDLE, TRACKING, Controller, ControllerConfig  # noqa: E402
from crane_controller.goals import GoalRunner  # noqa: E402
from crane_controller.reference import hold  # noqa: E402
from crane_controller.types import AxisMeas, Sway  # noqa: E402
from crane_description import load  # noqa: E402


class _Handle:
    """The parts of rclpy's ServerGoalHandle that GoalRunner uses."""

    def __init__(self, n: int, preempt: bool = False):
        self.request = SimpleNamespace(preempt=preempt, trajectory=SimpleNamespace(points=[]),
                                       position_tolerance=0.0, timeout_s=0.0)
        self.goal_id = SimpleNamespace(uuid=bytes([n]) * 16)
        self.is_cancel_requested = False
        self.ended = ""

    def abort(self):
        self.ended = "aborted"

    def canceled(self):
        self.ended = "canceled"

    def succeed(self):
        self.ended = "succeeded"


class _Logger:
    def info(self, _msg):
        pass

    warning = info


def _runner():
    crane = load("hoang_lab")
    core = Controller(crane, ControllerConfig(law="feedforward", control_period=0.02))
    x0 = crane.axis("trolley").limits.start_position
    meas = {a: AxisMeas(x0, 0.0) for a in core.axes}
    core.update(0.0, meas, {"x": Sway(), "y": Sway()})
    node = SimpleNamespace(core=core, meas=meas, meas_t=0.0, sway_ready=lambda: True, crane=crane,
                           p={"position_tolerance": 0.005, "soft_limit_margin": 0.05}, get_logger=_Logger)
    runner = GoalRunner(node)
    plans: list[Future] = []

    async def plan(_goal):  # plan_move: answers when the test sets the future
        fut = Future()
        plans.append(fut)
        return await fut

    runner._plan = plan
    return runner, core, plans, x0


def _step(coro):
    """Run ``coro`` until it waits; its result if it ended, else None."""
    try:
        coro.send(None)
    except StopIteration as stop:
        return stop.value
    return None


def test_a_goal_while_another_is_planned_is_refused():
    runner, core, plans, x0 = _runner()
    first = runner.execute(a := _Handle(1))
    assert _step(first) is None and len(plans) == 1  # planning
    res = _step(runner.execute(b := _Handle(2)))
    assert b.ended == "aborted" and res.message.startswith("rejected: a move is active"), res.message
    plans[0].set_result(hold({"trolley": x0 + 1.0}))
    assert _step(first) is None  # planned: the move runs
    assert runner.handle is a and not a.ended and core.state == TRACKING


def test_preempt_while_planned_ends_the_planned_goal_without_moving():
    runner, core, plans, x0 = _runner()
    first = runner.execute(a := _Handle(1))
    _step(first)
    second = runner.execute(b := _Handle(2, preempt=True))
    assert _step(second) is None and len(plans) == 2  # accepted, planning
    plans[0].set_result(hold({"trolley": x0 + 1.0}))
    res = _step(first)
    assert a.ended == "aborted" and res.message == "preempted by a new goal (while it was being planned)"
    assert runner.handle is None and core.state == IDLE  # the first plan was not started
    plans[1].set_result(hold({"trolley": x0 + 0.5}))
    assert _step(second) is None and runner.handle is b and core.state == TRACKING


def test_the_stop_service_during_planning_keeps_the_crane_still():
    runner, core, plans, x0 = _runner()
    first = runner.execute(a := _Handle(1))
    _step(first)
    runner.stop_requested("stopped by the stop service")
    plans[0].set_result(hold({"trolley": x0 + 1.0}))
    res = _step(first)
    assert a.ended == "aborted" and res.message == "stopped by the stop service (while the goal was being planned)"
    assert runner.handle is None and core.state == IDLE and not runner.planning
    # and the next goal runs as usual
    nxt = runner.execute(_Handle(3))
    _step(nxt)
    plans[1].set_result(hold({"trolley": x0 + 1.0}))
    assert _step(nxt) is None and core.state == TRACKING


def test_a_cancel_during_planning_ends_the_goal_canceled_before_it_moves():
    runner, core, plans, x0 = _runner()
    first = runner.execute(a := _Handle(1))
    _step(first)
    a.is_cancel_requested = True
    plans[0].set_result(hold({"trolley": x0 + 1.0}))
    res = _step(first)
    assert a.ended == "canceled" and "while it was being planned" in res.message
    assert runner.handle is None and core.state == IDLE


def test_a_failed_plan_frees_the_runner():
    runner, core, plans, x0 = _runner()
    first = runner.execute(a := _Handle(1))
    _step(first)
    plans[0].set_exception(ValueError("plan_move: goal outside the rails"))
    res = _step(first)
    assert a.ended == "aborted" and res.message == "invalid goal: plan_move: goal outside the rails"
    assert not runner.planning and runner.refusal(SimpleNamespace(preempt=False)) == ""
