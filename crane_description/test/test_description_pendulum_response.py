"""crane_description.pendulum_response against scipy.signal (lsim, cont2discrete) and against physics: the
exact free oscillation, the steady deflection of a constant acceleration, and linearity."""
import math

import numpy as np
import pytest

from crane_description.pendulum_response import sway_response

G = 9.81


def _accel(t):
    return np.where(t < 1.0, 0.5, np.where(t < 2.0, -0.5, 0.0)) + 0.1 * np.sin(3.0 * t)


@pytest.mark.parametrize("hold", ["zoh", "linear"])
@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_equals_scipys_lsim(hold, damping):
    from scipy import signal
    w = math.sqrt(G / 1.3)
    t = np.arange(0.0, 8.0, 0.02)
    a = _accel(t)
    sys = signal.StateSpace([[0.0, 1.0], [-w * w, -2 * damping * w]], [[0.0], [-w * w / G]], np.eye(2),
                            np.zeros((2, 1)))
    _, y, _ = signal.lsim(sys, a, t, X0=[0.01, -0.02], interp=hold == "linear")
    th, thd = sway_response(t, a, w, G, damping, hold, initial=(0.01, -0.02))
    assert np.max(np.abs(th - y[:, 0])) < 1e-12 and np.max(np.abs(thd - y[:, 1])) < 1e-12
    assert np.max(np.abs(th)) > 0.02  # it swings


def test_free_oscillation_and_steady_deflection_are_exact():
    w = 2.0
    t = np.sort(np.concatenate([np.linspace(0.0, 10.0, 301), [0.123, 4.56]]))  # non-uniform grid
    th, thd = sway_response(t, np.zeros_like(t), w, G, initial=(0.1, 0.0))
    assert th == pytest.approx(0.1 * np.cos(w * t), abs=1e-13)
    assert thd == pytest.approx(-0.1 * w * np.sin(w * t), abs=1e-13)
    # a constant acceleration from rest: θ = −(a/g)(1 − cos ωt), about the steady deflection −a/g
    th, _ = sway_response(t, np.full_like(t, 0.7), w, G)
    assert th == pytest.approx(-(0.7 / G) * (1 - np.cos(w * t)), abs=1e-13)


def test_linear_in_the_acceleration():
    t = np.arange(0.0, 5.0, 0.04)
    a1, a2 = _accel(t), np.cos(t)
    s = sway_response(t, 2.0 * a1 - 3.0 * a2, 1.7, G, 0.02, "linear")[0]
    assert s == pytest.approx(2.0 * sway_response(t, a1, 1.7, G, 0.02, "linear")[0]
                              - 3.0 * sway_response(t, a2, 1.7, G, 0.02, "linear")[0], abs=1e-14)


def test_bad_input_is_named():
    t = np.arange(0.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="hold"):
        sway_response(t, t, 1.0, G, hold="foh")
    with pytest.raises(ValueError, match="same length"):
        sway_response(t, t[:-1], 1.0, G)
    with pytest.raises(ValueError, match="increasing"):
        sway_response(t[::-1], t, 1.0, G)
    with pytest.raises(ValueError, match="omega"):
        sway_response(t, t, 0.0, G)
