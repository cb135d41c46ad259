"""param_get's read asks again when no answer comes (Fast DDS drops a response whose way back is not matched yet:
"failed to send response (timeout)"; once in a clean-clone CI run param_get got no answer from sim_node in 10 s)."""
import types

from crane_bringup.graph_tools import _Node


class _Future:
    def __init__(self, answer):
        self.answer = answer

    def done(self):
        return self.answer is not None

    def result(self):
        return self.answer


class _Client:
    """Drops the first ``lost`` requests' responses; answers the later ones with their number."""

    def __init__(self, lost):
        self.lost, self.sent = lost, 0

    def call_async(self, request):
        self.sent += 1
        return _Future(None if self.sent <= self.lost else (request, self.sent))


def _tool():
    return types.SimpleNamespace(rclpy=types.SimpleNamespace(spin_once=lambda node, timeout_sec: None), node=None)


def test_a_lost_response_is_asked_for_again_and_the_first_answer_taken():
    client = _Client(lost=2)
    got = _Node.call_idempotent(_tool(), client, "req", timeout_s=5.0, retry_s=0.01)
    assert got == ("req", 3) and client.sent == 3


def test_no_answer_within_the_timeout_is_none():
    client = _Client(lost=10**9)
    assert _Node.call_idempotent(_tool(), client, "req", timeout_s=0.2, retry_s=0.05) is None
    assert 3 <= client.sent <= 5  # asked again every retry_s, never in a busy loop
