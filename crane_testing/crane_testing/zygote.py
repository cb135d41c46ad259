"""A fork server for the harness (``CRANE_ZYGOTE=1``, set by ``./crane test``): node processes are forked from
one Python process that has already imported their modules, instead of each starting a new interpreter.

Why: a node process spends 0.45-0.8 s of CPU importing numpy, rclpy, scipy and its own modules before it does
anything, and the test suite starts a few hundred of them on a 2-core machine whose test phase is bound by
CPU. Forked from a process that has imported them once, a node starts with those imports done.

What a forked node gets is what :class:`~crane_testing.harness.Harness` gives an executed one: its own session
(``setsid``: stopped by PID with a signal to its group), stdout and stderr in its log file, stdin from
/dev/null, the request's environment, working directory and ``sys.argv``; then it runs the executable's console
entry point (``module:function``, read from the installed script and the package's metadata) and exits as the
interpreter exits (``atexit`` handlers run). Nothing of the DDS stack exists before the fork: the server only
imports (rclpy's context, Fast DDS participants and their threads are created in the child), and it runs no
threads of its own (``OPENBLAS_NUM_THREADS=1``, as ``./crane`` exports it, keeps numpy's from existing too).

Protocol: one JSON request per line on a Unix socket (``CRANE_ZYGOTE_SOCKET``), one JSON answer per line:
``{"pid": N}`` or ``{"error": "..."}`` (the caller then executes the program the usual way). The server is
the parent of the nodes, so it reaps them and writes each exit status (``subprocess`` convention: negative =
killed by that signal) and its CPU time to ``<status_dir>/<pid>``. The process that started it stops and reaps it
(:func:`close`; the pytest plugin does at the end of its run), and it exits by itself once that process is gone.

CPU accounting: a forked node is not a child of the process that asked for it, so that process's
``RUSAGE_CHILDREN`` never holds it. A request names an account (``CRANE_ZYGOTE_ACCOUNT``, default the
requesting process's PID; the pytest plugin sets it to each pytest process's own, and ``run_scenario`` run by
a test inherits it), and the server keeps the CPU of the reaped processes of each account in
``<status_dir>/account-<name>`` (:func:`account_cpu_s`; crane_testing.suite_cpu adds it to a test's children).

Processes started by a process that inherits ``CRANE_ZYGOTE_SOCKET`` (``run_scenario`` run by a test) use the
same server. Not for deployments: ``./crane run`` and ``ros2 run`` execute the installed program.
"""
from __future__ import annotations

import importlib
import importlib.metadata
import json
import os
import re
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_SCRIPT = re.compile(r"EASY-INSTALL-ENTRY-SCRIPT: '([^']+)','console_scripts','([^']+)'")


def entry_point(script: str) -> str | None:
    """``module:function`` of an installed console script (setuptools' entry script), None if it is not one."""
    try:
        head = Path(script).read_text(errors="replace")[:2000]
    except OSError:
        return None
    m = _SCRIPT.search(head)
    if m is None or not head.startswith(f"#!{sys.executable}\n"):  # another interpreter: execute it instead
        return None
    try:
        eps = importlib.metadata.distribution(m.group(1)).entry_points
    except importlib.metadata.PackageNotFoundError:
        return None
    found = [ep.value for ep in eps if ep.group == "console_scripts" and ep.name == m.group(2)]
    return found[0] if found else None


# ---- server -------------------------------------------------------------------------------------------------
def _status(code: int) -> int:
    return -os.WTERMSIG(code) if os.WIFSIGNALED(code) else os.WEXITSTATUS(code)


def _write(path: str, text: str) -> None:
    tmp = os.path.join(os.path.dirname(path), "." + os.path.basename(path))
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _reap(status_dir: str, accounts: dict[int, str], totals: dict[str, float]) -> None:
    """Every ended child: ``<pid>`` gets "exit-status cpu-s", its account's file the account's new total."""
    while True:
        try:
            pid, code, usage = os.wait4(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        cpu = usage.ru_utime + usage.ru_stime
        _write(os.path.join(status_dir, str(pid)), f"{_status(code)} {cpu:.6f}")
        account = accounts.pop(pid, None)
        if account is not None:
            totals[account] = totals.get(account, 0.0) + cpu
            _write(os.path.join(status_dir, f"account-{account}"), f"{totals[account]:.6f}")


def _loaded_entry(script: str, entries: dict[str, str | None]) -> tuple[str | None, str]:
    """``script``'s entry point with its module imported here, once (every fork then has it), or None and why
    (the caller executes the program instead and sees the error itself). ``entries`` caches the answers."""
    if script not in entries:
        entries[script] = entry_point(script)
    entry = entries[script]
    if entry is None:
        return None, f"{script}: not a console script of this interpreter"
    try:
        before = len(sys.modules)
        importlib.import_module(entry.split(":")[0])
    except Exception as exc:  # noqa: BLE001 - any import failure: execute it instead
        entries[script] = None
        return None, f"importing {entry}: {exc!r}"
    if len(sys.modules) != before:
        _warm_inspect()
    return entry, ""


def _warm_inspect() -> None:
    """Fill inspect's module-by-file tables for every module imported so far. rclpy's logger finds its caller
    with ``inspect.getframeinfo`` on every call, and the first call in a process walks all ~700 modules
    (the first log line in a fork of a process with the controller and planner imported: 59-61 ms of CPU cold,
    2-4 ms with the tables filled before the fork): every fork inherits them filled."""
    import inspect

    inspect.getframeinfo(sys._getframe())


def _serve(sock_path: str, status_dir: str) -> dict | None:
    """Answer requests until the owner is gone (returns None) or, in a forked child, return its request."""
    owner = os.getppid()
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(sock_path)
    listener.listen(64)
    clients: dict[socket.socket, bytes] = {}
    entries: dict[str, str | None] = {}
    accounts: dict[int, str] = {}  # pid -> the account its CPU goes to
    totals: dict[str, float] = {}
    while os.getppid() == owner:
        ready, _, _ = select.select([listener, *clients], [], [], 0.05)
        _reap(status_dir, accounts, totals)
        for s in ready:
            if s is listener:
                conn, _ = listener.accept()
                clients[conn] = b""
                continue
            data = s.recv(1 << 20)
            if not data:  # that client is gone (a run_scenario that ended): the others stay served
                del clients[s]
                s.close()
                continue
            clients[s] += data
            while b"\n" in clients[s]:
                line, clients[s] = clients[s].split(b"\n", 1)
                req = json.loads(line)
                entry, error = _loaded_entry(req["argv"][0], entries)
                if entry is None:
                    answer = {"error": error}
                else:
                    pid = os.fork()
                    if pid == 0:
                        listener.close()
                        for c in clients:
                            c.close()
                        req["entry"] = entry
                        return req
                    answer = {"pid": pid}
                    if re.fullmatch(r"[\w.-]{1,64}", str(req.get("account", ""))):
                        accounts[pid] = str(req["account"])
                s.sendall((json.dumps(answer) + "\n").encode())
    return None


def _become(req: dict) -> None:
    """In the forked child: the process the harness would have executed."""
    _set_name(os.path.basename(req["argv"][0]))  # before setsid: a caller that sees the session sees the name
    os.setsid()
    log = os.open(req["log"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(log)
    os.close(null)
    for sig in (signal.SIGTERM, signal.SIGCHLD, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    os.chdir(req["cwd"])
    os.environ.clear()
    os.environ.update(req["env"])
    sys.argv = list(req["argv"])


def _set_name(name: str) -> None:
    """The process's name (``ps -o comm``, ``top``: 15 characters) is the program's; its command line stays
    the server's (``ps -o args``)."""
    import ctypes

    try:
        ctypes.CDLL(None).prctl(15, ctypes.c_char_p(name.encode()[:15]), 0, 0, 0)  # PR_SET_NAME
    except (OSError, AttributeError):
        pass


def main() -> None:
    sock_path, status_dir = sys.argv[1], sys.argv[2]
    req = _serve(sock_path, status_dir)
    if req is None:
        return
    _become(req)
    module, func = req["entry"].split(":")
    fn = importlib.import_module(module)
    for part in func.split("."):
        fn = getattr(fn, part)
    sys.exit(fn())


# ---- client -------------------------------------------------------------------------------------------------
def _status_dir(sock_path: str) -> str:
    """The server's status folder, beside its socket (what clients that inherit only the socket path read)."""
    return os.path.join(os.path.dirname(sock_path), "status")


class ZygotePopen:
    """The parts of ``subprocess.Popen`` the harness uses, for a process the server forked."""

    def __init__(self, args: list[str], pid: int, status_dir: str):
        self.args, self.pid, self._status = args, pid, os.path.join(status_dir, str(pid))
        self.returncode: int | None = None

    def _read(self) -> int | None:
        try:
            with open(self._status) as f:
                return int(f.read().split()[0])
        except FileNotFoundError:
            return None

    def poll(self) -> int | None:
        if self.returncode is None:
            self.returncode = self._read()
        if self.returncode is None and not os.path.exists(f"/proc/{self.pid}"):
            # reaped: the server writes the status right after its waitpid (give it 2 s), else it died and
            # init reaped the process
            deadline = time.monotonic() + 2.0
            while self.returncode is None and time.monotonic() < deadline:
                time.sleep(0.01)
                self.returncode = self._read()
            if self.returncode is None:
                self.returncode = 255
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll() is None:
            if deadline is not None and time.monotonic() >= deadline:
                raise subprocess.TimeoutExpired(self.args, timeout)
            time.sleep(0.01)
        return self.returncode


class Zygote:
    """A connection to the server (started by this process if ``CRANE_ZYGOTE_SOCKET`` names none)."""

    def __init__(self) -> None:
        path = os.environ.get("CRANE_ZYGOTE_SOCKET")
        self.server: subprocess.Popen | None = None
        if path is None:
            tmp = tempfile.mkdtemp(prefix="crane-zygote-")
            path = os.path.join(tmp, "socket")
            status = _status_dir(path)
            os.mkdir(status)
            env = dict(os.environ, PYTHONUNBUFFERED="1")
            with open(os.path.join(tmp, "server.log"), "wb") as log:
                self.server = subprocess.Popen([sys.executable, "-m", "crane_testing.zygote", path, status],
                                               stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                               env=env, start_new_session=True)
            deadline = time.monotonic() + 30.0
            while not os.path.exists(path):
                if self.server.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"the zygote server did not start (log: {tmp}/server.log)")
                time.sleep(0.01)
            os.environ["CRANE_ZYGOTE_SOCKET"] = path  # processes this one starts (run_scenario) use it too
        self.status_dir = _status_dir(path)
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.connect(path)
        self.file = self.sock.makefile("rb")
        self.broken = False

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop the server this process started, and reap it: its CPU and that of the processes it reaped then
        count in this process's RUSAGE_CHILDREN (``/usr/bin/time ./crane test``). (It would exit by itself once
        this process is gone, unreaped.)"""
        self.sock.close()
        if self.server is not None and self.server.poll() is None:
            self.server.terminate()
            try:
                self.server.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.server.kill()
                self.server.wait()

    def spawn(self, argv: list[str], env: dict[str, str], cwd: str, log_path: str) -> ZygotePopen | None:
        """Fork ``argv`` (an installed console script and its arguments); None: execute it instead."""
        if self.broken:
            return None
        req = {"argv": argv, "env": env, "cwd": cwd, "log": log_path, "account": account()}
        try:
            self.sock.sendall((json.dumps(req) + "\n").encode())
            answer = json.loads(self.file.readline())
        except (OSError, ValueError) as exc:  # the server is gone: execute from now on, and say so once
            self.broken = True
            print(f"crane_testing.zygote: the fork server does not answer ({exc!r}); executing processes instead",
                  file=sys.stderr, flush=True)
            return None
        if "pid" not in answer:
            return None
        return ZygotePopen(argv, answer["pid"], self.status_dir)


_CLIENT: Zygote | None = None


def account() -> str:
    """The account this process's requests go to (module docstring, "CPU accounting")."""
    return os.environ.get("CRANE_ZYGOTE_ACCOUNT") or str(os.getpid())


def account_cpu_s(name: str | None = None) -> float:
    """CPU seconds of the forked processes of account ``name`` (default this process's) that have ended; 0
    without a server."""
    path = os.environ.get("CRANE_ZYGOTE_SOCKET")
    if not path:
        return 0.0
    try:
        with open(os.path.join(_status_dir(path), f"account-{name or account()}")) as f:
            return float(f.read())
    except (OSError, ValueError):
        return 0.0


def client() -> Zygote | None:
    """This process's connection, or None when ``CRANE_ZYGOTE`` is not 1 (or the server cannot start)."""
    global _CLIENT
    if os.environ.get("CRANE_ZYGOTE") != "1":
        return None
    if _CLIENT is None:
        try:
            _CLIENT = Zygote()
        except (OSError, RuntimeError) as exc:
            print(f"crane_testing.zygote: no fork server ({exc}); executing processes instead", file=sys.stderr,
                  flush=True)
            os.environ["CRANE_ZYGOTE"] = "0"
            return None
    return _CLIENT


def close() -> None:
    """Stop and reap this process's server, if it started one (the pytest plugin, at the end of the run)."""
    global _CLIENT
    if _CLIENT is not None:
        _CLIENT.close()
        _CLIENT = None


if __name__ == "__main__":
    main()
