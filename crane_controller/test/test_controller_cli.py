"""The executables' command-line behaviour: --help, invalid parameters exit 2 naming the parameter, execute_move
argument checks."""
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(*args, timeout=300):
    return subprocess.run([str(ROOT / "crane"), "run", "crane_controller", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=str(ROOT))


def test_help_prints_the_parameter_table():
    r = _run("controller_node", "--help", timeout=60)
    assert r.returncode == 0
    for name in ("control_law", "sway_timeout_s", "soft_limit_margin", "smc_lambda"):
        assert name in r.stdout


@pytest.mark.parametrize("param, value, message", [
    ("control_law", "magic", "control_law"),
    ("sway_timeout_s", "-1.0", "sway_timeout_s"),
    ("crane", "no_such_crane", "crane"),
    ("rope_length", "99.0", "rope_length"),
    ("sway_timout_s", "0.3", "sway_timeout_s"),  # a typo: refused with the close match
])
def test_invalid_parameter_exits_2_naming_it(param, value, message):
    r = _run("controller_node", "--ros-args", "-p", f"{param}:={value}", timeout=60)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("args, message", [(["--goal", "nan"], "--goal"), (["--goal", "1", "--timeout", "-3"], "--timeout"),
                                           (["--goal", "1", "--cancel-wait", "-1"], "--cancel-wait")])
def test_execute_move_cli_rejects_bad_arguments(args, message):
    r = _run("execute_move", *args, timeout=60)
    assert r.returncode == 2 and message in r.stderr
