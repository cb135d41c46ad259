"""The project's one definition of the move metrics (crane_sim.metrics)."""
import math

import numpy as np
import pytest

from crane_sim.metrics import max_in_window, residual_window, settle_time, sway_series


def test_settle_time_is_the_last_entry_into_the_band():
    t = np.arange(10.0)
    x = np.array([0, 0.5, 0.99, 1.2, 1.0, 1.001, 0.999, 1.0, 1.0, 1.0])
    assert settle_time(t, x, 1.0, 0.005, 0.0) == 4.0  # 1.2 at t = 3 was the last sample outside ±5 mm
    assert settle_time(t, x, 1.0, 0.005, 1.5) == 2.5  # counted from the move start
    assert math.isnan(settle_time(t, np.append(x[:-1], 2.0), 1.0, 0.005, 0.0))  # ends outside: never settled


def test_sway_magnitude_is_the_angle_of_the_rope_from_the_vertical_in_both_planes():
    sx, sy = np.array([0.03, -0.04]), np.array([0.04, 0.03])
    assert np.allclose(sway_series(sx, sy), [0.05, 0.05])
    assert np.allclose(sway_series(sx, sy, "x"), [0.03, 0.04])


def test_residual_window_is_three_periods_after_the_move_and_refuses_a_short_record():
    assert residual_window(10.0, 2.0, 3.0, 100.0) == (10.0, 16.0)
    with pytest.raises(ValueError, match="needs samples up to 16.000 s"):
        residual_window(10.0, 2.0, 3.0, 12.0)
    t = np.linspace(0, 20, 2001)
    v = np.sin(t) * (t < 10)
    assert max_in_window(t, np.abs(v), 10.0, 16.0) < 1e-9  # nothing after the move in this record
    assert max_in_window(t, np.abs(v), 0.0, 16.0) == pytest.approx(1.0, abs=1e-4)
