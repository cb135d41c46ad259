"""``cranes`` — list the crane parameter sets or show one as JSON.

    ./crane run crane_description cranes              # names (files that do not load are reported on stderr)
    ./crane run crane_description cranes show NAME    # the validated parameter set, JSON
    ./crane run crane_description cranes check FILE   # validate your own YAML: every problem, exit 2 if any
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from .cliutil import guard_pipe, interrupt_exits_130
from .loader import CraneConfigError, available, load, load_file, problems


@interrupt_exits_130("cranes", message=None)
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="cranes", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="cmd")
    show = sub.add_parser("show", help="print one crane as JSON")
    show.add_argument("name", help="crane name, optionally name:variant")
    check = sub.add_parser("check", help="validate a crane YAML file (lists every problem)")
    check.add_argument("file")
    args = parser.parse_args(argv)
    with guard_pipe():
        try:
            if args.cmd == "show":
                crane = load(args.name)
                print(json.dumps(dataclasses.asdict(crane), indent=2))
            elif args.cmd == "check":
                crane = load_file(args.file)
                print(f"ok: {crane.name} ({len(crane.axes)} axes, rope {crane.rope.length} m)")
            else:
                print("\n".join(available()))
                for path, why in problems().items():
                    print(f"cranes: not listed, {path} does not load:\n  {why}", file=sys.stderr)
        except CraneConfigError as exc:
            print(report(exc), file=sys.stderr)
            return 2
    return 0


def report(exc: CraneConfigError) -> str:
    """Every problem of a crane file under one heading: the file's label once, then one problem per line."""
    errors = list(getattr(exc, "errors", None) or [str(exc)])
    label = _common_label(errors)
    if len(errors) == 1:
        return f"cranes: {' '.join(errors[0].split())}"  # one line (a YAML parser error spans several)
    head = f"cranes: {label}: {len(errors)} problems:" if label else f"cranes: {len(errors)} problems:"
    cut = len(label) + 2 if label else 0
    return "\n".join([head] + [f"  {e[cut:]}" for e in errors])


def _common_label(errors: list[str]) -> str:
    """The ``crane 'x' (x.yaml)`` prefix every problem starts with ('' when they differ)."""
    first = errors[0].split(": ", 1)[0]
    return first if all(e.startswith(first + ": ") for e in errors) else ""


if __name__ == "__main__":
    sys.exit(main())
