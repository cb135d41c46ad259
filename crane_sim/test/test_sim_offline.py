"""Offline API, batches, the Plant stepper, friction wiring, paper reproductions and cranebench agreement."""
import dataclasses
import json
import math

import numpy as np
import pytest
from crane_description import load

from crane_description.reproduce import DERIVED, PRINTED, Row

from crane_sim import cli, repro_plant, reproduce
from crane_sim.numeric_model import acceleration, force
from crane_sim.registry import make_model
from crane_sim.offline import run_acceleration_profile, run_commands
from crane_sim.plant import Plant, make_plant


def test_hoang2014_N1_profile_swing_and_residual_on_nonlinear_model():
    # [hoang2014] Table 1, N=1 k=1: a0 = vmax ωn/2π for one period; θmax 2.654°, zero residual (linear theory)
    T = 2 * math.pi / math.sqrt(9.81 / 1.2)
    t = np.arange(0.0, 10.0, 1e-3)
    a = np.where(t < T, 0.5 / T, 0.0)
    r = run_acceleration_profile("hoang_lab", t, a, extra_time=3 * T + 0.1, interpolation="zoh")
    assert abs(math.degrees(float(r.max_sway())) - 2.654) < 0.01
    assert math.degrees(float(r.residual_sway())) < 0.02  # only the nonlinear remainder is left
    assert abs(r.trolley_velocity[-1] - 0.5) < 0.5 / T * 1e-3  # within one 1 ms sample of the switch
    assert np.all(r.sway_x[(r.t > 0) & (r.t < T)] < 0)  # accelerating forward: load behind
    with pytest.raises(ValueError, match="extra_time"):
        run_acceleration_profile("hoang_lab", t, a).residual_sway()


def test_holding_force_of_a_prescribed_acceleration():
    # at the first instant the rope transmits no inertial force ([hoang2014] eqs 1, 3: θ'' = -x''/l): F = m_t x''
    t = np.arange(0, 1.0, 0.01)
    r = run_acceleration_profile("hoang_lab", t, np.full(t.size, 0.3))
    assert math.isclose(float(r.axis_forces["trolley"][0]), 2.0 * 0.3, rel_tol=1e-12)
    # later: eq (1) with the simulated sway and velocity
    k = 50
    th, thd, xd = r.sway_x[k], r.sway_x_rate[k], r.trolley_velocity[k]
    thdd = (-9.81 * math.sin(th) - math.cos(th) * 0.3) / 1.2
    F = 2.85 * 0.3 + 0.85 * 1.2 * (math.cos(th) * thdd - thd ** 2 * math.sin(th)) + 10.0 * xd
    assert math.isclose(float(r.axis_forces["trolley"][k]), F, rel_tol=1e-9)


def test_batch_rope_length_sweep_equals_single_runs():
    t = np.arange(0.0, 4.0, 0.01)
    a = np.where(t < 1.0, 0.4, 0.0)
    lengths = np.array([0.6, 1.2, 2.0])
    batch = run_acceleration_profile("hoang_lab", t, a, overrides={"l": lengths}, extra_time=1.0)
    assert batch.sway_x.shape == (3, batch.t.size)
    for i, l in enumerate(lengths):
        one = run_acceleration_profile("hoang_lab", t, a, rope_length=float(l), extra_time=1.0)
        assert np.allclose(batch.sway_x[i], one.sway_x, atol=1e-13)
    # longer rope: slower pendulum, smaller peak sway for this short pulse
    assert batch.max_sway()[0] > batch.max_sway()[2]


def test_linear_interpolation_is_exact_for_a_ramp():
    t = np.linspace(0.0, 2.0, 21)  # 0.1 s samples of a = t
    r = run_acceleration_profile("hoang_lab", t, t.copy(), interpolation="linear")
    assert np.allclose(r.trolley, r.t ** 3 / 6, atol=1e-12)
    z = run_acceleration_profile("hoang_lab", t, t.copy(), interpolation="zoh")
    assert abs(z.trolley[-1] - 8 / 6) > 1e-2


def test_run_commands_velocity_drive_and_force():
    c = load("industrial_overhead_5t")  # velocity drives, time constant 0.05 s
    t = np.arange(0.0, 6.0, 0.01)
    r = run_commands(c, t, {"trolley": ("velocity", np.full(t.size, 0.5))}, model="double_pendulum")
    assert abs(r.trolley_velocity[-1] - 0.5) < 1e-6 and r.has_load_pendulum
    assert np.abs(r.load_sway_x).max() > 1e-3
    f = run_commands("hoang_lab", t, {"trolley": ("force", np.full(t.size, 2.85))})
    assert f.trolley_velocity[-1] > 0 and f.trolley_velocity[-1] < 1.0  # f11 = 10 N s/m limits the speed


def test_hoisting_profile_changes_rope_length():
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    r = run_acceleration_profile("yusop_lab", t, {"hoist": np.where(t < 1.0, 0.1, -0.1)}, model="planar_hoist",
                                 interpolation="zoh")
    assert math.isclose(float(r.rope_length[-1]), 0.305 + 0.1, abs_tol=1e-9)


def test_plant_steps_like_the_offline_api_and_state_round_trips():
    p = Plant(make_model("hoang_lab"))
    for _ in range(100):
        p.step(0.01, {"trolley": acceleration(0.2)})
    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    r = run_acceleration_profile("hoang_lab", t, np.full(t.size, 0.2), interpolation="zoh")
    assert math.isclose(p.crane_state()["sway_x"], float(r.sway_x[-1]), abs_tol=1e-12)
    s = p.get_state()
    p.step(0.05, {"trolley": 1.0})
    p.set_state(s.q, s.qd, t=s.t)
    assert p.t == s.t and np.array_equal(p.q, s.q)
    p.set_state(sway_x=0.1, trolley_rate=0.2)
    assert p.crane_state()["sway_x"] == pytest.approx(0.1) and p.crane_state()["trolley_velocity"] == 0.2
    with pytest.raises(ValueError):
        p.step(0.0105)


def test_plant_stiction_holds_then_breaks_away():
    c = load("hoang_lab")
    tr = dataclasses.replace(c.trolley, friction=dataclasses.replace(c.trolley.friction, coulomb=3.0, stiction=5.0))
    p = make_plant(dataclasses.replace(c, trolley=tr))
    for _ in range(20):
        p.step(0.01, {"trolley": force(4.0)})  # below the 5 N break-away force
    assert p.crane_state()["trolley_velocity"] == 0.0 and p.crane_state()["trolley"] == 0.0
    for _ in range(20):
        p.step(0.01, {"trolley": force(6.0)})
    assert p.crane_state()["trolley_velocity"] > 0.0


def test_alfares_uncontrolled_plan_reproduces_paper_within_15_percent():
    rows = repro_plant.rows_alfares()
    assert len(rows) == 3
    for row in rows:
        assert abs(row.ours - row.paper) <= 0.15 * row.paper, row


def test_reproduce_rows_and_exit_status(capsys, monkeypatch):
    """[hoang2014] Table 1 rows are printed numbers and all within tolerance; the executable's exit status is 0
    when every row is ok and 1 as soon as one misses (a MISS must not pass silently)."""
    rows = repro_plant.rows_hoang2014()
    assert len(rows) == 6 and all(r.provenance == PRINTED and r.ok for r in rows), rows
    miss = Row("[test]", "a deliberately wrong value", 2.0, "m", 0.1, DERIVED, expected=1.0, why="test")
    monkeypatch.setattr(reproduce, "ROW_PRODUCERS", [lambda: rows])
    assert reproduce.main([]) == 0
    monkeypatch.setattr(reproduce, "ROW_PRODUCERS", [lambda: rows, lambda: [miss]])
    capsys.readouterr()
    assert reproduce.main(["--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert [d["ok"] for d in data] == [True] * 6 + [False] and data[-1]["paper"] is None


def test_simulate_cli_json_csv_and_bad_arguments(tmp_path, capsys):
    assert cli.simulate_main(["--crane", "hoang_lab", "--distance", "1.0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_sway_deg"] > 0 and abs(out["final_position"] - 1.0) < 1e-6
    csv = tmp_path / "run.csv"
    assert cli.simulate_main(["--crane", "hoang_lab", "--distance", "0.5", "--csv", str(csv)]) == 0
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "t" and "sway_x" in header
    with pytest.raises(SystemExit) as e:
        cli.simulate_main(["--model", "nonsense"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        cli.simulate_main(["--physics-dt", "-1"])
    assert e.value.code == 2
    for bad, reason in ((["--distance", "400"], "outside the trolley rail"), (["--distance", "nan"], "finite"),
                        (["--crane", "nope"], "unknown crane 'nope'")):
        with pytest.raises(SystemExit) as e:
            cli.simulate_main(["--crane", "hoang_lab", *bad] if bad[0] != "--crane" else bad)
        assert e.value.code == 2
        assert reason in capsys.readouterr().err


def test_agrees_with_cranebench_planar_hoisting_plant():
    cb = pytest.importorskip("cranebench.plants.planar")
    from cranebench.integrate import rk4

    P = cb.PlanarParams(c_theta=0.0, u_max=np.array([1e9, 1e9]), l0=8.0)
    plant = cb.PlanarCrane(P)
    ours = make_model(load("yusop_lab"), "planar_hoist", overrides=dict(
        m_t=P.m_trolley, m_h=P.m_winch, m_p=P.m_payload, c_x=P.b_x, c_l=P.b_l, g=cb.G))
    dt, n = 1e-3, 3000
    t = np.arange(n + 1) * dt
    Fx = 2e4 * np.sin(1.3 * t)
    Fl = -P.m_payload * cb.G + 3e3 * np.cos(0.7 * t)
    x = np.array([0.0, 8.0, 0.05, 0.0, 0.0, 0.0])
    X = [x]
    for k in range(n):
        x = rk4(plant.dynamics, t[k], x, dt, np.array([Fx[k], Fl[k]]), np.zeros(3))
        X.append(x)
    X = np.array(X)
    r = run_commands(ours, t, {"trolley": ("force", Fx), "hoist": ("force", Fl)},
                     initial=(np.array([0.0, 8.0, 0.05]), np.zeros(3)), interpolation="zoh")
    assert np.abs(r.q - X[:, :3]).max() < 1e-8


def test_large_batch_split_across_threads_equals_single_runs(monkeypatch):
    """Batches of >= 32 scenarios run in worker threads (contiguous slices): every slice boundary must map to
    the right scenario."""
    monkeypatch.setenv("CRANE_SIM_THREADS", "3")
    t = np.arange(0.0, 2.0, 0.01)
    a = np.where(t < 0.5, 0.3, 0.0)
    lengths = np.linspace(0.5, 1.5, 50)
    batch = run_acceleration_profile("hoang_lab", t, a, overrides={"l": lengths})
    for i in (0, 16, 17, 33, 34, 49):
        one = run_acceleration_profile("hoang_lab", t, a, rope_length=float(lengths[i]))
        assert np.allclose(batch.sway_x[i], one.sway_x, atol=1e-13)
