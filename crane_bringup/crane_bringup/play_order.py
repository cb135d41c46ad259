"""The order and timing in which the player republishes a bag (ROS-free).

``log`` (the default): as recorded — by log time, the instant the recorder received each message. Under load the
recorder's per-topic readers drift apart, so in log-time order one topic can lead another by seconds of sample
time (a clean-clone CI bag: the IMU led joint_states by 5.2 s); a node fed that stream sees the same disorder.

``stamp``: by the messages' own time — the ``header.stamp`` of a message whose definition starts with a
``std_msgs/Header``, the ``clock`` of a ``rosgraph_msgs/Clock`` — which is the order the plant produced them in,
whatever the recorder's load. A message without either keeps its place after the stamped message it was
recorded after; equal stamps keep their log-time order. The timing then follows the stamps too: a lockstep bag
(sim time ran faster than the wall) plays in sim time, ``rate`` times as fast.
"""
from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Protocol

ORDERS = ("log", "stamp")
_STAMPED_FIELDS = {("std_msgs/Header", "header"), ("Header", "header"), ("std_msgs/msg/Header", "header"),
                   ("builtin_interfaces/Time", "clock"), ("builtin_interfaces/msg/Time", "clock")}


class Recorded(Protocol):
    log_time_ns: int
    data: bytes
    schema: str


def first_field(schema: str) -> tuple[str, str] | None:
    """(type, name) of the first field of a ros2msg definition (constants and comments skipped), or None."""
    for raw in schema.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith("==="):
            return None  # the nested definitions begin: the message has no fields of its own
        parts = line.split()
        if len(parts) < 2 or "=" in parts[1] or (len(parts) > 2 and parts[2].startswith("=")):
            continue  # a constant (TYPE NAME=VALUE)
        return parts[0], parts[1]
    return None


def leading_stamp_ns(data: bytes) -> int:
    """The builtin_interfaces/Time a CDR message starts with (after the 4-byte encapsulation header), in ns."""
    if len(data) < 12:
        raise ValueError(f"a stamped message needs at least 12 bytes of CDR, got {len(data)}")
    fmt = "<iI" if data[1] & 1 else ">iI"  # encapsulation kind 0x0001 = CDR little endian, 0x0000 = big
    sec, nanosec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nanosec


#: stamps beyond this are wall-clock time (sim time never runs 11.6 days): there, a zero stamp is an unset one
WALL_CLOCK_NS = 1_000_000 * 1_000_000_000


def play_keys(msgs: Sequence[Recorded], order: str) -> list[int]:
    """The play time (ns) of each message in ``msgs`` (which must be in log-time order), by ``order``. With
    ``stamp``, a message without a stamp takes the stamp of the stamped message recorded before it (the first
    stamped one for those before it); so does a zero stamp in a bag on the wall clock (an unset header)."""
    if order not in ORDERS:
        raise ValueError(f"order must be one of {', '.join(ORDERS)}, got {order!r}")
    if order == "log":
        return [m.log_time_ns for m in msgs]
    stamped: dict[str, bool] = {}
    own: list[int | None] = []
    for m in msgs:
        has = stamped.get(m.schema)
        if has is None:
            has = stamped[m.schema] = first_field(m.schema) in _STAMPED_FIELDS
        own.append(leading_stamp_ns(m.data) if has else None)
    if max((k for k in own if k is not None), default=0) > WALL_CLOCK_NS:
        own = [None if k == 0 else k for k in own]
    last = next((k for k in own if k is not None), 0)
    keys = []
    for k in own:
        last = k if k is not None else last
        keys.append(last)
    return keys


def play_order(msgs: Sequence[Recorded], order: str) -> tuple[list[int], list[int]]:
    """(indices into ``msgs`` in play order, their play times in ns); ``msgs`` in log-time order."""
    keys = play_keys(msgs, order)
    idx = sorted(range(len(msgs)), key=lambda i: (keys[i], msgs[i].log_time_ns, i))
    return idx, [keys[i] for i in idx]
