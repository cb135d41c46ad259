"""Each derived model against the hand-written equations printed in the papers / notes (independent derivation)."""
import math

import numpy as np
import pytest

from crane_sim.numeric_model import acceleration, force
from crane_sim.registry import make_model

RNG = np.random.default_rng(7)
TOL = 1e-8


def close(a, b, tol=TOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert np.allclose(a, b, rtol=tol, atol=tol * max(1.0, float(np.abs(b).max()))), (a, b)


# ---------------------------------------------------------------- [hoang2014] eqs (1)-(2), (3)
@pytest.mark.parametrize("seed", range(5))
def test_planar_matches_hoang2014_eqs_1_2(seed):
    rng = np.random.default_rng(seed)
    m = make_model("hoang_lab", "planar")
    mt, mp, l, f11, g = (m.params[k] for k in ("m_t", "m_p", "l", "c_x", "g"))
    x, th, xd, thd, u = rng.uniform(-1, 1, 5) * [2, 1.2, 1, 2, 20]
    s, c = math.sin(th), math.cos(th)
    A = np.array([[mt + mp, mp * l * c], [mp * l * c, mp * l * l]])
    b = np.array([u + mp * l * thd ** 2 * s - f11 * xd, -mp * g * l * s])
    close(m.accelerations([x, th], [xd, thd], {"trolley": force(u)}), np.linalg.solve(A, b))
    # kinematic input: eq (3) l θ'' + g sinθ = -cosθ x'', and the drive force is eq (1)'s left side
    sol = m.solve([x, th], [xd, thd], {"trolley": acceleration(u / 10)})
    thdd = (-g * s - c * u / 10) / l
    close(sol.qdd, [u / 10, thdd])
    close(sol.axis_forces["trolley"], (mt + mp) * u / 10 + mp * l * c * thdd - mp * l * thd ** 2 * s + f11 * xd)


# ---------------------------------------------------------------- [yusop2006] eqs 4.8-4.10
@pytest.mark.parametrize("seed", range(5))
def test_planar_hoist_matches_yusop2006(seed):
    rng = np.random.default_rng(100 + seed)
    m = make_model("yusop_lab", "planar_hoist")
    M, mm, g = m.params["m_t"], m.params["m_p"], m.params["g"]
    x, th, xd, ld, thd = rng.uniform(-1, 1, 5) * [1, 1.2, 1, 0.3, 3]
    l = rng.uniform(0.15, 0.6)
    Fx, Fl = rng.uniform(-5, 5, 2)
    s, c = math.sin(th), math.cos(th)
    # unknowns (x'', l'', θ'')
    A = np.array([[M + mm, mm * s, mm * l * c], [mm * s, mm, 0.0], [c, 0.0, l]])
    b = np.array([Fx + mm * l * thd ** 2 * s - 2 * mm * ld * thd * c, Fl + mm * l * thd ** 2 + mm * g * c,
                  -2 * ld * thd - g * s])
    qdd = m.accelerations([x, l, th], [xd, ld, thd], {"trolley": force(Fx), "hoist": force(Fl)})
    close(qdd, np.linalg.solve(A, b))


# ---------------------------------------------------------------- [alfares] exact equations (notes)
def _e001(th1, th2, d1, d2, dd1=0.0, dd2=0.0):
    """Rope unit vector in our frame, e = (s1 c2, s1 s2, -c1) (x_001 = our y, y_001 = our x, z_001 down)."""
    s1, c1, s2, c2 = math.sin(th1), math.cos(th1), math.sin(th2), math.cos(th2)
    e = np.array([s1 * c2, s1 * s2, -c1])
    ed = np.array([c1 * c2 * d1 - s1 * s2 * d2, c1 * s2 * d1 + s1 * c2 * d2, s1 * d1])
    edd = np.array([-s1 * c2 * d1 ** 2 - 2 * c1 * s2 * d1 * d2 - s1 * c2 * d2 ** 2 + c1 * c2 * dd1 - s1 * s2 * dd2,
                    -s1 * s2 * d1 ** 2 + 2 * c1 * c2 * d1 * d2 - s1 * s2 * d2 ** 2 + c1 * s2 * dd1 + s1 * c2 * dd2,
                    c1 * d1 ** 2 + s1 * dd1])
    return e, ed, edd


def _accel_alfares(p, l, ld, th1, th2, d1, d2, Fr, Ft, Fh):
    """Solve the notes' exact [alfares] Lagrange equations for (u'', v'', l'', θ1'', θ2'') (Q = 0, Ia = 0 here)."""
    M, Mu, Mv, Ml, It, Ia, g = p
    s1, c1, s2, c2 = math.sin(th1), math.cos(th1), math.sin(th2), math.cos(th2)
    J = M * l * l + It - Ia
    I2 = (M * l * l + It) * s1 ** 2 + Ia * c1 ** 2
    A = np.array([
        [Mu, 0, M * s1 * s2, M * l * c1 * s2, M * l * s1 * c2],
        [0, Mv, M * s1 * c2, M * l * c1 * c2, -M * l * s1 * s2],
        [M * s1 * s2, M * s1 * c2, Ml, 0, 0],
        [M * l * c1 * s2, M * l * c1 * c2, 0, M * l * l + It, 0],
        [M * l * s1 * c2, -M * l * s1 * s2, 0, 0, I2]])
    b = np.array([
        Fr - M * (2 * ld * (c1 * s2 * d1 + s1 * c2 * d2) + 2 * l * c1 * c2 * d1 * d2 - l * s1 * s2 * (d1 ** 2 + d2 ** 2)),
        Ft - M * (2 * ld * (c1 * c2 * d1 - s1 * s2 * d2) - 2 * l * c1 * s2 * d1 * d2 - l * s1 * c2 * (d1 ** 2 + d2 ** 2)),
        M * l * (d1 ** 2 + s1 ** 2 * d2 ** 2) + M * g * c1 - Fh,
        -2 * M * l * ld * d1 + J * s1 * c1 * d2 ** 2 - M * g * l * s1,
        -2 * M * l * ld * s1 ** 2 * d2 - 2 * J * s1 * c1 * d1 * d2])
    return np.linalg.solve(A, b)


@pytest.mark.parametrize("seed", range(6))
def test_gantry_3d_matches_alfares_exact_equations(seed):
    rng = np.random.default_rng(200 + seed)
    m = make_model("container_gantry_45t", "gantry_3d", twist=False, overrides={"I_a": 0.0})
    P = m.params
    M, g = P["m_p"], P["g"]
    p_alfares = (M, M + P["m_b"] + P["m_t"], M + P["m_t"], M + P["m_h"], P["I_t"], 0.0, g)
    th1, th2 = rng.uniform(0.1, 1.0), rng.uniform(-math.pi, math.pi)
    d1, d2, ld = rng.uniform(-0.3, 0.3, 3)
    l = rng.uniform(5, 30)
    Fr, Ft, Fh = rng.uniform(-3e5, 3e5), rng.uniform(-5e4, 5e4), M * g * rng.uniform(0.8, 1.2)
    u_dd, v_dd, l_dd, dd1, dd2 = _accel_alfares(p_alfares, l, ld, th1, th2, d1, d2, Fr, Ft, Fh)
    e, ed, edd = _e001(th1, th2, d1, d2, dd1, dd2)
    # our coordinates: e = (sin a, cos a sin b, -cos a cos b)
    a, b = math.asin(e[0]), math.atan2(e[1], -e[2])
    ad = ed[0] / math.cos(a)
    bd = (ed[1] * (-e[2]) - e[1] * (-ed[2])) / (e[1] ** 2 + e[2] ** 2)
    vx, vy = rng.uniform(-1, 1, 2)
    q, qd = np.array([0.3, -2.0, l, a, b]), np.array([vx, vy, ld, ad, bd])
    sol = m.solve(q, qd, {"trolley": force(Ft), "bridge": force(Fr), "hoist": force(-Fh)})
    close(sol.qdd[:3], [v_dd, u_dd, l_dd])
    hk = m.hook_kinematics(q, qd, sol.qdd)
    close(hk.velocity, np.array([vx, vy, 0.0]) + ld * e + l * ed)
    close(hk.acceleration, np.array([v_dd, u_dd, 0.0]) + l_dd * e + 2 * ld * ed + l * edd)
    st = m.crane_state(q, qd)
    close([st["theta1"], math.cos(st["theta2"] - th2)], [th1, 1.0])


# ---------------------------------------------------------------- [imu2020] eqs (10)-(13)
def _p003(m1, m2, l1, l2, b1, b2):
    N0 = m2 * l1 * l2  # a1 = a2 = 1, J1 = J2 = 0 (point masses)
    return ((m1 * l1 ** 2 + m2 * l1 ** 2) / N0, (m1 * l1 + m2 * l1) / N0, b1 / N0, b2 / N0, m2 * l2 ** 2 / N0, 1 / l1)


def _accel_imu2020(p, g, th1, th2, d1, d2, u):
    p1, p2, p3, p4, p5, p6 = p
    A = np.array([[p1, math.cos(th1 - th2)], [math.cos(th2 - th1), p5]])
    b = np.array([-p2 * (-g * math.sin(th1) + u * math.cos(th1)) - p3 * d1 - p4 * (d1 - d2) - d2 ** 2 * math.sin(th1 - th2),
                  -p6 * (-g * math.sin(th2) + u * math.cos(th2)) - p4 * (d2 - d1) - d1 ** 2 * math.sin(th2 - th1)])
    return np.linalg.solve(A, b)


@pytest.mark.parametrize("plane", ["x", "y"])
@pytest.mark.parametrize("seed", range(4))
def test_double_pendulum_matches_imu2020_eqs_10_12(seed, plane):
    rng = np.random.default_rng(300 + seed)
    b1, b2 = 40.0, 15.0
    m = make_model("industrial_overhead_5t", "double_pendulum", rope_damping=b1, sling_damping=b2)
    P = m.params
    p = _p003(P["m_k"], P["m_p"], P["l"], P["l2"], b1, b2)
    f1, f2, fd1, fd2 = rng.uniform(-1, 1, 4) * [0.8, 0.8, 1.5, 1.5]
    u = rng.uniform(-1, 1)
    # [imu2020] angles from the upward vertical: θ = π - φ (φ our planar angle, positive toward +x / +y)
    th = _accel_imu2020(p, P["g"], math.pi - f1, math.pi - f2, -fd1, -fd2, u)
    q, qd = np.zeros(6), np.zeros(6)
    ia, ib = (2, 4) if plane == "x" else (3, 5)
    q[[ia, ib]], qd[[ia, ib]] = [f1, f2], [fd1, fd2]
    axis = "trolley" if plane == "x" else "bridge"
    qdd = m.accelerations(q, qd, {axis: acceleration(u), ("bridge" if plane == "x" else "trolley"): acceleration(0)})
    close(qdd[[ia, ib]], -th)
    other = [i for i in (2, 3, 4, 5) if i not in (ia, ib)]
    close(qdd[other], [0.0, 0.0])
