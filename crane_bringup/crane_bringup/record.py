"""``record`` — the recorder node: raw (serialized) subscriptions into a rosbag2 directory with one MCAP file.

    ./crane run crane_bringup record --ros-args -p output:=bags/my_run -p regex:='^/crane/'

Topics are selected by name (``topics``) or regular expression (``regex``), minus ``exclude``; new topics are
discovered every ``discovery_period_s``. Each topic's QoS follows its publishers (reliable only when every
publisher is; transient-local when every publisher offers it and ``durability`` is ``auto``). SIGINT/SIGTERM
finalize the bag (summary, index, metadata.yaml); after SIGKILL every chunk flushed so far (at least every
``flush_interval_s``) stays readable (:func:`crane_bringup.bagio.reindex` restores the index).
"""
from __future__ import annotations

import json
import os
import re
import signal
import sys
import time
from datetime import datetime
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from crane_description.ros_params import declare_parameters, prepare_args, run_node

from . import msgdefs
from .bagio import BagWriter
from .msgconv import get_interface
from .params import RECORD_PARAMS


def _hidden(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("/") if part)


class RecorderNode(Node):
    def __init__(self) -> None:
        super().__init__("recorder")
        p = declare_parameters(self, RECORD_PARAMS)
        self.names = {t.strip() for t in p["topics"].split(",") if t.strip()}
        try:
            self.regex = re.compile(p["regex"]) if p["regex"] else None
        except re.error as exc:
            raise ValueError(f"regex: {exc}") from None
        try:
            self.exclude = re.compile(p["exclude"]) if p["exclude"] else None
        except re.error as exc:
            raise ValueError(f"exclude: {exc}") from None
        run_info = {}
        if p["run_info"]:
            try:
                run_info = json.loads(p["run_info"])
            except json.JSONDecodeError as exc:
                raise ValueError(f"run_info: not JSON: {exc}") from None
            if not isinstance(run_info, dict):
                raise ValueError("run_info: must be a JSON object")
        output = p["output"] or f"bags/rosbag2_{datetime.now():%Y_%m_%d-%H_%M_%S}"
        self.p = p
        try:
            self.bag = BagWriter(output, compression=p["compression"], chunk_size=p["chunk_size"],
                                 flush_interval_s=p["flush_interval_s"], run_info=run_info)
        except (FileExistsError, OSError) as exc:
            raise ValueError(f"output: {exc}") from None
        self.subs = {}
        self.skipped: set[str] = set()
        self._closed = False
        self.create_timer(p["discovery_period_s"], self._discover)
        self.create_timer(p["flush_interval_s"], self._flush)
        # SIGINT/SIGTERM only set a flag: the default handlers raise inside whatever runs, which can be the middle
        # of writing a record (a corrupt last chunk); a timer ends the node between two messages instead
        self._stop_signal = 0
        #: a stop signal ends the spin by raising SystemExit from a timer (run_node's loop); main()'s events loop
        #: sets False: EventsExecutor reports an exception from a callback as FATAL before passing it on
        self.exit_by_raise = True
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)
        self.create_timer(0.05, self._check_stop)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(f"recording into {Path(output).resolve()}")
        self._discover()

    def _on_set_parameters(self, params):
        from rcl_interfaces.msg import SetParametersResult

        for prm in params:
            if prm.name != "run_info":
                return SetParametersResult(successful=False, reason=f"{prm.name} is read-only")
            try:
                info = json.loads(prm.value) if prm.value else {}
            except (json.JSONDecodeError, TypeError) as exc:
                return SetParametersResult(successful=False, reason=f"run_info: not JSON: {exc}")
            if not isinstance(info, dict):
                return SetParametersResult(successful=False, reason="run_info: must be a JSON object")
            if not self._closed:
                self.bag.set_run_info(info)
        return SetParametersResult(successful=True)

    def _on_signal(self, signum, frame) -> None:
        self._stop_signal = signum

    def _check_stop(self) -> None:
        if self._stop_signal and self.exit_by_raise:  # run_node's spin: SystemExit ends it; the events loop
            self.close()                               # checks the flag itself and drains first (main)
            raise SystemExit(0)

    def _selected(self, name: str) -> bool:
        if self.exclude is not None and self.exclude.search(name):
            return False
        if _hidden(name) and not self.p["include_hidden"]:
            return False
        if name in self.names:
            return True
        if self.regex is not None:
            return bool(self.regex.search(name))
        return not self.names  # nothing named, no regex: every topic

    def _qos(self, name: str) -> tuple[QoSProfile, list[dict]] | None:
        pubs = self.get_publishers_info_by_topic(name)
        if not pubs:
            return None
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in pubs)
        latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in pubs)
        mode = self.p["durability"]
        durable = latched if mode == "auto" else mode == "transient_local"
        qos = QoSProfile(depth=self.p["depth"], history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if durable else DurabilityPolicy.VOLATILE)
        offered = [{"reliability": "reliable" if i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                    else "best_effort",
                    "durability": "transient_local" if i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                    else "volatile", "depth": i.qos_profile.depth} for i in pubs]
        return qos, offered

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self.subs or name in self.skipped or not self._selected(name):
                continue
            msgtype = types[0]
            if not msgdefs.known(msgtype):
                self.skipped.add(name)
                self.get_logger().warning(f"not recording {name}: type {msgtype} has no definition here")
                continue
            qos = self._qos(name)
            if qos is None:
                continue  # no publisher yet: its QoS is unknown
            profile, offered = qos
            try:
                msg_class = _import_type(msgtype)
            except (ImportError, AttributeError, ValueError) as exc:
                self.skipped.add(name)
                self.get_logger().warning(f"not recording {name}: {exc}")
                continue
            self.bag.add_topic(name, msgtype, offered)
            self.subs[name] = self.create_subscription(
                msg_class, name, lambda data, topic=name: self._on_message(topic, data), profile, raw=True)
            self.get_logger().info(f"recording {name} [{msgtype}] ({profile.reliability.name.lower()}, "
                                   f"{profile.durability.name.lower()})")

    def _on_message(self, topic: str, data: bytes) -> None:
        if not self._closed:
            self.bag.write(topic, data, self.get_clock().now().nanoseconds)

    def _flush(self) -> None:
        if not self._closed:
            self.bag.flush()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self.bag.close()
        counts = ", ".join(f"{k}={v}" for k, v in self.bag.counts().items())
        print(f"recorder: wrote {self.bag.message_count} messages to {self.bag.path}: {counts}", flush=True)

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()


def _import_type(msgtype: str):
    return get_interface(msgdefs.normalize(msgtype))


def _drain(ex, node, quiet_s: float = 0.5, limit_s: float = 3.0) -> None:
    """After a stop signal, take what the readers still hold before the bag is closed: a loaded recorder's
    queue of one topic can be seconds of sim time behind another's (a clean-clone CI bag lost the last 1.2 s
    of estimates while it had the states). Spins until nothing new came for ``quiet_s`` (at most ``limit_s``:
    publishers still running keep it busy that long). 0.5 s, was 0.2 s: a starved recorder's readers can go
    quiet that long with estimates still on their way (a clean-clone CI bag lacked the last 1.5 s of them)."""
    end = time.monotonic() + limit_s
    count, last_new = node.bag.message_count, time.monotonic()
    while time.monotonic() < end and time.monotonic() - last_new < quiet_s:
        ex.spin_once(timeout_sec=0.02)
        if node.bag.message_count != count:
            count, last_new = node.bag.message_count, time.monotonic()


def main(argv: list[str] | None = None) -> int:
    """Strict parameters as every node (crane_description.ros_params); spun by rclpy's EventsExecutor through
    ``spin_once`` (its ``spin()`` busy-loops without dispatching in these wheels; ``spin_once`` does not), which
    takes about 3x less CPU per message than the SingleThreadedExecutor."""
    if os.environ.get("CRANE_RECORD_EXECUTOR", "events") != "events":
        return run_node(RECORD_PARAMS, RecorderNode, argv, executor="single")
    args, _ = prepare_args(RECORD_PARAMS, argv)
    import rclpy
    from rclpy.experimental import EventsExecutor

    rclpy.init(args=args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        node = RecorderNode()
    except (ValueError, TypeError, KeyError) as exc:
        print(f"{RECORD_PARAMS.node}: invalid parameter: {exc}", file=sys.stderr, flush=True)
        rclpy.try_shutdown()
        return 2
    node.exit_by_raise = False
    ex = EventsExecutor()
    ex.add_node(node)
    try:
        while not node._stop_signal:
            ex.spin_once(timeout_sec=0.05)
        _drain(ex, node)
    finally:
        node.close()
        try:
            ex.shutdown(timeout_sec=1.0)
            node.destroy_node()
        except Exception:  # noqa: BLE001 - best effort during shutdown
            pass
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
