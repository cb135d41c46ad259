"""Standard impulse shapers (literature sensitivity: ZV 15.64/30.9 %, ZVD 2.45/9.55 %, ZVDD 0.38/2.95 %,
EI(V = 5 %) 2.43/5.03 % with a 5 % band 0.80–1.20) and the notch prefilter of [kress]."""

import numpy as np
import pytest
from crane_description import load

from crane_planner.api import plan
from crane_planner.methods.notch import length_factor_residual, notch_biquad, notch_response, filtered_steps
from crane_planner.profiles import trapezoid
from crane_planner.request import PlanRequest
from crane_planner.shapers import SHAPER_NAMES, SHAPERS, build_shaper, residual_vibration

ANALYTIC = {"zv": (15.64, 30.9), "zvd": (2.45, 9.55), "zvdd": (0.38, 2.95), "ei": (2.43, 5.03)}


@pytest.mark.parametrize("name", sorted(ANALYTIC))
def test_residual_at_frequency_error(name):
    seq = build_shaper(name, 2.0)
    v10, v20 = ANALYTIC[name]
    got = residual_vibration(seq, 2.0 * np.array([0.9, 1.1, 0.8, 1.2])) * 100
    np.testing.assert_allclose(got[:2], v10, rtol=0.01)
    np.testing.assert_allclose(got[2:], v20, rtol=0.01)


def test_ei_band():
    seq = build_shaper("ei", 1.0, tolerance=0.05)
    r = np.linspace(0.5, 1.5, 20001)
    ok = r[residual_vibration(seq, r) <= 0.05 + 1e-12]
    assert ok.min() == pytest.approx(0.80, abs=0.005) and ok.max() == pytest.approx(1.20, abs=0.005)


def test_ei_hump_shapers_widen_the_band():
    r = np.linspace(0.3, 1.7, 14001)
    widths = [np.ptp(r[residual_vibration(build_shaper(n, 1.0), r) <= 0.05 + 1e-9]) for n in ("ei", "ei2", "ei3")]
    assert widths[0] < widths[1] < widths[2]
    for n in ("ei2", "ei3"):  # humps never exceed V inside the band
        v = residual_vibration(build_shaper(n, 1.0), r)
        assert v[(r > 0.7) & (r < 1.3)].max() <= 0.05 + 1e-9


@pytest.mark.parametrize("name", SHAPER_NAMES)
@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.15])
def test_table_shapers(name, zeta):
    seq = build_shaper(name, 3.0, zeta)
    assert seq.amplitudes.sum() == pytest.approx(1.0) and np.all(seq.amplitudes > 0)
    assert seq.times[0] == 0.0 and np.all(np.diff(seq.times) > 0)
    v1 = residual_vibration(seq, [3.0], zeta)[0]
    assert v1 < (0.051 if name in ("ei", "ei3") else 0.01)


def test_damped_zv_cancels_damped_mode():
    seq = build_shaper("zv", 2.0, 0.1)
    assert residual_vibration(seq, [2.0], 0.1)[0] < 1e-12


def test_one_table():
    assert [s.name for s in SHAPERS] == ["zv", "zvd", "zvdd", "mzv", "ei", "ei2", "ei3"]


@pytest.mark.parametrize("name", SHAPER_NAMES)
def test_shaped_plan(name):
    crane = load("hoang_lab")
    p = plan(PlanRequest.move(4.0, method=name, v_max=0.5, a_max=0.5), crane)
    seq = build_shaper(name, p.design_frequency)
    assert p.duration == pytest.approx(p.rigid_body_time + seq.duration, abs=1e-9)
    ax = p.axes["trolley"]
    assert ax.position[-1] == pytest.approx(4.0, abs=1e-9)
    assert np.max(np.abs(ax.velocity)) <= 0.5 + 1e-12 and np.max(np.abs(ax.acceleration)) <= 0.5 + 1e-9
    base = p.residual_vs_ratio(np.array([1.0]))  # = trapezoid residual × V
    trap = plan(PlanRequest.move(4.0, method="trapezoid", v_max=0.5, a_max=0.5), crane)
    r = np.array([0.8, 0.9, 1.0, 1.1, 1.2])
    np.testing.assert_allclose(p.residual_vs_ratio(r), trap.residual_vs_ratio(r) *
                               residual_vibration(seq, r * p.design_frequency), rtol=1e-9, atol=1e-15)
    assert base[0] == pytest.approx(p.predicted_residual_sway, abs=1e-15)


# ---- [kress] notch ----

def test_notch_properties():
    assert abs(notch_response([0.0], 1.0, 0.5)[0]) == pytest.approx(1.0)
    assert abs(notch_response([1.0], 1.0, 0.5)[0]) < 1e-15
    assert abs(notch_response([0.99], 1.0, 0.5)[0]) == pytest.approx(0.020, abs=0.0005)
    # [kress] prints ω_n = 1.005 rad/s for M 1000 kg, m 10 kg, L 10 m, g 10: the shared force-input formula
    from crane_description.physics import force_input_frequency
    assert force_input_frequency(1000.0, 10.0, 10.0, 10.0) == pytest.approx(1.005, abs=5e-4)


def test_length_factor_curve():
    lf = [0.5, 0.8, 0.9, 1.1, 1.2, 1.5, 2.0, 3.5]
    want = [0.577, 0.218, 0.105, 0.095, 0.180, 0.378, 0.577, 0.801]
    np.testing.assert_allclose(length_factor_residual(lf), want, rtol=0.05)
    assert np.all(length_factor_residual(np.linspace(0.8, 1.2, 41)) <= 0.22)


def test_notch_plan_uses_the_length_factor_curve():
    crane = load("ornl_overhead")
    p = plan(PlanRequest.move(10.0, method="notch"), crane)
    trap = plan(PlanRequest.move(10.0, method="trapezoid", v_max=p.parameters["v_max"]), crane)
    lf = np.array([0.8, 1.2, 2.0])
    r = 1 / np.sqrt(lf)
    np.testing.assert_allclose(p.residual_vs_ratio(r) / trap.residual_vs_ratio(r), length_factor_residual(lf),
                               rtol=1e-5)
    ax = p.axes["trolley"]
    assert ax.position[-1] == pytest.approx(10.0, abs=1e-3) and abs(ax.velocity[-1]) < 1e-3
    assert np.max(np.abs(ax.velocity)) <= 1.0 + 1e-9


def test_notch_discretization():
    """Prewarped bilinear biquad: zero exactly at ω_n, DC gain 1, and filtering the sampled trapezoid velocity
    reproduces the exact continuous plan."""
    wn, zeta, dt = 1.0, 0.5, 0.01
    b, a = notch_biquad(wn, zeta, dt)
    assert np.allclose(np.abs(np.angle(np.roots(b))), wn * dt, atol=1e-12)
    assert b.sum() / a.sum() == pytest.approx(1.0)
    from scipy import signal
    base = trapezoid(10.0, 1.0, 1.0).steps()
    t = np.arange(0, 40, dt)
    v_disc = signal.lfilter(b, a, base.velocity(t))
    _, v_exact, _ = filtered_steps(base, t, wn, zeta)
    assert np.max(np.abs(v_disc - v_exact)) < 1e-3
