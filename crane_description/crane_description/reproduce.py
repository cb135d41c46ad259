"""One reproduction framework for every package: rows that compare our numbers with the papers'.

A :class:`Row` says where its reference value comes from (:data:`PRINTED` in the paper, :data:`DERIVED` by us
from the paper's data, :data:`RECONSTRUCTED` where the paper's text is garbled or missing), the tolerance and why.
The ``paper`` column holds only numbers the paper prints; a derived or reconstructed row carries its reference
in ``expected``. A row whose tolerance cannot tell the effect apart is marked ``discriminating=False``: it is
reported, but says so. :func:`reproduce_main` is the ``reproduce`` executable of each package: a table or JSON,
exit 1 when any row misses, no traceback on a closed pipe.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from typing import Callable, Iterable

from .cliutil import guard_pipe

PRINTED = "printed"
DERIVED = "derived"
RECONSTRUCTED = "reconstructed"
PROVENANCES = (PRINTED, DERIVED, RECONSTRUCTED)


@dataclass
class Row:
    """One reproduced result. ``tolerance`` is absolute, in ``unit``."""

    source: str          # citation key and place, e.g. "[hoang2014] Table 1"
    quantity: str        # what is compared, e.g. "N=3 ZV a_0"
    ours: float | None   # our value (None: could not be computed -> a miss)
    unit: str
    tolerance: float
    provenance: str      # PRINTED | DERIVED | RECONSTRUCTED
    paper: float | None = None     # the printed number (PRINTED rows only)
    expected: float | None = None  # the reference of a DERIVED/RECONSTRUCTED row
    why: str = ""                  # why this tolerance
    discriminating: bool = True    # False: the tolerance cannot tell the effect apart

    def __post_init__(self) -> None:
        if self.provenance not in PROVENANCES:
            raise ValueError(f"Row {self.quantity}: provenance must be one of {PROVENANCES}, got {self.provenance!r}")
        if self.provenance == PRINTED:
            if self.paper is None:
                raise ValueError(f"Row {self.quantity}: a printed row needs the paper's number")
            if self.expected is None:
                self.expected = self.paper
        else:
            if self.paper is not None:
                raise ValueError(f"Row {self.quantity}: 'paper' holds printed numbers only; use 'expected' for "
                                 f"a {self.provenance} value")
            if self.expected is None:
                raise ValueError(f"Row {self.quantity}: a {self.provenance} row needs 'expected'")
        if not (self.tolerance >= 0):
            raise ValueError(f"Row {self.quantity}: tolerance must be >= 0")

    @property
    def deviation(self) -> float | None:
        if self.ours is None or self.expected is None or not math.isfinite(self.ours):
            return None
        return self.ours - self.expected

    @property
    def ok(self) -> bool:
        d = self.deviation
        return d is not None and abs(d) <= self.tolerance * (1 + 1e-12)

    def as_dict(self) -> dict:
        return {"source": self.source, "quantity": self.quantity, "paper": self.paper, "expected": self.expected,
                "ours": self.ours, "deviation": self.deviation, "tolerance": self.tolerance, "unit": self.unit,
                "provenance": self.provenance, "discriminating": self.discriminating, "ok": self.ok,
                "why": self.why}


def _fmt(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.6g}"


def format_table(rows: Iterable[Row]) -> str:
    rows = list(rows)
    head = ("source", "quantity", "paper", "expected", "ours", "tol", "unit", "prov", "result")
    body = [(r.source, r.quantity, _fmt(r.paper), _fmt(r.expected), _fmt(r.ours), _fmt(r.tolerance), r.unit,
             r.provenance[:5], ("ok" if r.ok else "MISS") + ("" if r.discriminating else " (not discriminating)"))
            for r in rows]
    widths = [max(len(x[i]) for x in [head, *body]) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(x, widths)).rstrip() for x in [head, *body]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def summary(rows: list[Row]) -> str:
    miss = [r for r in rows if not r.ok]
    nd = sum(not r.discriminating for r in rows)
    return (f"{len(rows) - len(miss)} of {len(rows)} rows within tolerance"
            + (f", {len(miss)} MISS" if miss else "") + (f" ({nd} marked not discriminating)" if nd else ""))


def reproduce_main(rows_fn: Callable[[], list[Row]] | dict[str, Callable[[], list[Row]]], prog: str,
                   argv: list[str] | None = None, description: str = "") -> int:
    """The ``reproduce`` executable: ``--json`` prints the rows as a list of objects; exit 1 on any miss.

    ``rows_fn`` may be a table of producers by paper (``{"hoang2014": fn, ...}``): ``--source A,B`` then
    recomputes only those papers' rows (exit 2 naming the choices for an unknown one)."""
    parser = argparse.ArgumentParser(prog=prog, description=description or "reproduce the papers' results")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    table = rows_fn if isinstance(rows_fn, dict) else None
    if table is not None:
        parser.add_argument("--source", default="", help=f"comma-separated papers to reproduce (default all: "
                                                          f"{', '.join(table)})")
    args = parser.parse_args(argv)
    if table is not None:
        chosen = [s.strip() for s in args.source.split(",") if s.strip()] or list(table)
        unknown = [s for s in chosen if s not in table]
        if unknown:
            parser.error(f"--source: unknown paper {unknown[0]!r} (choose from {', '.join(table)})")
        producers = [table[s] for s in dict.fromkeys(chosen)]
    else:
        producers = [rows_fn]
    with guard_pipe():
        rows = [r for fn in producers for r in fn()]
        if args.json:
            print(json.dumps([r.as_dict() for r in rows], indent=1))
        else:
            print(format_table(rows))
            print(summary(rows))
        sys.stdout.flush()
    return 0 if all(r.ok for r in rows) else 1
