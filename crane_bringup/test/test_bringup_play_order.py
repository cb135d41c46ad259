"""crane_bringup.play_order (ROS-free): the player's ``order:=stamp`` puts a bag back into the order the plant
produced its messages in, whatever the recorder's per-topic receive skew was."""
from __future__ import annotations

import pytest

from crane_bringup import bagio, msgdefs
from crane_bringup.play_order import first_field, leading_stamp_ns, play_keys, play_order

NS = 1_000_000_000


def test_first_field_skips_constants_and_comments():
    assert first_field(msgdefs.msgdef("sensor_msgs/msg/Imu")) == ("std_msgs/Header", "header")
    assert first_field(msgdefs.msgdef("crane_msgs/msg/AxisCommand")) == ("std_msgs/Header", "header")  # after MODE_*
    assert first_field(msgdefs.msgdef("rosgraph_msgs/msg/Clock")) == ("builtin_interfaces/Time", "clock")
    assert first_field(msgdefs.msgdef("std_msgs/msg/String")) == ("string", "data")
    assert first_field("# only a comment\nint32 A=1\n") is None


def _imu(t_ns: int) -> bytes:
    m = msgdefs.typestore().types["sensor_msgs/msg/Imu"]
    store = msgdefs.typestore()
    hdr = store.types["std_msgs/msg/Header"](stamp=store.types["builtin_interfaces/msg/Time"](
        sec=t_ns // NS, nanosec=t_ns % NS), frame_id="hook")
    import numpy as np
    q = store.types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    v = store.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=9.81)
    z9 = np.zeros(9)
    return msgdefs.serialize(m(header=hdr, orientation=q, orientation_covariance=z9, angular_velocity=v,
                               angular_velocity_covariance=z9, linear_acceleration=v,
                               linear_acceleration_covariance=z9), "sensor_msgs/msg/Imu")


def _msg(topic: str, msgtype: str, log_ns: int, data: bytes) -> bagio.BagMessage:
    return bagio.BagMessage(topic, msgtype, log_ns, data, msgdefs.msgdef(msgtype))


def test_leading_stamp_reads_the_header_of_real_cdr():
    assert leading_stamp_ns(_imu(3 * NS + 250)) == 3 * NS + 250
    with pytest.raises(ValueError, match="12 bytes"):
        leading_stamp_ns(b"\x00\x01\x00\x00")


def test_stamp_order_undoes_a_receive_skew_and_log_order_keeps_it():
    """The recorder received the IMU of 1.0-1.4 s before the joints of 0.0-0.4 s (its readers drifted apart);
    a String (no stamp) recorded between them stays behind the stamped message it came after."""
    string = msgdefs.typestore().types["std_msgs/msg/String"]
    msgs = [_msg("/imu", "sensor_msgs/msg/Imu", 100 + k, _imu(NS + k * NS // 10)) for k in range(5)]
    msgs.append(_msg("/note", "std_msgs/msg/String", 106, msgdefs.serialize(string(data="x"), "std_msgs/msg/String")))
    msgs += [_msg("/imu", "sensor_msgs/msg/Imu", 110 + k, _imu(k * NS // 10)) for k in range(5)]
    idx, keys = play_order(msgs, "stamp")
    assert [msgs[i].topic for i in idx][:5] == ["/imu"] * 5
    assert keys == sorted(keys)
    assert [leading_stamp_ns(msgs[i].data) for i in idx[:5]] == [k * NS // 10 for k in range(5)]
    note = [i for i in idx].index(5)
    assert keys[note] == NS + 4 * NS // 10  # the stamp of the message recorded before it
    log_idx, log_keys = play_order(msgs, "log")
    assert log_idx == list(range(len(msgs))) and log_keys == [m.log_time_ns for m in msgs]


def test_unstamped_messages_before_the_first_stamp_take_it_and_a_zero_wall_clock_stamp_counts_as_none():
    string = msgdefs.typestore().types["std_msgs/msg/String"]
    s = msgdefs.serialize(string(data="hello"), "std_msgs/msg/String")
    wall = 1_797_000_000 * NS  # a realtime bag: wall-clock stamps
    msgs = [_msg("/note", "std_msgs/msg/String", 1, s), _msg("/imu", "sensor_msgs/msg/Imu", 2, _imu(wall)),
            _msg("/imu", "sensor_msgs/msg/Imu", 3, _imu(0)), _msg("/imu", "sensor_msgs/msg/Imu", 4, _imu(wall + 5))]
    assert play_keys(msgs, "stamp") == [wall, wall, wall, wall + 5]  # no key of 0: the player would wait 57 years


def test_unknown_order_is_refused():
    with pytest.raises(ValueError, match="order must be one of log, stamp"):
        play_keys([], "time")
