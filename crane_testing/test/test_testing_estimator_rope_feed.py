"""estimator_node's rope identification path (crane_estimator.rope_id.RopeFeed on a real Estimator, fed in the
node's order: a step's joint readings, then its IMU samples — hold_for_joints) on crane_sim data whose rope is
20 % longer than the description says: the rope is found within 3 %, the EKF takes it, and its sway error
against the plant's truth drops below that of the EKF left on the description's rope."""
import math

import numpy as np
import pytest

from crane_estimator.core import Estimator, config_for_crane
from crane_estimator.rope_id import RopeFeed
from crane_testing.estimator_scenario import Move, Scenario, record


def _run(rec, feed: bool):
    cfg = config_for_crane(rec.crane)
    est = Estimator(cfg)
    rope_feed = RopeFeed(rec.crane) if feed else None
    acc_var, gyro_var = rec.imu_cov
    cov_a, cov_g = [acc_var, 0, 0, 0, acc_var, 0, 0, 0, acc_var], [gyro_var, 0, 0, 0, gyro_var, 0, 0, 0, gyro_var]
    out, held, applied_at = [], [], None
    for ev in rec.events:
        if ev[0] == "imu":
            held.append(ev[1])
            continue
        _, t, names, pos = ev
        est.joints(t, names, pos)
        for s in held:
            e = est.imu(s.stamp, s.accel, s.gyro, cfg.frame_id, cov_a, cov_g)
            if e is not None:
                out.append(e)
                if rope_feed is not None and rope_feed.sample(est, s.stamp, s.accel, s.gyro) is not None:
                    applied_at = applied_at or s.stamp
        held = []
    return est, rope_feed, out, applied_at


def _sway_rms(rec, estimates, t0):
    truth = np.interp([e.stamp for e in estimates], rec.truth_t, rec.truth["sway_x"])
    err = [e.sway[0] - x for e, x in zip(estimates, truth) if e.stamp >= t0 and e.valid]
    return math.sqrt(sum(d * d for d in err) / len(err))


@pytest.fixture(scope="module")
def long_rope():
    told = 1.2  # hoang_lab's description
    return record(Scenario("hoang_lab", duration=12.0, moves=(Move(0.5, 3.3, 0.6, 0.0),),
                           sim={"rope_length": 1.2 * told, "imu_noise": True})), told


def test_the_node_path_identifies_the_longer_rope_and_the_ekf_takes_it(long_rope):
    rec, told = long_rope
    est, feed, estimates, applied_at = _run(rec, feed=True)
    assert feed.applied == pytest.approx(1.2 * told, rel=0.03), (feed.applied, feed.rid.taken, feed.rid.windows)
    assert applied_at is not None and applied_at < 8.0
    assert est.pend.rope_length == feed.applied
    assert estimates[-1].rope_length == pytest.approx(feed.applied)  # what the estimate carries to the controller
    _, _, plain, _ = _run(rec, feed=False)
    assert plain[-1].rope_length == pytest.approx(told)
    fed, left = _sway_rms(rec, estimates, applied_at + 1.0), _sway_rms(rec, plain, applied_at + 1.0)
    assert fed < 0.7 * left, (math.degrees(fed), math.degrees(left))


def test_on_the_described_rope_nothing_is_applied():
    rec = record(Scenario("hoang_lab", duration=8.0, moves=(Move(0.5, 3.3, 0.6, 0.0),), sim={"imu_noise": True}))
    _, feed, estimates, applied_at = _run(rec, feed=True)
    assert applied_at is None and feed.applied is None and feed.rid.taken >= 1  # windows taken, within 3 %
    assert estimates[-1].rope_length == pytest.approx(1.2)
