"""topic_pub / topic_echo: a single message is received, values are checked against the type, any field type
prints as JSON and YAML, and a topic of another type is named."""
import json

import pytest
import yaml

pytest.importorskip("rclpy")

pytestmark = pytest.mark.dds


def test_count_one_is_received(harness):
    echo = harness.start("crane_bringup", "topic_echo", "/tt/cmd", "crane_msgs/msg/AxisCommand", "--count", "1",
                         "--json", "--timeout-s", "40")
    pub = harness.start("crane_bringup", "topic_pub", "/tt/cmd", "crane_msgs/msg/AxisCommand",
                        "{mode: 1, trolley: 0.25}", "--count", "1", "--wait-s", "40")
    assert harness.wait_exit(pub, 60) == 0, pub.tail()
    assert harness.wait_exit(echo, 60) == 0, echo.tail()
    msg = json.loads([ln for ln in echo.log().splitlines() if ln.startswith("{")][0])
    assert msg["mode"] == 1 and msg["trolley"] == 0.25


def test_bytes_fields_print_as_json_and_yaml(harness):
    echo_json = harness.start("crane_bringup", "topic_echo", "/tt/diag", "diagnostic_msgs/msg/DiagnosticArray",
                              "--count", "1", "--json", "--timeout-s", "40")
    echo_yaml = harness.start("crane_bringup", "topic_echo", "/tt/diag", "diagnostic_msgs/msg/DiagnosticArray",
                              "--count", "1", "--timeout-s", "40")
    pub = harness.start("crane_bringup", "topic_pub", "/tt/diag", "diagnostic_msgs/msg/DiagnosticArray",
                        "{status: [{level: 1, name: sim, values: [{key: k, value: v}]}]}", "--rate", "5")
    assert harness.wait_exit(echo_json, 60) == 0, echo_json.tail()
    assert harness.wait_exit(echo_yaml, 60) == 0, echo_yaml.tail()
    harness.stop(pub)
    line = [ln for ln in echo_json.log().splitlines() if ln.startswith("{")][0]
    assert json.loads(line)["status"][0]["level"] == 1
    text = echo_yaml.log()
    assert "!!binary" not in text
    doc = yaml.safe_load(text[text.index("header:"):text.index("---")])
    assert doc["status"][0]["level"] == 1 and doc["status"][0]["values"] == [{"key": "k", "value": "v"}]


def test_bad_values_exit_2_naming_the_field(harness):
    for text, expect in (("{trolley: fast}", "AxisCommand.trolley: expected a number"),
                         ("{mode: 300}", "AxisCommand.mode: 300 is outside uint8"),
                         ("{trolly: 1.0}", "has no field 'trolly'")):
        p = harness.start("crane_bringup", "topic_pub", "/tt/bad", "crane_msgs/msg/AxisCommand", text)
        assert harness.wait_exit(p, 30) == 2
        assert expect in p.log(), p.log()


def test_wrong_type_on_a_live_topic_is_named(harness):
    pub = harness.start("crane_bringup", "topic_pub", "/tt/state", "crane_msgs/msg/CraneState", "{trolley: 1.0}",
                        "--rate", "5", "--no-wait")
    echo = harness.start("crane_bringup", "topic_echo", "/tt/state", "crane_msgs/msg/AxisCommand",
                         "--timeout-s", "30")
    assert harness.wait_exit(echo, 45) == 2
    harness.stop(pub)
    assert "is published as crane_msgs/msg/CraneState, not crane_msgs/msg/AxisCommand" in echo.log(), echo.log()


def test_no_subscriber_times_out_with_a_message(harness):
    p = harness.start("crane_bringup", "topic_pub", "/tt/nobody", "crane_msgs/msg/AxisCommand", "{}",
                      "--count", "1", "--wait-s", "1")
    assert harness.wait_exit(p, 30) == 1
    assert "no subscriber matched on /tt/nobody within 1.0 s" in p.log()
