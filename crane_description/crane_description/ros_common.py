"""Small rclpy helpers every node uses, written once: stamp <-> seconds, the /diagnostics message, a wall-clock
timer that runs whatever the node's clock (``use_sim_time``), the "time went back" test of a sim reset, and a
service call that asks again when no answer comes.

Time itself (who owns it, how a lockstep step goes) is described once, in docs/architecture.md "Time".
"""
from __future__ import annotations

import time
from typing import Any, Callable, Iterable

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType

NS = 1_000_000_000
#: a stamp this much older than the newest one seen means the time went back (a sim reset, a bag played again),
#: not a late message: a lockstep history arrives oldest first, so any older stamp is a jump; 1 µs is rounding
TIME_JUMP_S = 1e-6

LEVELS = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}


def stamp_ns(t: float) -> int:
    """Integer nanoseconds of ``t`` seconds (the one rounding rule: to the nearest ns)."""
    return int(round(t * 1e9))


def to_stamp(t: float) -> Time:
    """builtin_interfaces/Time of ``t`` seconds."""
    ns = stamp_ns(t)
    return Time(sec=ns // NS, nanosec=ns % NS)


def msg_ns(stamp) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (exact: for comparing stamps)."""
    return stamp.sec * NS + stamp.nanosec


def stamp_s(stamp) -> float:
    """Seconds of a builtin_interfaces/Time (or a message's header.stamp)."""
    return stamp.sec + stamp.nanosec * 1e-9


def diagnostics(node, name: str, hardware_id: str, level: str, message: str,
                values: Iterable[tuple[str, object]]) -> DiagnosticArray:
    """One DiagnosticArray with one status (``level``: ok | warn | error), stamped with the node's clock."""
    st = DiagnosticStatus(name=name, hardware_id=hardware_id, level=LEVELS[level], message=message,
                          values=[KeyValue(key=str(k), value=str(v)) for k, v in values])
    arr = DiagnosticArray(status=[st])
    arr.header.stamp = node.get_clock().now().to_msg()
    return arr


def wall_timer(node, period_s: float, callback: Callable[[], None]):
    """A timer on the steady (wall) clock: health reports and watchdogs keep running while sim time stands
    still (lockstep waits, a paused sim), also when the node uses ``use_sim_time``."""
    return node.create_timer(period_s, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


class Timeline:
    """The newest message time a node has seen, and whether a new stamp means the time went back (a reset)."""

    def __init__(self) -> None:
        self.newest: float | None = None

    def jumped_back(self, t: float) -> bool:
        """True when ``t`` is older than the newest stamp seen (then the timeline restarts at ``t``)."""
        back = self.newest is not None and t < self.newest - TIME_JUMP_S
        self.newest = t if self.newest is None or back else max(self.newest, t)
        return back

    def reset(self) -> None:
        self.newest = None


def call_with_retry(client, request, timeout_s: float, retry_s: float, spin_once: Callable[[], None],
                    each_look: Callable[[], None] | None = None,
                    on_retry: Callable[[], None] | None = None) -> tuple[Any | None, int]:
    """(the first answer to ``request`` within ``timeout_s`` or None, the requests sent), sending it again every
    ``retry_s`` without one. For requests that may be repeated: Fast DDS drops a response whose way back to the
    client is not matched yet ("failed to send response (timeout)"), and ``wait_for_service`` /
    ``service_is_ready`` only say the request path is; no answer ever comes to that request. ``spin_once`` spins
    the client's node for at most a short while (e.g. 0.05 s); ``each_look`` runs before each look (it may
    raise); ``on_retry`` before each request sent again."""
    deadline = time.monotonic() + timeout_s
    futures = [client.call_async(request)]
    sent = time.monotonic()
    while time.monotonic() < deadline:
        if each_look is not None:
            each_look()
        done = next((f for f in futures if f.done()), None)
        if done is not None:
            return done.result(), len(futures)
        if time.monotonic() - sent >= retry_s:
            if on_retry is not None:
                on_retry()
            futures.append(client.call_async(request))
            sent = time.monotonic()
        spin_once()
    done = next((f for f in futures if f.done()), None)
    return (None if done is None else done.result()), len(futures)
