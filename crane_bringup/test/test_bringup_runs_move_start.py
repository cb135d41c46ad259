"""load_run's move start (the plan's t = 0, from which every verdict window is measured) is the controller's first
TRACKING status in the bag, which the recorder keeps without loss, over the run info's: run_scenario writes there
what its own probe saw, and a starved probe once saw the first TRACKING 0.76 s late (a clean-clone CI verdict
then judged a container_gantry move at another phase of its sway: MISSED at -8.4 mm, where the bag's own
start gives -2.0 mm, as every quiet run does). The probe's value is kept beside it; an operator session keeps its
script start; a bag without statuses keeps the run info's."""
import pytest

from crane_bringup import bagio, msgdefs
from crane_bringup.runs import load_run

DT = 0.02
FIRST_TRACKING = 0.5  # s


def _bag(path, info: dict, statuses: bool = True):
    T = msgdefs.typestore().types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    w = bagio.BagWriter(path, run_info=info)
    w.add_topic("/crane/state_truth", "crane_msgs/msg/CraneState")
    w.add_topic("/crane/controller/status", "crane_msgs/msg/ControllerStatus")
    for k in range(150):
        t = k * DT
        ns = int(round(t * 1e9))
        hdr = Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="world")
        x = 0.0 if t < FIRST_TRACKING else 0.1 * (t - FIRST_TRACKING)
        st = T["crane_msgs/msg/CraneState"](
            header=hdr, trolley=x, trolley_velocity=0.0, bridge=0.0, bridge_velocity=0.0, rope_length=1.2,
            rope_rate=0.0, sway_x=0.0, sway_y=0.0, sway_x_rate=0.0, sway_y_rate=0.0, has_load_pendulum=False,
            load_sway_x=0.0, load_sway_y=0.0, load_sway_x_rate=0.0, load_sway_y_rate=0.0, twist=0.0,
            payload_mass=0.85)
        w.write("/crane/state_truth", msgdefs.serialize(st, "crane_msgs/msg/CraneState"), k * 1000)
        if statuses:
            s = T["crane_msgs/msg/ControllerStatus"](
                header=hdr, state=1 if t >= FIRST_TRACKING - 1e-9 else 0, control_law="feedforward", saturated=False,
                watchdog_ok=True, position_error=0.0, sway_x=0.0, sway_y=0.0, command_trolley=0.0,
                command_bridge=0.0, cause=0, ready=True, message="")
            w.write("/crane/controller/status", msgdefs.serialize(s, "crane_msgs/msg/ControllerStatus"), k * 1000 + 1)
    w.close()


INFO = {"crane": "hoang_lab", "method": "zv", "start": 0.0, "goal": 0.2, "plan_duration": 2.0}


def test_the_bags_first_tracking_wins_over_a_late_probe(tmp_path):
    _bag(tmp_path / "late", {**INFO, "move_start": 1.26})
    run = load_run(tmp_path / "late")
    assert run.info["move_start"] == pytest.approx(FIRST_TRACKING)
    assert run.info["move_start_probe"] == pytest.approx(1.26)
    _bag(tmp_path / "agrees", {**INFO, "move_start": FIRST_TRACKING})
    run = load_run(tmp_path / "agrees")
    assert run.info["move_start"] == pytest.approx(FIRST_TRACKING) and "move_start_probe" not in run.info


def test_an_operator_session_and_a_bag_without_statuses_keep_the_run_infos(tmp_path):
    _bag(tmp_path / "session", {**INFO, "move_start": 0.2, "session_end": 3.0})
    assert load_run(tmp_path / "session").info["move_start"] == pytest.approx(0.2)
    _bag(tmp_path / "no_status", {**INFO, "move_start": 1.26}, statuses=False)
    assert load_run(tmp_path / "no_status").info["move_start"] == pytest.approx(1.26)
