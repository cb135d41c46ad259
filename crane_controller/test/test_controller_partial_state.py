"""[imu2020] partial-state feedback: placed poles exact; design 2 + notch stable for ω_d ∈ [0.01, 1.8] rad/s;
without the notch the second mode goes unstable on the paper's identified model; design 1 destabilises the
full model at low ω_d; the free real pole meets −ω_d near 1.8 rad/s; the discrete notch is the continuous one."""
import numpy as np
import pytest
from crane_description import double_pendulum_modes, load
from scipy import signal

from crane_controller import identified, linear_models as lm, partial_state as ps

WD_RANGE = np.r_[0.01, np.linspace(0.05, 1.8, 36)]


@pytest.fixture(scope="module")
def model():
    c = load("industrial_overhead_5t")
    # the paper's identified modal damping ([imu2020] eq. 21: ζ1 = 0.00171, ζ2 = 0.00664)
    return lm.for_crane(c, damping_ratios=tuple(identified.modes()[1]))


def test_linear_model_modes_match_the_description():
    c = load("industrial_overhead_5t")
    w, _ = lm.modes(lm.for_crane(c))
    assert w == pytest.approx(double_pendulum_modes(c.hook.mass, c.payload.mass, c.rope.length,
                                                    c.hook.sling_length, c.gravity), rel=1e-9)
    assert w == pytest.approx(identified.modes()[0], rel=2e-3)  # the crane was built from eq. 21's modes


def test_butterworth_pattern():
    p = ps.butterworth_poles(1.8)
    assert np.sort_complex(p) == pytest.approx(np.sort_complex([-1.8, -0.9 + 1.5588457j, -0.9 - 1.5588457j]))
    from scipy import signal
    for order in (1, 2, 3, 4, 5):
        assert ps.butterworth_poles(2.5, order) == pytest.approx(np.sort_complex(signal.buttap(order)[1] * 2.5),
                                                                 rel=1e-12)


def test_ackermann_gives_scipys_single_input_gain(model):
    """place_single_input against scipy.signal.place_poles on the reduced model and on random controllable
    systems; an uncontrollable pair and a two-column B are refused."""
    from scipy import signal
    red = lm.reduced_mode1(model)
    cases = [(red.A, red.B, ps.butterworth_poles(1.8))]
    rng = np.random.default_rng(5)
    for n in (2, 3, 4):
        cases.append((rng.normal(size=(n, n)), rng.normal(size=(n, 1)), -rng.uniform(0.5, 3.0, size=n)))
    for A, B, poles in cases:
        K = ps.place_single_input(A, B, poles)
        ref = signal.place_poles(A, B, poles).gain_matrix
        assert K == pytest.approx(ref, rel=1e-7, abs=1e-9)
        assert np.sort_complex(np.linalg.eigvals(A - B @ K)) == pytest.approx(np.sort_complex(poles), abs=1e-8)
    with pytest.raises(ValueError, match="not controllable"):
        ps.place_single_input(np.diag([1.0, 2.0]), np.array([[1.0], [0.0]]), [-1.0, -2.0])
    with pytest.raises(ValueError, match="one column"):
        ps.place_single_input(np.eye(2), np.eye(2), [-1.0, -2.0])


@pytest.mark.parametrize("design", ["design1", "design2", "design2+notch"])
def test_placed_poles_are_exact(model, design):
    wd = 1.8
    if design == "design1":
        g = ps.design1(model, wd)
        poles = ps.closed_loop_poles(lm.reduced_mode1(model), g)
    else:
        g = ps.design2(model, wd, ps.second_mode_notch(model) if design.endswith("notch") else None)
        poles = ps.closed_loop_poles(model, g)
    for p in ps.butterworth_poles(wd):
        assert np.min(np.abs(poles - p)) < 1e-9


def test_design2_with_notch_stable_over_the_papers_range(model):
    notch = ps.second_mode_notch(model)
    worst = max(ps.closed_loop_poles(model, ps.design2(model, wd, notch)).real.max() for wd in WD_RANGE)
    assert worst < 0
    # and on the paper's own identified control model (eq. 22)
    worst_id = max(identified.design2(wd, identified.mode2_notch())[1].real.max() for wd in WD_RANGE)
    assert worst_id < 0


def test_without_notch_the_second_mode_goes_unstable():
    """[imu2020]: design 2 without the notch destabilises mode 2 (identified model): a pole pair near ω2 in the
    right half plane."""
    w2 = identified.modes()[0][1]
    _, poles = identified.design2(1.8, None)
    unstable = poles[poles.real > 0]
    assert unstable.size == 2 and np.all(np.abs(np.abs(unstable) - w2) < 0.5)
    k, with_notch = identified.design2(1.8, identified.mode2_notch())
    assert with_notch.real.max() < 0


def test_design1_on_the_full_model_is_unstable_at_low_bandwidth(model):
    assert ps.closed_loop_poles(model, ps.design1(model, 0.05)).real.max() > 0
    assert ps.closed_loop_poles(model, ps.design1(model, 1.8)).real.max() < 0


def test_free_real_pole_meets_minus_omega_d_near_1_8(model):
    notch = ps.second_mode_notch(model)
    wd = ps.free_pole_meets_omega_d(model, notch)
    assert wd == pytest.approx(1.81, abs=0.05)  # derived on the identified model: ≈ 1.81 rad/s
    assert ps.free_real_pole(model, wd - 0.1, notch) < -(wd - 0.1)  # left of −ω_d before, right after
    assert ps.free_real_pole(model, wd + 0.02, notch) > -(wd + 0.02)


def test_discrete_notch_matches_the_continuous_one():
    n = ps.Notch(6.487, 0.00664)
    dt = 0.01
    d = ps.DiscreteNotch(n, dt)
    w = np.array([0.5, 1.737, 3.0])
    _, h = signal.freqz(d.b, d.a, worN=w * dt)
    hc = np.array([n(1j * x) for x in w])
    assert np.abs(h) == pytest.approx(np.abs(hc), abs=0.02)
    # the impulse response of the biquad equals scipy's lfilter of the same coefficients
    x = np.zeros(50)
    x[0] = 1.0
    y = [d(v) for v in x]
    assert y == pytest.approx(signal.lfilter(d.b, d.a, x), abs=1e-12)


def test_the_discrete_notch_is_scipys_bilinear_transform(model):
    from scipy import signal
    notch = ps.second_mode_notch(model)
    for dt in (0.01, 0.02, 0.04):
        b, a = ps.bilinear_biquad(*notch.tf(), dt)
        bd, ad, _ = signal.cont2discrete(notch.tf(), dt, method="bilinear")
        assert b == pytest.approx(list(np.ravel(bd) / ad[0]), rel=1e-12)
        assert a == pytest.approx(list(ad / ad[0]), rel=1e-12)
        f = ps.DiscreteNotch(notch, dt)  # and the biquad passes a constant (the notch's dc gain is 1)
        out = [f(1.0) for _ in range(4000)]
        assert out[-1] == pytest.approx(1.0, rel=1e-9)
