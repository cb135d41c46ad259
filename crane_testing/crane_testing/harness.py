"""Process harness for tests and tools: start node executables as separate processes, wait for topics and
services, capture logs, stop by PID.

Every process is started as ``./crane run PKG EXE`` would start it (the installed executable, in the workspace's
environment) in its own session, with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and the harness's
``ROS_DOMAIN_ID``. Inside that environment already (``./crane test``, ``./crane shell``: ``CRANE_ENV_ROOT`` is
this workspace) the executable is started directly — ``./crane run`` would source the same environment again,
~0.4 s of CPU per process —, otherwise through ``./crane run``. Processes are stopped by PID
(SIGINT, then SIGTERM, then SIGKILL) — never by name. A process that died shows its log tail. A process runs in
the folder its starter runs in (as ``./crane run`` would): a relative path a tool hands to a node (``run_scenario
--out bags``) means the same folder to both.
"""
from __future__ import annotations

import copy
import os
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[2]
CRANE = ROOT / "crane"


def run_tool(argv: list[str], *, timeout_s: float, env: dict[str, str] | None = None, cwd: str | Path | None = None,
             stop_wait_s: float = 60.0) -> subprocess.CompletedProcess:
    """``subprocess.run(argv, capture_output=True, text=True, timeout=timeout_s)`` for a tool that starts nodes
    of its own (``run_scenario``): on a timeout, a pytest-timeout or a Ctrl-C of the test, the tool gets SIGINT
    and up to ``stop_wait_s`` to stop its nodes and close its bag before it is killed, and the exception goes
    on. (``subprocess.run`` kills it at once, which leaves its nodes running in their own sessions.)"""
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                            text=True, env=env, cwd=None if cwd is None else str(cwd))
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except BaseException:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=stop_wait_s)
        except BaseException:
            proc.kill()
            proc.communicate()
        raise
    return subprocess.CompletedProcess(argv, proc.returncode, out, err)


_DOMAIN_LOCKS: dict[int, Any] = {}


def domain_for(key: str, low: int = 10, high: int = 99) -> int:
    """A ROS_DOMAIN_ID in [low, high] for ``key`` (e.g. the test module name), unique on this machine.

    The search starts at a value derived from ``key`` and takes the first ID whose lock file
    (``$TMPDIR/crane-ros-domain-<id>.lock``) this process can lock, so two modules of one run, and two runs at
    the same time (two terminals, parallel CI jobs), never share a domain. The lock is held until
    :func:`release_domain` or the process ends.
    """
    return consecutive_domains(key, 1, low, high)


def consecutive_domains(key: str, n: int, low: int = 10, high: int = 99) -> int:
    """The first of ``n`` consecutive ROS_DOMAIN_IDs in [low, high], each locked as :func:`domain_for` says
    (:func:`domain_for` is this with n = 1): for a subprocess that takes a base and uses base + 0..n−1 (``run_scenario --jobs n`` with
    ``CRANE_DOMAIN_BASE``). Give each back with :func:`release_domain`."""
    import zlib

    span = high - low + 1 - (n - 1)
    start = zlib.crc32(key.encode()) % span
    for i in range(span):
        base = low + (start + i) % span
        taken: list[int] = []
        for domain in range(base, base + n):
            if not _lock_domain(domain):
                break
            taken.append(domain)
        if len(taken) == n:
            return base
        for domain in taken:
            release_domain(domain)
    if n == 1:
        raise RuntimeError(f"no free ROS_DOMAIN_ID in [{low}, {high}]: {span} test modules or runs hold them all")
    raise RuntimeError(f"no {n} consecutive free ROS_DOMAIN_IDs in [{low}, {high}]")


def _lock_domain(domain: int) -> bool:
    """Take ``domain``'s lock file (``$TMPDIR/crane-ros-domain-<id>.lock``) unless this process or another holds it."""
    import fcntl

    if domain in _DOMAIN_LOCKS:
        return False
    f = open(Path(tempfile.gettempdir()) / f"crane-ros-domain-{domain}.lock", "w")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        return False
    _DOMAIN_LOCKS[domain] = f
    return True


def release_domain(domain: int) -> None:
    """Give back a domain taken by :func:`domain_for` or :func:`consecutive_domains`."""
    f = _DOMAIN_LOCKS.pop(domain, None)
    if f is not None:
        f.close()


COLLECT_DEPTH = 20_000  #: messages a collecting reader keeps between spins (20 s of a 1 kHz wall-clock stream)


def _deep(qos: Any) -> Any:
    """``qos`` (a depth or a QoSProfile) with a KEEP_LAST depth of at least :data:`COLLECT_DEPTH`."""
    from rclpy.qos import HistoryPolicy, QoSProfile

    if isinstance(qos, int):
        return max(qos, COLLECT_DEPTH)
    if isinstance(qos, QoSProfile) and qos.history != HistoryPolicy.KEEP_ALL and qos.depth < COLLECT_DEPTH:
        qos = copy.copy(qos)
        qos.depth = COLLECT_DEPTH
    return qos


def _launcher(package: str, executable: str) -> list[str]:
    """The argv prefix that runs ``package``'s ``executable`` like ``./crane run`` does."""
    path = ROOT / "install" / package / "lib" / package / executable
    if os.environ.get("CRANE_ENV_ROOT") == str(ROOT) and path.is_file() and os.access(path, os.X_OK):
        return [str(path)]
    return [str(CRANE), "run", package, executable]


def _zygote():
    from .zygote import client  # CRANE_ZYGOTE=1: forked from a process with the imports done (zygote.py)

    return client()


@dataclass
class Proc:
    name: str
    popen: Any  #: subprocess.Popen, or zygote.ZygotePopen for a forked one (poll, wait, pid, returncode)
    log_path: Path
    stopped_by_us: bool = False
    started: float = field(default_factory=time.monotonic)

    def cpu_s(self) -> float | None:
        """User + system CPU of the process so far (Linux /proc), None when it is gone."""
        try:
            fields = Path(f"/proc/{self.pid}/stat").read_text().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except (OSError, IndexError, ValueError):
            return None

    @property
    def pid(self) -> int:
        return self.popen.pid

    def alive(self) -> bool:
        return self.popen.poll() is None

    def log(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""

    def tail(self, lines: int = 40) -> str:
        return "\n".join(self.log().splitlines()[-lines:])


@dataclass
class Harness:
    """Owns the processes of one test module (or one tool run) on one ROS domain."""

    domain_id: int
    log_dir: Path
    procs: list[Proc] = field(default_factory=list)

    def env(self, extra: dict[str, str] | None = None) -> dict[str, str]:
        env = dict(os.environ)
        env["ROS_DOMAIN_ID"] = str(self.domain_id)
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        env["PYTHONUNBUFFERED"] = "1"
        env.update(extra or {})
        return env

    def start(self, package: str, executable: str, *args: str, params: dict[str, Any] | None = None,
              name: str | None = None, env: dict[str, str] | None = None) -> Proc:
        """Start ``./crane run package executable args... [--ros-args -p k:=v ...]`` (see the module docstring)."""
        argv = [*_launcher(package, executable), *args]
        if params:
            argv += ["--ros-args"] + [x for k, v in params.items() for x in ("-p", f"{k}:={_param_text(v)}")]
        name = name or executable
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log_path = self.log_dir / f"{name}-{len(self.procs)}.log"
        log_path.write_bytes(b"")
        full_env = self.env(env)
        cwd = os.getcwd()
        zygote = _zygote()
        popen = None if zygote is None else zygote.spawn(argv, full_env, cwd, str(log_path))
        if popen is None:
            with open(log_path, "ab") as log:
                popen = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                         env=full_env, cwd=cwd, start_new_session=True)
        proc = Proc(name, popen, log_path)
        self.procs.append(proc)
        return proc

    def wait_exit(self, proc: Proc, timeout_s: float) -> int:
        try:
            return proc.popen.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise TimeoutError(f"{proc.name} (pid {proc.pid}) still running after {timeout_s} s; log tail:\n"
                               f"{proc.tail()}") from None

    def stop(self, proc: Proc, timeout_s: float = 5.0) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL to the process's own group (by PID)."""
        self.stop_together([proc], timeout_s)
        return proc.popen.poll()

    def stop_together(self, procs: list[Proc], timeout_s: float = 5.0) -> None:
        """:meth:`stop` for several processes at once: each signal goes to every one still running, then all are
        waited for (their shutdowns overlap).

        With ``$CRANE_TEST_CPU_LOG`` set, a line per process goes to that file first: name, CPU seconds, seconds
        alive, the current test (what the suite's time budget is spent on)."""
        for proc in procs:
            proc.stopped_by_us = True
            if os.environ.get("CRANE_TEST_CPU_LOG") and proc.alive():
                with open(os.environ["CRANE_TEST_CPU_LOG"], "a") as f:
                    f.write(f"{proc.name}\t{proc.cpu_s()}\t{time.monotonic() - proc.started:.2f}\t"
                            f"{os.environ.get('PYTEST_CURRENT_TEST', '')}\n")
        for sig, wait in ((signal.SIGINT, timeout_s), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
            running = [p for p in procs if p.alive()]
            for proc in running:
                try:
                    os.killpg(proc.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait
            for proc in running:
                try:
                    proc.popen.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass

    def died(self) -> list[Proc]:
        return [p for p in self.procs if not p.alive() and not p.stopped_by_us and p.popen.returncode != 0]

    def report(self) -> str:
        """Log tails of every process that died on its own with a non-zero status."""
        return "\n".join(f"--- {p.name} (pid {p.pid}) exited {p.popen.returncode}; log tail:\n{p.tail()}"
                         for p in self.died())

    def stop_all(self) -> None:
        self.stop_together([p for p in reversed(self.procs) if p.alive()])


def _param_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_param_text(v) for v in value) + "]"
    return str(value)


class RosProbe:
    """An rclpy node inside the test process, on the harness's domain, to wait for topics and services."""

    def __init__(self, domain_id: int, name: str = "test_probe", executor: str = "single"):
        """``executor``: "single" (rclpy's SingleThreadedExecutor) or "events" (rclpy.experimental's
        EventsExecutor, C++: less CPU per message; the runner's probe, which reads every state of a run)."""
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        if executor not in ("single", "events"):
            raise ValueError(f"executor: 'single' or 'events', got {executor!r}")

        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.context = Context()
        # no rclpy signal handlers: the process hosting the probe handles Ctrl-C itself (run_one's SIGINT flag,
        # pytest's KeyboardInterrupt) and still needs the probe's context while its cleanup stops the nodes
        rclpy.init(context=self.context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        if executor == "events":
            from rclpy.experimental import EventsExecutor

            self.executor = EventsExecutor(context=self.context)
        else:
            self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    def spin_until(self, predicate: Callable[[], bool], timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return
            self.executor.spin_once(timeout_sec=0.05)
        if predicate():
            return
        raise TimeoutError(f"timed out after {timeout_s} s waiting for {what}")

    def collect(self, msg_type, topic: str, qos: Any = 10) -> list:
        """Subscribe and return the list that received messages are appended to.

        The reader keeps at least :data:`COLLECT_DEPTH` messages whatever depth is asked for: DDS queues what
        arrives while this process is busy or starved of CPU (a loaded machine, a lockstep stack running ~10x
        real time beside it) until the next spin, and a shallow history would silently drop the oldest.
        """
        box: list = []
        self.node.create_subscription(msg_type, topic, box.append, _deep(qos))
        return box

    def wait_for_message(self, msg_type, topic: str, timeout_s: float = 10.0, qos: Any = 10):
        box = self.collect(msg_type, topic, qos)
        self.spin_until(lambda: bool(box), timeout_s, f"a message on {topic}")
        return box[0]

    def wait_for_service(self, srv_type, name: str, timeout_s: float = 10.0):
        client = self.node.create_client(srv_type, name)
        deadline = time.monotonic() + timeout_s
        while not client.wait_for_service(timeout_sec=0.1):
            self.executor.spin_once(timeout_sec=0.0)
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out after {timeout_s} s waiting for service {name}")
        return client

    def call(self, client, request, timeout_s: float = 10.0):
        future = client.call_async(request)
        self.spin_until(future.done, timeout_s, f"a response from {client.srv_name}")
        return future.result()

    def execute_move_client(self, harness: "Harness | None" = None, timeout_s: float = 60.0, ready: bool = True):
        """An ActionClient for /crane/execute_move once the controller serves it, plan_move is up and (``ready``)
        the controller says it is ready (controller/status ``ready``: states in, and a valid estimate for a law
        that feeds the sway back); a timeout names the processes that died, from ``harness``."""
        from rclpy.action import ActionClient

        from crane_msgs.action import ExecuteMove
        from crane_msgs.msg import ControllerStatus
        from crane_msgs.srv import PlanMove

        statuses = self.collect(ControllerStatus, "/crane/controller/status", 10) if ready else None

        client = ActionClient(self.node, ExecuteMove, "/crane/execute_move")
        deadline = time.monotonic() + timeout_s
        while not client.wait_for_server(timeout_sec=0.1):
            self.spin_for(0.05)
            if time.monotonic() > deadline:
                raise TimeoutError((harness.report() if harness else "") or "execute_move server did not appear")
        self.wait_for_service(PlanMove, "/crane/plan_move", timeout_s=timeout_s)
        if ready:
            try:
                self.spin_until(lambda: any(m.ready for m in statuses), max(1.0, deadline - time.monotonic()),
                                "controller/status ready")
            except TimeoutError:
                raise TimeoutError((harness.report() if harness else "") or "the controller never said ready "
                                   f"(last status: {statuses[-1] if statuses else 'none'})") from None
        return client

    def wait_move_taken(self, status: list, truth: list, since: int, timeout_s: float = 20.0) -> None:
        """Wait until this probe has taken a move's controller statuses (``status[since:]``: TRACKING, then a
        status after it) and ``truth`` (state_truth) up to that last status. A lockstep stack runs as fast as it
        can and the execute_move result travels on its own topic, so it can come while these readers still hold
        a queue: judged then, a loaded machine once showed no TRACKING at all, a stale start position and a
        residual window mid-move."""
        from crane_msgs.msg import ControllerStatus

        tracking = ControllerStatus.STATE_TRACKING
        scan = [since, False]  # next status to look at, TRACKING seen: each status is looked at once (a rescan of
        # the whole list at every spin made the wait quadratic and a busy probe never caught up, in CI once)

        def ended() -> bool:
            while not scan[1] and scan[0] < len(status):
                scan[1] = status[scan[0]].state == tracking
                scan[0] += 1
            return scan[1] and status[-1].state != tracking

        self.spin_until(ended, timeout_s, "the move's controller statuses (TRACKING, then its end)")
        end = status[-1].header.stamp
        self.spin_until(lambda: truth and (truth[-1].header.stamp.sec, truth[-1].header.stamp.nanosec)
                        >= (end.sec, end.nanosec), timeout_s, "state_truth up to the move's end")

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
