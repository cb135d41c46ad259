"""The control loop imports nothing at run time: once controller_node's module is loaded (what the node process
has before its loop runs), a goal's reference with its sway prediction loads no further module. scipy.linalg,
imported lazily by that prediction, held the first step of every move ~250 ms (controller_node's docstring)."""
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
