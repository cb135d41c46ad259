"""rclpy glue for :mod:`crane_description.params`: strict command lines, declared descriptors, one ``main``.

- :func:`prepare_args` checks a node's command line *before* ``rclpy.init``: ``--help`` prints the parameter
  table and exits 0; an unknown flag or an undeclared ``-p NAME:=VALUE`` (or a name in a ``--params-file``)
  exits 2 naming it and its close matches; a value of the wrong type exits 2 with the expected type; an integer
  given for a float parameter is rewritten as a float (rclpy would refuse it).
- :func:`declare_parameters` declares every parameter with a descriptor carrying the description, unit, range
  (``floating_point_range`` / ``integer_range``), choices (``additional_constraints``) and ``read_only``, and
  returns the validated values.
- :func:`on_set_parameters` takes the parameters a table marks settable (``read_only=False``) at run time: each
  new value is checked against its row (type, range, choices) and handed to its handler; a refusal names the
  parameter and the reason (rclpy refuses the read-only ones itself).
- :func:`run_node` is the ``main`` of every node: prepare the arguments, build the node (a ``ValueError`` there
  exits 2 as "NODE: invalid parameter ..."), spin, and leave cleanly on SIGINT/SIGTERM (no traceback).
"""
from __future__ import annotations

import os
import sys
import tempfile
from typing import Any, Callable

import yaml

from .cliutil import guard_pipe
from .params import ParamTable

#: ROS arguments that take a value (rcl's argument parser), and those that don't
_ROS_WITH_VALUE = {"-p", "--param", "-r", "--remap", "--params-file", "--log-level", "--log-config-file",
                   "-e", "--enclave", "--log-file-name"}
_ROS_FLAGS = {"--enable-rosout-logs", "--disable-rosout-logs", "--enable-stdout-logs", "--disable-stdout-logs",
              "--enable-external-lib-logs", "--disable-external-lib-logs"}


class UsageError(Exception):
    """A bad command line: the message says what and why; the caller exits with code 2."""


def _split_name(table: ParamTable, name: str) -> str:
    # `-p node_name:param:=v` addresses one node; keep the parameter part
    if ":" in name:
        node, _, rest = name.partition(":")
        if node.strip("/").split("/")[-1] == table.node:
            return rest
    return name


def _coerce_text(table: ParamTable, name: str, text: str) -> str:
    """The override text for rcl, with ints made floats for float parameters; UsageError on a wrong type."""
    p = table[name]
    try:
        parsed = yaml.safe_load(text) if text != "" else ""
    except yaml.YAMLError as exc:
        raise UsageError(f"parameter '{name}': cannot parse {text!r}: {exc}") from None
    if p.type_name == "string":
        value = parsed if isinstance(parsed, str) else text  # `-p crane:=123` is the text '123'
    else:
        value = parsed
    try:
        coerced = p.coerce(value)
    except ValueError as exc:
        raise UsageError(f"parameter {exc}") from None
    problem = p.check(coerced)
    if problem:
        raise UsageError(f"parameter '{name}': {problem}")
    if p.type_name == "string":
        return text if isinstance(parsed, str) else "'" + text.replace("'", "''") + "'"
    if p.type_name == "float":
        return _float_text(coerced)
    if p.type_name == "float[]":
        return "[" + ", ".join(_float_text(v) for v in coerced) + "]"
    return text


def _float_text(x: float) -> str:
    """repr with a dot in the mantissa (1e-07 -> 1.0e-07): rcl's YAML reads an exponent without one as text."""
    r = repr(float(x))
    if "e" in r and "." not in r.split("e")[0]:
        m, e = r.split("e")
        r = f"{m}.0e{e}"
    return r


def _check_params_file(table: ParamTable, path: str) -> str:
    """Validate a --params-file for this node; return the path of a copy with ints made floats."""
    try:
        with open(path) as f:
            doc = yaml.safe_load(f) or {}
    except OSError as exc:
        raise UsageError(f"--params-file {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise UsageError(f"--params-file {path}: not YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise UsageError(f"--params-file {path}: expected 'node_name: {{ros__parameters: {{...}}}}'")
    changed = False
    for key, section in doc.items():
        if not isinstance(section, dict) or "ros__parameters" not in section:
            raise UsageError(f"--params-file {path}: section '{key}' has no 'ros__parameters'")
        if str(key) not in ("/**", table.node) and not str(key).endswith("/" + table.node):
            continue  # another node's section
        params = section["ros__parameters"] or {}
        bad = table.unknown(params)
        if bad:
            raise UsageError(f"--params-file {path}: " + "; ".join(bad))
        for name, value in params.items():
            if name == "use_sim_time":
                continue
            try:
                coerced = table[name].coerce(value)
            except ValueError as exc:
                raise UsageError(f"--params-file {path}: parameter {exc}") from None
            problem = table[name].check(coerced)
            if problem:
                raise UsageError(f"--params-file {path}: parameter '{name}': {problem}")
            if coerced != value or type(coerced) is not type(value):
                params[name], changed = coerced, True
    if not changed:
        return path
    fd, copy = tempfile.mkstemp(prefix=f"{table.node}-params-", suffix=".yaml")
    with os.fdopen(fd, "w") as f:
        yaml.safe_dump(doc, f)
    return copy


def check_args(table: ParamTable, argv: list[str], allow_extra: bool = False) -> tuple[list[str], list[str]]:
    """(arguments for rclpy.init, the non-ROS arguments). Raises UsageError; ``--help`` is the caller's."""
    out, extra = [argv[0] if argv else table.node], []
    i, in_ros = 1, False
    while i < len(argv):
        a = argv[i]
        if a == "--ros-args":
            in_ros = True
            out.append(a)
        elif a == "--" and in_ros:
            in_ros = False
            out.append(a)
        elif in_ros:
            if a in _ROS_WITH_VALUE:
                if i + 1 >= len(argv):
                    raise UsageError(f"{a} needs a value")
                value = argv[i + 1]
                if a in ("-p", "--param"):
                    name, sep, text = value.partition(":=")
                    if not sep:
                        raise UsageError(f"{a} {value!r}: expected NAME:=VALUE")
                    name = _split_name(table, name)
                    bad = table.unknown([name])
                    if bad:
                        raise UsageError(bad[0])
                    if name != "use_sim_time":
                        value = f"{name}:={_coerce_text(table, name, text)}"
                elif a == "--params-file":
                    value = _check_params_file(table, value)
                out += [a, value]
                i += 1
            elif a in _ROS_FLAGS or ":=" in a:  # flags, and bare remaps like __ns:=/x
                out.append(a)
            else:
                raise UsageError(f"unknown ROS argument '{a}' (parameters are given as -p NAME:=VALUE)")
        elif allow_extra:
            extra.append(a)
        else:
            hint = ""
            name = a.lstrip("-").split("=")[0].replace("-", "_")
            if a.startswith("-") and name:
                near = [name] if name in table.names else table.close_matches(name)
                if near:
                    hint = f" (parameters are set as --ros-args -p {near[0]}:=VALUE)"
            raise UsageError(f"unknown argument '{a}'{hint}; see --help")
        i += 1
    return out, extra


def prepare_args(table: ParamTable, argv: list[str] | None = None, allow_extra: bool = False
                 ) -> tuple[list[str], list[str]]:
    """:func:`check_args` for a ``main``: prints the help and exits 0, or the error and exits 2."""
    argv = list(sys.argv if argv is None else argv)
    ros_part = argv[argv.index("--ros-args"):] if "--ros-args" in argv else []
    before = argv[1:len(argv) - len(ros_part)]
    if not allow_extra and any(a in ("-h", "--help") for a in before):
        with guard_pipe():
            print(table.help_text())
        raise SystemExit(0)
    try:
        return check_args(table, argv, allow_extra)
    except UsageError as exc:
        print(f"{table.node}: {exc}", file=sys.stderr, flush=True)
        raise SystemExit(2) from None


def declare_parameters(node: Any, table: ParamTable) -> dict[str, Any]:
    """Declare every parameter of ``table`` on ``node``; return the validated values (ValueError names one)."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    for p in table:
        d = ParameterDescriptor(name=p.name, read_only=p.read_only,
                                description=p.description + (f" [{p.unit}]" if p.unit else ""),
                                additional_constraints=p.range_text)
        t = p.type_name
        if t in ("float", "int") and (p.min is not None or p.max is not None):
            if t == "float":
                d.floating_point_range = [FloatingPointRange(
                    from_value=float("-inf") if p.min is None else float(p.min),
                    to_value=float("inf") if p.max is None else float(p.max))]
            else:
                d.integer_range = [IntegerRange(from_value=-(2 ** 62) if p.min is None else int(p.min),
                                                to_value=2 ** 62 if p.max is None else int(p.max), step=0)]
        node.declare_parameter(p.name, p.default, d)
    values = {p.name: node.get_parameter(p.name).value for p in table}
    return table.validate(values)


def on_set_parameters(node: Any, table: ParamTable, handlers: dict[str, Callable[[Any], None]]) -> None:
    """Take ``ros2 param set`` of the settable parameters of ``table``: one handler per name, called with the
    checked value once every parameter of the request passed (a request is applied whole or not at all)."""
    settable = {p.name for p in table if not p.read_only}
    if set(handlers) != settable:
        raise ValueError(f"{table.node}: handlers for {sorted(handlers)}, settable parameters {sorted(settable)}")

    def callback(params):
        from rcl_interfaces.msg import SetParametersResult

        checked = []
        for prm in params:
            if prm.name not in handlers:
                return SetParametersResult(successful=False, reason=f"{prm.name}: read-only")
            row = table[prm.name]
            try:
                value = row.coerce(prm.value)
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            problem = row.check(value)
            if problem:
                return SetParametersResult(successful=False, reason=f"{prm.name}: {problem}")
            checked.append((prm.name, value))
        for name, value in checked:
            handlers[name](value)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)


def run_node(table: ParamTable, factory: Callable[[], Any], argv: list[str] | None = None,
             executor: str = "single") -> int:
    """The ``main`` of a node: strict arguments, construction errors as exit 2, spin, clean shutdown.

    ``executor``: ``"single"`` (rclpy's SingleThreadedExecutor) or ``"events"``
    (``rclpy.experimental.EventsExecutor``: 2-6x less CPU per message and per timer callback; spun through
    ``spin_until_future_complete``, because its ``spin()`` fires no timers in these wheels). The environment variable
    ``CRANE_EXECUTOR`` (single | events) overrides it, for benchmarks; ``CRANE_PROFILE=DIR`` writes a cProfile
    of the spinning thread to ``DIR/<node>-<pid>.prof`` when the node ends.
    """
    executor = os.environ.get("CRANE_EXECUTOR", executor)
    args, _ = prepare_args(table, argv)
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=args)
    try:
        node = factory()
    except Exception as exc:
        if not rclpy.ok():  # SIGINT/SIGTERM while the node was being built: a clean stop, not a bad parameter
            rclpy.try_shutdown()
            return 0
        # ValueError & co. from the parameter checks, and rclpy's parameter exceptions: name the problem, exit 2
        if isinstance(exc, (ValueError, TypeError, KeyError)) or type(exc).__module__.startswith("rclpy"):
            print(f"{table.node}: invalid parameter: {exc}", file=sys.stderr, flush=True)
            rclpy.try_shutdown()
            return 2
        raise
    if executor == "events":
        from rclpy.experimental import EventsExecutor
        ex = EventsExecutor()
    elif executor == "single":
        ex = SingleThreadedExecutor()
    else:
        raise ValueError(f"executor: 'single' or 'events', got {executor!r}")
    code = 0
    profile = _start_profile()
    try:
        ex.add_node(node)
        if executor == "events":
            from rclpy.task import Future

            never = Future()  # spin until shutdown (ExternalShutdownException) or a node's SystemExit: one call
            while rclpy.ok():  # dispatches events in C++ (a timer callback 63 µs of CPU against 129 µs through
                ex.spin_until_future_complete(never, timeout_sec=1.0)  # a spin_once loop)
        else:
            ex.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except SystemExit as exc:  # a node that ends itself: raise SystemExit(code)
        code = int(exc.code or 0)
    except Exception:
        if rclpy.ok():
            raise
        # a callback that ran into the shutdown (publishing on a finished context): not an error
    finally:
        try:
            ex.shutdown(timeout_sec=1.0)
        except Exception:  # noqa: BLE001 - best effort during shutdown
            pass
        try:
            node.destroy_node()
        except Exception:  # noqa: BLE001
            pass
        rclpy.try_shutdown()
        _stop_profile(profile, table.node)
    return code


def _start_profile():
    """``CRANE_PROFILE=DIR``: cProfile the spinning thread (executor and every callback), for benchmarks."""
    if not os.environ.get("CRANE_PROFILE"):
        return None
    import cProfile
    import time

    prof = cProfile.Profile(time.thread_time)  # CPU time of this thread: waiting in the executor is not counted
    prof.enable()
    return prof


def _stop_profile(prof, name: str) -> None:
    """Write the profile to ``$CRANE_PROFILE/<node>-<pid>.prof`` (read it with ``python -m pstats``)."""
    if prof is None:
        return
    prof.disable()
    out = os.path.join(os.environ["CRANE_PROFILE"], f"{name}-{os.getpid()}.prof")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    prof.dump_stats(out)
