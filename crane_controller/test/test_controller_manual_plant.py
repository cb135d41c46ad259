"""Operator mode through the controller core and a small linear crane plant (ROS-free, no crane_sim): a
full-deflection step and release on the seed cranes leaves ≤ 10 % of the unshaped ramp's residual sway and the
load at rest within ±10 mm of the trolley's stop point within one pendulum period; the shaper follows a hoisting
rope; the reduced-overtravel shaper overtravels less than ZVD; inching, return to release, soft approach; the
watchdog and exit in MANUAL.

The plant: per travel axis the drive of the crane description (velocity: first-order lag + acceleration limit;
force: the rigid trolley with viscous friction and the payload's reaction m_p g θ, [hoang2014] eqs 1–2 linearised)
and the linear pendulum of :func:`crane_controller.linear_models.for_crane` (single: θ̈ = −(gθ + a + 2 l̇ θ̇)/l
with a changing rope; double pendulum for a hook + load), RK4 at 5 ms (or half the drive lag)."""
import math

import numpy as np
import pytest
from crane_description import load

from crane_controller import linear_models
from crane_controller.controller import FAULT, IDLE, MANUAL, STOPPING, Controller, ControllerConfig
from crane_controller.manual import ManualConfig, StickInput
from crane_controller.types import AxisMeas, StopCause, Sway

CYCLES = {"hoang_lab": 0.02, "industrial_overhead_5t": 0.04, "ornl_overhead": 0.02}


class LinearCrane:
    """One travel axis (the trolley) and its load, linear, for tests of the core."""

    def __init__(self, crane, rope: float | None = None, rope_rate: float = 0.0, start: float | None = None):
        self.c = crane
        self.l0, self.l_rate = rope or crane.rope.length, rope_rate
        self.t = 0.0
        self.x = crane.trolley.limits.start_position if start is None else start
        self.v = 0.0
        self.double = crane.hook is not None
        self.q = np.zeros(4 if self.double else 2)  # angles then rates
        self.cmd = 0.0
        self._models = {}
        self.kind = crane.trolley.drive.kind
        self.bridge = crane.bridge.limits.start_position if crane.bridge is not None else 0.0  #: m, at rest

    @property
    def rope(self) -> float:
        return self.l0 + self.l_rate * self.t

    def _deriv(self, x, v, q, t):
        c, g = self.c, self.c.gravity
        l = self.l0 + self.l_rate * t
        lim = c.trolley.limits
        if self.kind == "force":
            f = min(max(self.cmd, -lim.max_force), lim.max_force)
            a = (f - c.trolley.friction.viscous * v + c.payload.mass * g * q[0]) / c.trolley.mass
        else:
            tau = max(c.trolley.drive.time_constant, 0.01)
            a = min(max((self.cmd - v) / tau, -lim.max_acceleration), lim.max_acceleration)
        if self.double:
            key = round(l, 3)
            if key not in self._models:
                m = linear_models.for_crane(c, key)
                self._models[key] = (m.A[:4, :4], m.B[:4, 0])
            A, B = self._models[key]
            dq = A @ q + B * a
        else:
            dq = np.array([q[1], -(g * q[0] + a + 2 * self.l_rate * q[1]) / l])
        return v, a, dq

    def step(self, dt: float):
        h = 5e-3 if self.kind == "force" else min(5e-3, 0.5 * max(self.c.trolley.drive.time_constant, 0.01))
        n = max(1, int(math.ceil(dt / h - 1e-9)))
        h = dt / n
        for _ in range(n):
            x, v, q, t = self.x, self.v, self.q, self.t
            k1 = self._deriv(x, v, q, t)
            k2 = self._deriv(x + h / 2 * k1[0], v + h / 2 * k1[1], q + h / 2 * k1[2], t + h / 2)
            k3 = self._deriv(x + h / 2 * k2[0], v + h / 2 * k2[1], q + h / 2 * k2[2], t + h / 2)
            k4 = self._deriv(x + h * k3[0], v + h * k3[1], q + h * k3[2], t + h)
            self.x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            self.v += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            self.q = q + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
            self.t += h

    @property
    def sway(self) -> tuple[float, float]:
        n = len(self.q) // 2
        return float(self.q[0]), float(self.q[n])

    @property
    def load_x(self) -> float:
        """m: the load's horizontal position (hook + sling on a double pendulum)."""
        if self.double:
            return self.x + self.rope * math.sin(self.q[0]) + self.c.hook.sling_length * math.sin(self.q[1])
        return self.x + self.rope * math.sin(self.q[0])


def session(name, stick_at, duration, shaper="zvd", law="partial_state", pass_rope=True, rope_rate=0.0,
            config=None, sway_ok_at=None, plant_rope=None, start=None, retune_at=None):
    """Run the core in MANUAL on the plant; ``stick_at(t)`` → (StickInput | None, antisway); ``retune_at``:
    (t, rope) — from t on the controller is given that identified rope (:meth:`Controller.retune_rope`)."""
    crane = load(name)
    dt = CYCLES.get(name, 0.02)
    plant = LinearCrane(crane, plant_rope, rope_rate, start)
    c = Controller(crane, ControllerConfig(law=law, control_period=dt))
    cfg = config or ManualConfig(shaper=shaper)
    assert c.enter_manual(0.0, cfg) == ""
    rec = []
    for k in range(int(round(duration / dt))):
        t = k * dt
        stick, antisway = stick_at(t)
        c.set_stick(stick, antisway)
        th, thd = plant.sway
        ok = True if sway_ok_at is None else sway_ok_at(t)
        if retune_at is not None and t >= retune_at[0]:
            c.retune_rope(retune_at[1])
        meas = {"trolley": AxisMeas(plant.x, plant.v), "bridge": AxisMeas(plant.bridge, 0.0)}
        out = c.update(t, meas, {"x": Sway(th, thd), "y": Sway()} if ok else None, sway_ok=ok,
                       why_not="" if ok else "estimate stale", rope_length=plant.rope if pass_rope else None)
        rec.append((t, plant.x, plant.v, th, plant.load_x, out.state, out.cause))
        plant.cmd = out.values["trolley"]
        plant.step(dt)
    r = np.array(rec)
    return c, {"t": r[:, 0], "x": r[:, 1], "v": r[:, 2], "sway": r[:, 3], "load": r[:, 4], "state": r[:, 5],
               "cause": r[:, 6]}, plant


def full_step(t_hold):
    return lambda t: (StickInput(trolley=1.0) if t < t_hold else StickInput() if t < t_hold + 1.0 else None, True)


def unshaped_step(t_hold):
    return lambda t: (StickInput(trolley=1.0) if t < t_hold else StickInput() if t < t_hold + 1.0 else None, False)


def _period(name):
    crane = load(name)
    m = linear_models.for_crane(crane)
    w = linear_models.modes(m)[0][0] if m.A.shape[0] == 5 else math.sqrt(-m.A[1, 0])
    return 2 * math.pi / w


def _hold_time(name):
    """s at full speed: 2.5 periods, so the unshaped start's and stop's swings add (the worst case for the
    baseline), well inside the rails."""
    lim = load(name).trolley.limits
    return min(2.5 * _period(name), 0.6 * (lim.position_max - lim.start_position) / lim.max_velocity)


def _after_stop(c, tr):
    rel = [r for r in c.manual_status()["releases"] if r["axis"] == "trolley"]
    assert rel and rel[0]["t_stop"] is not None, "the shaped stop never came to rest"
    return rel[0], tr["t"] >= rel[0]["t_stop"] - 1e-9


@pytest.mark.parametrize("name", ["hoang_lab", "industrial_overhead_5t", "ornl_overhead"])
@pytest.mark.parametrize("law", ["feedforward", "partial_state"])
def test_full_step_and_release_leaves_under_10_percent_of_the_unshaped_sway(name, law):
    T = _period(name)
    th = _hold_time(name)
    dur = th + 1.0 + 2 * T + 3 * T + 2.0
    c, tr, _ = session(name, full_step(th), dur, law=law)
    rel, after = _after_stop(c, tr)
    res = np.abs(tr["sway"][after]).max()
    cu, tu, _ = session(name, unshaped_step(th), dur, law=law)
    rel_u, after_u = _after_stop(cu, tu)
    res_u = np.abs(tu["sway"][after_u]).max()
    assert res_u > math.radians(1.0)  # the unshaped ramp throws the load
    assert res <= 0.1 * res_u and res <= math.radians(0.3), (math.degrees(res), math.degrees(res_u))
    # the load at rest within ±10 mm of the trolley's stop point, at the latest one period after it stops
    settled = tr["t"] >= rel["t_stop"] + T
    window = settled & (tr["t"] <= rel["t_stop"] + 3 * T)
    assert np.abs(tr["load"][window] - rel["stop"]).max() <= 0.010
    assert abs(tr["x"][-1] - rel["stop"]) <= 0.010
    assert np.all(tr["state"][tr["t"] < rel["t_stop"]] == MANUAL) and tr["state"][-1] == IDLE


def test_the_shaper_follows_a_hoisting_rope():
    """ornl_overhead hoisting 10 m → 16 m during the move: the shaper at the hoist joint's rope leaves less sway
    than the one frozen at the description's rope (Singhose et al. 2000)."""
    name, rate = "ornl_overhead", 0.4
    th = 12.0
    dur = th + 1.0 + 1.2 * _period(name) * math.sqrt(1.6) + 15.0

    def stick(t):
        s, a = full_step(th)(t)
        return s, a

    res = {}
    for pass_rope in (True, False):
        c, tr, plant = session(name, stick, dur, law="feedforward", pass_rope=pass_rope, rope_rate=rate)
        rel, after = _after_stop(c, tr)
        res[pass_rope] = np.abs(tr["sway"][after]).max()
    assert plant.rope > 15.0
    assert res[True] < 0.5 * res[False], {k: math.degrees(v) for k, v in res.items()}
    assert res[True] < math.radians(0.3)


def test_reduced_overtravel_shaper_overtravels_less_than_zvd_in_closed_loop():
    name = "ornl_overhead"
    th = 10.0
    ot = {}
    for shaper in ("zvd", "umzvd", "zv"):
        c, tr, _ = session(name, full_step(th), th + 25.0, shaper=shaper, law="feedforward")
        rel, after = _after_stop(c, tr)
        ot[shaper] = rel["overtravel"]
        assert np.abs(tr["sway"][after]).max() < math.radians(0.3)
    T = _period(name)
    assert ot["zvd"] == pytest.approx(1.0 * T / 2, rel=0.02)  # v·T/2 at 1 m/s
    assert ot["umzvd"] < 0.8 * ot["zvd"] and ot["zv"] < ot["zvd"]


def test_inching_tap_moves_the_inching_distance_sway_free():
    name = "industrial_overhead_5t"
    cfg = ManualConfig(shaper="zvd", inching_distance=0.05, inching_tap_s=0.3)
    x0 = load(name).trolley.limits.start_position
    c, tr, plant = session(name, lambda t: (StickInput(trolley=1.0) if 0.2 <= t < 0.4 else StickInput()
                                            if t < 6.0 else None, True), 14.0, config=cfg)
    assert plant.x == pytest.approx(x0 + 0.05, abs=0.002)
    assert np.abs(tr["sway"]).max() < math.radians(0.3)
    assert c.state == IDLE


def test_return_to_release_comes_back_to_the_release_point():
    name = "ornl_overhead"
    cfg = ManualConfig(shaper="zvd", return_to_release=True)
    c, tr, plant = session(name, lambda t: (StickInput(trolley=0.5) if t < 8.0 else StickInput() if t < 9
                                            else None, True), 40.0, config=cfg)
    rel = c.manual_status()["releases"][0]
    assert plant.x == pytest.approx(rel["position"], abs=0.005)
    assert c.state == IDLE


@pytest.mark.parametrize("name", ["hoang_lab", "ornl_overhead"])
def test_soft_approach_stops_sway_free_before_the_soft_limit(name):
    crane = load(name)
    lim = crane.trolley.limits
    start = lim.position_max - 15.0 if name == "ornl_overhead" else None
    c, tr, plant = session(name, lambda t: (StickInput(trolley=1.0), True), 40.0 if name == "ornl_overhead" else 16.0,
                           start=start)
    soft_max = c.limits["trolley"].soft_max
    assert tr["x"].max() < soft_max and plant.x > soft_max - 0.05  # stopped just inside, on the stick
    assert np.all(tr["state"] == MANUAL) and np.all(tr["cause"] == StopCause.NONE)
    moving = np.flatnonzero(np.abs(tr["v"]) > 5e-3)  # m/s: the approach is over (the position loop creeps on)
    at_rest = tr["t"] > tr["t"][moving[-1]]
    assert tr["t"][-1] - tr["t"][moving[-1]] > _period(name)  # at rest for over a period before the end
    assert np.abs(tr["sway"][at_rest]).max() < math.radians(0.3)
    assert lim.position_max > soft_max


def test_watchdog_in_manual_stops_and_faults_with_the_cause():
    name = "industrial_overhead_5t"
    c, tr, plant = session(name, lambda t: (StickInput(trolley=1.0), True), 12.0, law="partial_state",
                           sway_ok_at=lambda t: t < 4.0)
    assert STOPPING in tr["state"] and tr["state"][-1] == FAULT
    assert int(tr["cause"][-1]) == StopCause.SWAY_ESTIMATE_LOST
    assert abs(plant.v) < 1e-3
    assert "FAULT" in c.enter_manual(12.0)


def test_exit_manual_ramps_to_rest_then_idle_and_antisway_off_is_the_plain_ramp():
    name = "ornl_overhead"
    crane = load(name)
    dt = CYCLES[name]
    c = Controller(crane, ControllerConfig(law="feedforward", control_period=dt))
    plant = LinearCrane(crane)
    c.enter_manual(0.0, ManualConfig(shaper="zvd"))
    v_ref = []
    for k in range(int(30 / dt)):
        t = k * dt
        if k * dt < 5.0:
            c.set_stick(StickInput(trolley=1.0), antisway=False)
        elif abs(t - 5.0) < dt / 2:
            c.exit_manual(t)
        meas = {"trolley": AxisMeas(plant.x, plant.v), "bridge": AxisMeas(plant.bridge, 0.0)}
        out = c.update(t, meas, {"x": Sway(*plant.sway), "y": Sway()}, rope_length=plant.rope)
        v_ref.append(out.values["trolley"])
        plant.cmd = out.values["trolley"]
        plant.step(dt)
    a = crane.trolley.limits.max_acceleration
    assert v_ref[int(round(1.0 / (a * dt))) + 1] == pytest.approx(1.0, abs=1e-9)  # unshaped: full speed after v/a
    assert c.state == IDLE and abs(plant.v) < 1e-6


def test_soft_approach_stops_before_a_blocked_zone():
    from crane_controller.manual import BlockedZone
    cfg = ManualConfig(shaper="zvd", blocked_zones=(BlockedZone(trolley=(3.0, 4.0)),))
    c, tr, plant = session("hoang_lab", lambda t: (StickInput(trolley=1.0), True), 14.0, config=cfg)
    assert tr["load"].max() < 3.0 and plant.x > 3.0 - 0.05
    assert np.all(tr["state"] == MANUAL)
    with pytest.raises(ValueError, match=r"blocked_zones\[0\]\.trolley"):
        ManualConfig(blocked_zones=(BlockedZone(trolley=(4.0, 3.0)),)).check()



@pytest.mark.parametrize("rope", [1.3, 1.44])
def test_lqr_microspeed_release_comes_to_rest_without_a_kick_or_a_creep(rope):
    """lqr in MANUAL on hoang_lab's force drive, the true sway fed back, the rope (as a hoist joint reports it)
    longer than the description's: a microspeed press and release comes to rest where the shaped reference
    stops, and the load stays there. The LQG nominal is put at rest on the step after the reference's last
    deceleration step; put at rest one step early (the old code: whenever that step's speed was not 0, which
    depends on where the shaper's delays fall on the control grid) the step was applied on top of a nominal at
    rest, so the nominal ran on at −a·dt (0.9 mm/s: 6.6 mm in the window below at 1.44 m) and swung in the model,
    and the feedback put 0.014° into the load; now 0.0007°, 0.02 mm."""
    name = "hoang_lab"
    T = _period(name) * math.sqrt(rope / load(name).rope.length)
    hold = 2.3 * T
    stick = lambda t: (StickInput(trolley=1.0, microspeed=True) if t < hold else StickInput(microspeed=True), True)  # noqa: E731
    c, tr, _ = session(name, stick, hold + 2 * T + 3 * T, law="lqr", plant_rope=rope)
    rel, after = _after_stop(c, tr)
    window = after & (tr["t"] <= rel["t_stop"] + 3 * T)
    res = np.abs(tr["sway"][window]).max()
    creep = np.abs(tr["x"][window] - rel["stop"]).max()
    assert creep <= 0.5e-3, f"the trolley moved {1e3 * creep:.2f} mm after the stop"
    assert res <= math.radians(0.003), f"{math.degrees(res):.4f} deg after a microspeed release"
    L = c.lqg["trolley"]
    assert L.nominal[1] == 0.0 and abs(L.nominal[2]) <= math.radians(1e-4)  # the nominal at rest, not swinging


def test_lqr_rope_20_percent_long_identified_mid_move():
    """lqr in MANUAL, the rope 20 % longer than the description's and measured by no joint, the true sway fed
    back: a microspeed press released after ~1 period (issue 17's misses: hoang_lab session 4, ornl_overhead
    session 4). On the description's rope the lqr's nominal is the wrong pendulum (0.0136° here, 3.5 % of the
    unshaped 0.39°; through the EKF in bench_operator 0.025°, 32 %); given the rope mid-move (as
    crane_estimator.rope_id has it ~0.9 period after the press), the design is redone and its nominal replayed
    (LqgAxis.retune): 0.0053°, 1.3 % — the shaper keeps the description's rope until the next press.
    (ornl_overhead, the same release: 0.0100 → 0.0033°; not run here, 19 s.)"""
    name = "hoang_lab"
    crane = load(name)
    rope = 1.2 * crane.rope.length
    T = _period(name) * math.sqrt(1.2)
    stick = lambda t: (StickInput(trolley=1.0 * (t >= 1.0), microspeed=True) if t < 1.0 + 1.05 * T  # noqa: E731
                       else StickInput(microspeed=True), True)
    dur = 1.0 + 1.05 * T + 2 * T + 3 * T
    out = {}
    for label, law, retune in (("unshaped", "feedforward", None), ("told", "lqr", None),
                               ("identified", "lqr", (1.0 + 0.9 * T, rope))):
        shaper = "none" if label == "unshaped" else "zvd"
        c, tr, _ = session(name, stick, dur, shaper=shaper, law=law, pass_rope=False, plant_rope=rope,
                           retune_at=retune)
        rel, after = _after_stop(c, tr)
        window = after & (tr["t"] <= rel["t_stop"] + 3 * T)
        out[label] = np.abs(tr["sway"][window]).max()
        if retune:
            assert c.lqg["trolley"].d.rope_length == pytest.approx(rope, rel=0.02)
            assert c._manual is None or c._manual.rope == pytest.approx(crane.rope.length)  # shaper unchanged
    print({k: round(math.degrees(v), 5) for k, v in out.items()})
    assert out["identified"] < 0.5 * out["told"]
    assert out["identified"] <= 0.1 * out["unshaped"]


def test_lqg_retune_replays_the_nominal_on_the_new_rope():
    """LqgAxis.retune mid-motion: the nominal is the one a design on the new rope would have had from the last
    rest (to rounding), and the filter's belief (nominal + deviation) is unchanged."""
    from crane_controller.lqg import LqgAxis

    crane = load("hoang_lab")
    u = 0.5 * np.sin(np.linspace(0.0, 6.0, 120)) ** 2  # m/s², a force drive's nominal acceleration
    told, true = (LqgAxis(crane, "trolley", "force", 0.02, rope_length=r) for r in (1.2, 1.44))
    for L in (told, true):
        L.reset(1.0)
        for k, a in enumerate(u):
            L.advance(float(a), 0.0)
            if k == 60 and L is told:
                L.z_dev[2] = 0.01  # a deviation the retune must not lose
                total = told.z_nom + told.z_dev
                assert told.retune(1.44)
                assert np.allclose(told.z_nom + told.z_dev, total, atol=1e-12)
                assert np.allclose(told.z_nom, _replayed(crane, u[:61]), atol=1e-12)
    assert told.d.rope_length == true.d.rope_length
    assert np.allclose(told.z_nom, true.z_nom, atol=1e-12)


def _replayed(crane, u):
    from crane_controller.lqg import LqgAxis

    L = LqgAxis(crane, "trolley", "force", 0.02, rope_length=1.44)
    L.reset(1.0)
    for a in u:
        L.advance(float(a), 0.0)
    return L.z_nom


@pytest.mark.parametrize("microspeed,retuned", [(True, True), (False, False)])
def test_lqr_retune_mid_move_waits_for_the_rest_when_the_shaper_error_would_be_followed(microspeed, retuned):
    """hoang_lab, the rope 20 % long, the identified rope given 0.9 period into a press: the ZVD on the told
    rope leaves V = 1.9 % of a speed step's swing on the true one — 0.014° at microspeed (0.05 m/s), below
    MIDMOVE_RETUNE_SWING (0.02°): redesigned mid-move; 0.14° at full speed: the design waits for the rest
    (the lqr on the true rope would follow that swing instead of damping it)."""
    from crane_controller.discrete_step import MIDMOVE_RETUNE_SWING

    crane = load("hoang_lab")
    rope = 1.2 * crane.rope.length
    T = _period("hoang_lab") * math.sqrt(1.2)
    stick = lambda t: (StickInput(trolley=1.0 * (t >= 1.0), microspeed=microspeed), True)  # noqa: E731
    c, _, _ = session("hoang_lab", stick, 1.0 + 1.2 * T, law="lqr", pass_rope=False, plant_rope=rope,
                      retune_at=(1.0 + 0.9 * T, rope))
    follow = c._manual.followed_error(c.frequency_at(rope))
    assert (follow <= MIDMOVE_RETUNE_SWING) == microspeed, math.degrees(follow)
    assert (c.lqg["trolley"].d.rope_length == pytest.approx(rope, rel=0.02)) == retuned
    assert (c._retune_pending is None) == retuned
