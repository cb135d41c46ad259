"""estimator_node over DDS with IMU and joint messages published by the test (reliable + transient-local like
sim_node's), ``publish:=sample``: one sway per accepted sample with the
IMU stamp, every bad input counted in /diagnostics, silence in message time -> invalid + warning, recovery; bad
parameters exit 2. (The per-step protocol is tested with sim_node in test_estimator_sim.py.)"""
import math

import pytest

pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

from crane_msgs.msg import SwayEstimate  # noqa: E402

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
IMU_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

pytestmark = pytest.mark.dds
DT = 0.005
W = math.sqrt(9.81 / 1.2)


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _set_stamp(header, t):
    ns = int(round(t * 1e9))
    header.stamp.sec, header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000


def _imu(t, frame="hook_imu", cov=1e-4, spike=0.0, bad=None):
    m = Imu()
    _set_stamp(m.header, t)
    m.header.frame_id = frame
    m.orientation_covariance[0] = -1.0
    m.linear_acceleration.z = 9.81
    m.angular_velocity.y = 0.05 * W * math.sin(W * t) + spike  # a 0.05 rad free swing
    if bad == "nan":
        m.linear_acceleration.x = math.nan
    if bad == "inf":
        m.angular_velocity.x = math.inf
    m.linear_acceleration_covariance = [cov, 0.0, 0.0, 0.0, cov, 0.0, 0.0, 0.0, cov]
    m.angular_velocity_covariance = [cov, 0.0, 0.0, 0.0, cov, 0.0, 0.0, 0.0, cov]
    return m


@pytest.fixture(scope="module")
def node(harness, ros):
    proc = harness.start("crane_estimator", "estimator_node", params={
        "crane": "hoang_lab", "imu_latency_s": 0.0, "converge_time_s": 0.2, "imu_timeout_s": 0.3,
        "diagnostics_period_s": 0.3, "publish": "sample", "hold_for_joints": False})
    sway = ros.collect(SwayEstimate, "/crane/sway", 1000)
    diags = ros.collect(DiagnosticArray, "/diagnostics", 50)
    imu_pub = ros.node.create_publisher(Imu, "/crane/hook/imu", IMU_QOS)  # as sim_node's
    js_pub = ros.node.create_publisher(JointState, "/crane/joint_states", STATE_QOS)  # as sim_node (latched)
    ros.spin_until(lambda: imu_pub.get_subscription_count() > 0 and js_pub.get_subscription_count() > 0
                   and ros.node.count_publishers("/crane/sway") > 0, 30, "estimator_node")
    return proc, sway, diags, imu_pub, js_pub


def _values(diags, key_needed):
    """The first (oldest) estimator status whose values satisfy ``key_needed``."""
    for d in diags:
        for st in d.status:
            if st.name.startswith("crane_estimator"):
                vals = {kv.key: kv.value for kv in st.values}
                if key_needed(vals):
                    return st, vals
    return None


def _joints(js_pub, t):
    m = JointState(name=["trolley"], position=[0.0], velocity=[0.0])
    _set_stamp(m.header, t)
    js_pub.publish(m)


def _publish_good(ros, pub, sway, t0, n):
    start = len(sway)
    for k in range(n):
        pub.publish(_imu(t0 + k * DT))
        if k % 20 == 19:
            ros.spin_for(0.0)
    ros.spin_until(lambda: len(sway) >= start + n, 20, f"{n} sway estimates")
    return sway[start:]


def test_one_estimate_per_sample_with_the_imu_stamp(ros, node):
    _, sway, _, imu_pub, js_pub = node
    _joints(js_pub, 0.0)
    got = _publish_good(ros, imu_pub, sway, DT, 200)
    assert [_ns(m.header.stamp) for m in got] == [int(round((k + 1) * DT * 1e9)) for k in range(200)]
    last = got[-1]
    assert last.valid and last.status == "ok"
    assert len(last.covariance) == 16 and last.covariance[0] > 0 and last.covariance[10] > 0
    assert last.rope_length == pytest.approx(1.2) and last.natural_frequency == pytest.approx(W, rel=1e-6)
    # a free swing of 0.05 rad: the rate estimate follows the gyro (sway_x' = -omega_y)
    t = 200 * DT
    assert last.sway_x_rate == pytest.approx(-0.05 * W * math.sin(W * t), abs=0.01)


def test_bad_inputs_are_counted_in_diagnostics(ros, node):
    proc, sway, diags, imu_pub, _ = node
    t = 1.5
    start = len(sway)
    for m in (_imu(t, bad="nan"), _imu(t + DT, bad="inf"), _imu(0.2), _imu(t - DT),  # backwards; repeated next
              _imu(t - DT), _imu(t + 2 * DT, frame="base_link"), _imu(t + 3 * DT, cov=-1.0),
              _imu(t + 4 * DT, cov=0.0), _imu(t + 5 * DT, spike=5.0)):
        imu_pub.publish(m)
    # accepted: t - DT (first), the two missing-covariance samples and the outlier (published, gated update)
    ros.spin_until(lambda: len(sway) >= start + 4, 20, "the accepted samples")
    found = []
    ros.spin_until(lambda: found.append(_values(diags, lambda v: v.get("wrong_frame") == "1"
                                                 and v.get("rejected_outliers") != "0")) or found[-1], 20,
                   "diagnostics with the rejections")
    st, v = found[-1]
    assert (v["non_finite"], v["stamp_backwards"], v["stamp_repeated"], v["wrong_frame"]) == ("2", "1", "1", "1")
    assert int(v["missing_covariance"]) >= 4 and int(v["rejected_outliers"]) >= 1
    assert int(v["rejected_samples"]) == 5 and v["state"] == "running"
    assert {"update_rate_hz", "mean_nis", "processed", "published"} <= set(v)
    assert st.level == DiagnosticStatus.WARN  # samples were rejected in this period
    assert len(sway) == start + 4 and proc.alive()


def test_silence_invalidates_then_recovers(ros, node):
    proc, sway, _, imu_pub, js_pub = node
    t0 = 2.0
    _publish_good(ros, imu_pub, sway, t0, 100)
    t_last = t0 + 99 * DT
    start = len(sway)
    _joints(js_pub, t_last + 0.5)  # message time moves on without IMU samples (a dropout)
    ros.spin_until(lambda: any(not m.valid for m in sway[start:]), 20, "an invalid estimate")
    bad = [m for m in sway[start:] if not m.valid][0]
    assert "no imu" in bad.status and bad.covariance[0] > sway[start - 1].covariance[0]
    got = _publish_good(ros, imu_pub, sway, t_last + 0.6, 100)
    assert not got[0].valid and got[0].status == "converging"
    assert got[-1].valid
    ros.spin_until(lambda: "estimate invalid" in proc.log(), 10, "the timeout warning in the log")


def test_invalid_parameter_exits_2(harness):
    for params, name in (({"method": "kalman"}, "method"), ({"imu_timeout_s": -1.0}, "imu_timeout_s"),
                         ({"publish": "often"}, "publish"),
                         ({"crane": "no_such_crane"}, "crane")):
        p = harness.start("crane_estimator", "estimator_node", params=params, name=f"bad-{name}")
        assert harness.wait_exit(p, 60) == 2
        assert name in p.log() and "Traceback" not in p.log()
    # identify_rope where the rope cannot be identified: a hook block (double pendulum), the quaternion filter
    for params, why in (({"crane": "industrial_overhead_5t", "identify_rope": True}, "a hook block"),
                        ({"crane": "hoang_lab", "identify_rope": True, "method": "quaternion"},
                         "estimator 'quaternion'")):
        p = harness.start("crane_estimator", "estimator_node", params=params, name="bad-identify_rope")
        assert harness.wait_exit(p, 60) == 2
        assert "identify_rope: needs the pendulum estimator" in p.log() and why in p.log(), p.log()
        assert "Traceback" not in p.log()
