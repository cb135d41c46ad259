"""Comparison tables of recorded runs: terminal text with the best value per column marked, markdown, CSV and
JSON (ROS-free). Reference rows (the rigid-body minimum and the time-optimal plan for the same move and limits)
are listed first and are not ranked."""
from __future__ import annotations

import csv
import io
import json
import math

from .run_metrics import COLUMNS

SHOWN = ("move_time", "time_ratio", "max_sway", "residual_sway", "est_rms", "est_max", "peak_command", "effort")
HEADERS = {"move_time": "move time [s]", "time_ratio": "ratio", "max_sway": "max sway [°]",
           "residual_sway": "residual [°]", "est_rms": "est. RMS [°]", "est_max": "est. max [°]",
           "peak_command": "peak cmd", "effort": "effort"}


def best_per_column(rows: list[dict]) -> dict[str, str]:
    """column -> run name with the lowest finite value (reference rows excluded)."""
    best = {}
    for col in SHOWN:
        vals = [(r[col], r["run"]) for r in rows if not r.get("reference") and _finite(r.get(col))]
        if vals and COLUMNS[col][1]:
            best[col] = min(vals)[1]
    return best


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


def _fmt(v, col: str) -> str:
    if not _finite(v):
        return "–"
    if col in ("max_sway", "residual_sway", "est_rms", "est_max"):
        return f"{v:.4f}"
    if col == "effort":
        return f"{v:.4g}"
    return f"{v:.3f}"


def text_table(rows: list[dict], markdown: bool = False) -> str:
    best = best_per_column(rows)
    head = ["run"] + [HEADERS[c] for c in SHOWN]
    body = []
    for r in rows:
        name = f"({r['run']})" if r.get("reference") else r["run"]
        cells = [name]
        for c in SHOWN:
            s = _fmt(r.get(c), c)
            if best.get(c) == r["run"] and not r.get("reference"):
                s = f"**{s}**" if markdown else f"{s}*"
            cells.append(s)
        body.append(cells)
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(c) + " |" for c in body]
        return "\n".join(lines) + "\n\nBold: best per column. Rows in parentheses are reference limits."
    widths = [max(len(x[i]) for x in [head, *body]) for i in range(len(head))]
    lines = ["  ".join(h.ljust(w) if i == 0 else h.rjust(w) for i, (h, w) in enumerate(zip(head, widths)))]
    lines.append("  ".join("-" * w for w in widths))
    for cells in body:
        lines.append("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths))))
    return "\n".join(lines) + "\n* best per column; (rows) are reference limits, not runs"


def csv_text(rows: list[dict]) -> str:
    keys = ["run", "reference", "method", "crane", "rope_length", "design_rope_length"] + \
        [k for k in sorted({k for r in rows for k in r}) if k not in ("run", "reference", "method", "crane",
                                                                       "rope_length", "design_rope_length")]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in keys})
    return buf.getvalue()


def json_text(rows: list[dict]) -> str:
    def clean(v):
        return None if isinstance(v, float) and not math.isfinite(v) else v
    return json.dumps([{k: clean(v) for k, v in r.items()} for r in rows], indent=2)
