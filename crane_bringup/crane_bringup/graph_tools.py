"""The ros2cli verbs this project needs, for machines without a ROS install (ros2cli has no wheel): call a
service, list the graph, measure a topic's rate, read a node's parameters.

    ./crane run crane_bringup service_call /crane/stop std_srvs/srv/Trigger
    ./crane run crane_bringup service_call /crane/reset crane_msgs/srv/ResetSim '{to_rest: true}'
    ./crane run crane_bringup topic_list [-t]          # names [and types] of every topic in the graph
    ./crane run crane_bringup service_list [-t]
    ./crane run crane_bringup node_list
    ./crane run crane_bringup topic_hz /crane/joint_states [--window 100] [--duration-s 5]
    ./crane run crane_bringup param_get /crane/sim_node control_period [NAME...]

Like ``ros2 service call``, ``ros2 topic list``, ``ros2 service list``, ``ros2 node list``, ``ros2 topic hz``
and ``ros2 param get``. Responses print as YAML (``--json``: one strict-JSON object); a field with named
constants also gets its name (``state: 1`` and ``state_name: TRACKING``, from the type's STATE_* constants).
The request values are checked against the type (the field is named when one does not fit). Exit codes: 0 done,
1 nothing answered / arrived within the time, 2 bad arguments or type; Ctrl-C exits 130 without a traceback.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Callable

import yaml

from crane_description.cliutil import count_sigint, interrupt_exits_130

from .msgconv import fill, get_interface, to_dict, to_named_dict


def _strict(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _strict(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_strict(x) for x in v]
    return v


def _emit(data, as_json: bool) -> None:
    print(json.dumps(_strict(data), allow_nan=False) if as_json else yaml.safe_dump(data, sort_keys=False).rstrip(),
          flush=True)


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


class _Node:
    """rclpy set up for one short-lived tool (init, a node, shutdown) with Ctrl-C as KeyboardInterrupt."""

    def __init__(self, name: str):
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        self.rclpy = rclpy
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name)

    def spin_until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > deadline:
                return False
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
        return True

    def call_idempotent(self, client, request, timeout_s: float, retry_s: float = 2.0):
        """The first answer to ``request`` within ``timeout_s``, asking again every ``retry_s`` (None: none came);
        for requests that may be repeated (parameter reads): ``crane_description.ros_common.call_with_retry``."""
        from crane_description.ros_common import call_with_retry

        return call_with_retry(client, request, timeout_s, retry_s,
                               lambda: self.rclpy.spin_once(self.node, timeout_sec=0.05))[0]

    def close(self) -> None:
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def _run(prog: str, body: Callable[[], int]) -> int:
    count_sigint()
    try:
        return interrupt_exits_130(prog)(lambda _argv: body())(None)
    except BrokenPipeError:
        return 0


# ---- service_call -------------------------------------------------------------------------------------------
def service_call_main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="service_call", description="Call a service (like ros2 service call).")
    p.add_argument("service", help="e.g. /crane/stop")
    p.add_argument("type", help="e.g. std_srvs/srv/Trigger")
    p.add_argument("values", nargs="?", default="{}", help="YAML/JSON mapping of request fields")
    p.add_argument("--timeout-s", type=_positive, default=10.0, help="wait this long for the service and its answer")
    p.add_argument("--json", action="store_true", help="print the response as one JSON object (default YAML)")
    args = p.parse_args(argv)

    def body() -> int:
        parts = args.type.split("/")
        if len(parts) != 3 or parts[1] != "srv":
            print(f"service_call: bad service type '{args.type}': expected PKG/srv/NAME", file=sys.stderr)
            return 2
        try:
            srv = get_interface(args.type)
            values = yaml.safe_load(args.values) if args.values.strip() else {}
            if values is None:
                values = {}
            if not isinstance(values, dict):
                raise ValueError(f"request values must be a mapping, got {args.values!r}")
            request = fill(srv.Request(), values)
        except (ValueError, yaml.YAMLError) as exc:
            print(f"service_call: {' '.join(str(exc).split())}", file=sys.stderr)  # one line (YAML errors span several)
            return 2
        ros = _Node("service_call")
        try:
            client = ros.node.create_client(srv, args.service)
            if not client.wait_for_service(timeout_sec=args.timeout_s):
                known = dict(ros.node.get_service_names_and_types())
                why = (f"; it exists as {', '.join(known[args.service])}" if args.service in known else "")
                print(f"service_call: service {args.service} not available within {args.timeout_s} s{why}",
                      file=sys.stderr)
                return 1
            fut = client.call_async(request)
            if not ros.spin_until(fut.done, args.timeout_s) or fut.result() is None:
                print(f"service_call: no response from {args.service} within {args.timeout_s} s", file=sys.stderr)
                return 1
            _emit(to_named_dict(fut.result()), args.json)
            return 0
        finally:
            ros.close()

    return _run("service_call", body)


# ---- graph listings -----------------------------------------------------------------------------------------
def _discover(ros: _Node, wait_s: float, settle_s: float = 1.0, extra_s: float = 5.0) -> None:
    """Give discovery time (ros2cli's daemon holds the graph; without it we listen): at least ``wait_s``, then
    until the graph has not changed for ``settle_s`` (at most ``extra_s`` more)."""
    def snapshot():
        n = ros.node
        return (frozenset(x for x, _ in n.get_topic_names_and_types()),
                frozenset(x for x, _ in n.get_service_names_and_types()),
                frozenset(n.get_node_names_and_namespaces()))

    start = time.monotonic()
    last, changed = snapshot(), time.monotonic()
    while True:
        ros.rclpy.spin_once(ros.node, timeout_sec=0.05)
        now = time.monotonic()
        cur = snapshot()
        if cur != last:
            last, changed = cur, now
        if now - start >= wait_s and (now - changed >= settle_s or now - start >= wait_s + extra_s):
            return


def _list_main(kind: str, argv: list[str] | None) -> int:
    prog = f"{kind}_list"
    p = argparse.ArgumentParser(prog=prog, description=f"List the {kind}s of the ROS graph (like ros2 {kind} list).")
    if kind != "node":
        p.add_argument("-t", "--show-types", action="store_true", help="also print each type")
    p.add_argument("--wait-s", type=_positive, default=1.0, help="listen this long for discovery (default 1 s)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)

    def body() -> int:
        ros = _Node(f"{kind}_list")
        try:
            _discover(ros, args.wait_s)
            own = f"/{ros.node.get_name()}/"
            if kind == "topic":
                entries = sorted(ros.node.get_topic_names_and_types())
            elif kind == "service":
                entries = sorted(e for e in ros.node.get_service_names_and_types() if not e[0].startswith(own))
            else:
                me = ros.node.get_name()
                entries = sorted((f"{ns.rstrip('/')}/{n}", []) for n, ns in ros.node.get_node_names_and_namespaces()
                                 if n != me)
            if args.json:
                print(json.dumps({name: types for name, types in entries} if kind != "node" else
                                 [name for name, _ in entries]))
            else:
                for name, types in entries:
                    show = kind != "node" and args.show_types
                    print(f"{name} [{', '.join(types)}]" if show else name)
            return 0
        finally:
            ros.close()

    return _run(prog, body)


def topic_list_main(argv: list[str] | None = None) -> int:
    return _list_main("topic", argv)


def service_list_main(argv: list[str] | None = None) -> int:
    return _list_main("service", argv)


def node_list_main(argv: list[str] | None = None) -> int:
    return _list_main("node", argv)


# ---- topic_hz -----------------------------------------------------------------------------------------------
def rate_stats(stamps: list[float]) -> dict[str, float]:
    """Rate (Hz) and the period's min / max / standard deviation (s) of arrival times, as ros2 topic hz prints."""
    import numpy as np

    d = np.diff(np.asarray(stamps, float))
    mean = float(d.mean())
    return {"rate_hz": 1.0 / mean if mean > 0 else math.inf, "min_s": float(d.min()), "max_s": float(d.max()),
            "std_dev_s": float(d.std()), "window": int(d.size)}


def topic_hz_main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="topic_hz", description="Measure a topic's rate (like ros2 topic hz).")
    p.add_argument("topic")
    p.add_argument("--window", type=int, default=1000, help="rate over the last N arrivals (default 1000)")
    p.add_argument("--duration-s", type=_positive, default=None,
                   help="measure this long, print once and exit (default: print every second until Ctrl-C)")
    p.add_argument("--timeout-s", type=_positive, default=10.0,
                   help="exit 1 if the topic does not appear / no message arrives within this time")
    p.add_argument("--json", action="store_true", help="one JSON object per report")
    args = p.parse_args(argv)
    if args.window < 2:
        p.error("--window must be >= 2")

    def body() -> int:
        from rclpy.qos import qos_profile_sensor_data

        ros = _Node("topic_hz")
        try:
            types: dict = {}
            if not ros.spin_until(lambda: types.update(dict(ros.node.get_topic_names_and_types())) or
                                  args.topic in types, args.timeout_s):
                print(f"topic_hz: topic {args.topic} does not exist within {args.timeout_s} s", file=sys.stderr)
                return 1
            msg_type = get_interface(types[args.topic][0])
            arrivals: list[float] = []

            def on_msg(_msg) -> None:
                arrivals.append(time.monotonic())
                if len(arrivals) > args.window + 1:
                    del arrivals[0]

            # raw=True: count arrivals without deserializing (the rate of a fast topic is not limited by Python)
            ros.node.create_subscription(msg_type, args.topic, on_msg, qos_profile_sensor_data, raw=True)
            if not ros.spin_until(lambda: len(arrivals) >= 2, args.timeout_s):
                print(f"topic_hz: fewer than 2 messages on {args.topic} within {args.timeout_s} s", file=sys.stderr)
                return 1
            start = time.monotonic()
            while True:
                ros.spin_until(lambda: False, 1.0 if args.duration_s is None else args.duration_s)
                stats = {"topic": args.topic, **rate_stats(arrivals)}
                if args.json:
                    print(json.dumps(_strict(stats), allow_nan=False), flush=True)
                else:
                    print(f"average rate: {stats['rate_hz']:.3f} Hz\n\tmin: {stats['min_s']:.4f} s max: "
                          f"{stats['max_s']:.4f} s std dev: {stats['std_dev_s']:.5f} s window: {stats['window']}",
                          flush=True)
                if args.duration_s is not None and time.monotonic() - start >= args.duration_s:
                    return 0
        finally:
            ros.close()

    return _run("topic_hz", body)


# ---- param_get ----------------------------------------------------------------------------------------------
def parameter_value(value) -> object:
    """rcl_interfaces/ParameterValue -> Python value (None when not set)."""
    from rcl_interfaces.msg import ParameterType as T

    return {T.PARAMETER_BOOL: lambda v: v.bool_value, T.PARAMETER_INTEGER: lambda v: v.integer_value,
            T.PARAMETER_DOUBLE: lambda v: v.double_value, T.PARAMETER_STRING: lambda v: v.string_value,
            T.PARAMETER_BYTE_ARRAY: lambda v: list(v.byte_array_value),
            T.PARAMETER_BOOL_ARRAY: lambda v: list(v.bool_array_value),
            T.PARAMETER_INTEGER_ARRAY: lambda v: list(v.integer_array_value),
            T.PARAMETER_DOUBLE_ARRAY: lambda v: list(v.double_array_value),
            T.PARAMETER_STRING_ARRAY: lambda v: list(v.string_array_value)}.get(value.type, lambda v: None)(value)


#: ParameterType -> the word ``ros2 param get`` prints
TYPE_WORDS = {1: "Boolean", 2: "Integer", 3: "Double", 4: "String", 5: "Byte values", 6: "Boolean values",
              7: "Integer values", 8: "Double values", 9: "String values"}


def param_get_main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="param_get", description="Read node parameters (like ros2 param get), through "
                                "the node's rcl_interfaces/srv/GetParameters service.")
    p.add_argument("node", help="fully qualified node name, e.g. /crane/sim_node")
    p.add_argument("names", nargs="*", help="parameter names (none: every parameter the node lists)")
    p.add_argument("--timeout-s", type=_positive, default=10.0)
    p.add_argument("--json", action="store_true", help="print one JSON object {name: value}")
    args = p.parse_args(argv)
    node_name = args.node if args.node.startswith("/") else f"/{args.node}"

    def body() -> int:
        from rcl_interfaces.srv import GetParameters, ListParameters

        ros = _Node("param_get")
        try:
            names = list(args.names)
            if not names:
                lc = ros.node.create_client(ListParameters, f"{node_name}/list_parameters")
                if not lc.wait_for_service(timeout_sec=args.timeout_s):
                    return _no_node(ros, node_name, args.timeout_s)
                listed = ros.call_idempotent(lc, ListParameters.Request(), args.timeout_s)
                if listed is None:
                    print(f"param_get: no answer from {node_name} within {args.timeout_s} s", file=sys.stderr)
                    return 1
                names = sorted(listed.result.names)
            client = ros.node.create_client(GetParameters, f"{node_name}/get_parameters")
            if not client.wait_for_service(timeout_sec=args.timeout_s):
                return _no_node(ros, node_name, args.timeout_s)
            got = ros.call_idempotent(client, GetParameters.Request(names=names), args.timeout_s)
            if got is None:
                print(f"param_get: no answer from {node_name} within {args.timeout_s} s", file=sys.stderr)
                return 1
            answer = list(got.values)
            raw = dict(zip(names, answer)) if len(answer) == len(names) else {}  # unknown names: an empty answer
            values = {n: parameter_value(raw[n]) if n in raw else None for n in names}
            unset = [n for n, v in values.items() if v is None]
            if args.json:
                print(json.dumps(_strict(values), allow_nan=False))
            elif len(values) == 1 and not unset:  # ros2 param get's wording
                (name, value), = values.items()
                print(f"{TYPE_WORDS.get(raw[name].type, 'Parameter')} value is: {value}")
            else:
                for n, v in values.items():
                    print(f"{n}: {'(not set)' if v is None else v}")
            if unset:
                print(f"param_get: {node_name} has no parameter {', '.join(unset)}", file=sys.stderr)
                return 1
            return 0
        finally:
            ros.close()

    return _run("param_get", body)


def _no_node(ros: _Node, node_name: str, timeout_s: float) -> int:
    nodes = sorted(f"{ns.rstrip('/')}/{n}" for n, ns in ros.node.get_node_names_and_namespaces()
                   if n != ros.node.get_name())
    print(f"param_get: node {node_name} not found within {timeout_s} s (nodes: {', '.join(nodes) or 'none'})",
          file=sys.stderr)
    return 1


__all__ = ["service_call_main", "topic_list_main", "service_list_main", "node_list_main", "topic_hz_main",
           "param_get_main", "rate_stats", "parameter_value", "to_dict"]
