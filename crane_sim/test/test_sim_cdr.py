"""crane_description.cdr against rclpy's own serialization, for every loop message type the nodes publish or take
serialized (sim_node, estimator_node, controller_node), and sim_node's serialized state messages against its
message objects. Library level: no DDS."""
from __future__ import annotations

import math
import random

import pytest
from crane_description.cdr import Codec
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import MarkerArray

from crane_msgs.msg import AxisCommand, ControllerStatus, CraneState, SwayEstimate
from crane_sim.sim_messages import StateMessages
from crane_sim.simulator import CraneSimulator, SimConfig

TYPES = (Imu, JointState, AxisCommand, CraneState, SwayEstimate, ControllerStatus, Clock)


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b and type(a) is type(b)


def _random_message(msg_type, r: random.Random):
    """A message with every leaf set: numbers (NaN and inf among them), strings of every length mod 4 (and
    non-ASCII), sequences empty or not."""
    codec = Codec(msg_type)
    m = msg_type()
    for name in codec.names:
        *path, leaf = name.split(".")
        obj = m
        for part in path:
            obj = getattr(obj, part)
        field, _, idx = leaf.partition("[")
        cur = getattr(obj, field)
        value = cur[int(idx[:-1])] if idx else cur
        if isinstance(value, bool):
            new = r.random() < 0.5
        elif isinstance(value, int):
            new = r.randint(0, 200)
        elif isinstance(value, float) or hasattr(value, "dtype"):
            new = r.choice([r.uniform(-1e3, 1e3), 0.0, -0.0, float("nan"), float("inf"), 1e-300])
        elif isinstance(value, str):
            new = r.choice(["", "a", "ab", "abc", "abcd", "hook_imu", "größe"])
        elif name.endswith("name"):
            new = [r.choice(["trolley", "bridge", "hoist", "x"]) for _ in range(r.randint(0, 3))]
        else:
            new = [r.uniform(-5, 5) for _ in range(r.randint(0, 3))]
        if idx:
            cur[int(idx[:-1])] = new
        else:
            setattr(obj, field, new)
    return m


@pytest.mark.parametrize("msg_type", TYPES, ids=lambda t: t.__name__)
def test_codec_matches_rclpy_serialization(msg_type):
    codec, r = Codec(msg_type), random.Random(7)
    for _ in range(60):
        m = _random_message(msg_type, r)
        values = codec.flatten(m)
        assert len(values) == len(codec.names)
        decoded = codec.decode(serialize_message(m))  # what rclpy sends, read by the codec
        assert all(_same(a, b) for a, b in zip(decoded, values)), (msg_type.__name__, decoded, values)
        back = codec.flatten(deserialize_message(codec.encode(values), msg_type))  # what the codec sends, read
        assert all(_same(a, b) for a, b in zip(back, values)), (msg_type.__name__, back, values)  # by rclpy


def test_codec_names_and_errors():
    assert Codec(Clock).names == ["clock.sec", "clock.nanosec"]
    imu = Codec(Imu).names
    assert imu[:3] == ["header.stamp.sec", "header.stamp.nanosec", "header.frame_id"]
    assert imu.index("linear_acceleration_covariance[8]") == len(imu) - 1
    with pytest.raises(TypeError, match="sequences of visualization_msgs/Marker"):
        Codec(MarkerArray)
    with pytest.raises(ValueError, match="2 values expected, got 1"):
        Codec(Clock).encode([1])
    big_endian = b"\x00\x00\x00\x00" + serialize_message(Clock())[4:]  # another encapsulation: rclpy decodes it
    assert Codec(Clock).decode(big_endian) == [0, 0]


def test_sim_serialized_state_equals_the_message_objects():
    sim = CraneSimulator(SimConfig(crane="hoang_lab", control_period=0.02))
    msgs = StateMessages(sim, "world")
    sim.command("force", {"trolley": 1.5})
    samples = [s for _ in range(5) for s in sim.step().imu]
    assert len(samples) == 20  # 200 Hz IMU, 20 ms steps
    imu = [(msgs.imu_bytes(s), Codec(Imu).flatten(msgs.imu(s, _stamp(s.stamp)))) for s in samples[-2:]]
    assert imu[0][1][1] != imu[1][1][1]  # two stamps
    for raw, values in imu:
        assert Codec(Imu).flatten(deserialize_message(raw, Imu)) == values
    pairs = []
    pairs += [(msgs.joints_bytes(sim.t), msgs.joints(_stamp(sim.t))), (msgs.truth_bytes(sim.t), msgs.truth(
        _stamp(sim.t))), (msgs.clock_bytes(sim.t), Clock(clock=_stamp(sim.t)))]
    for raw, obj in pairs:  # (the message objects are refilled per call: compare each at once)
        codec = Codec(type(obj))
        assert codec.flatten(deserialize_message(raw, type(obj))) == codec.flatten(obj), type(obj).__name__


def _stamp(t: float):
    from crane_description.ros_common import to_stamp

    return to_stamp(t)
