"""The strict parameter framework: one table -> command-line check, descriptors, validation, help, README table."""
from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from crane_description.params import Param, ParamTable
from crane_description.ros_params import UsageError, check_args

TABLE = ParamTable("demo_node", "a node for the tests", [
    Param("crane", "hoang_lab", "crane description name"),
    Param("imu_rate", 100.0, "IMU rate", unit="Hz", min=0.0, min_inclusive=False),
    Param("mode", "lockstep", "time mode", choices=("lockstep", "realtime")),
    Param("max_steps", 0, "steps before stopping", min=0),
    Param("wind_force", [0.0, 0.0, 0.0], "steady wind force", unit="N"),
    Param("imu_noise", True, "add IMU noise"),
])


def _p(*ros: str) -> list[str]:
    return check_args(TABLE, ["demo_node", "--ros-args", *ros])[0]


def test_unknown_parameter_is_refused_with_close_matches():
    with pytest.raises(UsageError, match=r"unknown parameter 'cranee' \(did you mean crane\?\)"):
        _p("-p", "cranee:=yusop_lab")
    with pytest.raises(UsageError, match="unknown parameter 'crane_name'.*crane"):
        _p("-p", "crane_name:=container_gantry_45t")


def test_unknown_flag_outside_ros_args_names_the_parameter_syntax():
    with pytest.raises(UsageError, match=r"unknown argument '--crane'.*-p crane:=VALUE"):
        check_args(TABLE, ["demo_node", "--crane", "container_gantry_45t"])


def test_int_for_float_is_rewritten_and_wrong_types_are_named():
    assert _p("-p", "imu_rate:=10")[-1] == "imu_rate:=10.0"
    assert _p("-p", "wind_force:=[1, 2, 3]")[-1] == "wind_force:=[1.0, 2.0, 3.0]"
    # an exponent without a dot is text to YAML 1.1 (and so to rcl): taken as the number, passed on dotted
    assert _p("-p", "imu_rate:=1e3")[-1] == "imu_rate:=1000.0"
    assert _p("-p", "imu_rate:=2.5e-07")[-1] == "imu_rate:=2.5e-07"
    assert _p("-p", "imu_rate:=1e-07")[-1] == "imu_rate:=1.0e-07"
    assert _p("-p", "wind_force:=[2e-3, 1, 0]")[-1] == "wind_force:=[0.002, 1.0, 0.0]"
    with pytest.raises(UsageError, match="imu_rate: expected float, got string"):
        _p("-p", "imu_rate:=fast")
    with pytest.raises(UsageError, match="max_steps: expected int, got float"):
        _p("-p", "max_steps:=1.5")
    with pytest.raises(UsageError, match=r"imu_rate.*must be > 0 Hz; got -5.0"):
        _p("-p", "imu_rate:=-5")
    with pytest.raises(UsageError, match="mode.*one of lockstep, realtime"):
        _p("-p", "mode:=fast")


def test_string_parameter_takes_numeric_text_and_remaps_pass_through():
    assert _p("-p", "crane:=123")[-1] == "crane:='123'"
    args = _p("-r", "cmd:=/other/cmd", "-r", "__ns:=/x", "--log-level", "debug", "-p", "demo_node:mode:=realtime")
    assert args[-2:] == ["-p", "mode:=realtime"] and "cmd:=/other/cmd" in args


def test_params_file_names_checked_and_ints_made_floats(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("demo_node:\n  ros__parameters:\n    imu_rate: 10\n    crane: yusop_lab\n"
                    "other_node:\n  ros__parameters:\n    anything: 1\n")
    args = _p("--params-file", str(good))
    import yaml
    copied = yaml.safe_load(open(args[-1]))
    assert copied["demo_node"]["ros__parameters"]["imu_rate"] == 10.0
    assert isinstance(copied["demo_node"]["ros__parameters"]["imu_rate"], float)
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    imu_rat: 10\n")
    with pytest.raises(UsageError, match="imu_rat.*did you mean imu_rate"):
        _p("--params-file", str(bad))
    with pytest.raises(UsageError, match="No such file"):
        _p("--params-file", str(tmp_path / "missing.yaml"))


def test_validate_and_tables():
    v = TABLE.validate({"imu_rate": 50, "max_steps": 3})
    assert v["imu_rate"] == 50.0 and isinstance(v["imu_rate"], float) and v["max_steps"] == 3
    with pytest.raises(ValueError, match="^max_steps: must be ≥ 0"):
        TABLE.validate({"max_steps": -1})
    md = TABLE.markdown().splitlines()
    assert md[0].startswith("| parameter | type | default | unit | range |") and len(md) == 2 + len(TABLE.params)
    assert "| `imu_rate` | float | `100` | Hz | > 0 |" in TABLE.markdown()
    assert "lockstep \\| realtime" in TABLE.markdown()
    assert all(p.name in TABLE.help_text() for p in TABLE)
    with pytest.raises(ValueError, match="default"):
        Param("bad", -1.0, "x", min=0.0)


NODE = textwrap.dedent("""
    import sys
    from rclpy.node import Node
    from crane_description.params import Param, ParamTable
    from crane_description.ros_params import declare_parameters, run_node
    T = ParamTable("probe_node", "test node", [Param("rate", 5.0, "rate", unit="Hz", min=0.0, max=100.0),
                                               Param("count", 2, "count", min=1)])
    class N(Node):
        def __init__(self):
            super().__init__("probe_node")
            p = declare_parameters(self, T)
            d = self.describe_parameter("rate")
            print("VALUES", p["rate"], p["count"], d.read_only, d.floating_point_range[0].to_value, flush=True)
            r = self.set_parameters([__import__("rclpy").parameter.Parameter("rate", value=7.0)])[0]
            print("SET", r.successful, flush=True)
            if p["count"] == 3:
                raise ValueError("count: three is not allowed here")
            raise SystemExit(0)
    sys.exit(run_node(T, N))
""")


def _run_on(domain_id: int, *args: str):
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": str(domain_id)}
    import os
    return subprocess.run([sys.executable, "-c", NODE, *args], capture_output=True, text=True, timeout=60,
                          env={**os.environ, **env})


def test_node_declares_descriptors_and_refuses_set_and_bad_values(harness):
    def _run(*args: str):  # on the module's own (locked) ROS_DOMAIN_ID
        return _run_on(harness.domain_id, *args)

    r = _run("--ros-args", "-p", "rate:=10")
    assert r.returncode == 0, r.stderr
    assert "VALUES 10.0 2 True 100.0" in r.stdout and "SET False" in r.stdout
    r = _run("--help")
    assert r.returncode == 0 and "rate" in r.stdout and "Hz" in r.stdout and "VALUES" not in r.stdout
    r = _run("--ros-args", "-p", "rat:=10")
    assert r.returncode == 2 and "unknown parameter 'rat' (did you mean rate?)" in r.stderr
    r = _run("--ros-args", "-p", "count:=3")
    assert r.returncode == 2 and "probe_node: invalid parameter: count: three is not allowed" in r.stderr
    r = _run("--ros-args", "-p", "rate:=200")
    assert r.returncode == 2 and "rate" in r.stderr and "≤ 100" in r.stderr


def test_settable_parameters_are_checked_against_their_row_and_applied_whole():
    """``on_set_parameters``: a request is applied only when every value passes its row (type, range); a
    refusal names the parameter and why; a read-only name is refused; handlers must match the settable rows."""
    pytest.importorskip("rcl_interfaces")
    from rclpy.parameter import Parameter

    from crane_description.ros_params import on_set_parameters

    table = ParamTable("demo_node", "", [Param("crane", "hoang_lab", "crane"),
                                         Param("end_time_s", 0.0, "end", unit="s", min=0.0, read_only=False),
                                         Param("gain", 1.0, "gain", min=0.0, max=2.0, read_only=False)])

    class Node:
        def add_on_set_parameters_callback(self, cb):
            self.cb = cb

    node, got = Node(), []
    on_set_parameters(node, table, {"end_time_s": lambda v: got.append(("end", v)),
                                    "gain": lambda v: got.append(("gain", v))})
    assert node.cb([Parameter("end_time_s", value=12.5), Parameter("gain", value=1.5)]).successful
    assert got == [("end", 12.5), ("gain", 1.5)]
    for params, reason in (([Parameter("end_time_s", value=-1.0)], "end_time_s: must be ≥ 0 s; got -1.0"),
                           ([Parameter("gain", value=0.5), Parameter("gain", value=3.0)], "gain: must be ≤ 2; got 3.0"),
                           ([Parameter("end_time_s", value="soon")], "end_time_s: expected float, got string 'soon'"),
                           ([Parameter("crane", value="yusop_lab")], "crane: read-only")):
        r = node.cb(params)
        assert not r.successful and r.reason == reason, (r.reason, reason)
    assert got == [("end", 12.5), ("gain", 1.5)]  # nothing of a refused request applied
    assert node.cb([Parameter("end_time_s", value=3)]).successful and got[-1] == ("end", 3.0)  # an int: a float
    with pytest.raises(ValueError, match="settable parameters"):
        on_set_parameters(Node(), table, {"end_time_s": print})
