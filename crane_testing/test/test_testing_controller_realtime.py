"""Realtime mode over DDS: sim_node, estimator_node and controller_node on wall-clock time; the controller steps
on each estimate with the latest state (cmd stamped with the estimate's IMU stamp) and damps an initial swing."""
import math
import time

import pytest

pytest.importorskip("rclpy")

from crane_msgs.msg import AxisCommand, CraneState, SwayEstimate  # noqa: E402

pytestmark = [pytest.mark.dds, pytest.mark.alone]  # nodes on the wall clock: with nothing beside them


def _t(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_realtime_controller_damps_an_initial_swing(harness, ros):
    harness.start("crane_sim", "sim_node", params={"crane": "hoang_lab", "mode": "realtime",
                                                   "initial_sway_x": math.radians(5.0), "imu_rate": 100.0})
    harness.start("crane_estimator", "estimator_node", params={"crane": "hoang_lab", "mode": "realtime"})
    cmds = ros.collect(AxisCommand, "/crane/cmd", 1000)
    sways = ros.collect(SwayEstimate, "/crane/sway", 1000)
    truth = ros.collect(CraneState, "/crane/state_truth", 1000)
    # the swing is there before the controller starts (the realtime sim runs from its start)
    ros.spin_until(lambda: any(abs(m.sway_x) > math.radians(4.0) for m in truth), 60, "the initial 5 deg swing")
    # sway_timeout_s 1.5 s, not the default 0.3 s: this test is about the damping; the watchdog has its own test
    # (test_testing_controller_watchdog.py). In a suite run while the host stole 8 % of both vCPUs (~50 % in the
    # minute after it, /proc/stat), the estimates stopped for 0.3 s and the watchdog's FAULT held the swing
    harness.start("crane_controller", "controller_node", params={"crane": "hoang_lab", "mode": "realtime",
                                                                 "sway_timeout_s": 1.5})
    ros.spin_until(lambda: len(cmds) > 20, 60, "realtime cmds")
    t_start = _t(truth[-1])
    period = 2 * math.pi / math.sqrt(9.81 / 1.2)
    ros.spin_until(lambda: _t(truth[-1]) > t_start + 4 * period, 60, "four periods of sim time")
    late = [abs(m.sway_x) for m in truth if _t(m) > t_start + 3 * period]
    assert math.degrees(max(late)) < 0.2  # and is gone
    stamps = {_t(s) for s in sways}
    answered = [c for c in cmds if _t(c) in stamps]
    assert len(answered) > 0.8 * len(cmds)  # cmd stamps are estimate (IMU) stamps
    span = time.monotonic()
    n0 = len(cmds)
    ros.spin_for(1.0)
    rate = (len(cmds) - n0) / (time.monotonic() - span)
    assert rate < 1.5 / 0.01  # one step per 10 ms timer period at most (a slow machine steps less: not asserted)
