"""run_one's service calls survive a lost response: Fast DDS drops a response whose reader the server has not
matched yet (a clean-clone CI run: planner_node answered a plan_move that never arrived, and the run failed after
120 s). The call is sent again every SERVICE_RETRY_S, the first answer is taken, and a server that never answers
still ends in a NodeFailure naming it. ROS-free stand-ins for the client, the executor and the harness."""
from types import SimpleNamespace

import pytest

from crane_bringup import runner


class _Future:
    def __init__(self, answer=None):
        self.answer = answer

    def done(self) -> bool:
        return self.answer is not None

    def result(self):
        return self.answer


class _Client:
    """Loses the answers to the first ``lost`` requests (they never complete)."""

    def __init__(self, lost: int):
        self.lost, self.requests = lost, []

    def call_async(self, req):
        self.requests.append(req)
        return _Future(None if len(self.requests) <= self.lost else f"plan for {req}")


ROS = SimpleNamespace(executor=SimpleNamespace(spin_once=lambda timeout_sec: None))
HARNESS = SimpleNamespace(procs=[])


def test_a_lost_answer_is_asked_again_and_the_first_answer_taken(monkeypatch, capsys):
    monkeypatch.setattr(runner, "SERVICE_RETRY_S", 0.01)
    client = _Client(lost=2)
    assert runner._call(ROS, HARNESS, client, "zvd", 5.0, "a plan_move answer", "planner_node") == "plan for zvd"
    assert client.requests == ["zvd"] * 3
    assert capsys.readouterr().err.count("no answer from planner_node") == 2


def test_an_answered_call_is_sent_once_and_a_silent_server_is_named(monkeypatch):
    client = _Client(lost=0)
    assert runner._call(ROS, HARNESS, client, "zvd", 5.0, "a plan_move answer", "planner_node") == "plan for zvd"
    assert client.requests == ["zvd"]
    monkeypatch.setattr(runner, "SERVICE_RETRY_S", 0.01)
    with pytest.raises(runner.NodeFailure, match=r"planner_node.*timed out after 0 s waiting for a plan_move "
                                                  r"answer \(\d+ requests sent\)"):
        runner._call(ROS, HARNESS, _Client(lost=10**6), "zvd", 0.1, "a plan_move answer", "planner_node")
