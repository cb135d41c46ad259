"""Operator mode hoisting while travelling (issue 17): the shaper's delays follow the pendulum's phase while the
rope changes (:mod:`crane_controller.hoist_phase`; Singhose, Porter, Kenison & Kriikku, "Effects of hoisting on
the input shaping control of gantry cranes", Control Eng. Pract. 8(10), 2000).

The plant (ROS-free, no crane_sim — the package order keeps crane_sim out of the controller's tests): the
trolley's drive (first-order lag, the acceleration limit) and the nonlinear pendulum on a rope that the
controller's own hoist speed command lengthens or shortens,

    l θ̈ + 2 l̇ θ̇ + g sin θ = −a cos θ,   l̇ = the commanded hoist speed,

RK4 at 5 ms. container_gantry_45t, ZVD open loop: the trolley at full speed (1.6 m/s) while the hoist raises
(or lowers) at half its speed for 16 s, 8 m of rope, then both sticks released. Figures (the no-warp run,
``ManualConfig.hoist_phase`` off, is the code before it: the sequence's own times at the current rope):

| hoist | residual, phase delays | no warp | unshaped | at rest, phase delays | no warp | stop point − trolley, no warp |
|---|---|---|---|---|---|---|
| raise 20 → 12 m | 0.0018° | 0.196° | 2.74° | 0.4 mm | 41 mm | 0.85 m (phase delays: 2 mm) |
| lower 12 → 20 m | 0.0013° | 0.117° | 1.73° | 0.5 mm | 41 mm | −0.74 m (1 mm) |

(crane_sim's 3-D plant, bench_operator --cranes container_gantry_45t --sessions 12 --conditions nominal --shapers
zvd --feedback-shapers zvd: open loop 42 → 100 % of the releases in bounds, at rest 39.6 → 6.6 mm max.)
"""
import math

import numpy as np
import pytest
from crane_description import load, shapers

from crane_controller import hoist_phase
from crane_controller.controller import Controller, ControllerConfig
from crane_controller.manual import ManualConfig, StickInput
from crane_controller.manual_axis import ShapedAxis
from crane_controller.types import AxisMeas, Sway

NAME, DT, PRESS, HOLD = "container_gantry_45t", 0.04, 1.0, 16.0


class HoistingPendulum:
    """The trolley (velocity drive: lag + acceleration limit) and the load on a rope the hoist command changes."""

    def __init__(self, crane, rope: float) -> None:
        self.c, self.l = crane, rope
        self.x, self.v = crane.trolley.limits.start_position, 0.0
        self.th = self.thd = 0.0
        self.cmd = self.hoist = 0.0

    def _deriv(self, s: np.ndarray) -> np.ndarray:
        x, v, th, thd, l = s
        lim, g = self.c.trolley.limits, self.c.gravity
        tau = max(self.c.trolley.drive.time_constant, 0.01)
        a = min(max((self.cmd - v) / tau, -lim.max_acceleration), lim.max_acceleration)
        return np.array([v, a, thd, -(g * math.sin(th) + a * math.cos(th) + 2 * self.hoist * thd) / l, self.hoist])

    def step(self, dt: float, h: float = 5e-3) -> None:
        s = np.array([self.x, self.v, self.th, self.thd, self.l])
        n = int(math.ceil(dt / h - 1e-9))
        h = dt / n
        for _ in range(n):
            k1 = self._deriv(s)
            k2 = self._deriv(s + h / 2 * k1)
            k3 = self._deriv(s + h / 2 * k2)
            k4 = self._deriv(s + h * k3)
            s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.x, self.v, self.th, self.thd, self.l = (float(c) for c in s)

    @property
    def load_x(self) -> float:
        return self.x + self.l * math.sin(self.th)


def _session(rope0: float, hoist: float, antisway: bool = True, phase: bool = True, shaper: str = "zvd") -> dict:
    """ZVD open loop: full trolley speed with the hoist at ``hoist`` (deflection) for HOLD s, both released; →
    the residual (max |θ| over 3 periods after the shaped stop) and the load's distance from the trolley from one
    period after it, at the final rope."""
    crane = load(NAME)
    plant = HoistingPendulum(crane, rope0)
    c = Controller(crane, ControllerConfig(law="feedforward", control_period=DT, rope_length=rope0))
    assert c.enter_manual(0.0, ManualConfig(shaper=shaper, hoist_phase=phase)) == ""
    rec = []
    t_end = PRESS + HOLD + 60.0
    for k in range(int(round(t_end / DT))):
        t = k * DT
        moving = PRESS <= t < PRESS + HOLD
        c.set_stick(StickInput(trolley=1.0 if moving else 0.0, hoist=hoist if moving else 0.0), antisway)
        out = c.update(t, {"trolley": AxisMeas(plant.x, plant.v), "bridge": AxisMeas(0.0, 0.0)},
                       {"x": Sway(plant.th, plant.thd), "y": Sway()}, rope_length=plant.l)
        rec.append((t, plant.x, plant.th, plant.load_x, plant.l))
        plant.cmd, plant.hoist = out.values["trolley"], out.values.get("hoist", 0.0)
        plant.step(DT)
    t, x, th, load_x, rope = np.array(rec).T
    rel = [r for r in c.manual_status()["releases"] if r["axis"] == "trolley"][0]
    T = 2 * math.pi / math.sqrt(crane.gravity / rope[-1])
    after = (t >= rel["t_stop"]) & (t <= rel["t_stop"] + 3 * T)
    settled = after & (t >= rel["t_stop"] + T)
    assert t[-1] >= rel["t_stop"] + 3 * T, "the window after the stop is not in the run"
    return {"residual": float(np.abs(th[after]).max()), "at_rest": float(np.abs(load_x[settled] - x[settled]).max()),
            "rope": float(rope[-1]), "stop": rel["stop"], "x_end": float(x[-1])}


@pytest.mark.parametrize("rope0, hoist", [(20.0, -0.5), (12.0, 0.5)], ids=["raise", "lower"])
def test_hoisting_while_travelling_meets_the_operator_bounds(rope0, hoist):
    warp = _session(rope0, hoist)
    assert abs(warp["rope"] - rope0) > 7.0  # the hoist moved the rope by ~8 m during the shaped motion
    unshaped = _session(rope0, hoist, antisway=False)
    # issue 17's bounds: ≤ 10 % of the unshaped ramp's residual and ≤ 0.3°, the load at rest within ±10 mm of the
    # trolley from one period after the stop
    assert warp["residual"] <= 0.1 * unshaped["residual"] and warp["residual"] <= math.radians(0.3), \
        (math.degrees(warp["residual"]), math.degrees(unshaped["residual"]))
    assert warp["at_rest"] <= 0.010, warp
    # the shaped reference's stop point is where the trolley stops (its position is ∫ v_s while the delays change)
    assert abs(warp["stop"] - warp["x_end"]) <= 0.01, warp
    # the sequence's own times at the current rope (the code before the phase delays) miss the at-rest bound
    frozen = _session(rope0, hoist, phase=False)
    assert frozen["at_rest"] > 0.010 and frozen["residual"] > 5 * warp["residual"], \
        (math.degrees(frozen["residual"]), frozen["at_rest"])


def test_a_unity_magnitude_shaper_keeps_the_bounds_while_raising():
    """UM-ZVD (+1, −1, +1, −1, +1) raising 20 → 12 m at full trolley speed: its speed limit checks the window on
    the phase-true delays and its ramp keeps 30 % of the acceleration limit in hand (the delays drift while the
    rope changes). Before (the sequence's times, the whole limit): 0.236°, 49.5 mm at rest, and the trolley
    stopped 0.66 m from the reference's stop point; the phase delays alone: 0.058°, 12.1 mm (the drive clipped)."""
    um, unshaped = _session(20.0, -0.5, shaper="umzvd"), _session(20.0, -0.5, antisway=False)
    assert um["residual"] <= 0.1 * unshaped["residual"] and um["residual"] <= math.radians(0.3), um
    assert um["at_rest"] <= 0.010 and abs(um["stop"] - um["x_end"]) <= 0.01, um


def test_phase_delays_invert_the_integrated_frequency():
    """A rope shortening at a constant rate (ω rising): φ(t) − φ(t − τᵢ) = ω(t) tᵢ, φ the integral of ω; a
    constant ω (or one changed while at rest, :meth:`PhaseHistory.forget`) gives None (the sequence's times)."""
    dt, n, g = 0.04, 400, 9.81
    ph = hoist_phase.PhaseHistory(n, dt)
    rope = lambda k: 30.0 - 0.5 * dt * k  # noqa: E731
    omega = lambda k: math.sqrt(g / rope(k))  # noqa: E731
    for k in range(50):
        ph.push(k % n, omega(0))
    seq = shapers.zvd(omega(0))
    assert ph.delays(49, seq.times, seq.duration) is None
    for k in range(50, 350):
        ph.push(k % n, omega(k - 50))
    k = 349
    seq = shapers.zvd(omega(k - 50))
    tau = ph.delays(k % n, seq.times, seq.duration)
    # the exact phase back over τ: ∫ sqrt(g/l) dt with l linear, l̇ = −0.5 m/s: 4 sqrt(g) (sqrt(l0) − sqrt(l1))
    t_now = (k - 50) * dt
    phase = [4 * math.sqrt(g) * (math.sqrt(30.0 - 0.5 * (t_now - d)) - math.sqrt(30.0 - 0.5 * t_now)) for d in tau]
    assert np.allclose(phase, omega(k - 50) * seq.times, atol=1e-4)
    assert tau[-1] > seq.duration * 1.02  # the past had the longer rope: more time for the same phase
    ph.forget()
    ph.push((k + 1) % n, omega(k - 49))
    assert ph.delays((k + 1) % n, seq.times, seq.duration) is None
    with pytest.raises(ValueError, match="omega"):
        ph.push(0, 0.0)


def test_a_constant_rope_gives_the_sequence_times_exactly():
    """The phase history costs nothing on a crane that does not hoist: the shaped reference is bit-identical."""
    seq = shapers.zvd(0.7)
    a = ShapedAxis(1.6, 0.3, DT, 5.0, 12.0)
    b = ShapedAxis(1.6, 0.3, DT, 5.0, 12.0)
    for k in range(600):
        req = 1.0 if k < 200 else (-0.5 if k < 260 else 0.0)
        assert a.step((k + 1) * DT, req, seq) == b.step((k + 1) * DT, req, seq, omega=0.7)
    assert b.x_offset == 0.0 and b.at_rest(601 * DT, seq) == a.at_rest(601 * DT, seq)
