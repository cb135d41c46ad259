"""The compiled per-sample step of the pendulum EKF (crane_estimator.pendulum_c) against the numpy reference
(``PendulumEKF(..., backend="numpy")``) through the whole Estimator, on a swinging pendulum integrated here
(no simulator: the estimator's tests do not depend on crane_sim): every estimate, covariance, NIS, disturbance
and counter agrees to 1e-9 (rounding differences only: the kernels sum in another order; measured ≤ 4e-15)."""
import math

import numpy as np
import pytest
from crane_description import load

from crane_estimator.core import Estimator, config_for_crane
from crane_estimator.pendulum import PendulumEKF


def _swing(crane, seconds: float = 12.0, hoist_rate: float = 0.0):
    """A trolley move (0.4 m/s² for 1.5 s, coast, brake) of a pendulum with the crane's rope, a 1 − cos gust
    on the load from 6 s, the hook IMU's gyro and tangential specific force with white noise and two outliers,
    and the joints at 50 Hz: (imu samples (t, accel, gyro), joint readings (t, names, positions))."""
    g, l0, h, rate = crane.gravity, crane.rope.length, crane.imu.offset[2], crane.imu.rate
    rng = np.random.default_rng(21)
    dt = 1.0 / rate

    def acc(t):
        return 0.4 if t < 1.5 else (-0.4 if 4.0 <= t < 5.5 else 0.0)

    def gust(t):  # force per unit load mass, m/s²
        return 0.5 * 0.4 * (1 - math.cos(2 * math.pi * (t - 6.0))) if 6.0 <= t <= 7.0 else 0.0

    th, w, x, v = 0.02, 0.0, 0.0, 0.0
    imu, joints = [], []
    for k in range(int(seconds * rate)):
        t = k * dt
        l = l0 + hoist_rate * t
        a, u = acc(t), gust(t)
        wdd = -(g * math.sin(th) + (a - u) * math.cos(th)) / l - 2 * hoist_rate / l * w
        ft = (h / l) * (a * math.cos(th) + g * math.sin(th)) + ((l - h) / l) * u * math.cos(th)
        f = [ft + rng.normal(0, 0.01), 0.003 + rng.normal(0, 0.01), g + rng.normal(0, 0.01)]
        gy = [rng.normal(0, 1e-3), -w + rng.normal(0, 1e-3), 0.0]
        if k in (700, 1400):
            f[0] += 5.0  # outliers for the gate
        imu.append((t + dt, f, gy))  # stamped one sample later: the IMU's output latency
        if k % max(1, int(rate / 50)) == 0:
            names, pos = ["trolley", "bridge"], [x, 0.0]
            if hoist_rate:
                names, pos = names + ["hoist"], pos + [l]
            joints.append((t, names, [math.floor(p / 1e-4) * 1e-4 for p in pos]))
        th, w = th + w * dt + 0.5 * wdd * dt * dt, w + wdd * dt
        x, v = x + v * dt + 0.5 * a * dt * dt, v + a * dt
    return imu, joints


def _estimates(crane, backend: str, imu, joints, **cfg):
    est = Estimator(config_for_crane(crane, **cfg))
    est.pend = PendulumEKF(est.cfg.pendulum, backend=backend)
    out, j = [], 0
    for t, f, gy in imu:
        while j < len(joints) and joints[j][0] <= t:
            est.joints(*joints[j])
            j += 1
        e = est.imu(t, f, gy, crane.imu.frame_id)
        if e is not None:
            out.append(e)
    return out, est


@pytest.mark.parametrize("crane_name, cfg, hoist", [("hoang_lab", {}, 0.0), ("industrial_overhead_5t", {}, 0.0),
                                                    ("yusop_lab", {}, 0.05)],
                         ids=["single", "double", "hoisting"])
def test_compiled_step_equals_the_numpy_reference(crane_name, cfg, hoist):
    if not PendulumEKF(config_for_crane(load(crane_name)).pendulum).compiled:
        pytest.skip("no C compiler: the estimator runs the numpy reference only")
    crane = load(crane_name)
    imu, joints = _swing(crane, hoist_rate=hoist)
    fast, ef = _estimates(crane, "auto", imu, joints, **cfg)
    ref, er = _estimates(crane, "numpy", imu, joints, **cfg)
    assert ef.pend.compiled and not er.pend.compiled
    assert len(fast) == len(ref) == len(imu)
    assert max(abs(e.sway[0]) for e in ref) > math.radians(1.0)  # a real swing, estimated
    tol = 1e-9
    for a, b in zip(fast, ref):
        assert a.stamp == b.stamp and a.valid == b.valid and a.status == b.status
        for f in ("sway", "rate", "covariance", "disturbance", "load_sway", "load_rate"):
            va, vb = getattr(a, f), getattr(b, f)
            assert (va is None) == (vb is None), f
            if va is not None:
                assert np.max(np.abs(va - vb)) <= tol, f
        assert a.nis == pytest.approx(b.nis, rel=1e-9, abs=tol)
        assert a.rope_length == pytest.approx(b.rope_length, rel=1e-9)
        assert a.natural_frequency == pytest.approx(b.natural_frequency, rel=1e-9)
    assert ef.counts == er.counts and ef.counts["rejected_outliers"] >= 1  # the gate took the same decisions
    assert np.max(np.abs(ef.pend.x - er.pend.x)) <= tol and np.max(np.abs(ef.pend.P - er.pend.P)) <= tol


def test_unknown_backend_is_refused():
    with pytest.raises(ValueError, match="backend"):
        PendulumEKF(config_for_crane(load("hoang_lab")).pendulum, backend="fortran")


def _faulty_stream(crane, hoist_rate: float):
    """:func:`_swing` with what takes the special paths: a NaN sample, a repeated stamp, a 0.5 s silence, a
    burst of absurd specific forces that makes the filter diverge."""
    imu, joints = _swing(crane, hoist_rate=hoist_rate)
    imu = [(t, list(f), list(g)) for t, f, g in imu]
    imu[300][1][0] = math.nan
    imu[501] = (imu[500][0], imu[501][1], imu[501][2])  # the stamp of the sample before: repeated
    for k in range(900, 906):
        imu[k][1][0] += 1e4
    rate = crane.imu.rate
    imu = [s for s in imu if not 6.0 <= s[0] < 6.5]  # silence
    return imu, joints, rate


def _grouped(crane, imu, joints, rate, batch: bool, size: int = 5):
    """The stream in steps of ``size`` sample slots (joints up to the step's end first, a silence check at its
    end): the last estimate of each step through :meth:`Estimator.imu_batch` or :meth:`Estimator.imu`."""
    est = Estimator(config_for_crane(crane))
    out, j, k = [], 0, 0
    t_end = imu[-1][0]
    step = 0
    while k < len(imu):
        t1 = (step + 1) * size / rate + 1e-9
        group = []
        while k < len(imu) and imu[k][0] <= t1:
            group.append(imu[k])
            k += 1
        while j < len(joints) and joints[j][0] <= t1:
            est.joints(*joints[j])
            j += 1
        frame = "other_frame" if step == 40 else crane.imu.frame_id
        if batch:
            e = est.imu_batch([s[0] for s in group], [s[1] for s in group], [s[2] for s in group], frame)
        else:
            e = None
            for s in group:
                e = est.imu(s[0], s[1], s[2], frame) or e
        out.append((e, est.check_timeout(min(t1, t_end))))
        step += 1
    return out, est


@pytest.mark.parametrize("crane_name, hoist", [("hoang_lab", 0.0), ("industrial_overhead_5t", 0.0),
                                               ("yusop_lab", 0.05)], ids=["single", "double", "hoisting"])
def test_batch_of_a_step_equals_the_samples_one_by_one(crane_name, hoist):
    """Estimator.imu_batch (one compiled call per run of ordinary samples, one Estimate per step) against
    Estimator.imu per sample: the same last estimate of every step, bit for bit, the same counters and filter."""
    crane = load(crane_name)
    if not PendulumEKF(config_for_crane(crane).pendulum).compiled:
        pytest.skip("no C compiler: imu_batch is imu per sample")
    imu, joints, rate = _faulty_stream(crane, hoist)
    fast, ef = _grouped(crane, imu, joints, rate, batch=True)
    ref, er = _grouped(crane, imu, joints, rate, batch=False)
    assert len(fast) == len(ref)
    for (a, ta), (b, tb) in zip(fast, ref):
        for x, y in ((a, b), (ta, tb)):
            assert (x is None) == (y is None)
            if x is None:
                continue
            for f in x.__dataclass_fields__:
                va, vb = getattr(x, f), getattr(y, f)
                if isinstance(va, np.ndarray) or isinstance(vb, np.ndarray):
                    assert np.array_equal(va, vb), f
                else:
                    assert va == vb, f
    for k in ("non_finite", "stamp_repeated", "wrong_frame", "timeouts", "divergences", "rejected_outliers"):
        assert er.counts[k] >= 1, k  # every special path was taken
    assert ef.counts == er.counts
    assert (ef.nis_sum, ef.nis_n) == (er.nis_sum, er.nis_n)
    assert np.array_equal(ef.pend.x, er.pend.x) and np.array_equal(ef.pend.P, er.pend.P)


def test_tracker_floats_equal_the_numpy_form(monkeypatch):
    """The encoder tracker's float step against its numpy form, through readings at 50 Hz with a gap (restart)
    and a reading back in time. The matrix products sum in another order (numpy's BLAS), and the filter
    amplifies that rounding: its acceleration is a second difference of positions it trusts to 0.1 mm /√12, so
    a 1e-16 difference in P shows as ~1e-11 there (measured 1.4e-11 m/s² of 0.84); the closed loops built on it
    agree to ~1e-14 relative (crane_sweep/test/test_sweep_fastpath.py)."""
    from crane_estimator.suspension import AxisTracker

    rng = np.random.default_rng(3)
    t = np.concatenate([np.arange(0, 4, 0.02), np.arange(5, 8, 0.02), [7.5], np.arange(8, 9, 0.013)])
    pos = np.floor((0.2 * t**2 + 1e-3 * rng.standard_normal(t.size)) / 1e-4) * 1e-4
    runs = {}
    for floats in (True, False):
        monkeypatch.setattr(AxisTracker, "floats", floats)
        tr, states = AxisTracker(), []
        for ti, pi in zip(t.tolist(), pos.tolist()):
            tr.update(ti, pi)
            states.append(np.concatenate([tr.x, tr.P.ravel(), tr.state_at(ti + 0.005)]))
        runs[floats] = np.array(states)
    a, b = runs[True], runs[False]
    assert np.max(np.abs(a[:, 2])) > 0.3  # the acceleration is tracked (0.4 m/s²)
    assert np.all(np.abs(a - b) <= 1e-9 * np.maximum(1.0, np.abs(b)))


def test_joint_readings_out_of_stamp_order_are_applied_in_stamp_order():
    """Estimator.joints keeps its pending readings sorted by stamp (re-sorting only when one arrives older than
    the newest waiting): readings handed over in pairs swapped (and one repeated stamp) give exactly the
    estimates of the readings handed over in order."""
    crane = load("hoang_lab")
    imu, joints = _swing(crane, seconds=4.0)
    swapped = list(joints)
    for k in range(0, len(swapped) - 1, 2):
        swapped[k], swapped[k + 1] = swapped[k + 1], swapped[k]
    swapped.insert(10, (swapped[10][0], swapped[10][1], [p + 1e-4 for p in swapped[10][2]]))
    inorder = sorted(swapped, key=lambda r: r[0])  # the stable order the estimator applies them in

    def run(readings):
        est = Estimator(config_for_crane(crane))
        out, j = [], 0
        for t, f, gy in imu:
            while j < len(readings) and readings[j][0] <= t + 0.05:  # up to 2.5 readings ahead of the sample
                est.joints(*readings[j])
                j += 1
            e = est.imu(t, f, gy, crane.imu.frame_id)
            out.append(None if e is None else (e.sway.tolist(), e.rate.tolist()))
        return out, est.tracker.axes["trolley"]._x

    a, b = run(swapped), run(inorder)
    assert a == b and sum(e is not None for e in a[0]) > 500
