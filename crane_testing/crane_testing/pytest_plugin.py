"""pytest fixtures of the harness (registered for every package by the repository's conftest.py).

- ``harness``: a :class:`~crane_testing.harness.Harness` per test module on its own ROS_DOMAIN_ID; stops every
  process it started (by PID) at module end and prints the log tail of any that died.
- ``ros``: a :class:`~crane_testing.harness.RosProbe` in the test process on the same domain.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from .harness import Harness, RosProbe, domain_for, release_domain

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    """With ``CRANE_ZYGOTE=1``: one fork server for the whole run, started here, before pytest-xdist starts its
    workers, so they and the tools they run (``run_scenario``) inherit its socket (crane_testing.zygote). Every
    pytest process (each worker too) is the account of the processes forked for it and for the tools it runs,
    so crane_testing.suite_cpu can count their CPU."""
    os.environ["CRANE_ZYGOTE_ACCOUNT"] = str(os.getpid())
    if os.environ.get("CRANE_ZYGOTE") == "1" and not os.environ.get("PYTEST_XDIST_WORKER"):
        from .zygote import client

        client()


def pytest_unconfigure(config):
    """The fork server this process started is stopped and reaped, so a whole run's CPU includes it."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        from .zygote import close

        close()


@pytest.fixture(scope="module")
def harness(request):
    module = request.module.__name__
    log_dir = Path(tempfile.mkdtemp(prefix=f"crane-test-{module.rsplit('.', 1)[-1]}-"))
    h = Harness(domain_id=domain_for(module), log_dir=log_dir)
    yield h
    report = h.report()
    h.stop_all()
    release_domain(h.domain_id)
    if report:
        print(f"\n[harness] processes that died in {module}:\n{report}")


@pytest.fixture(scope="module")
def ros(harness, request):
    """The test's probe node. Its executor: ``CRANE_PROBE_EXECUTOR`` if set, else the module's
    ``PROBE_EXECUTOR`` if it has one, else "single" (RosProbe's choices)."""
    executor = os.environ.get("CRANE_PROBE_EXECUTOR") or getattr(request.module, "PROBE_EXECUTOR", "single")
    probe = RosProbe(harness.domain_id, executor=executor)
    yield probe
    probe.close()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and not hasattr(rep, "wasxfail") and os.environ.get("CI") and item.get_closest_marker("dds") is not None:
        # under CI a DDS test must run: a skip (rclpy not importable, a node missing) would hide a broken stack
        reason = rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr)
        rep.outcome = "failed"
        rep.longrepr = f"DDS test skipped under CI=true (a skipped DDS test fails the run): {reason}"
    if rep.when == "call" and rep.failed and "harness" in item.fixturenames:
        h = item.funcargs.get("harness")
        if h is not None:
            tails = "\n".join(f"--- {p.name} (pid {p.pid}, {'alive' if p.alive() else f'exited {p.popen.returncode}'}):"
                              f"\n{p.tail(25)}" for p in h.procs)
            rep.sections.append(("harness process logs", tails))


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and os.environ.get("CI"):
        reason = rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr)
        if "rclpy" in reason or "crane_msgs" in reason:  # a module of DDS tests skipped because ROS is missing
            rep.outcome = "failed"
            rep.longrepr = f"DDS test module skipped under CI=true (a skipped DDS test fails the run): {reason}"


@pytest.hookimpl(tryfirst=True)  # before any other plugin looks at the marks (xdist reads them at collection end)
def pytest_collection_modifyitems(config, items):
    """Work units for ``./crane test``'s workers (pytest-xdist, ``--dist loadgroup``).

    Every test stays with its module, so a module-scoped fixture (a DDS stack) is built once and a module's DDS
    stack never runs beside itself; the tests marked ``alone`` (nodes on the wall clock) are all in one unit, so
    two of them never run at once, unless ``CRANE_ALONE_UNITS=module``: then per module as well. An explicit
    ``xdist_group`` mark wins. Without xdist the marks do nothing. (``./crane test`` runs the ``alone`` tests in a
    phase of their own, with nothing of the CPU-bound phase 1 beside them, one at a time unless
    ``CRANE_ALONE_WORKERS`` says more, collecting only
    the files ``CRANE_ALONE_FILES`` lists: a test marked ``alone`` in any other file is a usage error.)

    The modules with DDS tests come first (stable otherwise): they are the long units — one of them is a single
    test of ~65 s of CPU — and xdist hands units out in this order with ``--no-loadscope-reorder`` (its default
    order, most tests first, put those one-test stacks at the end, where one worker ran them while the other
    had nothing left).
    """
    listed = os.environ.get("CRANE_ALONE_FILES")
    if listed is not None:  # ./crane test's phase 2 collects only these files (grep for the mark): none may be missed
        files = {os.path.realpath(f) for f in listed.split(os.pathsep) if f}
        missed = sorted({str(item.path) for item in items
                         if item.get_closest_marker("alone") is not None and os.path.realpath(item.path) not in files})
        if missed:
            raise pytest.UsageError(f"tests marked alone in {', '.join(missed)}, a file ./crane test's phase 2 would "
                                    "not collect: it lists the test files with 'mark.alone' in their text")
    alone_by_module = os.environ.get("CRANE_ALONE_UNITS") == "module"  # ./crane test's phase 2
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        alone = item.get_closest_marker("alone") is not None and not alone_by_module
        group = "alone" if alone else item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(group))
    dds_modules = {item.nodeid.split("::", 1)[0] for item in items if item.get_closest_marker("dds") is not None}
    items.sort(key=lambda item: item.nodeid.split("::", 1)[0] not in dds_modules)
