"""``execute_move`` — send one crane_msgs/action/ExecuteMove goal to controller_node and print the feedback and
the result (JSON lines). The client side of the action for machines without ros2cli.

    ./crane run crane_controller execute_move --goal 2.0 [--method zvd] [--bridge Y] [--tolerance 0.005]
        [--max-velocity V] [--max-acceleration A] [--timeout 120] [--namespace /crane] [--cancel-after S]
        [--cancel-wait 60] [--preempt]

Output: one JSON object per line, strict JSON (no NaN: a missing number is null), SI units throughout — metres,
seconds, angles in radians. ``{"feedback": {...}}`` lines carry the progress, position error, sway and the
controller's state by name (``controller``: ControllerStatus STATE_* / CAUSE_* names, e.g. TRACKING, STOPPING);
the last line is ``{"result": {...}}`` with the goal status by name (action_msgs GoalStatus: SUCCEEDED,
CANCELED, ABORTED).

Ctrl-C (SIGINT) cancels the goal — the controller then makes its controlled stop, as ``ros2 action send_goal``
does — waits up to ``--cancel-wait`` (60 s) for the canceled result, prints it and exits 130 (a second Ctrl-C
exits 130 at once). The wait covers a big crane's stop: container_gantry_45t's trolley from 3.2 m/s at 0.35 m/s²
plus the ZV stop's half period on a 35 m rope is about 15 s of real time.
Exit 0 when the move succeeded, 1 when it ended without success (aborted, canceled, no result in --timeout), 2 on
bad arguments or when no action server answers.
"""
from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
import time


class GoalStatus:
    """action_msgs/msg/GoalStatus STATUS_* (the values of the action protocol; kept here so this package needs
    no action_msgs dependency of its own)."""

    STATUS_UNKNOWN, STATUS_ACCEPTED, STATUS_EXECUTING, STATUS_CANCELING = 0, 1, 2, 3
    STATUS_SUCCEEDED, STATUS_CANCELED, STATUS_ABORTED = 4, 5, 6


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="execute_move", description=__doc__.split("\n\n")[0])
    ap.add_argument("--goal", type=float, required=True, help="[m] trolley goal")
    ap.add_argument("--bridge", type=float, default=None, help="[m] bridge goal (also moves the bridge)")
    ap.add_argument("--method", default="", help="PlanMove method ('' = the node's plan_method)")
    ap.add_argument("--tolerance", type=float, default=0.0, help="[m] position tolerance (0 = 0.005)")
    ap.add_argument("--max-velocity", type=float, default=0.0, help="[m/s] (0 = crane limit)")
    ap.add_argument("--max-acceleration", type=float, default=0.0, help="[m/s^2] (0 = crane limit)")
    ap.add_argument("--timeout", type=float, default=120.0, help="[s] wall-clock wait for the result")
    ap.add_argument("--cancel-after", type=float, default=0.0, help="[s] cancel the goal after this (0 = never)")
    ap.add_argument("--cancel-wait", type=float, default=60.0,
                    help="[s] after Ctrl-C, the wall-clock wait for the canceled result (the controlled stop)")
    ap.add_argument("--preempt", action="store_true", help="replace a move in progress")
    ap.add_argument("--namespace", default="/crane")
    return ap


def constant_name(cls, prefix: str, value: int) -> str:
    """The name of ``value`` among the ``PREFIX_*`` constants of a message class (e.g. ControllerStatus, 'STATE_',
    1 -> 'TRACKING'); the number as text when none matches."""
    for name in dir(cls):
        if name.startswith(prefix) and getattr(cls, name) == value:
            return name[len(prefix):]
    return str(value)


def strict(value):
    """JSON-safe: nan/inf -> None (json.dumps would write NaN, which strict JSON parsers such as jq reject)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict(v) for v in value]
    return value


def _print(obj: dict) -> None:
    print(json.dumps(strict(obj), allow_nan=False), flush=True)


#: Ctrl-Cs received (SIGINT sets a flag, the loops look at it: a KeyboardInterrupt raised inside rclpy's take of a
#: message came out of pybind11 as "RuntimeError: Unable to convert call argument" and a traceback, exit 1)
_interrupts = [0]


def _on_sigint(_signum, _frame) -> None:
    _interrupts[0] += 1


def _interrupted() -> int:
    print("execute_move: interrupted", file=sys.stderr, flush=True)
    return 130


def main(argv: list[str] | None = None) -> int:
    if threading.current_thread() is threading.main_thread():
        # Ctrl-C cancels the goal even when started from a shell that ignores SIGINT for background jobs (as
        # rclpy's own handler would); Python leaves an inherited "ignore" in place otherwise
        signal.signal(signal.SIGINT, _on_sigint)
    _interrupts[0] = 0
    try:
        return _main(argv)
    except KeyboardInterrupt:  # not from our handler (another thread's caller sent it): nothing to cancel
        return _interrupted()


def _spin_until(node, done, timeout_s: float) -> bool:
    """Spin until ``done()``, ``timeout_s`` or a Ctrl-C; True when done."""
    import rclpy

    deadline = time.monotonic() + timeout_s
    while not done() and time.monotonic() < deadline and not _interrupts[0]:
        rclpy.spin_once(node, timeout_sec=0.1)
    return bool(done())


def _main(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    for name in ("goal", "tolerance", "max_velocity", "max_acceleration", "timeout", "cancel_after", "cancel_wait"):
        v = getattr(args, name)
        if not math.isfinite(v) or (name != "goal" and v < 0):
            print(f"execute_move: --{name.replace('_', '-')}: must be a finite number"
                  f"{'' if name == 'goal' else ' >= 0'}, got {v}", file=sys.stderr)
            return 2
    if args.bridge is not None and not math.isfinite(args.bridge):
        print(f"execute_move: --bridge: must be a finite number, got {args.bridge}", file=sys.stderr)
        return 2
    import rclpy
    from rclpy.action import ActionClient
    from rclpy.signals import SignalHandlerOptions

    from crane_msgs.action import ExecuteMove
    from crane_msgs.msg import ControllerStatus

    # Python's own SIGINT handler (KeyboardInterrupt): the context must stay up to send the cancel request
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("execute_move_client")
    ns = args.namespace.rstrip("/")
    status: dict = {}

    def on_status(msg) -> None:
        status["controller"] = {"state": constant_name(ControllerStatus, "STATE_", msg.state),
                                "cause": constant_name(ControllerStatus, "CAUSE_", msg.cause),
                                "message": msg.message}

    node.create_subscription(ControllerStatus, f"{ns}/controller/status", on_status, 10)
    gh = None
    try:
        client = ActionClient(node, ExecuteMove, f"{ns}/execute_move")
        if not _spin_until(node, client.server_is_ready, 10.0):
            if _interrupts[0]:
                return _interrupted()
            print(f"execute_move: no {ns}/execute_move action server within 10 s", file=sys.stderr)
            return 2
        goal = ExecuteMove.Goal(method=args.method, goal_trolley=args.goal, position_tolerance=args.tolerance,
                                max_velocity=args.max_velocity, max_acceleration=args.max_acceleration)
        if args.preempt:
            goal.preempt = True
        if args.bridge is not None:
            goal.move_bridge, goal.goal_bridge = True, args.bridge

        def feedback(msg):
            f = msg.feedback
            _print({"feedback": {"progress": round(f.progress, 4), "position_error": f.position_error,
                                 "sway_x": f.sway_x, "sway_y": f.sway_y, **status}})

        fut = client.send_goal_async(goal, feedback_callback=feedback)
        # a Ctrl-C now still waits for the goal's response, so that an accepted goal is canceled
        deadline = time.monotonic() + 10.0
        while not fut.done() and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        gh = fut.result() if fut.done() else None
        if gh is None and _interrupts[0]:
            return _interrupted()
        if gh is None or not gh.accepted:
            _print({"accepted": False, **status})
            return 1
        res_fut = gh.get_result_async()
        start = time.monotonic()
        canceled = False
        while not res_fut.done() and time.monotonic() - start < args.timeout:
            if _interrupts[0]:
                return _cancel_on_interrupt(node, gh, res_fut, status, args.cancel_wait)
            rclpy.spin_once(node, timeout_sec=0.1)
            if args.cancel_after and not canceled and time.monotonic() - start > args.cancel_after:
                gh.cancel_goal_async()
                canceled = True
        if not res_fut.done():
            print(f"execute_move: no result within {args.timeout} s", file=sys.stderr)
            return 1
        r = res_fut.result()
        _print({"result": _result(r, status)})
        return 0 if r.result.success else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _result(r, status: dict) -> dict:
    return {"status": constant_name(GoalStatus, "STATUS_", r.status), "success": r.result.success,
            "message": r.result.message, "final_position_error": r.result.final_position_error,
            "residual_sway": r.result.residual_sway, "move_time": r.result.move_time, **status}


def _cancel_on_interrupt(node, gh, res_fut, status: dict, wait_s: float) -> int:
    """Ctrl-C during the move: cancel the goal (the controller's controlled stop), print the result, exit 130."""
    import rclpy

    print("execute_move: interrupted: canceling the goal (controlled stop)", file=sys.stderr, flush=True)
    gh.cancel_goal_async()
    deadline = time.monotonic() + wait_s
    first = _interrupts[0]
    while not res_fut.done() and time.monotonic() < deadline and _interrupts[0] == first:
        rclpy.spin_once(node, timeout_sec=0.1)
    if _interrupts[0] != first and not res_fut.done():  # a second Ctrl-C: leave without the result
        print("execute_move: interrupted again: not waiting for the stop's result (the controller still stops the "
              "crane)", file=sys.stderr, flush=True)
        return 130
    if res_fut.done():
        rclpy.spin_once(node, timeout_sec=0.1)  # the status after the stop
        _print({"result": _result(res_fut.result(), status)})
    else:
        print(f"execute_move: no result within {wait_s:g} s of the cancel request (--cancel-wait); the controller "
              f"may still be stopping the crane", file=sys.stderr)
    return 130


if __name__ == "__main__":
    sys.exit(main())
