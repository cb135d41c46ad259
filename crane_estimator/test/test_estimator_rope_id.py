"""The rope identification from the hook IMU and the trolley speed (crane_estimator.rope_id) on a synthetic single
pendulum whose rope is 20 % longer than the description says (hoang_lab: 1.2 m told, 1.44 m true): the hook IMU
of crane_sim's sensor model (f_t = a cos θ + (l − h) θ'' + g sin θ, gyro −θ' on the hook y axis) with the BMI088's
noise at 200 Hz and a gyro bias, driven by a microspeed press (0.05 m/s) shaped by ZVD on the told rope — the
release the lqr missed its bound on in issue 17 (a 0.08° swing). Then the same under a gust on the load, which
an identification on the pendulum's equation of motion reads as a rope error."""
import math

import numpy as np
import pytest
from crane_description import load
from crane_description.sensors import imu_spec

from crane_estimator.core import Estimator, config_for_crane
from crane_estimator.rope_id import RopeIdConfig, RopeIdentifier, identifiable

TRUE_ROPE = 1.44


def _zvd_speed(t, v, w_told):
    """ZVD-shaped speed step at t = 1 s (impulses 1/4, 1/2, 1/4 at 0, T/2, T of the told rope's period)."""
    T = 2 * math.pi / w_told
    return v * sum(a for a, d in ((0.25, 0.0), (0.5, T / 2), (0.25, T)) if t >= 1.0 + d)


def _pendulum(crane, t_end, gust=0.0, seed=3):
    """Samples (t, accel, gyro, trolley speed) of the true pendulum: θ'' = −((a − u) cos θ + g sin θ)/l, RK4 at
    1 ms, sampled at 200 Hz; u = a 1 − cos gust of ``gust`` g for 1 s from t = 2 s (per unit load mass)."""
    g, h, l = crane.gravity, crane.imu.offset[2], TRUE_ROPE
    spec = imu_spec(crane.imu.sensor_class)
    rate_hz = crane.imu.rate
    sg, sa = spec.gyro_noise_density * math.sqrt(rate_hz / 2), spec.accel_noise_density * math.sqrt(rate_hz / 2)
    rng = np.random.default_rng(seed)
    w_told = math.sqrt(g / crane.rope.length)
    a_max = crane.trolley.limits.max_acceleration
    dt, th, om, v = 1e-3, 0.0, 0.0, 0.0
    out, n_sub = [], int(round(1.0 / rate_hz / dt))
    bias = 2e-3  # rad/s, a turn-on gyro bias the fit must absorb

    def u_of(t):
        return gust * g * 0.5 * (1 - math.cos(2 * math.pi * (t - 2.0))) if 2.0 <= t <= 3.0 else 0.0

    def acc_of(t, v):
        return max(-a_max, min(a_max, (_zvd_speed(t, 0.05, w_told) - v) / dt))

    t = 0.0
    for k in range(int(round(t_end / dt))):
        a = acc_of(t, v)

        def f(th_, t_):
            return -((a - u_of(t_)) * math.cos(th_) + g * math.sin(th_)) / l
        k1t, k1w = om, f(th, t)
        k2t, k2w = om + 0.5 * dt * k1w, f(th + 0.5 * dt * k1t, t + 0.5 * dt)
        k3t, k3w = om + 0.5 * dt * k2w, f(th + 0.5 * dt * k2t, t + 0.5 * dt)
        k4t, k4w = om + dt * k3w, f(th + dt * k3t, t + dt)
        th += dt / 6 * (k1t + 2 * k2t + 2 * k3t + k4t)
        om += dt / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
        v += a * dt
        t = (k + 1) * dt
        if (k + 1) % n_sub == 0:
            thdd = f(th, t)
            f_t = a * math.cos(th) + (l - h) * thdd + g * math.sin(th)
            accel = (f_t + sa * rng.standard_normal(), 0.0, g)
            gyro = (0.0, -om + bias + sg * rng.standard_normal(), 0.0)
            out.append((t, accel, gyro, v, th))
    return out


def _identify(crane, samples):
    rid = RopeIdentifier(RopeIdConfig.for_crane(crane))
    first = None
    for t, accel, gyro, v, _ in samples:
        if rid.imu(t, accel, gyro, v) is not None and first is None:
            first = t
    return rid, first


@pytest.mark.parametrize("gust", [0.0, 0.05])
def test_rope_20_percent_long_is_identified_before_the_microspeed_release(gust):
    crane = load("hoang_lab")
    assert identifiable(crane) and crane.rope.length == pytest.approx(1.2)
    samples = _pendulum(crane, 3.3, gust)  # the release of issue 17's session 4 came at 3.32 s
    swing = max(abs(s[4]) for s in samples)
    assert math.radians(0.05) < swing < math.radians(5.0)  # 0.3° from the press; the gust's 3.3°
    rid, first = _identify(crane, samples)
    assert first is not None and first < 3.0, "no window taken before the release"
    assert rid.rope == pytest.approx(TRUE_ROPE, rel=0.03), (rid.rope, rid.std, rid.windows, rid.taken)
    assert rid.std < 0.03 * TRUE_ROPE
    assert rid.for_model(crane.rope.length) == rid.rope  # 20 % off: the models take it


def test_no_swing_no_rope():
    """At rest the windows see noise only: none is taken, and no rope is reported (the told one stays)."""
    crane = load("hoang_lab")
    rid = RopeIdentifier(RopeIdConfig.for_crane(crane))
    rng = np.random.default_rng(5)
    for k in range(1, 2000):  # 10 s at rest: noise only
        t = k / crane.imu.rate
        rid.imu(t, (0.01 * rng.standard_normal(), 0.0, crane.gravity), (0.0, 2e-3 * rng.standard_normal(), 0.0), 0.0)
    assert rid.windows > 10 and rid.taken == 0 and rid.rope is None
    assert rid.for_model(crane.rope.length) == crane.rope.length


def test_a_rope_within_the_identification_error_keeps_the_description():
    crane = load("hoang_lab")
    rid = RopeIdentifier(RopeIdConfig.for_crane(crane))
    rid.rope = 1.02 * crane.rope.length  # within max_rel_std (3 %) of the told rope
    assert rid.for_model(crane.rope.length) == crane.rope.length


def test_the_identified_rope_sets_the_ekf_model():
    crane = load("hoang_lab")
    est = Estimator(config_for_crane(crane))
    est.set_rope(TRUE_ROPE)
    assert est.pend.rope_length == TRUE_ROPE
    assert est.pend.natural_frequency() == pytest.approx(math.sqrt(crane.gravity / TRUE_ROPE))


@pytest.mark.parametrize("field,value", [("window_s", 0.0), ("max_rel_std", -1.0), ("smooth_s", math.nan),
                                         ("memory", 0)])
def test_bad_configuration_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        RopeIdentifier(RopeIdConfig(**{field: value}))
