"""The control loop imports nothing at run time: once controller_node's module is loaded (what the node process
has before its loop runs), neither a goal's reference with its sway prediction nor the first manual steps (any
law a shipped crane takes) load a further module. scipy.linalg, imported lazily by that prediction, held the
first step of every move ~250 ms (controller_node's docstring); the manual mode's discrete model imported it too."""
import json
import subprocess
import sys

import pytest

pytest.importorskip("rclpy")

FIRST_GOAL = """
import json, sys
import numpy as np
import crane_controller.controller_node  # noqa: F401
from crane_controller import reference
from crane_description import load

crane = load("hoang_lab")
t = np.arange(0.0, 3.0, 0.02)
x = np.where(t < 1.5, 0.5 * 0.4 * t**2, 0.45 + 0.6 * (t - 1.5) - 0.5 * 0.4 * (t - 1.5) ** 2)
before = set(sys.modules)
ref = reference.from_arrays(t, {"trolley": {"position": x}}, crane, None, "test", 0.0)
print(json.dumps({"new": sorted(set(sys.modules) - before), "scipy.linalg": "scipy.linalg" in before,
                  "duration": ref.duration}))
"""


def test_a_goals_reference_loads_no_module_after_the_node_module():
    out = subprocess.run([sys.executable, "-c", FIRST_GOAL], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["duration"] > 2.9  # the reference was built (the prediction ran)
    assert got["scipy.linalg"], "scipy.linalg is not loaded with controller_node (the manual mode and LQR need it)"
    assert got["new"] == [], f"modules imported at the first goal, inside the loop: {got['new']}"


MANUAL_STEPS = """
import json, sys
import crane_controller.controller_node  # noqa: F401
from crane_controller.controller import LAWS, Controller, ControllerConfig
from crane_controller.manual import StickInput
from crane_controller.types import AxisMeas, Sway
from crane_description import load

crane = load("hoang_lab")
rows = {}
for law in LAWS:
    try:  # what the node builds at start-up
        c = Controller(crane, ControllerConfig(law=law, control_period=0.02))
    except ValueError:  # pole_placement needs a two-axis crane with force drives (no shipped crane has them)
        continue
    meas = {a: AxisMeas(crane.axis(a).limits.start_position, 0.0) for a in c.axes}
    sway = {"x": Sway(), "y": Sway()}
    c.update(0.0, meas, sway)
    before = set(sys.modules)
    assert c.enter_manual(0.02) == "", law
    c.set_stick(StickInput(trolley=0.5))
    for k in range(2, 40):
        c.update(0.02 * k, meas, sway)
    rows[law] = sorted(set(sys.modules) - before)
print(json.dumps(rows))
"""


def test_the_first_manual_steps_load_no_module_with_any_law():
    out = subprocess.run([sys.executable, "-c", MANUAL_STEPS], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = json.loads(out.stdout.strip().splitlines()[-1])
    assert set(rows) >= {"partial_state", "smc", "feedforward", "lqr", "antisway_smc"}
    assert all(not new for new in rows.values()), {law: new for law, new in rows.items() if new}
