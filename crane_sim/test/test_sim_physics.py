"""Physical laws and the papers' linear models: linearizations, energy conservation, sign convention,
hook kinematics, and the compiled backend against the numpy path."""
import math

import numpy as np
import pytest

from crane_sim.integrate import simulate
from crane_sim.numeric_model import acceleration, force
from crane_sim.registry import make_model


def _f(m, x, inputs):
    n = m.n
    return np.concatenate([x[n:], m.accelerations(x[:n], x[n:], inputs)])


def jacobian(fun, x0, h=1e-6):
    cols = [(fun(x0 + h * e) - fun(x0 - h * e)) / (2 * h) for e in np.eye(x0.size)]
    return np.array(cols).T


def test_planar_linearization_is_002_state_space():
    m = make_model("yusop_lab", "planar")
    M, mm, l, g = m.params["m_t"], m.params["m_p"], m.params["l"], m.params["g"]
    x0 = np.zeros(4)
    A = jacobian(lambda x: _f(m, x, {"trolley": force(0.0)}), x0)
    B = (_f(m, x0, {"trolley": force(1e-3)}) - _f(m, x0, {"trolley": force(-1e-3)})) / 2e-3
    A002 = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, mm * g / M, 0, 0], [0, -(M + mm) * g / (M * l), 0, 0]])
    B002 = np.array([0, 0, 1 / M, -1 / (M * l)])
    assert np.allclose(A, A002, atol=1e-6) and np.allclose(B, B002, atol=1e-7)
    assert math.isclose(math.sqrt((M + mm) * g / (M * l)), 7.609, abs_tol=2e-3)  # [yusop2006]'s ω_c


def test_double_pendulum_linearization_is_003_rows_4_5_and_b():
    b1, b2 = 60.0, 25.0
    m = make_model("industrial_overhead_5t", "double_pendulum", rope_damping=b1, sling_damping=b2)
    P = m.params
    N0 = P["m_p"] * P["l"] * P["l2"]
    p1, p2 = (P["m_k"] + P["m_p"]) * P["l"] ** 2 / N0, (P["m_k"] + P["m_p"]) * P["l"] / N0
    p3, p4, p5, p6 = b1 / N0, b2 / N0, P["m_p"] * P["l2"] ** 2 / N0, 1 / P["l"]
    g, D = P["g"], 1 - p1 * p5
    row4 = np.array([p2 * p5 * g, -p6 * g, 0, p4 + p3 * p5 + p4 * p5, -(p4 + p4 * p5), 0]) / D
    row5 = np.array([-p2 * g, p1 * p6 * g, 0, -(p3 + p4 + p1 * p4), p4 + p1 * p4, 0]) / D
    b003 = np.array([0, 0, 0, (p6 - p2 * p5) / D, (p2 - p1 * p6) / D, 1])
    # our x-plane state [φ1, φ2, x, φ1', φ2', x'] (φ = π - θ), trolley acceleration prescribed
    sel = [2, 4, 0]

    def f6(z, u=0.0):
        q, qd = np.zeros(6), np.zeros(6)
        q[sel], qd[sel] = z[:3], z[3:]
        qdd = m.accelerations(q, qd, {"trolley": acceleration(u), "bridge": acceleration(0.0)})
        return np.concatenate([qd[sel], qdd[sel]])

    A = jacobian(f6, np.zeros(6))
    b = (f6(np.zeros(6), 1e-3) - f6(np.zeros(6), -1e-3)) / 2e-3
    S = np.diag([-1, -1, 1, -1, -1, 1.0])
    A003, bb = S @ A @ S, S @ b
    assert np.allclose(A003[3], row4, rtol=1e-6, atol=1e-6) and np.allclose(A003[4], row5, rtol=1e-6, atol=1e-6)
    assert np.allclose(bb, b003, rtol=1e-6, atol=1e-8)


ENERGY_CASES = [
    ("hoang_lab", "planar", {}, {"sway_x": 0.4}, {"trolley_rate": 0.3, "sway_x_rate": 0.5}),
    ("yusop_lab", "planar_hoist", {}, {"hoist": 0.3, "sway_x": 0.5}, {"trolley_rate": -0.2, "hoist_rate": 0.05}),
    ("container_gantry_45t", "gantry_3d", {"twist": True}, {"swing_x": 0.2, "swing_y": -0.15, "twist": 0.3},
     {"swing_y_rate": 0.1, "twist_rate": 0.05, "bridge_rate": 1.0}),
    ("industrial_overhead_5t", "double_pendulum", {}, {"swing_x": 0.2, "load_swing_y": -0.3, "swing_y": 0.1},
     {"load_swing_x_rate": 0.4, "trolley_rate": 0.2}),
]


@pytest.mark.parametrize("crane,name,opts,q_init,qd_init", ENERGY_CASES, ids=[c[1] for c in ENERGY_CASES])
def test_energy_conserved_without_damping_and_forces(crane, name, opts, q_init, qd_init):
    m = make_model(crane, name, viscous=False, **opts)
    q, qd = m.rest_state()
    for k, v in q_init.items():
        q[m.index(k)] = v
    for k, v in qd_init.items():
        qd[m.index(k[:-5])] = v
    # free axes; a hoisting model holds the load with a constant (conservative) hoist force F: H = E - F l
    F_h = -float(m.params["m_p"]) * float(m.params["g"]) if "hoist" in m.coordinate_names else 0.0
    axes = [a for a in m.axes if a not in m.locked_axes]
    vals = {a: np.full(30001, F_h if a == "hoist" else 0.0) for a in axes}
    tr = simulate(m, q, qd, 1e-3, 30000, {a: "force" for a in axes}, vals, interpolation="zoh")
    lq = tr.q[:, m.index("hoist")] if "hoist" in m.coordinate_names else 0.0
    H = m.energy(tr.q, tr.qd) - F_h * lq
    q_rest = q.copy()
    for i, c in enumerate(m.coordinate_names):
        if c not in ("trolley", "bridge", "hoist"):
            q_rest[i] = 0.0
    scale = float(H[0] - (m.potential_energy(q_rest) - F_h * (q_rest[m.index("hoist")] if F_h else 0.0)))
    assert scale > 0
    drift = float(np.abs(H - H[0]).max()) / scale
    assert drift < 1e-6, drift
    assert np.ptp(tr.q[:, m.n - 1]) > 0.05  # it really swung


@pytest.mark.parametrize("crane,name", [("hoang_lab", "planar"), ("yusop_lab", "planar_hoist"),
                                        ("container_gantry_45t", "gantry_3d"),
                                        ("industrial_overhead_5t", "double_pendulum")])
def test_positive_trolley_acceleration_gives_negative_sway(crane, name):
    m = make_model(crane, name)
    q, qd = m.rest_state()
    for axis, key in (("trolley", "sway_x"), ("bridge", "sway_y")):
        if axis not in m.axes or axis in m.locked_axes:
            continue
        modes = {a: "acceleration" for a in m.axes}
        vals = {a: np.full(501, 0.5 if a == axis else 0.0) for a in m.axes}
        tr = simulate(m, q, qd, 1e-3, 500, modes, vals)
        st = m.crane_state(tr.q[-1], tr.qd[-1])
        assert st[key] < -1e-3 and st[key + "_rate"] < 0
        other = "sway_y" if key == "sway_x" else "sway_x"
        assert abs(st[other]) < 1e-9


def test_compiled_backend_matches_numpy_path():
    m = make_model("container_gantry_45t", "gantry_3d", twist=True)
    q, qd = m.rest_state()
    q[3], qd[4] = 0.05, -0.02
    modes = {"trolley": "force", "bridge": "acceleration", "hoist": "velocity"}
    vals = {"trolley": np.linspace(0, 4e4, 301), "bridge": np.linspace(0.3, -0.1, 301), "hoist": np.full(301, 0.5)}
    runs = [simulate(m, q, qd, 1e-3, 300, modes, vals, time_constants={"hoist": 0.2}, backend=b)
            for b in ("numpy", "c")]
    assert np.allclose(runs[0].q, runs[1].q, rtol=1e-10, atol=1e-12)
    for a in modes:
        assert np.allclose(runs[0].axis_forces[a], runs[1].axis_forces[a], rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("crane,name", [("yusop_lab", "planar_hoist"), ("container_gantry_45t", "gantry_3d"),
                                        ("industrial_overhead_5t", "double_pendulum")])
def test_hook_kinematics_consistent_with_finite_differences(crane, name):
    m = make_model(crane, name)
    q, qd = m.rest_state()
    q[-1], qd[-2] = 0.2, 0.3
    modes = {a: "acceleration" for a in m.axes}
    vals = {a: 0.2 * np.sin(np.linspace(0, 6, 2001) + i) for i, a in enumerate(m.axes)}
    tr = simulate(m, q, qd, 1e-3, 2000, modes, vals)
    h = 1e-3
    k = 1000
    hk = [m.hook_kinematics(tr.q[j], tr.qd[j], tr.qdd[j]) for j in (k - 1, k, k + 1)]
    R = hk[1].R_world_hook
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and math.isclose(np.linalg.det(R), 1.0, abs_tol=1e-12)
    assert np.allclose((hk[2].position - hk[0].position) / (2 * h), hk[1].velocity, atol=2e-6)
    assert np.allclose((hk[2].velocity - hk[0].velocity) / (2 * h), hk[1].acceleration, atol=2e-5)
    W = (hk[2].R_world_hook - hk[0].R_world_hook) / (2 * h) @ R.T
    assert np.allclose([W[2, 1], W[0, 2], W[1, 0]], hk[1].angular_velocity, atol=2e-6)
    assert np.allclose((hk[2].angular_velocity - hk[0].angular_velocity) / (2 * h), hk[1].angular_acceleration,
                       atol=2e-5)
    # hook z axis points up the rope toward the trolley
    st = m.crane_state(tr.q[k], tr.qd[k])
    top = np.array([st["trolley"], st["bridge"], 0.0])
    up = (top - hk[1].position) / np.linalg.norm(top - hk[1].position)
    assert np.allclose(R[:, 2], up, atol=1e-12)


def test_rest_hook_frame_is_identity_and_reads_plus_g():
    for crane, name in (("hoang_lab", "planar"), ("industrial_overhead_5t", "double_pendulum")):
        m = make_model(crane, name)
        q, qd = m.rest_state()
        hk = m.hook_kinematics(q, qd, m.accelerations(q, qd, {a: acceleration(0.0) for a in m.axes}))
        assert np.allclose(hk.R_world_hook, np.eye(3))
        assert np.allclose(hk.specific_force_hook(m.params["g"]), [0, 0, m.params["g"]])
