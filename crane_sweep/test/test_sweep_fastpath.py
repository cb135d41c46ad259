"""A sweep point's row through the fast paths of the library closed loop against their references: the step's
IMU samples in one compiled call with one Estimate per step (``EstimatorSway.batch``, reference
:meth:`Estimator.imu` per sample; bit for bit on its own) and the encoder tracker on floats
(``AxisTracker.floats``, reference its numpy form, which sums the matrix products in another order) give the
reference row to 1e-12 relative (measured ≤ 1e-14 on the benchmark point and eight variants of it)."""
import math

import pytest

from crane_estimator.pendulum import PendulumEKF
from crane_estimator.core import config_for_crane
from crane_estimator.suspension import AxisTracker
from crane_description import load
from crane_sweep.point import PointSpec, run_point
from crane_testing.estimated import EstimatorSway

#: partial_state feeds the estimate back, so any difference in the estimator shows in the plant's motion;
#: IMU noise, a bias and dropouts exercise the filter's gate and gaps; 5 ms physics keeps the test fast
POINTS = [PointSpec(crane="hoang_lab", distance=0.5, method="zvd", law="partial_state", estimator="pendulum",
                    physics_dt=0.005, rope_length_factor=1.1, imu_bias_accel=0.02, imu_dropout_fraction=0.05,
                    seed=7),
          PointSpec(crane="yusop_lab", distance=0.5, method="zv", law="partial_state", estimator="pendulum",
                    physics_dt=0.005, payload_mass_factor=1.3, seed=8)]  # a hoist joint: the rope is tracked


def _row(spec, monkeypatch, batch: bool, floats: bool) -> dict:
    monkeypatch.setattr(EstimatorSway, "batch", batch)
    monkeypatch.setattr(AxisTracker, "floats", floats)
    r = run_point(spec)
    assert r.ok, r.error
    return r.row()


def _differences(a: dict, b: dict, rel: float) -> dict:
    """The columns where rows a and b differ by more than ``rel`` relative (NaN equals NaN)."""
    out = {}
    for k, v in b.items():
        w = a[k]
        if isinstance(v, float) and isinstance(w, float):
            if not (math.isnan(v) and math.isnan(w)) and not abs(w - v) <= rel * max(1.0, abs(v)):
                out[k] = (w, v)
        elif w != v:
            out[k] = (w, v)
    return out


@pytest.mark.parametrize("spec", POINTS, ids=["hoang_lab", "yusop_lab"])
def test_fast_paths_give_the_reference_row(spec, monkeypatch):
    if not PendulumEKF(config_for_crane(load(spec.crane)).pendulum).compiled:
        pytest.skip("no C compiler: the estimator runs its numpy reference only")
    fast = _row(spec, monkeypatch, batch=True, floats=True)
    assert fast["max_sway_deg"] > 0.5 and fast["residual_sway_deg"] > 0.0  # a real move, a real residual
    # the batch alone is bit-identical (crane_estimator/test/test_estimator_fastpath.py); with the tracker:
    assert _differences(fast, _row(spec, monkeypatch, batch=False, floats=False), 1e-12) == {}
