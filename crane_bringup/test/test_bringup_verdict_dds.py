"""The verdict end to end through the real nodes: an open-loop ZVD move hit by a 1 s, 0.4 N gust during the move
ends about 20 mm past the goal (measured); asked to reach (``expect: reach``), ``run_scenario`` says it missed,
with the final error the bag's ground truth shows, and exits 1 — where it used to print "1/1 runs succeeded"."""
import json

import numpy as np
import pytest

pytest.importorskip("rclpy")

from crane_testing.harness import CRANE, ROOT, run_tool  # noqa: E402
from crane_bringup.run_metrics import final_time, move_spec  # noqa: E402
from crane_bringup.runs import load_run  # noqa: E402

pytestmark = pytest.mark.dds
SCENARIO = """
name: verdict
crane: hoang_lab
control_period: 0.02
moves:
  - {distance: 2.0}
disturbances: {wind_gusts: [[4.0, 1.0, 0.4, 0.0, 0.0]]}
runs:
  - {method: zvd, expect: reach}
"""


def test_a_missed_goal_fails_the_run_with_the_truths_final_error(harness, tmp_path):
    f = tmp_path / "verdict.yaml"
    f.write_text(SCENARIO)
    env = harness.env({"CRANE_DOMAIN_BASE": str(harness.domain_id)})
    out = run_tool([str(CRANE), "run", "crane_bringup", "run_scenario", str(f), "--out", str(tmp_path / "bags"),
                    "--json"], timeout_s=400, env=env, cwd=ROOT)
    assert out.returncode == 1, out.stderr[-3000:]
    doc = json.loads(out.stdout[out.stdout.index("{\n"):])  # strict JSON (no NaN) after any build output
    run = doc["runs"][0]
    assert run["action"]["status"] == "completed" and run["outcome"] == "missed" and not run["ok"]
    # the truth read back from the bag is the number the verdict shows: the trolley at the end of the residual
    # window (the plan's end + 3 pendulum periods), a fixed sim time
    bag = load_run(tmp_path / "bags" / "zvd")
    t_final = final_time(bag, move_spec(bag))
    assert t_final < bag.truth.t[-1] + 1e-9
    final_mm = (float(np.interp(t_final, bag.truth.t, bag.truth["trolley"])) - (bag.info["start"] + 2.0)) * 1000
    assert run["truth"]["final_error"] * 1000 == pytest.approx(final_mm, abs=1e-6)
    assert abs(final_mm) > 5.0  # beyond the 5 mm tolerance
    assert f"zvd: MISSED the goal: final error {final_mm:+.1f} mm (truth, tolerance 5 mm)" in out.stderr
    assert "0/1 runs reached the goal; 1 of 1 missed the goal (1 expected to reach it)" in out.stderr
    assert "succeeded" not in out.stderr
