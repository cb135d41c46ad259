"""``reproduce_controller`` — the controller's paper results as rows (crane_description.reproduce): SMC tracking and
residual ordering [hoang2014], partial-state pole placement, notch stability and closed loops [imu2020],
rank-1 pole placement [alfares]. Exit 1 when a row misses."""
from __future__ import annotations

import math

import numpy as np
from crane_controller import identified, linear_models as lm, partial_state as ps, pole_placement
from crane_description import load
from crane_description.reproduce import DERIVED, PRINTED, RECONSTRUCTED, Row, reproduce_main

from . import transport_alfares
from .tracking import TABLE1, run_smc_table1_case

WD_RANGE = np.r_[0.01, np.linspace(0.05, 1.8, 36)]


def _hoang_rows() -> list[Row]:
    runs = {name: run_smc_table1_case(name) for name in TABLE1}
    rows = [Row("[hoang2014] Sec. 5, eq. 29/30", f"SMC {name} max |e|", r.max_tracking_error, "m", 1e-3, DERIVED,
                expected=0.0, why="acceptance bound |e| < 1 mm") for name, r in runs.items()]
    derived = {"N1": (0.067, 0.005), "N5 ZV": (0.020, 0.003), "N3": (0.001, 0.003), "N5 ZVD": (0.001, 0.003)}
    for name, (value, tol) in derived.items():
        rows.append(Row("[hoang2014] Table 1 plans, closed loop", f"SMC {name} residual sway", 
                        math.degrees(runs[name].residual_sway), "deg", tol, DERIVED, expected=value,
                        why="full model (1)-(2), tanh(100 s); derived closed-loop value, not printed"))
    res = {k: r.residual_sway for k, r in runs.items()}
    ordered = max(res["N3"], res["N5 ZVD"]) < min(res["N1"], res["N5 ZV"])
    rows.append(Row("[hoang2014] Sec. 5", "residual ordering N3, N5-ZVD below N1, N5-ZV (1 = holds)",
                    float(ordered), "-", 0.0, DERIVED, expected=1.0, why="the paper's ranking of the designs"))
    return rows


def _imu_rows() -> list[Row]:
    crane = load("industrial_overhead_5t")
    model = lm.for_crane(crane, damping_ratios=tuple(identified.modes()[1]))
    notch = ps.second_mode_notch(model)
    g = ps.design2(model, 1.8, notch)
    poles = ps.closed_loop_poles(model, g)
    err = max(float(np.min(np.abs(poles - p))) for p in ps.butterworth_poles(1.8))
    stable = max(ps.closed_loop_poles(model, ps.design2(model, w, notch)).real.max() for w in WD_RANGE) < 0
    stable_id = max(identified.design2(w, identified.mode2_notch())[1].real.max() for w in WD_RANGE) < 0
    _, p_nonotch = identified.design2(1.8, None)
    unstable = float(np.sum(p_nonotch.real > 0) == 2)
    wd_meet = ps.free_pole_meets_omega_d(model, notch)
    rows = [
        Row("[imu2020] eq. 25, ωd = 1.8", "design 2 + notch: placed-pole error", err, "rad/s", 1e-9, DERIVED,
            expected=0.0, why="exact placement (linear solve)"),
        Row("[imu2020] Sec. 4", "design 2 + notch stable for all ωd in [0.01, 1.8] (crane model; 1 = yes)",
            float(stable), "-", 0.0, DERIVED, expected=1.0, why="the paper's stability claim"),
        Row("[imu2020] eq. 22", "design 2 + notch stable for all ωd in [0.01, 1.8] (identified model; 1 = yes)",
            float(stable_id), "-", 0.0, DERIVED, expected=1.0, why="the paper's stability claim on its model"),
        Row("[imu2020] eq. 22", "without the notch mode 2 unstable at ωd = 1.8 (identified model; 1 = yes)",
            unstable, "-", 0.0, DERIVED, expected=1.0, why="the paper reports the second mode going unstable"),
        Row("[imu2020] Sec. 4", "ωd where the free real pole meets −ωd", wd_meet, "rad/s", 0.05, RECONSTRUCTED,
            expected=1.81, why="derived value on the identified model; ours on the crane's physical model"),
    ]
    from crane_sim.simulator import CraneSimulator, SimConfig

    from crane_testing import closed_loop
    from crane_testing.estimated import EstimatorSway

    from crane_controller import reference
    from crane_controller.controller import Controller, ControllerConfig

    hoang = load("hoang_lab")
    T = 2 * math.pi / hoang.natural_frequency()
    sim = CraneSimulator(SimConfig(crane="hoang_lab", control_period=0.01, initial_sway_x=math.radians(5)))
    tr = closed_loop.run(sim, Controller(hoang, ControllerConfig()), 3 * T, sway_source=EstimatorSway(hoang))
    rows.append(Row("[imu2020] law, hoang_lab", "5 deg swing after 2 periods (pendulum estimator)",
                    math.degrees(float(np.abs(tr.sway_x[tr.t >= 2 * T]).max())), "deg", 0.1, DERIVED,
                    expected=0.0, why="acceptance: below 0.1 deg within two periods"))
    from crane_planner.api import plan
    from crane_planner.request import PlanRequest

    p = plan(PlanRequest.move(3.0, method="zvd", rope_length=1.2), hoang)
    sim = CraneSimulator(SimConfig(crane="hoang_lab", control_period=0.01, rope_length=1.44))
    T2 = 2 * math.pi / math.sqrt(hoang.gravity / 1.44)
    tr = closed_loop.run(sim, Controller(hoang, ControllerConfig(rope_length=1.2)), p.duration + 3 * T2 + 0.1,
                         reference.from_plan(p, hoang), sway_source=EstimatorSway(hoang))
    rows.append(Row("[imu2020] law + ZVD, hoang_lab", "residual sway, rope 20 % longer than designed",
                    math.degrees(float(np.abs(tr.sway_x[tr.window(p.duration, p.duration + 3 * T2)]).max())),
                    "deg", 0.1, DERIVED, expected=0.0, why="acceptance: below 0.1 deg"))
    return rows


def _alfares_rows() -> list[Row]:
    c = load("container_gantry_45t")
    g = pole_placement.design(c, (0.15, 0.3))
    err = max(float(np.min(np.abs(g.closed_loop_poles() - p))) for p in pole_placement.PAPER_POLES)
    unc = transport_alfares.run(False)
    unc_first = transport_alfares.run(False, duration=10.0, window=(0.0, 10.0))
    ctl = transport_alfares.run(True)
    return [
        Row("[alfares] Sec. 5.1", "rank-1 feedback: placed-pole error", err, "1/s", 1e-6, DERIVED, expected=0.0,
            why="place_poles on (A, B Z)"),
        Row("[alfares] Sec. 3", "uncontrolled max δθ1 of the plan (1 s after each phase change left out)", unc,
            "rad", 0.005, PRINTED, paper=0.035, why="paper reads ≈ 0.035 rad off a plot; metric reconstructed"),
        Row("[alfares] Sec. 3", "uncontrolled max δθ1 in the acceleration phase 0-10 s", unc_first, "rad", 0.005,
            PRINTED, paper=0.035, why="the same printed value against the first phase only"),
        Row("[alfares] Sec. 5.1", "controlled max δθ1 of the plan (1 s after each phase change left out)", ctl,
            "rad", 0.0015, PRINTED, paper=0.0025,
            why="paper prints 0.0025 rad; metric reconstructed, drive force limits lifted as in the paper"),
        Row("[alfares] abstract", "uncontrolled / controlled max δθ1 ≥ 10 (1 = holds)", float(unc >= 10 * ctl), "-",
            0.0, DERIVED, expected=1.0, why="'one tenth'"),
    ]


#: the rows by paper (``reproduce_controller --source imu2020,alfares`` recomputes only those)
SOURCES = {"hoang2014": _hoang_rows, "imu2020": _imu_rows, "alfares": _alfares_rows}


def rows() -> list[Row]:
    return [r for fn in SOURCES.values() for r in fn()]


def main(argv=None) -> int:
    return reproduce_main(SOURCES, "crane_papers reproduce_controller", argv)
