"""``play`` — the player node: republish a recorded bag with its original timing (or a rate factor), a topic
selection and renames, optionally looping and publishing ``/clock``.

    ./crane run crane_bringup play --ros-args -p bag:=bags/demo/zvd -p topics:=/crane/hook/imu,/crane/joint_states

Messages go out as recorded (the serialized CDR bytes, no re-encoding), each topic with the durability its
recording offered (latched topics stay latched). Replaying ``hook/imu`` and ``joint_states`` into a fresh
``estimator_node`` re-estimates a run offline; ``order:=stamp`` plays by header stamp instead of receive time, so
the re-estimate does not depend on how loaded the recorder was (crane_bringup.play_order).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import yaml
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from crane_description.ros_params import declare_parameters, run_node

from . import bagio, msgdefs
from .msgconv import get_interface
from .play_order import play_order
from .params import PLAY_PARAMS


def _remaps(text: str) -> dict[str, str]:
    out = {}
    for item in (t.strip() for t in text.split(",") if t.strip()):
        src, sep, dst = item.partition(":=")
        if not sep or not src or not dst:
            raise ValueError(f"remap: expected FROM:=TO, got {item!r}")
        out[src] = dst
    return out


def _latched(path) -> set[str]:
    meta = Path(path) / "metadata.yaml"
    if not meta.is_file():
        return set()
    doc = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
    return {t["topic_metadata"]["name"] for t in doc.get("topics_with_message_count", [])
            if any(q.get("durability") == "transient_local" for q in t["topic_metadata"].get("offered_qos_profiles") or [])}


class PlayerNode(Node):
    def __init__(self) -> None:
        super().__init__("player")
        p = declare_parameters(self, PLAY_PARAMS)
        if not p["bag"]:
            raise ValueError("bag: give the bag directory to play (-p bag:=bags/<run>)")
        self.p = p
        self.remap = _remaps(p["remap"])
        wanted = {t.strip() for t in p["topics"].split(",") if t.strip()}
        try:
            msgs = list(bagio.iter_messages(p["bag"], wanted or None))
        except FileNotFoundError as exc:
            raise ValueError(f"bag: {exc}") from None
        if not msgs:
            raise ValueError(f"bag: no messages{' on ' + ', '.join(sorted(wanted)) if wanted else ''} in {p['bag']}")
        missing = wanted - {m.topic for m in msgs}
        if missing:
            raise ValueError(f"topics: not in the bag: {', '.join(sorted(missing))}")
        msgs.sort(key=lambda m: m.log_time_ns)  # file order is per chunk; log time = the recorded order
        try:
            if p["order"] == "stamp":
                for m in msgs:  # a bag written without its definitions: the type store's
                    m.schema = m.schema or msgdefs.msgdef(m.msgtype)
            idx, self.keys = play_order(msgs, p["order"])
        except (ValueError, KeyError) as exc:  # an unknown type; a stamped message too short for its stamp
            raise ValueError(f"bag: order stamp: {exc}") from None
        self.msgs = msgs = [msgs[i] for i in idx]
        latched = _latched(p["bag"])
        self.pubs = {}
        for m in msgs:
            if m.topic in self.pubs:
                continue
            durable = m.topic in latched
            # 1000 deep for every topic, latched ones too: the loop's data topics are transient-local (the live
            # writers keep deep histories), and a reliable writer only 10 deep overwrote samples a starved reader
            # had not acknowledged yet (a replay at rate 2 lost IMU samples under load; the estimator then waited)
            qos = QoSProfile(depth=1000,
                             reliability=ReliabilityPolicy.RELIABLE if p["qos_reliable"] else ReliabilityPolicy.BEST_EFFORT,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if durable else DurabilityPolicy.VOLATILE)
            self.pubs[m.topic] = self.create_publisher(get_interface(m.msgtype), self.remap.get(m.topic, m.topic), qos)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if p["clock"] else None
        self.index = 0
        self.t0_bag = self.keys[0]
        self.t0_wall: float | None = None
        self.created = time.monotonic()
        self.last_clock = 0.0
        self.played = 0
        self.create_timer(0.001, self._tick)
        self.get_logger().info(f"playing {len(msgs)} messages on {len(self.pubs)} topics from {p['bag']} "
                               f"at rate {p['rate']}, in {p['order']} order")

    def _ready(self) -> bool:
        if time.monotonic() - self.created < self.p["start_delay_s"]:
            return False
        need = self.p["wait_for_subscribers"]
        if need and time.monotonic() - self.created < self.p["wait_timeout_s"]:
            return all(pub.get_subscription_count() >= need for pub in self.pubs.values())
        return True

    def _tick(self) -> None:
        if self.t0_wall is None:
            if not self._ready():
                return
            self.t0_wall = time.monotonic()
        elapsed_bag_ns = (time.monotonic() - self.t0_wall) * self.p["rate"] * 1e9
        while self.index < len(self.msgs) and self.keys[self.index] - self.t0_bag <= elapsed_bag_ns:
            m = self.msgs[self.index]
            self.pubs[m.topic].publish(m.data)
            self.index += 1
            self.played += 1
        if self.clock_pub is not None and time.monotonic() - self.last_clock >= 1.0 / (self.p["clock_rate"] * self.p["rate"]):
            ns = self.t0_bag + int(min(elapsed_bag_ns, self.keys[-1] - self.t0_bag))
            c = Clock()
            c.clock.sec, c.clock.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
            self.clock_pub.publish(c)
            self.last_clock = time.monotonic()
        if self.index >= len(self.msgs):
            if self.p["loop"]:
                self.index, self.t0_wall = 0, time.monotonic()
            elif self.p["exit_when_done"]:
                self.get_logger().info(f"played {self.played} messages")
                raise SystemExit(0)


def main(argv: list[str] | None = None) -> int:
    return run_node(PLAY_PARAMS, PlayerNode, argv, executor="single")


if __name__ == "__main__":
    sys.exit(main())
