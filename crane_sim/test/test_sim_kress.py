"""[kress] (Kress & Noakes) reproduction on the project's planar plant with stick–slip friction."""
from __future__ import annotations

import numpy as np
import pytest

from crane_description.reproduce import PRINTED, RECONSTRUCTED

from crane_sim import repro_kress as r4


@pytest.fixture(scope="module")
def found():
    """Every study of the module in one batched 45 s run (r4.studies)."""
    return r4.studies()


@pytest.fixture(scope="module")
def rows(found):
    return r4.reproduce_rows(found=found)


def _table2(rows):
    out = [x for x in rows if x.source == "[kress] Table 2"]
    assert len(out) == 21
    return out


def test_rows_say_where_their_reference_comes_from(rows):
    """Only Table 2's printed residuals (and the printed 0.1 rad) fill the paper column; the length-factor
    references are the reconstructed analytic curve (expected), never 'paper'."""
    assert len(rows) == 21 + len(r4.LENGTH_FACTORS) + 1
    assert [x.paper for x in _table2(rows)] == [r[3] for r in r4.TABLE2]
    assert all(x.provenance == PRINTED for x in _table2(rows))
    lf = [x for x in rows if "length factor" in x.quantity]
    assert lf and all(x.provenance == RECONSTRUCTED and x.paper is None for x in lf)
    assert all(x.why for x in rows) and all(np.isfinite(x.ours) for x in rows)


def test_table2_each_row_within_tolerance(rows):
    for x in _table2(rows):
        assert x.ok, x


def test_table2_linear_in_coulomb_force(rows):
    co = np.array([r[2] for r in r4.TABLE2])
    ours = np.array([x.ours for x in _table2(rows)])
    slope, icpt = np.polyfit(co, ours, 1)
    r2 = 1.0 - np.sum((ours - (slope * co + icpt)) ** 2) / np.sum((ours - ours.mean()) ** 2)
    assert slope == pytest.approx(2.0e-4, rel=0.10)
    assert r2 >= 0.99


def test_stiction_ratio_has_little_effect(rows):
    """[kress] conclusion 1: at equal Coulomb force the stiction/Coulomb ratio changes the residual by <= 0.002 rad."""
    by_fc: dict[float, list[float]] = {}
    for r, x in zip(r4.TABLE2, _table2(rows)):
        by_fc.setdefault(r[2], []).append(x.ours)
    shared = {fc: v for fc, v in by_fc.items() if len(v) > 1}
    assert len(shared) >= 5
    for fc, v in shared.items():
        assert max(v) - min(v) <= 0.002, (fc, v)


def test_stiction_decides_breakaway_not_residual():
    """A stiction level above the initial command (F0 = 1010 N) keeps the trolley stuck: no motion, no sway
    beyond the pendulum's own response, unlike the same Coulomb force with low stiction."""
    t, sway, _ = r4.simulate([100.0, 100.0], [150.0, 1500.0], t_end=10.0)
    assert np.abs(sway[:, 0]).max() > 0.05  # slides: swings toward the 0.09 rad steady angle
    assert np.abs(sway[:, 1]).max() == 0.0  # held: the rope stays vertical (force never exceeds 1500 N)


def test_length_factor_curve(rows):
    lf_rows = [x for x in rows if "length factor" in x.quantity]
    assert len(lf_rows) == len(r4.LENGTH_FACTORS)
    for lf, x in zip(r4.LENGTH_FACTORS, lf_rows):
        assert x.ours == pytest.approx(x.expected, rel=0.05)
        if 0.8 <= lf <= 1.2:
            assert x.ours <= 0.22
    assert lf_rows[-1].ours == pytest.approx(0.80, abs=0.02)


def test_steady_state_angle(rows):
    x = rows[-1]
    assert "steady-state" in x.quantity and not x.discriminating  # the step is chosen for 0.1 rad
    assert x.ours == pytest.approx(0.1, rel=0.05)


def test_tuned_notch_removes_residual_unfiltered_step_does_not(found):
    assert r4.PREFILTER == (True, False)
    res, raw = found.prefilter
    assert res < 1e-3
    assert raw == pytest.approx(1.0, rel=0.02)


def test_speed_discretization_needs_10_to_1(found):
    """[kress] Sec. 3.2: discretizations below 10:1 greatly increase the residual (round quantizer)."""
    assert r4.SPEED_STEPS == (2, 3, 4, 5, 10, 20, 50)
    res = found.speed_steps
    coarse, fine = res[:4], res[4:]
    assert coarse.mean() >= 3.0 * fine.mean()
    assert res[3] >= 3.0 * res[4]  # 5:1 vs 10:1
    assert res[4] < 0.05


def test_bad_step_raises():
    with pytest.raises(ValueError, match="step_angle"):
        r4.simulate(step_angle=0.0, t_end=0.1)
    with pytest.raises(ValueError, match="step_angle"):
        r4.simulate(step_angle=[0.1, -0.1], t_end=0.1)


def test_one_batch_gives_each_column_what_its_own_run_gives():
    """The reproduction puts Table 2, the length-factor curve and the steady state into one run: a column's
    result must not depend on its neighbours (step size, rope, friction, prefilter, quantizer)."""
    kw = dict(t_end=3.0)
    t, both, theta = r4.simulate([50.0, 0.0, 0.0], [100.0, 0.0, 0.0], length_factor=[1.0, 1.5, 1.0],
                                 step_angle=[0.1, 0.01, 0.1], prefilter=[True, True, False], **kw)
    for i, (co, st, lf, sa, pf) in enumerate([(50.0, 100.0, 1.0, 0.1, True), (0.0, 0.0, 1.5, 0.01, True),
                                              (0.0, 0.0, 1.0, 0.1, False)]):
        _, alone, th = r4.simulate(co, st, length_factor=lf, step_angle=sa, prefilter=pf, **kw)
        np.testing.assert_allclose(both[:, i], alone[:, 0], rtol=0, atol=1e-12)
        assert theta[i] == pytest.approx(th[0])
    _, mixed, _ = r4.simulate(speed_steps=[0, 10], **kw)  # a quantized column is held, a continuous one is not
    _, lin, _ = r4.simulate(**kw)
    _, zoh, _ = r4.simulate(speed_steps=10, **kw)
    np.testing.assert_allclose(mixed[:, 0], lin[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(mixed[:, 1], zoh[:, 0], rtol=0, atol=1e-12)
