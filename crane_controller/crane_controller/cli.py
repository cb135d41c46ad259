"""``execute_move`` — send one crane_msgs/action/ExecuteMove goal to controller_node and print the feedback and
the result (JSON lines). The client side of the action for machines without ros2cli.

    ./crane run crane_controller execute_move --goal 2.0 [--method zvd] [--bridge Y] [--tolerance 0.005]
        [--max-velocity V] [--max-acceleration A] [--timeout 120] [--namespace /crane] [--cancel-after S] [--preempt]

Exit 0 when the move succeeded, 1 when it ended without success (aborted, canceled), 2 on bad arguments or
when no action server answers.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time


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
    ap.add_argument("--preempt", action="store_true", help="replace a move in progress")
    ap.add_argument("--namespace", default="/crane")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    for name in ("goal", "tolerance", "max_velocity", "max_acceleration", "timeout", "cancel_after"):
        v = getattr(args, name)
        if not math.isfinite(v) or (name != "goal" and v < 0):
            print(f"execute_move: --{name.replace('_', '-')}: must be a finite number"
                  f"{'' if name == 'goal' else ' >= 0'}, got {v}", file=sys.stderr)
            return 2
    import rclpy
    from rclpy.action import ActionClient

    from crane_msgs.action import ExecuteMove

    rclpy.init()
    node = rclpy.create_node("execute_move_client")
    try:
        client = ActionClient(node, ExecuteMove, f"{args.namespace.rstrip('/')}/execute_move")
        if not client.wait_for_server(timeout_sec=10.0):
            print("execute_move: no execute_move action server within 10 s", file=sys.stderr)
            return 2
        goal = ExecuteMove.Goal(method=args.method, goal_trolley=args.goal, position_tolerance=args.tolerance,
                                max_velocity=args.max_velocity, max_acceleration=args.max_acceleration)
        if args.preempt:
            goal.preempt = True
        if args.bridge is not None:
            goal.move_bridge, goal.goal_bridge = True, args.bridge

        def feedback(msg):
            f = msg.feedback
            print(json.dumps({"feedback": {"progress": round(f.progress, 4), "position_error": f.position_error,
                                           "sway_x": f.sway_x, "sway_y": f.sway_y}}), flush=True)

        fut = client.send_goal_async(goal, feedback_callback=feedback)
        rclpy.spin_until_future_complete(node, fut, timeout_sec=10.0)
        gh = fut.result()
        if gh is None or not gh.accepted:
            print(json.dumps({"accepted": False}), flush=True)
            return 1
        res_fut = gh.get_result_async()
        start = time.monotonic()
        canceled = False
        while not res_fut.done() and time.monotonic() - start < args.timeout:
            rclpy.spin_once(node, timeout_sec=0.1)
            if args.cancel_after and not canceled and time.monotonic() - start > args.cancel_after:
                gh.cancel_goal_async()
                canceled = True
        if not res_fut.done():
            print(f"execute_move: no result within {args.timeout} s", file=sys.stderr)
            return 1
        r = res_fut.result()
        out = {"status": {4: "succeeded", 5: "canceled", 6: "aborted"}.get(r.status, str(r.status)),
               "success": r.result.success, "message": r.result.message,
               "final_position_error": r.result.final_position_error, "residual_sway": r.result.residual_sway,
               "move_time": r.result.move_time}
        print(json.dumps({"result": out}), flush=True)
        return 0 if r.result.success else 1
    except KeyboardInterrupt:
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
