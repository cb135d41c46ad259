"""Small helpers every command-line tool shares: exit 2 with a reason, output folders, closed pipes, Ctrl-C."""
from __future__ import annotations

import argparse
import contextlib
import functools
import os
import signal
import sys
import threading
from pathlib import Path
from typing import Callable, Iterator, NoReturn


def fail(message: str, prog: str | None = None) -> NoReturn:
    """Print ``prog: message`` on stderr and exit with code 2."""
    print(f"{prog or Path(sys.argv[0]).name}: {message}", file=sys.stderr, flush=True)
    raise SystemExit(2)


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1 (argparse then exits 2 naming the option)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def ensure_parent(path: str | os.PathLike, prog: str | None = None) -> Path:
    """Create the folder that will hold ``path``; exit 2 with the reason when it cannot be made."""
    p = Path(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        fail(f"cannot create the folder for {p}: {exc.strerror}", prog)
    if p.is_dir():
        fail(f"{p} is a folder, expected a file name", prog)
    return p


def ensure_dir(path: str | os.PathLike, prog: str | None = None) -> Path:
    """Create the folder ``path`` (and its parents); exit 2 with the reason when it cannot be made."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        fail(f"cannot create the folder {p}: {exc.strerror}", prog)
    return p


@contextlib.contextmanager
def guard_pipe() -> Iterator[None]:
    """Leave quietly when stdout is closed early (``tool | head``) instead of a BrokenPipeError traceback."""
    try:
        yield
        sys.stdout.flush()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python flushes stdout again at exit
        raise SystemExit(0) from None


def interrupt_exits_130(prog: str, message: str | None = "interrupted") -> Callable:
    """Decorator for a tool's ``main(argv)``: Ctrl-C (KeyboardInterrupt) prints ``PROG: message`` on stderr (none
    when ``message`` is None) and returns 130, the shell's code for SIGINT, instead of a traceback. A tool that
    spins rclpy calls :func:`count_sigint` first: then a Ctrl-C that came out of rclpy's binding as another
    exception (:func:`interrupted_in_binding`) is taken as one too."""
    def wrap(main: Callable[[list[str] | None], int]) -> Callable[[list[str] | None], int]:
        @functools.wraps(main)
        def run(argv: list[str] | None = None) -> int:
            try:
                return main(argv)
            except (KeyboardInterrupt, RuntimeError, TypeError) as exc:
                if not isinstance(exc, KeyboardInterrupt) and not interrupted_in_binding(exc):
                    raise
                if message is not None:
                    print(f"{prog}: {message}", file=sys.stderr, flush=True)
                return 130
        return run
    return wrap


_sigints = [0]


def count_sigint() -> None:
    """Make Ctrl-C raise KeyboardInterrupt as Python's own handler does, and count it (main thread only; it also
    undoes an inherited "ignore"). See :func:`interrupted_in_binding`."""
    def handler(_signum, _frame) -> None:
        _sigints[0] += 1
        raise KeyboardInterrupt

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, handler)


def interrupted_in_binding(exc: BaseException) -> bool:
    """True when ``exc`` is a Ctrl-C in disguise: a KeyboardInterrupt raised while rclpy's pybind11 code ran (its take
    of a message) leaves it as RuntimeError ("Unable to convert call argument") or TypeError, after a counted
    SIGINT (:func:`count_sigint`)."""
    return isinstance(exc, (RuntimeError, TypeError)) and _sigints[0] > 0
