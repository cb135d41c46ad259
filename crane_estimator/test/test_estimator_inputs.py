"""Bad input to the estimator core is counted, never raised: NaN/inf, stamps backwards or repeated, another
frame, missing covariances, outliers (gate), IMU silence (invalid + growing covariance) and recovery."""
import math

import numpy as np
import pytest
from crane_description import load

from crane_estimator.core import Estimator, config_for_crane

G = 9.81
COV = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]


def _swing(t, amp=0.05, w=math.sqrt(9.81 / 1.2)):
    """Ideal hook IMU of a free single pendulum (f_t = 0 at the hook point, h neglected)."""
    rate = -amp * w * math.sin(w * t)
    return (0.0, 0.0, G), (0.0, -rate, 0.0)


@pytest.fixture
def est():
    cfg = config_for_crane(load("hoang_lab"), method="pendulum", converge_time_s=0.2, latency_s=0.0)
    e = Estimator(cfg)
    e.joints(0.0, ["trolley"], [0.0])
    return e


def _feed(e, t0, n, dt=0.005):
    out = []
    for k in range(n):
        t = t0 + k * dt
        a, w = _swing(t)
        out.append(e.imu(t, a, w, "hook_imu", COV, COV))
    return out


def test_nan_inf_backwards_repeated_frame_are_counted(est):
    good = _feed(est, 0.005, 100)
    assert all(g is not None for g in good) and good[-1].valid
    t = 0.5
    assert est.imu(t + 0.005, (math.nan, 0, G), (0, 0, 0), "hook_imu") is None
    assert est.imu(t + 0.010, (0, 0, G), (0, math.inf, 0), "hook_imu") is None
    assert est.imu(t - 0.100, (0, 0, G), (0, 0, 0), "hook_imu") is None  # backwards
    assert est.imu(good[-1].stamp, (0, 0, G), (0, 0, 0), "hook_imu") is None  # repeated
    assert est.imu(t + 0.015, (0, 0, G), (0, 0, 0), "base_link") is None  # another frame
    c = est.counts
    assert (c["non_finite"], c["stamp_backwards"], c["stamp_repeated"], c["wrong_frame"]) == (2, 1, 1, 1)
    after = _feed(est, t + 0.02, 50)  # keeps working
    assert all(a is not None and np.all(np.isfinite(a.sway)) for a in after)


def test_missing_covariance_falls_back_to_the_imu_class(est):
    for cov in ([-1.0] + [0.0] * 8, [0.0] * 9):
        assert est.imu((est.last_stamp or 0) + 0.005, (0, 0, G), (0, 0, 0), "hook_imu", cov, cov) is not None
    assert est.counts["missing_covariance"] == 4  # accel and gyro, twice


def test_outlier_gyro_spike_is_gated(est):
    _feed(est, 0.005, 200)
    before = est.pend.x.copy()
    t = est.last_stamp + 0.005
    a, w = _swing(t)
    e = est.imu(t, a, (w[0], w[1] + 5.0, w[2]), "hook_imu", COV, COV)  # a 5 rad/s spike
    assert e is not None and est.counts["rejected_outliers"] >= 1
    assert abs(est.pend.x[0, 1] - before[0, 1]) < 0.05  # the spike did not enter the rate


def test_silence_invalidates_grows_covariance_and_recovers(est):
    last = _feed(est, 0.005, 200)[-1]
    assert last.valid
    assert est.check_timeout(last.stamp + 0.1) is None  # within imu_timeout_s (0.2 s)
    e1 = est.check_timeout(last.stamp + 0.5)
    e2 = est.check_timeout(last.stamp + 1.0)
    assert e1 is not None and not e1.valid and "no imu" in e1.status
    assert e2.covariance[0, 0] > e1.covariance[0, 0] > last.covariance[0, 0]
    assert est.counts["timeouts"] == 1  # one silence, one count
    back = _feed(est, last.stamp + 1.005, 100)
    assert not back[0].valid and back[-1].valid  # converging, then valid again
    assert back[-1].covariance[0, 0] < e2.covariance[0, 0]
