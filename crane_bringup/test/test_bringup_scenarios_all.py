"""Every shipped scenario can move from where its crane starts: one move of each (a feedback run where it has
one) through the real nodes (sim_node, planner_node, estimator_node, controller_node, record), judged by the
ground truth in its bag — the goal is accepted (not refused by the soft limits), the move completes and the load
ends at the goal. Scenarios that only include others are covered through them. Every stack at once."""
import math
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("rclpy")

from crane_testing.harness import domain_for, release_domain  # noqa: E402
from crane_bringup.scenario import SCENARIO_DIR, load_scenario  # noqa: E402
import yaml  # noqa: E402

pytestmark = pytest.mark.dds

#: the run each shipped scenario is checked with (the default is its first run): its feedback run where it has
#: one, as feedback is what must reach the goal
CHOSEN = {"demo": "zvd+lqr+gust", "hoang_lab_all": "staircase+smc", "industrial_overhead":
          "zvd+partial_state", "container_gantry": "zvd"}


def _shipped() -> dict[str, dict]:
    return {f.stem: yaml.safe_load(f.read_text()) for f in sorted(SCENARIO_DIR.glob("*.yaml"))}


def _chosen_runs():
    """(scenario, RunSpec) per shipped scenario that has moves of its own; include-only ones are checked to
    consist of covered scenarios."""
    shipped, chosen = _shipped(), []
    for name, raw in shipped.items():
        if "operator" in raw:
            continue  # an operator session has no goal to reach: test_bringup_operator_run runs one through the nodes
        if "moves" not in raw:
            assert raw.get("include"), f"{name}: neither moves nor include"
            for inc in raw["include"]:
                assert inc in shipped and "moves" in shipped[inc], f"{name} includes {inc}, not a shipped run set"
            continue
        runs = load_scenario(name).runs
        want = CHOSEN.get(name, runs[0].name)
        spec = next((r for r in runs if r.name == want), None)
        assert spec is not None, f"{name}: no run {want} (runs: {[r.name for r in runs]})"
        chosen.append((name, spec))
    return chosen


def _sim_seconds(spec) -> float:
    """s of sim time the run takes: a rough rigid-body move time plus the 3 pendulum periods after it."""
    from crane_description import load

    crane = load(spec.crane)
    lim = crane.trolley.limits
    dist = abs(spec.move.distance if spec.move.distance is not None else spec.move.goal - lim.start_position)
    return dist / lim.max_velocity + lim.max_velocity / lim.max_acceleration + \
        3 * 2 * math.pi * math.sqrt(crane.rope.length * spec.rope_factor / crane.gravity)


def test_one_move_of_every_shipped_scenario_reaches_its_goal_through_the_nodes(harness, tmp_path):
    from crane_bringup.run_scenario import run_all

    chosen = _chosen_runs()
    assert {n for n, _ in chosen} >= {"demo", "hoang_lab_all", "container_gantry", "industrial_overhead"}
    # run names are unique per scenario only: prefix the scenario; every run at once, each on its own domain
    # (lockstep: the load of the others only slows it), the longest move (sim time) first
    chosen.sort(key=lambda c: -_sim_seconds(c[1]))
    specs = [replace(s, name=f"{n}-{s.name}".replace("+", "_")) for n, s in chosen]
    more = [domain_for(f"{__name__}/{k}") for k in range(1, len(specs))]
    try:
        results = run_all(specs, tmp_path / "bags", len(specs), Path(tmp_path / "logs"), progress=False,
                          domains=[harness.domain_id, *more])
    finally:
        for d in more:
            release_domain(d)
    by_name = {r["name"]: r for r in results}
    assert len(results) == len(specs), [r.get("verdict") for r in results]
    for spec in specs:
        r = by_name[spec.name]
        assert r["action"].get("status") == "completed", r["verdict"]  # accepted: not refused, not aborted
        truth = r["truth"]
        assert truth["states"] > 100, r["verdict"]
        # the ground truth at the end: the trolley at the goal within the move's tolerance, whatever the law
        assert truth["reached"] and abs(truth["final_error"]) <= spec.move.position_tolerance, r["verdict"]
        assert r["outcome"] == "reached" and r["ok"], r["verdict"]
