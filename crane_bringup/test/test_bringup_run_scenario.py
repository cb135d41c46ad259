"""``run_scenario`` end to end through the real node processes (sim_node, planner_node, estimator_node,
controller_node, record) over DDS: every run completes, shaped moves leave at least 10x less residual sway than
the unshaped trapezoid at the design rope, every bag opens with rosbags and the mcap library with matching
counts and no lost lockstep state; a node killed mid-run is named, the runner exits non-zero and the partial bag
is readable; Ctrl-C stops the run in progress cleanly and exits 130.

estimator_node inside that stack (the zvd run): the estimated hook sway tracks state_truth within 0.2° RMS, the
SwayEstimate stamps are strictly increasing, there is one estimate per lockstep step and no false IMU silence.
Regression for a node that lagged behind the simulator under CPU load: joint_states (one per step) ran ahead of
the still queued IMU samples (four per step), so silence was declared and out-of-order invalid estimates were
published, and the filter diverged (sway_x −9.5 rad reported valid)."""
import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy")

from crane_bringup import bagio, msgdefs  # noqa: E402
from crane_testing.harness import CRANE, ROOT, consecutive_domains, release_domain, run_tool  # noqa: E402
from crane_bringup.run_metrics import estimator_error, metrics  # noqa: E402
from crane_bringup.runs import load_run  # noqa: E402

pytestmark = pytest.mark.dds
SCENARIO = """
name: accept
crane: hoang_lab
control_period: 0.02
moves:
  - {distance: 2.0}
runs:
  - {method: trapezoid}
  - {method: zvd}
  - {method: staircase}
"""


def _run(harness, tmp_path, *extra, timeout=600, base=None, relative=False):
    """run_scenario on SCENARIO, bags in tmp_path/bags; ``relative``: started in tmp_path with the scenario and
    ``--out`` given as relative paths, as a user in their own folder would."""
    f = tmp_path / "accept.yaml"
    f.write_text(SCENARIO)
    env = harness.env({"CRANE_DOMAIN_BASE": str(harness.domain_id if base is None else base)})
    files = ["accept.yaml", "--out", "bags"] if relative else [str(f), "--out", str(tmp_path / "bags")]
    return run_tool([str(CRANE), "run", "crane_bringup", "run_scenario", *files, "--json", *extra], timeout_s=timeout,
                    env=env, cwd=tmp_path if relative else ROOT)


@pytest.fixture(scope="module")
def scenario_run(harness, tmp_path_factory):
    """The three runs at once (``--jobs 3``, on three domains of their own; lockstep: load only slows them)."""
    tmp = tmp_path_factory.mktemp("run")
    base = consecutive_domains(f"{__name__}/jobs", 3)
    try:
        out = _run(harness, tmp, "--jobs", "3", base=base)
    finally:
        for d in range(base, base + 3):
            release_domain(d)
    return tmp, out


def test_every_run_completes_and_shaping_cuts_the_residual_tenfold(scenario_run):
    tmp, out = scenario_run
    assert out.returncode == 0, out.stderr[-3000:]
    doc = json.loads(out.stdout[out.stdout.index("{\n"):])  # after any build output of ./crane run
    assert [r["name"] for r in doc["runs"]] == ["trapezoid", "zvd", "staircase"]
    assert all(r["ok"] for r in doc["runs"])
    m = {name: metrics(load_run(tmp / "bags" / name)) for name in ("trapezoid", "zvd", "staircase")}
    for shaped in ("zvd", "staircase"):
        assert m[shaped]["residual_sway"] * 10 <= m["trapezoid"]["residual_sway"], m


@pytest.mark.parametrize("name", ["trapezoid", "zvd", "staircase"])
def test_bags_open_with_rosbags_and_mcap_and_lose_no_state(scenario_run, name):
    tmp, _ = scenario_run
    bag = tmp / "bags" / name
    info = bagio.bag_info(bag)
    assert info.complete and info.run_info["method"] == name
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:
        counts = {}
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    assert counts == info.counts
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with open(bagio.mcap_file(bag), "rb") as f:
        stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, _, _, m in
                  make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                      topics=["/crane/state_truth"], log_time_order=False)]
    # lockstep: one state per 20 ms from the first recorded to the last, none missing (the writers' histories
    # cover 10 s of sim time of a starved recorder; this once lost bursts of ~80 ms of every topic in CI)
    steps = np.diff(np.unique(np.round(stamps, 6)))
    assert steps.size > 500
    assert np.allclose(steps, 0.02, atol=1e-6), f"{int(np.sum(np.round(steps / 0.02) - 1))} lockstep states " \
        f"missing in the bag (largest gap {steps.max():.3f} s)"
    # every IMU sample on its 5 ms grid, and an estimate for every lockstep step (the estimator answers each
    # joint_states step with one estimate stamped with it: docs/architecture.md "Time") up to the last estimate
    imu = _stamps_ns(bag, "/crane/hook/imu")
    sway = _stamps_ns(bag, "/crane/sway")
    joints = sorted(set(_stamps_ns(bag, "/crane/joint_states")))
    assert np.all(np.diff(imu) == 5_000_000), "IMU samples missing in the bag"
    assert sway == [t for t in joints if t <= sway[-1]], "estimates missing in the bag"
    assert len(sway) > 0.95 * len(joints)


def _stamps_ns(bag, topic: str) -> list[int]:
    from crane_bringup import msgdefs
    out = []
    for m in bagio.iter_messages(bag, [topic]):
        h = msgdefs.deserialize(m.data, m.msgtype).header.stamp
        out.append(h.sec * 10**9 + h.nanosec)
    return sorted(out)


def test_a_killed_node_is_named_and_the_partial_bag_is_readable(harness, tmp_path):
    # 0.5 s of wall time after the move starts: mid-move at any loop speed (a quiet machine runs the whole
    # 15 s of sim in ~2 s of wall, so a kill after 2.0 s once came after the run had ended)
    # started in tmp_path with relative paths: the recorder writes where run_scenario looks (it once wrote into the
    # project's root, and the run said "no bag was written")
    out = _run(harness, tmp_path, "--only", "zvd", "--kill-after", "0.5", "controller_node", relative=True)
    assert out.returncode == 1
    assert "controller_node" in out.stderr and "exited with code" in out.stderr
    assert "Traceback" not in out.stderr.split("log tail")[0]
    bag = tmp_path / "bags" / "zvd"
    info = bagio.bag_info(bag)
    assert info.counts.get("/crane/state_truth", 0) > 10
    load_run(bag)  # the partial run still loads for compare


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ", 1)[1][0] != "Z"
    except (FileNotFoundError, IndexError):
        return False


def test_ctrl_c_stops_the_run_in_progress_and_exits_130(harness, tmp_path):
    """SIGINT to run_scenario's process group (a terminal's Ctrl-C) while the first run's loop steps: that run's
    nodes are stopped, its partial bag is closed and loads, no further run starts, exit 130 with the reason and no
    traceback (a KeyboardInterrupt inside an rclpy callback once surfaced as "FAILED: TypeError")."""
    f = tmp_path / "accept.yaml"
    f.write_text(SCENARIO)
    logs = tmp_path / "logs"
    proc = subprocess.Popen([str(CRANE), "run", "crane_bringup", "run_scenario", str(f), "--out", str(tmp_path / "bags"),
                             "--logs", str(logs)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # its nodes executed (not forked by the zygote): they are its children, found below
                            env=harness.env({"CRANE_DOMAIN_BASE": str(harness.domain_id), "CRANE_ZYGOTE": "0"}),
                            cwd=str(ROOT),
                            start_new_session=True,  # SIGINT at its default, as a terminal's job has it
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        sim_logs = []
        while not any("stepping" in p.read_text() for p in sim_logs):
            assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()[1][-3000:]
            time.sleep(0.1)
            sim_logs = list((logs / "trapezoid").glob("sim_node*.log"))
        nodes = [int(x) for x in Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()]
        assert len(nodes) >= 5, nodes  # sim, planner, estimator, recorder, controller
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err[-3000:]
    assert "interrupted (Ctrl-C): 0 of 3 runs had ended" in err and "Traceback" not in err, err[-3000:]
    assert not [pid for pid in nodes if _alive(pid)], "nodes left running after Ctrl-C"
    assert not (tmp_path / "bags" / "zvd").exists()  # no further run started
    info = bagio.bag_info(tmp_path / "bags" / "trapezoid")  # the partial bag, closed by the recorder
    assert info.counts.get("/crane/state_truth", 0) > 0
    load_run(tmp_path / "bags" / "trapezoid")


def test_replaying_imu_and_joints_into_a_fresh_estimator_reproduces_the_estimates(harness, ros, scenario_run):
    from crane_msgs.msg import SwayEstimate

    from crane_bringup import msgdefs
    from crane_bringup.scenario import load_scenario
    from crane_bringup.stack import estimator_params

    tmp, out = scenario_run
    assert out.returncode == 0
    bag = tmp / "bags" / "zvd"
    recorded = {}
    for m in bagio.iter_messages(bag, ["/crane/sway"]):
        s = msgdefs.deserialize(m.data, m.msgtype)
        recorded[(s.header.stamp.sec, s.header.stamp.nanosec)] = (s.sway_x, s.sway_x_rate)
    assert len(recorded) > 500
    (tmp / "accept.yaml").write_text(SCENARIO)
    spec = next(r for r in load_scenario(tmp / "accept.yaml").runs if r.name == "zvd")
    replay = ros.collect(SwayEstimate, "/crane/sway", 1000)
    # the player plays by header stamp (order stamp), the order the plant produced the messages in: in
    # receive-time order (order log, as recorded) a loaded recorder's per-topic readers drift apart — the IMU
    # once led joint_states by 5.2 s of sample time (clean-clone CI; the live estimator's diagnostics in the same
    # bag: released_without_joints 0, steps_without_samples 0) — and a replay of that stream released samples
    # without their joints and differed from t = 4.88 s on. step_wait_s 30 s (not the default 1 s): a starved
    # player must not make the replayed estimator answer a step without its samples
    est = harness.start("crane_estimator", "estimator_node", params={**estimator_params(spec), "step_wait_s": 30.0})
    ros.spin_until(lambda: ros.node.count_publishers("/crane/sway") > 0, 60, "the estimator")
    player = harness.start("crane_bringup", "play", params={
        "bag": str(bag), "topics": "/crane/hook/imu,/crane/joint_states", "order": "stamp", "rate": 2.0,
        "wait_for_subscribers": 1, "wait_timeout_s": 30.0})
    ros.spin_until(lambda: not player.alive(), 120, "the player to finish")
    assert player.popen.returncode == 0, player.tail()
    ros.spin_until(lambda: len(replay) >= 0.99 * len(recorded), 30, "the re-estimates")
    harness.stop(est)
    got = {(s.header.stamp.sec, s.header.stamp.nanosec): (s.sway_x, s.sway_x_rate) for s in replay}
    common = set(recorded) & set(got)
    assert len(common) >= 0.99 * len(recorded), (len(common), len(recorded))
    diffs = sorted((k, max(abs(a - b) for a, b in zip(recorded[k], got[k]))) for k in common)
    # the live estimator was paced by lockstep (never more than a step behind) and lost nothing: the replay of
    # its inputs gives the same numbers (1e-6 rad), however loaded the machine was during the run
    bad = [(k, d) for k, d in diffs if d > 1e-6]
    assert not bad, f"{len(bad)} of {len(diffs)} estimates differ by more than 1e-6 rad; first at t = " \
        f"{bad[0][0][0] + bad[0][0][1] * 1e-9:.3f} s ({bad[0][1]:.3g}), worst {max(d for _, d in bad):.3g}"


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


@pytest.fixture(scope="module")
def zvd_estimates(scenario_run):
    tmp, out = scenario_run
    assert out.returncode == 0, out.stderr[-3000:]
    bag = tmp / "bags" / "zvd"
    sway = [msgdefs.deserialize(m.data, m.msgtype) for m in bagio.iter_messages(bag, ["/crane/sway"])]
    imu = [msgdefs.deserialize(m.data, m.msgtype) for m in bagio.iter_messages(bag, ["/crane/hook/imu"])]
    return bag, sway, imu


def test_estimated_sway_tracks_the_truth_within_0_2_deg_rms(zvd_estimates):
    bag, sway, _ = zvd_estimates
    err = estimator_error(load_run(bag))  # estimate − truth at the estimate stamps, valid estimates only
    assert math.isfinite(err["est_rms"]) and err["est_rms"] < 0.2, err
    assert err["est_max"] < 1.0, err
    assert max(abs(m.sway_x) for m in sway) < 0.5  # rad: the 2 m move swings a few degrees


def test_estimates_come_in_stamp_order_once_per_step(zvd_estimates):
    """The lockstep protocol (docs/architecture.md "Time"): one estimate per step, stamped with the step, in order;
    no IMU silence is declared (every sample was delivered; only t = 0 precedes the first sample)."""
    _, sway, imu = zvd_estimates
    stamps = np.array([_stamp(m) for m in sway])  # in the order published (the recorder's receive order)
    assert stamps.size > 300
    steps = np.diff(stamps)
    assert np.all(steps > 0), f"{int(np.sum(steps <= 0))} stamps not after their predecessor, first at " \
        f"t = {stamps[1:][steps <= 0][0]:.3f} s"
    assert np.allclose(steps, steps[0], atol=1e-6), "a step without its estimate, or an extra one"
    silent = [(round(_stamp(m), 3), m.status) for m in sway if "no imu" in m.status and _stamp(m) > 0.0]
    assert not silent, f"IMU silence declared although every sample was delivered: {silent[:5]}"
    imu_keys = {round(_stamp(m), 6) for m in imu}
    assert {round(s, 6) for s in stamps[1:]} <= imu_keys  # each step ends on an IMU sample (200 Hz, 20 ms)
    assert sway[-1].valid and sway[-1].status == "ok", sway[-1].status
