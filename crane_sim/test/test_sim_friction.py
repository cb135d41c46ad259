"""Stick–slip friction (crane_sim.friction) on the project's planar plant."""
from __future__ import annotations

import math

import numpy as np
import pytest

from crane_description import Friction
from crane_sim.friction import FrictionParams, StickSlipFriction, friction_axis_force
from crane_sim.integrate import rk4_step
from crane_sim.numeric_model import FORCE, AxisInput
from crane_sim.registry import make_model


def run(model, friction, applied, t_end, dt=5e-3, q0=None, qd0=None):
    """Step the plant with friction (the documented protocol); applied(t) -> N. Returns t, q, qd, stuck."""
    q = np.zeros(model.n) if q0 is None else np.array(q0, float)
    qd = np.zeros(model.n) if qd0 is None else np.array(qd0, float)
    n = int(round(t_end / dt))
    Q, QD, S = [q.copy()], [qd.copy()], [bool(friction.stuck)]
    for k in range(n):
        f_app = applied(k * dt)
        f_fric, stuck = friction_axis_force(model, q, qd, "trolley", f_app, friction)
        inp = {"trolley": AxisInput(FORCE, f_app + f_fric)}
        q, qd = rk4_step(lambda t, qq, vv: model.solve(qq, vv, inp).qdd, k * dt, q, qd, dt)
        Q.append(q.copy()), QD.append(qd.copy()), S.append(bool(stuck))
    return np.arange(n + 1) * dt, np.array(Q), np.array(QD), np.array(S)


def zero_crossing_period(t, x):
    s = np.signbit(x)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    return 2.0 * np.mean(np.diff(tc))


def test_stuck_trolley_makes_a_fixed_pivot_pendulum():
    """Held by stiction (m g θ ≈ 10 N < 50 N), the load swings at sqrt(g/L) = 1 rad/s; free (no friction) at
    sqrt(g/L (1 + m/M)) = 1.005 rad/s ([kress] eq. 20)."""
    model = make_model("ornl_overhead", "planar")
    q0 = [0.0, 0.1]
    t, q, _, stuck = run(model, StickSlipFriction(FrictionParams(0.0, 40.0, 50.0)), lambda t: 0.0, 14.0, q0=q0)
    assert stuck.all() and np.abs(q[:, 0]).max() < 1e-6  # held (O(dt²) per-step drift only)
    assert 2 * math.pi / zero_crossing_period(t, q[:, 1]) == pytest.approx(1.0, rel=2e-3)
    t, q, _, stuck = run(model, StickSlipFriction(FrictionParams()), lambda t: 0.0, 14.0, q0=q0)
    assert not stuck.any()
    assert 2 * math.pi / zero_crossing_period(t, q[:, 1]) == pytest.approx(math.sqrt(1.01), rel=2e-3)


def test_breakaway_at_stiction_then_coulomb_acceleration():
    """A force ramp 100 N/s breaks the trolley away when it exceeds F_s = 300 N (t = 3 s); right after, the
    acceleration is (F − F_c)/M (pendulum still hanging straight)."""
    model = make_model("ornl_overhead", "planar", overrides={"m_p": 1e-6})
    fr = StickSlipFriction(FrictionParams(0.0, 200.0, 300.0))
    dt = 2e-3
    t, q, qd, stuck = run(model, fr, lambda t: 100.0 * t, 3.5, dt=dt)
    t_break = t[np.argmax(~stuck)]
    assert t_break == pytest.approx(3.0, abs=3 * dt)
    k = np.searchsorted(t, 3.3)
    acc = (qd[k + 1, 0] - qd[k - 1, 0]) / (2 * dt)
    assert acc == pytest.approx((100.0 * t[k] - 200.0) / 1000.0, rel=0.01)


def test_coulomb_stops_a_sliding_trolley_and_it_stays_stopped():
    """v0 = 0.5 m/s, F_c = 100 N, no drive: stops after M v0 / F_c = 5 s and does not reverse."""
    model = make_model("ornl_overhead", "planar", overrides={"m_p": 1e-6})
    t, q, qd, stuck = run(model, StickSlipFriction(FrictionParams(0.0, 100.0, 120.0), initially_at_rest=False),
                          lambda t: 0.0, 6.0, qd0=[0.5, 0.0])
    t_stop = t[np.argmax(stuck)]
    assert t_stop == pytest.approx(5.0, abs=0.01)
    assert np.abs(qd[t > 5.02, 0]).max() < 1e-9 and np.all(qd[:, 0] >= -1e-9)
    assert q[-1, 0] == pytest.approx(0.5 * 0.5 * 5.0, rel=1e-3)  # v0 t/2


def test_viscous_and_coulomb_sliding_force():
    fr = StickSlipFriction(FrictionParams(viscous=20.0, coulomb=50.0), initially_at_rest=False)
    assert fr.sliding_force(2.0) == pytest.approx(-90.0)
    assert fr.sliding_force(-2.0) == pytest.approx(90.0)
    out = fr.update(2.0, 0.0, 0.0)
    assert not out.stuck and out.force == pytest.approx(-90.0)


def test_batched_friction_equals_scalar():
    params = FrictionParams(0.0, np.array([10.0, 50.0, 80.0]), np.array([20.0, 60.0, 0.0]))
    batch = StickSlipFriction(params)
    singles = [StickSlipFriction(FrictionParams(0.0, c, s)) for c, s in zip([10.0, 50.0, 80.0], [20.0, 60.0, 0.0])]
    rng = np.random.default_rng(0)
    for _ in range(50):
        v, fa, fh = rng.normal(0, 1e-4, 3), rng.normal(0, 60, 3), rng.normal(0, 30, 3)
        out = batch.update(v, fa, fh)
        for i, s in enumerate(singles):
            o = s.update(v[i], fa[i], fh[i])
            assert bool(out.stuck[i]) == bool(o.stuck) and out.force[i] == pytest.approx(o.force)


def test_from_description_and_bad_parameters():
    p = FrictionParams.from_description(Friction(viscous=10.0, coulomb=5.0, stiction=8.0))
    assert (p.viscous, p.coulomb, p.breakaway) == (10.0, 5.0, 8.0)
    assert FrictionParams(coulomb=5.0).breakaway == 5.0
    for kwargs, name in (({"coulomb": -1.0}, "coulomb"), ({"viscous": math.nan}, "viscous"),
                         ({"coulomb": 10.0, "stiction": 5.0}, "stiction"), ({"stick_velocity": 0.0}, "stick_velocity")):
        with pytest.raises(ValueError, match=name):
            FrictionParams(**kwargs)


# ---- disturbances (crane_sim.disturbances): forces on the plant --------------------------------------------
from crane_sim.disturbances import Gust, InitialSwing, PayloadMassChange, WindForce, drag_force  # noqa: E402
from crane_sim.numeric_model import ACCELERATION  # noqa: E402
from crane_sim.plant import Plant  # noqa: E402


def test_steady_wind_equilibrium_angle():
    """A steady horizontal force F on the payload balances at tan θ = F/(m g) (trolley held)."""
    model = make_model("ornl_overhead", "planar")
    plant = Plant(model)
    wind = WindForce(steady=(5.0, 0.0, 0.0))
    theta = math.atan(5.0 / (10.0 * 10.0))
    plant.set_state(sway_x=theta)
    qdd = model.solve(plant.q, plant.qd, {"trolley": AxisInput(ACCELERATION, 0.0)}, wind(0.0, plant)).qdd
    assert abs(qdd[model.index("sway_x")]) < 1e-12
    plant.set_state(sway_x=0.0)
    qdd = model.solve(plant.q, plant.qd, {"trolley": AxisInput(ACCELERATION, 0.0)}, wind(0.0, plant)).qdd
    assert qdd[model.index("sway_x")] == pytest.approx(5.0 / (10.0 * 10.0), rel=1e-9)  # F/(m l), toward +x


def test_turbulence_statistics_and_gust_shape():
    w = WindForce(turbulence_std=20.0, correlation_time=2.0, seed=1)
    f = np.array([w.force_world(k * 0.1)[0] for k in range(20000)])
    assert f.std() == pytest.approx(20.0, rel=0.1)
    lag = 20  # 2 s = T
    rho = np.corrcoef(f[:-lag], f[lag:])[0, 1]
    assert rho == pytest.approx(math.exp(-1.0), abs=0.08)
    g = Gust(10.0, 4.0, (100.0, 0.0, 0.0))
    assert g.force(12.0)[0] == pytest.approx(100.0) and g.force(9.0)[0] == 0.0 and g.force(11.0)[0] == pytest.approx(50.0)


def test_payload_mass_change_and_initial_swing():
    model = make_model("ornl_overhead", "planar")
    change = PayloadMassChange(0.05, 20.0)
    plant = Plant(model, force_hooks=[change], default_inputs={"trolley": AxisInput(ACCELERATION, 0.0)})
    InitialSwing(sway_x=0.05).apply(plant)
    assert plant.crane_state()["sway_x"] == pytest.approx(0.05)
    plant.step(0.1)
    assert change.done and plant.model.params["m_p"] == 20.0
    with pytest.raises(ValueError, match="coordinate"):
        InitialSwing(sway_y=0.1).apply(plant)


def test_drag_force_and_bad_disturbance_parameters():
    assert drag_force((10.0, 0.0, 0.0), 10.0)[0] == pytest.approx(0.5 * 1.225 * 1.2 * 10.0 * 100.0)
    with pytest.raises(ValueError, match="correlation_time"):
        WindForce(correlation_time=0.0)
    with pytest.raises(ValueError, match="new_mass"):
        PayloadMassChange(1.0, 0.0)
    with pytest.raises(ValueError, match="area"):
        drag_force((1.0, 0.0, 0.0), -1.0)
