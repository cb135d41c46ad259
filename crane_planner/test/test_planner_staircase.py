"""[hoang2014] staircase: Table 1, the constraint sums, exact integration, robustness to rope-length error, the
experiment configuration, linearity and the infeasible case."""
import math

import numpy as np
import pytest
from crane_description import load, pendulum_frequency

from crane_planner import pendulum
from crane_planner.api import plan
from crane_planner.methods.staircase import constraint_matrix, design_stairs, staircase_move
from crane_planner.plan import PlanningError
from crane_planner.request import PlanRequest

G, L0, PD, VMAX = 9.81, 1.2, 4.0, 0.5
W = pendulum_frequency(L0, G)
T = 2 * math.pi / W

# Table 1 [PAPER]: (kwargs, amplitudes, times, tau_c, T_f, theta_max deg)
TABLE1 = [
    (dict(stairs=1, accel_periods=1), [0.2275, -0.2275], [0, 2.1975], 5.802, 10.197, 2.654),
    (dict(stairs=1, accel_periods=2), [0.1138, -0.1138], [0, 4.3951], 3.604, 12.395, 1.325),
    (dict(stairs=3), [0.1138, 0.1138, -0.1138, -0.1138], [0, 1.0988, 2.1975, 3.2963], 4.703, 11.296, 1.333),
    (dict(stairs=4), [0.0889, 0.1257, -0.0000, -0.1257, -0.0889], [0, 0.8241, 1.6482, 2.4722, 3.2963],
     4.703, 11.296, 1.775),
    (dict(stairs=5), [0.0822, 0.0938, 0.0658, -0.0658, -0.0938, -0.0822],
     [0, .6593, 1.3185, 1.9778, 2.6370, 3.2963], 4.703, 11.296, 1.705),
    (dict(stairs=5, constraint="zvd"), [0.1107, 0.0261, 0.1268, -0.1268, -0.0261, -0.1107],
     [0, .6593, 1.3185, 1.9778, 2.6370, 3.2963], 4.703, 11.296, 1.420),
]
IDS = ["N1k1", "N1k2", "N3zv", "N4zv", "N5zv", "N5zvd"]


@pytest.fixture(scope="module")
def crane():
    return load("hoang_lab")


def _plan(crane, **kw):
    return plan(PlanRequest.move(PD, method="staircase", v_max=VMAX, **kw), crane)


def test_frequency():  # check 1
    assert W == pytest.approx(2.8592, abs=1e-4)
    assert T == pytest.approx(2.1975, abs=1e-4)
    assert pendulum_frequency(0.6, G) == pytest.approx(4.044, abs=1e-3)


@pytest.mark.parametrize("kw,amps,times,tau_c,tf,thmax", TABLE1, ids=IDS)
def test_table1(crane, kw, amps, times, tau_c, tf, thmax):  # checks 2, 4, 6
    p = _plan(crane, **kw)
    ex = p.axes["trolley"].exact
    np.testing.assert_allclose(ex["amplitudes"], amps, atol=6e-5)
    np.testing.assert_allclose(ex["stair_times"], times, atol=1e-4)
    assert p.parameters["cruise_time"] == pytest.approx(tau_c, abs=0.002)
    assert p.duration == pytest.approx(tf, abs=0.002)
    assert math.degrees(p.predicted_max_sway) == pytest.approx(thmax, abs=0.01)
    assert max(abs(v) for v in ex["constraint_residuals"].values()) < 1e-10
    assert set(ex["constraint_residuals"]) >= ({"d_sin", "d_cos"} if kw.get("constraint") == "zvd" else {"sum"})


def test_closed_forms():  # check 3
    for k in (1, 2):
        d = design_stairs(W, VMAX, 1, accel_periods=k)
        assert d.amplitudes[0] == pytest.approx(VMAX * W / (2 * k * math.pi), rel=1e-12)
    d3 = design_stairs(W, VMAX, 3)
    np.testing.assert_allclose(np.abs(d3.amplitudes), VMAX * W / (4 * math.pi), rtol=1e-10)
    assert VMAX * W / (4 * math.pi) == pytest.approx(0.11377, abs=1e-5)
    d2 = design_stairs(W, VMAX, 2, accel_periods=2)
    np.testing.assert_allclose(d2.amplitudes, [0.1138, 0, -0.1138], atol=6e-5)


@pytest.mark.parametrize("kw", [t[0] for t in TABLE1], ids=IDS)
def test_exact_sway_and_kinematics(crane, kw):  # checks 5, 7
    p = _plan(crane, **kw)
    ax = p.axes["trolley"]
    st = design_stairs(W, VMAX, kw["stairs"], kw.get("constraint", "zv"), accel_periods=kw.get("accel_periods"))
    sm = staircase_move(PD, W, VMAX, 1.0, kw["stairs"], kw.get("constraint", "zv"),
                        accel_periods=kw.get("accel_periods"))
    prof = sm.profile()
    tn, tf = st.accel_time, sm.total_time
    th, thd = pendulum.step_sway(prof, W, np.array([tn]), G)
    assert abs(th[0]) < 1e-9 and abs(thd[0]) < 1e-9
    tt = np.linspace(tn, tn + sm.cruise_time, 50)
    assert np.max(np.abs(pendulum.step_sway(prof, W, tt, G)[0])) < 1e-9
    tt = np.linspace(tf, tf + 3 * T, 50)
    assert np.max(np.abs(pendulum.step_sway(prof, W, tt, G)[0])) < 1e-9
    assert prof.distance == pytest.approx(PD, abs=1e-12) and abs(prof.final_velocity) < 1e-12
    assert ax.position[-1] == pytest.approx(PD, abs=1e-9) and abs(ax.velocity[-1]) < 1e-9
    assert np.max(ax.velocity) == pytest.approx(VMAX, abs=1e-9)
    assert np.all(np.diff(ax.position) >= -1e-12)
    assert prof.max_acceleration == pytest.approx(np.max(np.abs(st.levels)), abs=1e-12)
    if kw["stairs"] >= 3:
        assert st.accel_distance == pytest.approx(0.8241, abs=1e-4)


def test_max_accel_levels():  # check 7
    got = [np.max(np.abs(design_stairs(W, VMAX, n, c).levels)) for n, c in ((1, "zv"), (4, "zv"), (5, "zv"), (5, "zvd"))]
    np.testing.assert_allclose(got, [0.2275, 0.2145, 0.2419, 0.2636], atol=1e-4)


def test_rank_deficient_n3():  # check 8
    tau = np.arange(4) * 1.5 * T / 3
    M, b, _ = constraint_matrix(tau, W, "zv")
    assert np.linalg.matrix_rank(M) < M.shape[0]
    d = design_stairs(W, VMAX, 3)
    assert np.all(np.isfinite(d.amplitudes))
    # the N = 3 solution is also ZVD: the ZVD system is consistent at 1.5 T
    dz = design_stairs(W, VMAX, 3, "zvd")
    np.testing.assert_allclose(dz.amplitudes, d.amplitudes, atol=1e-12)


def test_infeasible(crane):  # check 9
    exp = load("hoang_lab_experiment")
    req = PlanRequest.move(0.5, method="staircase", stairs=5, constraint="zvd", v_max=0.2)
    plan(req, exp)  # 0.2 m/s is feasible
    with pytest.raises(PlanningError, match=r"^v_max.*exceeds"):
        plan(req.with_changes(v_max=0.22), exp)  # above the rig's rail limit
    hi = crane  # hoang_lab allows 0.5 m/s; use its rope at l = 0.6 m
    req = PlanRequest.move(0.5, method="staircase", stairs=5, constraint="zvd", v_max=0.5, rope_length=0.6)
    with pytest.raises(PlanningError, match=r"needs v_max <= 0\.214\d\d") as err:
        plan(req, hi)
    limit = float(err.value.args[0].split("needs v_max <= ")[1].split()[0])
    assert limit == pytest.approx(0.2146, abs=1e-4)
    p = plan(req.with_changes(reduce_velocity_if_infeasible=True), hi)
    assert p.parameters["v_max"] == pytest.approx(0.2146, abs=1e-4)
    assert any("reduced" in m for m in p.messages)
    assert p.parameters["cruise_time"] == pytest.approx(0.0, abs=1e-9)
    assert p.axes["trolley"].position[-1] == pytest.approx(0.5, abs=1e-9)


def test_length_error_residuals():  # check 10 (l = 1.2 l0)
    r = math.sqrt(L0 / 1.44)
    want = {(1, "zv", 1): 0.718, (3, "zv", None): 0.098, (5, "zv", None): 0.285, (5, "zvd", None): 0.0998}
    got = {}
    for (n, c, k), deg in want.items():
        sm = staircase_move(PD, W, VMAX, 1.0, n, c, accel_periods=k)
        acc = sm.stairs
        from crane_planner.profiles import step_profile
        prof = step_profile(acc.times, acc.amplitudes)  # residual during cruise = after the acceleration phase
        got[(n, c)] = math.degrees(pendulum.residual_amplitude(prof, r * W, G)[0])
        assert got[(n, c)] == pytest.approx(deg, abs=0.001)
    assert got[(5, "zvd")] < got[(5, "zv")] < got[(1, "zv")]


def test_experiment_config():  # check 13
    exp = load("hoang_lab_experiment")
    p3 = plan(PlanRequest.move(0.5, method="staircase", stairs=3, accel_periods=1.25, v_max=0.2), exp)  # τ_N = 1.94 s = 1.25 T
    p5 = plan(PlanRequest.move(0.5, method="staircase", stairs=5, constraint="zvd", v_max=0.2), exp)
    assert math.degrees(p3.predicted_max_sway) == pytest.approx(1.087, abs=0.01)
    assert math.degrees(p5.predicted_max_sway) == pytest.approx(0.801, abs=0.01)
    assert p3.duration == pytest.approx(4.44, abs=0.01)
    assert p5.duration == pytest.approx(4.83, abs=0.01)
    np.testing.assert_allclose(p3.axes["trolley"].exact["stair_times"], [0, .65, 1.29, 1.94], atol=0.01)
    np.testing.assert_allclose(p5.axes["trolley"].exact["stair_times"], [0, .466, .932, 1.398, 1.864, 2.330],
                               atol=0.001)


@pytest.mark.parametrize("kw", [t[0] for t in TABLE1], ids=IDS)
def test_linearity(crane, kw):  # check 14
    p1 = _plan(crane, **kw)
    d1 = design_stairs(W, VMAX, kw["stairs"], kw.get("constraint", "zv"), accel_periods=kw.get("accel_periods"))
    d2 = design_stairs(W, 2 * VMAX, kw["stairs"], kw.get("constraint", "zv"), accel_periods=kw.get("accel_periods"))
    np.testing.assert_allclose(d2.amplitudes, 2 * d1.amplitudes, rtol=1e-12, atol=1e-15)
    sm = staircase_move(2 * PD, W, 2 * VMAX, 10.0, kw["stairs"], kw.get("constraint", "zv"),
                        accel_periods=kw.get("accel_periods"))
    assert pendulum.max_sway(sm.profile(), W, G) == pytest.approx(2 * p1.predicted_max_sway, rel=1e-6)


def test_bad_requests(crane):
    with pytest.raises(PlanningError, match="^stairs"):
        plan(PlanRequest.move(PD, method="staircase", stairs=-1), crane)
    with pytest.raises(PlanningError, match="^accel_time"):
        plan(PlanRequest.move(PD, method="staircase", stairs=1, accel_periods=1.5), crane)
    with pytest.raises(PlanningError, match="^accel_time"):
        plan(PlanRequest.move(PD, method="staircase", stairs=4, accel_time=0.9 * T), crane)
    with pytest.raises(PlanningError, match="^stairs.*ZVD"):
        plan(PlanRequest.move(PD, method="staircase", stairs=4, constraint="zvd"), crane)
