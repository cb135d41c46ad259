"""A scripted operator session end to end through the real nodes (issue 17 item 5): ``run_scenario``'s
``run_all`` on a session file — sim_node, planner_node, estimator_node, controller_node playing the rows itself in lockstep
(``operator_script``), the recorder — unshaped vs ZVD-shaped stick steps on hoang_lab. The per-release metrics in
the run results are the ones operator_metrics computes from the bag's ground truth; the bag holds the Joy the
controller played, stamped in sim time; the ZVD release leaves < 10 % of the unshaped release's residual sway
and ends where the unshaped ramp stops (a shaper's impulses sum to 1). A third session runs the lqr with sway
feedback on a rope 20 % longer than the description says, with ``rope_id`` (estimator_node ``identify_rope`` and
controller_node ``use_identified_rope``): the estimates carry the rope identified from the hook IMU, and the
release meets the issue's bounds by the truth."""
import math

import numpy as np
import pytest

pytest.importorskip("rclpy")

from crane_testing.harness import domain_for, release_domain  # noqa: E402
from crane_bringup import bagio, msgdefs  # noqa: E402
from crane_bringup.operator_metrics import run_outcome  # noqa: E402
from crane_bringup.runs import load_run  # noqa: E402
from crane_description.physics import pendulum_period  # noqa: E402

pytestmark = pytest.mark.dds
SCENARIO = """
name: session
crane: hoang_lab
control_period: 0.02
operator:
  - {t: 1.0, trolley: 1.0}
  - {t: 3.0, trolley: 0.0}
runs:
  - {manual_shaper: none, label: unshaped}
  - {manual_shaper: zvd}
  - {manual_shaper: zvd, controller: lqr, rope_length_factors: [1.2], rope_id: true, label: rope_id}
"""
ROPE_ID = "rope_id-rope1.2x"
V, A, T = 0.5, 1.0, pendulum_period(1.2)  # hoang_lab: rated speed, max acceleration, period


@pytest.fixture(scope="module")
def session(harness, tmp_path_factory):
    """The runs through run_scenario's run_all, the three stacks at once (the module's domain and two more)."""
    from crane_bringup.run_scenario import run_all
    from crane_bringup.scenario import load_scenario

    root = tmp_path_factory.mktemp("operator_run")
    f = root / "session.yaml"
    f.write_text(SCENARIO)
    more = [domain_for(f"{__name__}/{k}") for k in (1, 2)]
    try:
        results = run_all(load_scenario(f).runs, root / "bags", 3, root / "logs", progress=False,
                          domains=[harness.domain_id, *more])
    finally:
        for d in more:
            release_domain(d)
    return root, {r["name"]: r for r in results}


def test_every_session_plays_to_its_end(session):
    _, runs = session
    assert set(runs) == {"unshaped", "zvd", ROPE_ID}
    for name, r in runs.items():
        assert r["action"]["status"] == "completed", (name, r["message"], r.get("log_tail"))
        assert r["outcome"] in ("reached", "missed") and r["ok"], r["verdict"]  # open loop: reported
        assert len(r["truth"]["releases"]) == 1


@pytest.mark.parametrize("name", ["unshaped", "zvd"])
def test_the_metrics_are_the_bags_truth(session, name):
    root, runs = session
    bag = load_run(root / "bags" / name)
    assert bag.info["operator"][0]["t"] == 1.0 and bag.info["manual"]["manual_shaper"] == name.replace("unshaped", "none")
    again = run_outcome(bag)["releases"][0]
    got = runs[name]["truth"]["releases"][0]
    for key in ("t_stop", "overtravel", "lag_s", "residual_sway", "final_from_release", "settle_s"):
        a, b = got[key], again[key]
        assert (a is None or not math.isfinite(a)) and not math.isfinite(b) or a == pytest.approx(b, abs=1e-9), key
    # the truth speed at the release (t = 3 s, 2 s after the full deflection): the rated 0.5 m/s unshaped; ZVD
    # has passed its first two impulses' ramps (0.25 + 0.5 of the step) and not its third (at T = 2.2 s)
    assert got["v_release"] == pytest.approx(V if name == "unshaped" else 0.75 * V, abs=0.02)
    assert bag.truth.t[-1] >= got["window_end"] - 1e-9 and got["residual_periods"] == pytest.approx(3.0)
    # and no further: the sim holds at the session's end (end_time_s), however late the runner looked (runners
    # that read late once let these loops run 5,000-11,000 steps against ~700 needed)
    end = runs[name]["plan"]["session_end"]
    assert end - 1e-6 <= bag.truth.t[-1] < end + 0.02 + 1e-6, (bag.truth.t[-1], end)


def test_the_bag_holds_the_joy_the_controller_played(session):
    root, _ = session
    msgs = [(m, msgdefs.deserialize(m.data, m.msgtype)) for m in bagio.iter_messages(root / "bags" / "zvd", {"/crane/joy"})]
    assert msgs, "no /crane/joy in the bag"
    stamps = np.array([j.header.stamp.sec + j.header.stamp.nanosec * 1e-9 for _, j in msgs])
    axes = np.array([j.axes[0] for _, j in msgs])
    assert np.all(axes[(stamps >= 1.0 + 1e-6) & (stamps < 3.0 - 1e-6)] == pytest.approx(1.0))
    assert np.all(axes[stamps >= 3.0 + 1e-6] == pytest.approx(0.0))
    assert all(j.buttons[0] == 1 for _, j in msgs)  # deadman held


def test_zvd_release_cuts_the_residual_tenfold_and_stops_where_the_unshaped_stick_does(session):
    _, runs = session
    un, zvd = (runs[n]["truth"]["releases"][0] for n in ("unshaped", "zvd"))
    assert un["residual_sway"] > 1.0  # the drive's ramp alone leaves the load swinging
    assert zvd["residual_sway"] < 0.1 * un["residual_sway"]
    assert zvd["at_rest"] is True
    # a shaper's impulses sum to 1: the shaped stick ends where the unshaped ramp stops (v²/2a past the unshaped
    # release point); its overtravel is the distance it had not yet covered at its own release
    assert un["ramp_stop"] - un["x_release"] == pytest.approx(V**2 / (2 * A), abs=0.01)
    assert zvd["x_release"] + zvd["final_from_release"] == pytest.approx(un["ramp_stop"], abs=0.01)
    assert zvd["overtravel"] > 0.3
    assert zvd["lag_s"] > un["lag_s"] + 0.5 * T


def test_rope_id_feeds_the_identified_rope_and_the_release_meets_the_bounds(session):
    """The rope the estimates carry, against the truth's 1.44 m (the description says 1.2 m), and the release by
    the bag's ground truth: residual ≤ 0.3° and ≤ 10 % of the unshaped release's (issue 17's goals)."""
    root, runs = session
    bag = root / "bags" / ROPE_ID
    est = [msgdefs.deserialize(m.data, m.msgtype) for m in bagio.iter_messages(bag, {"/crane/sway"})]
    t = np.array([e.header.stamp.sec + e.header.stamp.nanosec * 1e-9 for e in est])
    rope = np.array([e.rope_length for e in est])
    true_rope = 1.2 * 1.2
    assert np.all(rope[t < 1.0] == pytest.approx(1.2))  # at rest nothing is identified: the description's rope
    late = rope[t >= 3.0]  # the stick moved the trolley from t = 1 s: identified within ~1 s of motion
    assert late.size and np.all(np.abs(late - true_rope) < 0.03 * true_rope), (late.min(), late.max())
    r, un = runs[ROPE_ID]["truth"]["releases"][0], runs["unshaped"]["truth"]["releases"][0]
    assert r["residual_sway"] <= 0.3 and r["residual_sway"] < 0.1 * un["residual_sway"], (r, un["residual_sway"])
    assert r["at_rest"] is True
