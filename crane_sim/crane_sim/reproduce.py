"""``./crane run crane_sim reproduce [--json]``: recompute the paper results that belong to the plant.

Rows (:class:`crane_description.reproduce.Row`: provenance printed / derived / reconstructed, ``paper`` only
for printed numbers, tolerance with its reason) come from the producers in :data:`ROW_PRODUCERS`; the table or
JSON and the exit status (1 when any row misses) are :func:`crane_description.reproduce.reproduce_main`'s.
"""
from __future__ import annotations

import sys
from typing import Callable

from crane_description.reproduce import Row, reproduce_main

from . import repro_kress, repro_plant

ROW_PRODUCERS: list[Callable[[], list[Row]]] = [
    repro_plant.rows_alfares,  # [alfares] uncontrolled transportation plan
    repro_plant.rows_hoang2014,  # [hoang2014] Table 1 max swing on the nonlinear model
    repro_kress.reproduce_rows,  # [kress] Table 2, length-factor curve, steady-state angle
]


def collect(producers: list[Callable[[], list[Row]]] | None = None) -> list[Row]:
    rows: list[Row] = []
    for produce in ROW_PRODUCERS if producers is None else producers:
        rows.extend(produce())
    return rows


def main(argv: list[str] | None = None) -> int:
    return reproduce_main(collect, "crane_sim reproduce", argv, "Recompute the plant's paper results.")


if __name__ == "__main__":
    sys.exit(main())
