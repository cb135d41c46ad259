"""crane_description.cliutil: the command-line helpers every tool shares (ROS-free)."""
import argparse

import pytest

from crane_description.cliutil import ensure_dir, interrupt_exits_130, positive_int


def test_interrupt_exits_130_with_one_line_and_passes_everything_else_through(capsys):
    @interrupt_exits_130("tool")
    def interrupted(argv):
        raise KeyboardInterrupt

    @interrupt_exits_130("tool", message=None)
    def quiet(argv):
        raise KeyboardInterrupt

    @interrupt_exits_130("tool")
    def normal(argv):
        return len(argv or [])

    @interrupt_exits_130("tool")
    def broken(argv):
        raise ValueError("a real error")

    assert interrupted(["x"]) == 130 and capsys.readouterr().err == "tool: interrupted\n"
    assert quiet(None) == 130 and capsys.readouterr().err == ""
    assert normal(["a", "b"]) == 2 and normal() == 0  # argv defaults to None, as a console script calls it
    with pytest.raises(ValueError, match="a real error"):  # only Ctrl-C is taken
        broken([])
    assert normal.__name__ == "normal"


def test_positive_int_and_ensure_dir_refuse_with_the_reason(tmp_path):
    assert positive_int("3") == 3
    for bad in ("0", "-2", "two"):
        with pytest.raises(argparse.ArgumentTypeError):
            positive_int(bad)
    made = ensure_dir(tmp_path / "a" / "b")
    assert made.is_dir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(SystemExit) as exc:
        ensure_dir(tmp_path / "file", "tool")
    assert exc.value.code == 2
