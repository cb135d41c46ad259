"""Operator mode hoisting while travelling on crane_sim's 3-D plant (issue 17), ground truth: container_gantry_45t
(20 m rope, induction-motor drives), ZVD open loop, the trolley at full speed while the hoist raises 8 m, then
both sticks released. The shaper's delays in the pendulum's phase (crane_controller.hoist_phase) leave the load
at rest within ±10 mm of the trolley; the sequence's times at the current rope (ManualConfig.hoist_phase off, the
code before it) do not. Measured (6.2 s CPU for the three runs): phase delays 0.0060°, 1.3 mm; before 0.168°
(13 % of the unshaped 1.25°), 35 mm."""
import math

import numpy as np
from crane_description import load
from crane_sim.simulator import CraneSimulator, SimConfig

from crane_controller.controller import Controller, ControllerConfig
from crane_controller.manual import ManualConfig, StickInput
from crane_testing import closed_loop

NAME, DT, PRESS, HOLD = "container_gantry_45t", 0.04, 1.0, 16.0


def _session(phase: bool, antisway: bool = True) -> dict:
    crane = load(NAME)
    sim = CraneSimulator(SimConfig(crane=NAME, control_period=DT, physics_dt=0.005, seed=1))
    ctl = Controller(crane, ControllerConfig(law="feedforward", control_period=DT))

    def operator(t):
        moving = PRESS <= t < PRESS + HOLD
        return StickInput(trolley=1.0 if moving else 0.0, hoist=-0.5 if moving else 0.0), antisway
    tr = closed_loop.run(sim, ctl, PRESS + HOLD + 60.0, operator=operator,
                         manual=ManualConfig(shaper="zvd", hoist_phase=phase))
    rel = [r for r in ctl.manual_status()["releases"] if r["axis"] == "trolley"][0]
    T = 2 * math.pi / math.sqrt(crane.gravity / tr.rope[-1])
    w = tr.window(rel["t_stop"], rel["t_stop"] + 3 * T)
    settled = tr.window(rel["t_stop"] + T, rel["t_stop"] + 3 * T)
    stop = float(tr.trolley[w][-1])
    return {"residual": float(np.abs(tr.sway_x[w]).max()), "at_rest": float(np.abs(tr.load_x[settled] - stop).max()),
            "rope": float(tr.rope[-1])}


def test_hoisting_while_travelling_on_the_3d_plant_meets_the_operator_bounds():
    on, off, unshaped = _session(True), _session(False), _session(True, antisway=False)
    assert on["rope"] < 12.5
    assert on["residual"] <= 0.1 * unshaped["residual"] and on["residual"] <= math.radians(0.3)
    assert on["at_rest"] <= 0.010, on
    assert off["at_rest"] > 0.010 and off["residual"] > 3 * on["residual"], (off, on)
