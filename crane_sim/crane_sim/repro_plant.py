"""Paper numbers that belong to the plant, recomputed (rows for ``reproduce``).

[alfares] (Al-Fares et al.): uncontrolled 30 s transportation plan of the 45 t gantry (gantry 0.3 m/s², trolley
0.15 m/s² for 10 s, 10 s constant speed, 10 s deceleration; l = 20 m, no hoisting), run as prescribed axis
accelerations through ``gantry_3d``. The paper says "θ1 reaches 0.035 radians", "oscillation about 0.7" and
"the container vibrates with an amplitude of 70 cm". A kinematic step of acceleration makes θ1 oscillate
between 0 and 2·θ10 (θ10 = a/g = 0.0342 rad) about θ10, so [interpretation] the 0.035 rad is read as the
oscillation amplitude (half peak-to-peak) of θ1 in the acceleration phase, and the 70 cm as l times it; the
frequency is measured from the zero crossings of the free swing after the plan (the paper prints "0.7 Hz";
sqrt(g/l) = 0.700 rad/s, so the notes read rad/s).

[hoang2014] (Hoang et al.) Table 1: maximum swing of each printed acceleration staircase on the nonlinear model
(eq. 3, the planar model with the trolley acceleration prescribed), the full move (accelerate, cruise τ_c,
mirrored deceleration) with the printed amplitudes a_i and switching times τ_i, l = 1.2 m, v_max = 0.5 m/s,
p_d = 4 m.
"""
from __future__ import annotations

import math

import numpy as np

from crane_description.reproduce import PRINTED, Row

from .offline import run_acceleration_profile


def plan_alfares(t: np.ndarray, a: float) -> np.ndarray:
    """[alfares]'s plan for one axis: +a for 10 s, 0 for 10 s, -a for 10 s (m/s²)."""
    return np.where(t < 10.0, a, np.where(t < 20.0, 0.0, np.where(t < 30.0, -a, 0.0)))


def uncontrolled_alfares(physics_dt: float = 1e-3, extra_time: float = 0.0):
    t = np.arange(0.0, 30.0 + 1e-9, 0.01)
    return run_acceleration_profile("container_gantry_45t", t, {"bridge": plan_alfares(t, 0.3),
                                    "trolley": plan_alfares(t, 0.15)}, model="gantry_3d", interpolation="zoh",
                                    physics_dt=physics_dt, extra_time=extra_time)


def crossing_frequency(t: np.ndarray, x: np.ndarray) -> float:
    """rad/s from the mean spacing of the zero crossings of x (linearly interpolated): half periods."""
    i = np.where(np.sign(x[:-1]) * np.sign(x[1:]) < 0)[0]
    if i.size < 2:
        return float("nan")
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return math.pi / float(np.mean(np.diff(tc)))


def rows_alfares() -> list[Row]:
    r = uncontrolled_alfares(extra_time=30.0)
    acc = r.t < 10.0
    th = r.theta1[acc]
    amp = 0.5 * (th.max() - th.min())
    free = r.t > 30.0  # the swing left after the plan, free oscillation
    w = crossing_frequency(r.t[free], r.sway_y[free])
    why = ("paper prints 2 digits read off its simulation plots with unprinted motor data; 15 % "
           "separates the 0.15 m/s^2 step's response (a/g = 0.034 rad) from half or double of it")
    return [Row("[alfares] Sec. 5", "uncontrolled plan: theta1 oscillation amplitude, acceleration phase",
                round(float(amp), 6), "rad", 0.15 * 0.035, PRINTED, paper=0.035, why=why),
            Row("[alfares] Sec. 5", "uncontrolled plan: theta1 oscillation frequency", round(float(w), 6),
                "rad/s", 0.15 * 0.70, PRINTED, paper=0.70,
                why="printed '0.7 Hz' read as rad/s (sqrt(g/l) = 0.700 rad/s at l = 20 m); 15 % as above"),
            Row("[alfares] Sec. 5", "uncontrolled plan: load swing amplitude l*theta1", round(float(20.0 * amp), 6),
                "m", 0.15 * 0.70, PRINTED, paper=0.70, why=why)]


#: [hoang2014] Table 1 as printed: (case, amplitudes a_i [m/s²], switching times τ_i [s], θmax [deg])
TABLE1_HOANG2014 = (
    ("N=1,k=1", (0.2275, -0.2275), (0.0, 2.1975), 2.654),
    ("N=1,k=2", (0.1138, -0.1138), (0.0, 4.3951), 1.325),
    ("N=3 ZV", (0.1138, 0.1138, -0.1138, -0.1138), (0.0, 1.0988, 2.1975, 3.2963), 1.333),
    ("N=4 ZV", (0.0889, 0.1257, 0.0, -0.1257, -0.0889), (0.0, 0.8241, 1.6482, 2.4722, 3.2963), 1.775),
    ("N=5 ZV", (0.0822, 0.0938, 0.0658, -0.0658, -0.0938, -0.0822),
     (0.0, 0.6593, 1.3185, 1.9778, 2.6370, 3.2963), 1.705),
    ("N=5 ZVD", (0.1107, 0.0261, 0.1268, -0.1268, -0.0261, -0.1107),
     (0.0, 0.6593, 1.3185, 1.9778, 2.6370, 3.2963), 1.420),
)


def staircase_move(a, tau, p_d: float = 4.0, v_max: float = 0.5, dt: float = 1e-3):
    """[hoang2014] eqs (14), (28): accelerate with the staircase, cruise τ_c, decelerate with the mirror x''(T_f -
    t)."""
    a, tau = np.asarray(a, float), np.asarray(tau, float)
    tn = float(tau[-1])
    x_tn = float(np.sum(a * (tn - tau) ** 2) / 2.0)
    tc = (p_d - 2.0 * x_tn) / v_max
    tf = 2.0 * tn + tc
    t = np.arange(0.0, tf + dt / 2, dt)
    stair = lambda s: np.sum(a[None, :] * (s[:, None] >= tau[None, :] - 1e-12), axis=1)  # noqa: E731
    acc = np.where(t < tn, stair(t), 0.0) - np.where(t > tf - tn, stair(np.clip(tf - t, 0.0, None)), 0.0)
    return t, acc, tf


def rows_hoang2014() -> list[Row]:
    rows = []
    for case, a, tau, paper in TABLE1_HOANG2014:
        t, acc, _ = staircase_move(a, tau)
        r = run_acceleration_profile("hoang_lab", t, acc, model="planar", interpolation="zoh")
        rows.append(Row("[hoang2014] Table 1", f"{case}: max swing, nonlinear model",
                        round(math.degrees(float(np.abs(r.sway_x).max())), 6), "deg", 0.02, PRINTED, paper=paper,
                        why="paper prints 3 decimals; 0.02 deg (1-2 %) allows its rounded 4-decimal switching "
                            "times and amplitudes"))
    return rows
