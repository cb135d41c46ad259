"""``topic_echo`` and ``topic_pub``: the parts of ``ros2 topic`` this project needs (ros2cli has no wheel).

    ./crane run crane_bringup topic_echo /crane/state_truth crane_msgs/msg/CraneState --count 1 --json
    ./crane run crane_bringup topic_pub /crane/cmd crane_msgs/msg/AxisCommand '{mode: 0, trolley: 0.1}' --rate 10

``topic_pub`` waits until a subscriber has matched before it publishes (``--wait-s``; ``--no-wait`` publishes at
once) and, with ``--count``, until every message was acknowledged, so ``--count 1`` is received. Values are
checked against the message type (the field is named when one does not fit). ``topic_echo`` prints any field
type as YAML or JSON (a field with named constants also as its name: ``state_name: TRACKING`` beside
``state: 1``) and says when the topic exists with another type. Exit codes: 0 done, 1 nothing
arrived / no subscriber within the time, 2 bad arguments, type or message text.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import yaml

from crane_description.cliutil import count_sigint, interrupt_exits_130

from .msgconv import fill, get_interface, to_named_dict, type_name_of


def _parse(argv, echo: bool):
    p = argparse.ArgumentParser(prog="topic_echo" if echo else "topic_pub")
    p.add_argument("topic")
    p.add_argument("type", help="e.g. crane_msgs/msg/CraneState")
    if echo:
        p.add_argument("--count", type=int, default=0, help="exit after N messages (0 = run until interrupted)")
        p.add_argument("--timeout-s", type=float, default=0.0, help="exit 1 if nothing arrives within this time")
        p.add_argument("--json", action="store_true", help="one JSON object per line (default YAML documents)")
        p.add_argument("--best-effort", action="store_true",
                       help="subscribe best effort (needed for best-effort publishers such as many sensor drivers)")
    else:
        p.add_argument("values", nargs="?", default="{}", help="YAML/JSON mapping of field values")
        p.add_argument("--rate", type=float, default=1.0, help="Hz")
        p.add_argument("--count", type=int, default=0, help="publish N times then exit (0 = forever)")
        p.add_argument("--wait-s", type=float, default=10.0,
                       help="wait this long for a matching subscriber before publishing (exit 1 if none)")
        p.add_argument("--no-wait", action="store_true", help="publish without waiting for a subscriber")
    args = p.parse_args(argv)
    if args.count < 0:
        p.error("--count must be >= 0")
    return args


def _other_types(node, topic: str, want: str, publishers: bool) -> list[str] | None:
    """The types the other side of ``topic`` (its publishers, or its subscribers) uses when none is ``want``."""
    topic = node.resolve_topic_name(topic)
    info = node.get_publishers_info_by_topic(topic) if publishers else node.get_subscriptions_info_by_topic(topic)
    types = sorted({i.topic_type for i in info if i.node_name != node.get_name()})
    return None if not types or want in types else types


@interrupt_exits_130("topic_echo", message=None)
def echo_main(argv: list[str] | None = None) -> int:
    count_sigint()
    return _echo(argv)


def _echo(argv: list[str] | None) -> int:
    args = _parse(argv, echo=True)
    try:
        msg_type = get_interface(args.type)
    except ValueError as exc:
        print(f"topic_echo: {exc}", file=sys.stderr)
        return 2
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import qos_profile_sensor_data

    rclpy.init()
    node = rclpy.create_node("topic_echo")
    received = []
    want = type_name_of(msg_type)

    def on_msg(msg):
        data = to_named_dict(msg)
        print(json.dumps(data) if args.json else yaml.safe_dump(data, sort_keys=False) + "---", flush=True)
        received.append(1)

    node.create_subscription(msg_type, args.topic, on_msg, qos_profile_sensor_data if args.best_effort else 10)
    start, checked = time.monotonic(), 0.0
    try:
        while rclpy.ok() and (args.count == 0 or len(received) < args.count):
            rclpy.spin_once(node, timeout_sec=0.1)
            now = time.monotonic() - start
            if not received and now - checked > 1.0:
                checked = now
                other = _other_types(node, args.topic, want, publishers=True)
                if other:
                    print(f"topic_echo: {args.topic} is published as {', '.join(other)}, not {want}",
                          file=sys.stderr)
                    return 2
            if args.timeout_s and not received and now > args.timeout_s:
                known = node.count_publishers(args.topic)
                print(f"topic_echo: no message on {args.topic} within {args.timeout_s} s "
                      f"({known} publisher{'s' if known != 1 else ''} matched)", file=sys.stderr)
                return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except BrokenPipeError:
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


@interrupt_exits_130("topic_pub", message=None)
def pub_main(argv: list[str] | None = None) -> int:
    count_sigint()
    return _pub(argv)


def _pub(argv: list[str] | None) -> int:
    args = _parse(argv, echo=False)
    try:
        msg_type = get_interface(args.type)
        values = yaml.safe_load(args.values) or {}
        if not isinstance(values, dict):
            raise ValueError(f"message values must be a mapping, got {args.values!r}")
        msg = fill(msg_type(), values)
    except (ValueError, yaml.YAMLError) as exc:
        print(f"topic_pub: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    if not args.rate > 0:
        print("topic_pub: --rate must be > 0", file=sys.stderr)
        return 2
    import rclpy
    from rclpy.duration import Duration
    from rclpy.executors import ExternalShutdownException

    rclpy.init()
    node = rclpy.create_node("topic_pub")
    pub = node.create_publisher(msg_type, args.topic, 10)
    want = type_name_of(msg_type)
    sent = 0
    try:
        if not args.no_wait:
            deadline = time.monotonic() + args.wait_s
            while pub.get_subscription_count() == 0:
                rclpy.spin_once(node, timeout_sec=0.05)
                if time.monotonic() > deadline:
                    other = _other_types(node, args.topic, want, publishers=False)
                    why = (f"; the topic exists as {', '.join(other)}, not {want}" if other else "")
                    print(f"topic_pub: no subscriber matched on {args.topic} within {args.wait_s} s{why} "
                          f"(--no-wait publishes anyway)", file=sys.stderr)
                    return 1
        next_t = time.monotonic()
        while rclpy.ok() and (args.count == 0 or sent < args.count):
            pub.publish(msg)
            sent += 1
            next_t += 1.0 / args.rate
            while (args.count == 0 or sent < args.count) and time.monotonic() < next_t:
                rclpy.spin_once(node, timeout_sec=max(0.0, next_t - time.monotonic()))
        if args.count:
            pub.wait_for_all_acked(Duration(seconds=5))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
