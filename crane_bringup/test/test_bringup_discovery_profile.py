"""The Fast DDS profile ./crane exports (crane_bringup/config/fastdds_discovery.xml): the environment names it, it
changes only discovery timing, and Fast DDS loads it without an error (a broken or missing file would only print
an XMLPARSER error and fall back to the 3 s default, silently slower)."""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

PROFILE = Path(__file__).resolve().parents[1] / "config" / "fastdds_discovery.xml"
NS = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def _seconds(el) -> float:
    return float(el.find("f:sec", NS).text) + float(el.find("f:nanosec", NS).text) * 1e-9


def test_crane_exports_the_profile_and_it_sets_only_discovery_timing():
    if "FASTRTPS_DEFAULT_PROFILES_FILE" not in os.environ:
        pytest.skip("not run through ./crane (which exports FASTRTPS_DEFAULT_PROFILES_FILE)")
    assert Path(os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"]).resolve() == PROFILE.resolve()
    root = ET.parse(PROFILE).getroot()
    (participant,) = root.findall("f:participant", NS)
    assert participant.get("is_default_profile") == "true"
    # nothing but the builtin discovery timing: no transports, locators, domain or QoS of its own
    assert [c.tag.split("}")[1] for c in participant] == ["rtps"]
    assert [c.tag.split("}")[1] for c in participant.find("f:rtps", NS)] == ["builtin"]
    disc = participant.find("f:rtps/f:builtin/f:discovery_config", NS)
    assert [c.tag.split("}")[1] for c in disc] == ["leaseAnnouncement", "initialAnnouncements"]
    assert _seconds(disc.find("f:leaseAnnouncement", NS)) == pytest.approx(0.5)
    initial = disc.find("f:initialAnnouncements", NS)
    assert int(initial.find("f:count", NS).text) == 10
    assert _seconds(initial.find("f:period", NS)) == pytest.approx(0.1)


@pytest.mark.dds
def test_fast_dds_loads_the_profile_without_an_error(harness):
    """A participant created with the profile: no XMLPARSER error; the same with a broken file prints one (so the
    check can fail)."""
    pytest.importorskip("rclpy")
    code = ("import rclpy, time; rclpy.init(); n = rclpy.create_node('profile_check'); time.sleep(0.5)"  # Fast DDS logs
            "; n.destroy_node(); rclpy.shutdown()")  # from a thread of its own: time to write
    env = {**os.environ, "ROS_DOMAIN_ID": str(harness.domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}

    def output_with(profile: Path) -> str:
        """What the process printed (Fast DDS logs its errors to stdout)."""
        run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                             env={**env, "FASTRTPS_DEFAULT_PROFILES_FILE": str(profile)})
        assert run.returncode == 0, run.stdout + run.stderr
        return run.stdout + run.stderr

    assert "XMLPARSER" not in output_with(PROFILE)
    broken = harness.log_dir / "broken_profile.xml"
    broken.write_text("<profiles><participant")
    assert "XMLPARSER" in output_with(broken)
