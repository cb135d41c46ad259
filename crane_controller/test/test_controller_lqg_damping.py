"""The lqr design (crane_controller.lqg) on the seed cranes at their control periods and with their drives: every
closed-loop mode damped (a double pendulum's hook-load mode too: it was left at ζ ≈ 0.01, a gust's hook-load swing
rang for minutes), stable with one control period of dead time it was not designed for, and the operator-mode
design (LqgWeights.for_operator) stops a pushed load within about one pendulum period, sooner than the plan's
design, without pulling the trolley back. Library level: the discrete model of the design itself, full state, no estimator."""
import math

import numpy as np
import pytest
from crane_description import load

from crane_controller import lqg

CRANES = {"hoang_lab": 0.02, "industrial_overhead_5t": 0.04, "ornl_overhead": 0.02}  # control periods (s)


def _design(name, weights, latency=0.0):
    crane = load(name)
    kind = "force" if crane.trolley.drive.kind == "force" else "velocity"
    return crane, kind, lqg.design(crane, "trolley", crane.rope.length, kind, CRANES[name], latency, weights)


def _damping(poles, dt):
    s = np.log(poles.astype(complex)) / dt
    return [(abs(x), -x.real / abs(x)) for x in s if x.imag > 1e-9]


def _pushed_load(name, weights, periods=12):
    """|hook angle| and trolley position after the load is pushed into a swing of the first mode (a rate in that
    mode's shape), closed loop u = −K x on the design model."""
    crane, _, d = _design(name, weights)
    x = np.zeros(d.Phi.shape[0])
    na = d.n_angles
    n = 2 + 2 * na
    lam, V = np.linalg.eig(-lqg.axis_plant(crane, "trolley", crane.rope.length, "force").A[2 + na:n, 2:2 + na])
    i = int(np.argmin(lam.real))
    x[2 + na:n] = V[:, i].real / V[0, i].real
    T = 2 * math.pi / crane.natural_frequency(crane.rope.length)
    n = int(periods * T / CRANES[name])
    th, p = np.zeros(n), np.zeros(n)
    for k in range(n):
        th[k], p[k] = x[2], x[0]
        x = d.Phi @ x + d.Gamma[:, 0] * float(-(d.K @ x)[0])
    return np.abs(th), p, T


@pytest.mark.parametrize("name", list(CRANES))
@pytest.mark.parametrize("operator", [False, True])
def test_every_closed_loop_mode_is_damped_and_survives_a_period_of_dead_time(name, operator):
    w = lqg.LqgWeights()
    w = w.for_operator() if operator else w
    _, _, d = _design(name, w)
    modes = _damping(d.closed_loop_poles, CRANES[name])
    assert modes and min(z for _, z in modes) >= 0.025, modes
    if name == "industrial_overhead_5t":  # the hook-load mode (6.5 rad/s; ζ 0.01 with the old mode2 weight 0.1)
        assert any(5.5 < wn < 7.5 and z >= 0.025 for wn, z in modes), modes
    # the same gain on a plant with one more control period of dead time than designed for: still stable
    crane, kind, _ = _design(name, w)
    Phi, Gam, _, _ = lqg.discretise(lqg.axis_plant(crane, "trolley", crane.rope.length, kind), CRANES[name],
                                    CRANES[name])
    Kz = np.zeros((1, Phi.shape[0]))
    Kz[0, :d.K.shape[1]] = d.K[0]
    assert max(abs(np.linalg.eigvals(Phi - Gam @ Kz))) < 1.0


@pytest.mark.parametrize("name", list(CRANES))
def test_operator_design_stops_a_pushed_load_within_about_a_period(name):
    th_op, p_op, T = _pushed_load(name, lqg.LqgWeights().for_operator())
    th_plan, p_plan, _ = _pushed_load(name, lqg.LqgWeights())
    dt = CRANES[name]

    def t10(th):  # s: the last time the swing is above 10 % of its peak
        return dt * np.nonzero(th > 0.1 * th.max())[0][-1]
    # measured: 1.00 / 1.07 / 1.05 T (plan weights 1.31 / 1.65 / 1.17 T)
    assert t10(th_op) <= 1.1 * T and t10(th_op) < t10(th_plan), (t10(th_op), t10(th_plan), T)
    # the plan weights pull the trolley back to the plan's position; the operator design lets it stay where it
    # caught the load (it creeps by < 5 % of its excursion over the last period: measured 2–3 %)
    assert abs(p_plan[-1]) <= 0.05 * np.abs(p_plan).max()
    assert abs(p_op[-1]) >= 0.2 * np.abs(p_op).max()
    assert np.ptp(p_op[-int(T / dt):]) <= 0.05 * np.abs(p_op).max()


def test_use_weights_keeps_the_states_and_accept_position_keeps_the_total():
    crane = load("hoang_lab")
    ax = lqg.LqgAxis(crane, "trolley", "force", 0.02)
    ax.reset(0.3, 0.0)
    ax.correct(0.35, 0.01, (math.radians(1.0), 0.0))
    nom, dev = ax.z_nom.copy(), ax.z_dev.copy()
    k_plan = ax.d.K.copy()
    ax.use_weights(lqg.LqgWeights().for_operator())
    assert np.array_equal(ax.z_nom, nom) and np.array_equal(ax.z_dev, dev)
    assert not np.allclose(ax.d.K, k_plan)
    total = ax.z_nom + ax.z_dev
    ax.accept_position()
    assert ax.z_dev[0] == 0.0 and np.allclose(ax.z_nom + ax.z_dev, total)
    assert ax.nominal[0] == pytest.approx(0.3 + dev[0])  # held where the filter has the axis, not at the nominal
    ax.use_weights(lqg.LqgWeights())
    assert np.allclose(ax.d.K, k_plan)


def test_manual_lqr_holds_speed_while_moving_and_stops_where_the_trolley_is():
    """MANUAL with lqr, no plant: the encoder follows the shaped reference but 30 mm ahead after a push; the
    operator design runs while the reference moves, and at rest the crane is held where the trolley is (the
    plan weights again), not pulled back to the reference's stop point."""
    from crane_controller.controller import IDLE, Controller, ControllerConfig
    from crane_controller.manual import StickInput
    from crane_controller.types import AxisMeas, Sway

    crane = load("hoang_lab")
    dt = 0.02
    ctl = Controller(crane, ControllerConfig(law="lqr", control_period=dt))
    assert ctl.enter_manual(0.0) == ""
    L = ctl.lqg["trolley"]
    x, x_ref, seen_operator = crane.trolley.limits.start_position, None, False
    for k in range(int(12.0 / dt)):
        t = k * dt
        ctl.set_stick(StickInput(trolley=0.5) if t < 1.0 else None)
        push = 0.03 if t > 0.8 else 0.0
        ctl.update(t, {"trolley": AxisMeas(x + push, 0.0)}, {"x": Sway(), "y": Sway()})
        seen_operator |= L.weights == ctl.cfg.lqg.for_operator()
        if ctl.state == IDLE:
            break
        x_ref = ctl._manual.ax["trolley"].xs if ctl._manual is not None else x_ref
        x = x_ref
    assert seen_operator and ctl.state == IDLE and L.weights == ctl.cfg.lqg
    assert ctl.reference.goal["trolley"] == pytest.approx(x + 0.03, abs=2e-3), (ctl.reference.goal, x)
