"""Benchmark: what one message and one timer callback cost in rclpy on this machine — the figures behind the idle
stack's choices (docs/performance.md "Idle stack"): the executor, and rclpy's Python message objects against
serialized messages (crane_description.cdr).

    ./crane shell -c "python benchmarks/bench_ros_message_cost.py [--seconds 10] [--rate 200]"

Prints CPU time (thread or process, not wall) per timer callback for the SingleThreadedExecutor and the
EventsExecutor (spun through ``spin_once`` and through ``spin_until_future_complete``), and per sensor_msgs/Imu
published (message object vs bytes) and taken (message object vs ``raw=True`` + the codec's decode) between two
processes at ``--rate`` Hz. Never fails.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

ROLE_ENV = "BENCH_MSG_COST_ROLE"


def _qos():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _executor(kind: str):
    if kind == "single":
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def _spin(ex, how: str, seconds: float) -> None:
    from rclpy.task import Future

    end = time.monotonic() + seconds
    if how == "spin_until_future_complete":
        ex.spin_until_future_complete(Future(), timeout_sec=seconds)
        return
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)


def timers(seconds: float) -> None:
    import rclpy
    from rclpy.clock import Clock, ClockType

    rclpy.init()
    for kind, how in (("single", "spin_once"), ("events", "spin_once"), ("events", "spin_until_future_complete")):
        node = rclpy.create_node(f"bench_timer_{kind}")
        ex = _executor(kind)
        ex.add_node(node)
        n = [0]
        node.create_timer(0.02, lambda: n.__setitem__(0, n[0] + 1), clock=Clock(clock_type=ClockType.STEADY_TIME))
        c0 = time.thread_time()
        _spin(ex, how, seconds)
        cpu = time.thread_time() - c0
        print(f"timer 50 Hz, {kind:6s} {how:27s} {n[0]:5d} callbacks, {1e6 * cpu / max(n[0], 1):6.0f} us CPU each",
              flush=True)
        ex.shutdown()
        node.destroy_node()
    rclpy.shutdown()


def subscriber(raw: bool, seconds: float) -> None:
    import rclpy
    from crane_description.cdr import Codec
    from sensor_msgs.msg import Imu

    rclpy.init()
    node = rclpy.create_node("bench_msg_sub")
    codec, n = Codec(Imu), [0]

    def on_msg(m) -> None:
        if raw:
            codec.decode(m)
        n[0] += 1
    node.create_subscription(Imu, "bench_imu", on_msg, _qos(), raw=raw)
    ex = _executor("events")
    ex.add_node(node)
    c0, p0 = time.thread_time(), time.process_time()
    _spin(ex, "spin_until_future_complete", seconds)
    print(f"  take {'raw + codec.decode' if raw else 'message object':20s} {n[0]:6d} messages, "
          f"{1e6 * (time.thread_time() - c0) / max(n[0], 1):5.0f} us CPU each (main thread), "
          f"{1e6 * (time.process_time() - p0) / max(n[0], 1):5.0f} us (process)", flush=True)
    rclpy.shutdown()


def publisher(as_bytes: bool, seconds: float, rate: float) -> None:
    import rclpy
    from crane_description.cdr import Codec
    from sensor_msgs.msg import Imu

    rclpy.init()
    node = rclpy.create_node("bench_msg_pub")
    pub = node.create_publisher(Imu, "bench_imu", _qos())
    time.sleep(1.5)  # discovery
    msg, codec = Imu(), Codec(Imu)
    msg.header.frame_id = "hook_imu"
    values = codec.flatten(msg)
    n, period, cpu = 0, 1.0 / rate, 0.0
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        c0 = time.thread_time()
        if as_bytes:
            values[0], values[28] = n, 0.001 * n
            pub.publish(codec.encode(values))
        else:
            msg.header.stamp.sec, msg.linear_acceleration.x = n, 0.001 * n
            pub.publish(msg)
        cpu += time.thread_time() - c0
        n += 1
        time.sleep(period)
    print(f"  publish {'bytes (codec.encode)' if as_bytes else 'message object':20s} {n:6d} messages, "
          f"{1e6 * cpu / n:5.0f} us CPU each (the publish call)", flush=True)
    rclpy.shutdown()


def main() -> None:
    role = os.environ.get(ROLE_ENV)
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--raw", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if role == "sub":
        return subscriber(args.raw, args.seconds)
    if role == "pub":
        return publisher(args.raw, args.seconds, args.rate)
    from crane_testing.harness import domain_for, release_domain

    domain = domain_for("bench_ros_message_cost")
    os.environ.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    try:
        timers(min(args.seconds, 5.0))
        for raw in (False, True):
            print(f"sensor_msgs/Imu at {args.rate:g} Hz between two processes, "
                  f"{'serialized' if raw else 'message objects'} (EventsExecutor):", flush=True)
            cmd = [sys.executable, __file__, "--seconds", str(args.seconds), "--rate", str(args.rate)]
            cmd += ["--raw"] if raw else []
            sub = subprocess.Popen(cmd[:3] + [str(args.seconds + 3.0)] + cmd[4:], env={**os.environ, ROLE_ENV: "sub"})
            time.sleep(0.5)
            subprocess.run(cmd, env={**os.environ, ROLE_ENV: "pub"}, check=False)
            sub.wait(timeout=60)
        print(f"(load average {os.getloadavg()[0]:.1f})")
    finally:
        release_domain(domain)


if __name__ == "__main__":
    main()
