"""Reproduce the papers' results with this package: ``./crane run crane_planner reproduce [--json]``.

Rows are :class:`crane_description.reproduce.Row` (provenance printed / derived / reconstructed, ``paper`` only
for printed numbers, tolerance and why); :data:`ROW_FUNCTIONS` lists the row functions. Exit status 1 when a
row misses.
"""
from __future__ import annotations

import math
import sys
from typing import Callable

from crane_description import pendulum_frequency
from crane_description.reproduce import DERIVED, PRINTED, RECONSTRUCTED, Row, reproduce_main

from . import pendulum, repro_yusop2006
from .methods.notch import length_factor_residual, notch_response
from .methods.staircase import staircase_move
from .profiles import step_profile
from .shapers import build_shaper, residual_vibration

_TABLE1 = [  # (label, stairs, constraint, k, amplitudes, times, tau_c, T_f, theta_max deg) — [hoang2014] Table 1
    ("N=1 k=1", 1, "zv", 1, [0.2275, -0.2275], [0, 2.1975], 5.802, 10.197, 2.654),
    ("N=1 k=2", 1, "zv", 2, [0.1138, -0.1138], [0, 4.3951], 3.604, 12.395, 1.325),
    ("N=3 ZV", 3, "zv", None, [0.1138, 0.1138, -0.1138, -0.1138], [0, 1.0988, 2.1975, 3.2963], 4.703, 11.296,
     1.333),
    ("N=4 ZV", 4, "zv", None, [0.0889, 0.1257, -0.0, -0.1257, -0.0889], [0, .8241, 1.6482, 2.4722, 3.2963],
     4.703, 11.296, 1.775),
    ("N=5 ZV", 5, "zv", None, [0.0822, 0.0938, 0.0658, -0.0658, -0.0938, -0.0822],
     [0, .6593, 1.3185, 1.9778, 2.6370, 3.2963], 4.703, 11.296, 1.705),
    ("N=5 ZVD", 5, "zvd", None, [0.1107, 0.0261, 0.1268, -0.1268, -0.0261, -0.1107],
     [0, .6593, 1.3185, 1.9778, 2.6370, 3.2963], 4.703, 11.296, 1.420),
]


def rows_hoang2014_table1() -> list[Row]:
    w = pendulum_frequency(1.2, 9.81)
    out: list[Row] = []
    for label, n, c, k, amps, times, tau_c, tf, thmax in _TABLE1:
        sm = staircase_move(4.0, w, 0.5, 1.0, n, c, accel_periods=k)
        src = f"[hoang2014] Table 1 {label}"
        out += [Row(src, f"a{i}", float(b), "m/s²", 6e-5, PRINTED, paper=a, why="printed to 4 decimals")
                for i, (a, b) in enumerate(zip(amps, sm.stairs.amplitudes))]
        out += [Row(src, f"tau{i}", float(b), "s", 1e-4, PRINTED, paper=a, why="printed to 4 decimals")
                for i, (a, b) in enumerate(zip(times, sm.stairs.times))]
        out += [Row(src, "tau_c", sm.cruise_time, "s", 0.002, PRINTED, paper=tau_c,
                    why="printed to 3 decimals; the paper's g and rounding of T shift it by up to 1.5e-3 s"),
                Row(src, "T_f", sm.total_time, "s", 0.002, PRINTED, paper=tf, why="as tau_c"),
                Row(src, "theta_max", math.degrees(pendulum.max_sway(sm.profile(), w, 9.81)), "deg", 0.01, PRINTED,
                    paper=thmax, why="printed to 3 decimals, read from the simulated curve")]
    return out


def rows_hoang2014_length_error() -> list[Row]:
    """Residual during the cruise when the rope is 1.2 l0 (1.44 m, designed for 1.2 m)."""
    w = pendulum_frequency(1.2, 9.81)
    r = math.sqrt(1.2 / 1.44)
    out = []
    for label, n, c, k, want in (("N1", 1, "zv", 1, 0.718), ("N3 ZV", 3, "zv", None, 0.098),
                                 ("N5 ZV", 5, "zv", None, 0.285), ("N5 ZVD", 5, "zvd", None, 0.0998)):
        st = staircase_move(4.0, w, 0.5, 1.0, n, c, accel_periods=k).stairs
        got = pendulum.residual_amplitude(step_profile(st.times, st.amplitudes), r * w, 9.81)[0]
        out.append(Row("[hoang2014] rope 1.2 l0 (l = 1.44 m)", f"{label} residual", math.degrees(got), "deg", 0.001,
                       DERIVED, expected=want,
                       why="independent evaluation of eq. 18 at the detuned frequency, 3 significant digits; "
                           "the ordering N5 ZVD < N3 < N5 ZV < N1 is the paper's conclusion"))
    return out


def rows_shapers() -> list[Row]:
    """Residual of the standard shapers at ±10/20 % frequency error (Singer & Seering 1990; Singhose 1994)."""
    want = {"zv": (15.64, 30.9), "zvd": (2.45, 9.55), "zvdd": (0.38, 2.95), "ei": (2.43, 5.03)}
    out = []
    for name, (v10, v20) in want.items():
        seq = build_shaper(name, 1.0)
        for err, v in ((-0.1, v10), (0.1, v10), (-0.2, v20), (0.2, v20)):
            got = 100 * residual_vibration(seq, [1.0 + err])[0]
            out.append(Row("shaper sensitivity (Singer & Seering; Singhose)", f"{name} V at {err:+.0%}",
                           float(got), "%", 0.01 * v, DERIVED, expected=v,
                           why="literature values to 3–4 digits; 1 % relative"))
    return out


def rows_kress_notch() -> list[Row]:
    out = [Row("[kress] eq. 17", "notch DC gain", float(abs(notch_response([0.0], 1.0, 0.5)[0])), "-", 1e-12,
               DERIVED, expected=1.0, why="N(0) = 1 exactly"),
           Row("[kress] eq. 17", "|N(j ω_n)|", float(abs(notch_response([1.0], 1.0, 0.5)[0])), "-", 1e-12,
               DERIVED, expected=0.0, why="the notch zero lies exactly at ω_n"),
           Row("[kress] eq. 17", "|N(j 0.99 ω_n)|", float(abs(notch_response([0.99], 1.0, 0.5)[0])), "-", 0.0005,
               PRINTED, paper=0.020, why="printed as ≈ 0.020"),
           Row("[kress] model", "ω_n (M 1000, m 10, L 10, g 10)", math.sqrt(10 / 10 * (1 + 10 / 1000)), "rad/s",
               5e-4, PRINTED, paper=1.005, why="printed to 3 decimals")]
    for lf, want in zip((0.5, 0.8, 0.9, 1.1, 1.2, 1.5, 2.0, 3.5), (.577, .218, .105, .095, .180, .378, .577, .801)):
        out.append(Row("[kress] Study 2", f"R(LF = {lf})", float(length_factor_residual(lf)), "-", 0.05 * want,
                       RECONSTRUCTED, expected=want,
                       why="the paper's length-factor values; the formula R(LF) = |N(jω_n/sqrt(LF))| is "
                           "reconstructed; 5 % relative"))
    return out


ROW_FUNCTIONS: list[Callable[[], list[Row]]] = [rows_hoang2014_table1, rows_hoang2014_length_error, rows_shapers,
                                                 rows_kress_notch, repro_yusop2006.rows]


def all_rows() -> list[Row]:
    return [r for fn in ROW_FUNCTIONS for r in fn()]


def main(argv: list[str] | None = None) -> int:
    return reproduce_main(all_rows, "crane_planner reproduce", argv,
                          description="reproduce the planner's paper results")


if __name__ == "__main__":
    sys.exit(main())
