#!/usr/bin/env python3
"""Operator mode (issue 17) through the library closed loop: random seeded operator sessions per seed crane,
per shaper and with / without sway feedback, on the crane description's drive (lag, speed quantisation) at the
crane's control period, also with the rope 20 % longer than the description says and with a gust.

Per release of the stick it measures: the residual sway (max |θ| over the 3 periods after the shaped reference
has come to rest; vs the same session unshaped and open loop), the load's distance from the trolley's stop point
from one period after the stop on, the overtravel beyond where the unshaped ramp from the release would have
stopped (per unit release speed: the shaper's Σ Aᵢtᵢ), and the speed lag (time to 90 % of the requested speed
after a press from rest, minus the plain ramp's). With feedback it also prints the feedback's standstill floor
(:func:`standstill_floor`: the max |θ| the loop leaves in a 3-period window on a crane standing still). Prints a
table; never fails on figures.

    ./crane shell -c "python benchmarks/bench_operator.py"                  # all seed cranes, 20 sessions
    ./crane shell -c "python benchmarks/bench_operator.py --cranes ornl_overhead --sessions 5"
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np
from crane_description import load
from crane_sim.simulator import CraneSimulator, SimConfig
from crane_testing import closed_loop
from crane_testing.estimated import EstimatorSway, RopeIdSway

from crane_controller.controller import Controller, ControllerConfig
from crane_controller.manual import ManualConfig, StickInput
from crane_estimator.rope_id import identifiable

CYCLES = {"hoang_lab": 0.02, "industrial_overhead_5t": 0.04, "ornl_overhead": 0.02}
EXTRA_CYCLES = {"container_gantry_45t": 0.04}  #: not seed cranes: --cranes only (a velocity-driven hoist: hoisting
#: while travelling, the rows' hoist deflections)
SHAPERS = ("zv", "zvd", "ei", "umzvd")
FEEDBACK_SHAPERS = ("zvd", "umzvd")  #: the shapers also run with sway feedback (the EKF runs are the costly ones)
FEEDBACK_LAW = "lqr"
PHYSICS_DT = 0.005  #: s, the sim's RK4 step (ω·h ≤ 0.033 on these cranes' modes; the IMU rates divide it)
#: feedback sessions identify the rope (crane_estimator.rope_id) on cranes whose rope no joint measures; the EKF
#: and the lqr design take it (--rope-id off: the description's rope throughout, the figures before it)
ROPE_ID = True
#: the operator shaper's delays follow the pendulum's phase while the rope changes (ManualConfig.hoist_phase;
#: --hoist-phase off: the sequence's times at the current rope, the figures before it)
HOIST_PHASE = True


def session_rows(crane, rng: np.random.Generator, period: float, releases: int = 3) -> tuple[list[dict], float]:
    """Random operator rows (t, trolley, hoist, microspeed), each held until the next: steps, reversals,
    partial deflections, microspeed; every release is followed by a rest long enough to measure it."""
    lim = crane.trolley.limits
    lo, hi = lim.position_min + 1.0, lim.position_max - 1.0
    x = lim.start_position
    t = 1.0
    rows: list[dict] = [{"t": 0.0, "trolley": 0.0}]
    hoists = crane.hoist is not None
    for _ in range(releases):
        kind = rng.choice(["step", "partial", "micro", "reversal"])
        d = 1.0 if kind in ("step", "micro", "reversal") else float(rng.uniform(0.3, 0.8))
        sign = 1.0 if (hi - x) > (x - lo) else -1.0
        micro = kind == "micro"
        v = d * lim.max_velocity * (0.1 if micro else 1.0)
        hold = float(rng.uniform(1.0, 2.5)) * period
        room = (hi - x) if sign > 0 else (x - lo)
        travel = v * hold + v * period + v * v / lim.max_acceleration
        if travel > room:
            hold = max(0.5 * period, (room - v * period - v * v / lim.max_acceleration) / v)
        hoist = float(rng.uniform(-0.5, 0.5)) if hoists else 0.0
        rows.append({"t": t, "trolley": sign * d, "hoist": hoist, "microspeed": micro})
        x += sign * v * hold
        t += hold
        if kind == "reversal":
            back = float(rng.uniform(0.5, 1.0)) * period
            rows.append({"t": t, "trolley": -sign * d, "hoist": 0.0, "microspeed": micro})
            x -= sign * v * back
            t += back
        rows.append({"t": t, "trolley": 0.0, "hoist": 0.0, "microspeed": micro})
        t += v / lim.max_acceleration + 1.5 * period + 3 * period + 1.0
    return rows, t


def operator_of(rows: list[dict], antisway: bool):
    times = np.array([r["t"] for r in rows])

    def at(t: float):
        i = int(np.searchsorted(times, t + 1e-9, side="right")) - 1
        r = rows[max(i, 0)]
        return StickInput(trolley=r["trolley"], hoist=r.get("hoist", 0.0), microspeed=r.get("microspeed", False)), \
            antisway
    return at


def run_session(name: str, rows, t_end: float, shaper: str, feedback: bool, rope_factor: float = 1.0,
                gust: tuple | None = None, rope_id: bool | None = None):
    crane = load(name)
    dt = {**CYCLES, **EXTRA_CYCLES}[name]
    cfg = SimConfig(crane=name, control_period=dt, physics_dt=PHYSICS_DT, imu_noise=feedback, seed=1,
                    rope_length=crane.rope.length * rope_factor, wind_gusts=(gust,) if gust else ())
    sim = CraneSimulator(cfg)
    law = FEEDBACK_LAW if feedback else "feedforward"
    ctl = Controller(crane, ControllerConfig(law=law, control_period=dt))
    source = None
    if feedback:
        use_id = (ROPE_ID if rope_id is None else rope_id) and identifiable(crane)
        # the rope from the hook IMU and the trolley encoder as the nodes run it: EKF and lqr take it
        est = RopeIdSway(crane, ctl) if use_id else EstimatorSway(crane)

        def source(sim_, imu, joints):
            s = est(sim_, imu, joints)
            return s if est.valid else None
    antisway = shaper != "none"
    tr = closed_loop.run(sim, ctl, t_end, sway_source=source, operator=operator_of(rows, antisway),
                         manual=ManualConfig(shaper=shaper if antisway else "zvd", hoist_phase=HOIST_PHASE))
    return ctl, tr


def standstill_floor(name: str, period: float, rope_factor: float = 1.0, windows: int = 8) -> float:
    """rad: the sway feedback's own floor — MANUAL with the stick at 0 and the load at rest, the max |θ| of the
    loop (lqr on the EKF's noisy estimate) over ``windows`` windows of 3 periods (the residual's window). A
    release whose 10 % bound lies below it cannot be judged on the ratio: the feedback leaves that much on a
    crane standing still (printed beside the misses; the share in bounds is not changed)."""
    t0 = 2.0
    ctl, tr = run_session(name, [{"t": 0.0, "trolley": 0.0}], t0 + windows * 3 * period, "zvd", True, rope_factor)
    return float(np.abs(tr.sway_x[tr.t >= t0]).max())


def release_figures(ctl, tr, period: float) -> list[dict]:
    out = []
    for r in ctl.manual_status()["releases"]:
        if r["t_stop"] is None or r["axis"] != "trolley":
            continue
        w = tr.window(r["t_stop"], r["t_stop"] + 3 * period)
        if not np.any(w) or tr.t[-1] < r["t_stop"] + 3 * period - 0.1:
            continue
        stop_point = float(tr.trolley[w][-1])
        settled = tr.window(r["t_stop"] + period, r["t_stop"] + 3 * period)
        out.append({"t": r["t"], "speed": abs(r["speed"]), "steady": r["steady"],
                    "residual": float(np.abs(tr.sway_x[w]).max()),
                    "t_peak": float(tr.t[w][np.argmax(np.abs(tr.sway_x[w]))]), "t_stop": r["t_stop"],
                    "at_rest": float(np.abs(tr.load_x[settled] - stop_point).max()),
                    "overtravel": r["overtravel"], "trolley_vs_ref": abs(stop_point - r["stop"])})
    return out


def speed_lag(rows, tr, crane) -> list[float]:
    """s: per press from rest, time to 90 % of the requested speed minus the plain ramp's 0.9 v/a."""
    lim = crane.trolley.limits
    v_meas = np.gradient(tr.trolley, tr.t)
    lags = []
    for prev, r in zip(rows[:-1], rows[1:]):
        if prev["trolley"] != 0.0 or r["trolley"] == 0.0:
            continue
        v_req = abs(r["trolley"]) * lim.max_velocity * (0.1 if r.get("microspeed") else 1.0)
        after = (tr.t >= r["t"]) & (np.abs(v_meas) >= 0.9 * v_req)
        if np.any(after):
            lags.append(float(tr.t[np.argmax(after)] - r["t"] - 0.9 * v_req / lim.max_acceleration))
    return lags


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cranes", nargs="+", default=list(CYCLES), choices=list(CYCLES) + list(EXTRA_CYCLES))
    ap.add_argument("--sessions", type=int, default=20)
    ap.add_argument("--seed", type=int, default=17)
    ap.add_argument("--releases", type=int, default=2, help="releases per session")
    ap.add_argument("--shapers", nargs="+", default=list(SHAPERS), help="shapers run open loop")
    ap.add_argument("--feedback-shapers", nargs="*", default=list(FEEDBACK_SHAPERS), help="shapers run with feedback")
    ap.add_argument("--condition-sessions", type=int, default=10, help="sessions for rope+20%% and gust")
    ap.add_argument("--conditions", nargs="+", default=["nominal", "rope+20%", "gust"])
    ap.add_argument("--per-release", action="store_true", help="print each release's figures and missed bounds")
    ap.add_argument("--rope-id", choices=("on", "off"), default="on",
                    help="feedback: identify the rope from the hook IMU (cranes without a hoist joint)")
    ap.add_argument("--hoist-phase", choices=("on", "off"), default="on",
                    help="the shaper's delays in the pendulum's phase while the rope changes (hoisting cranes)")
    args = ap.parse_args()
    global ROPE_ID, HOIST_PHASE
    ROPE_ID, HOIST_PHASE = args.rope_id == "on", args.hoist_phase == "on"
    t_wall = time.time()
    print(f"bench_operator: {args.sessions} sessions per crane, seed {args.seed}, feedback = {FEEDBACK_LAW} + "
          f"pendulum EKF (IMU noise on), rope identification {args.rope_id}, hoist phase {args.hoist_phase}, open "
          f"loop = feedforward (truth not used)")
    hdr = (f"{'crane':24s} {'condition':9s} {'shaper':6s} {'fb':3s} {'n':>3s} {'res max°':>8s} {'res p50°':>8s} "
           f"{'vs unsh max':>11s} {'vs unsh p50':>11s} {'rest max mm':>11s} {'rest p50 mm':>11s} "
           f"{'OT/v s':>7s} {'OT max m':>8s} {'lag s':>6s} {'≤bounds':>7s} {'floor°':>7s}")
    for name in args.cranes:
        crane = load(name)
        dt = {**CYCLES, **EXTRA_CYCLES}[name]
        ctl0 = Controller(crane, ControllerConfig(law="feedforward", control_period=dt))
        period = 2 * math.pi / ctl0.model_frequency
        rng = np.random.default_rng(args.seed)
        sessions = [session_rows(crane, rng, period, args.releases) for _ in range(args.sessions)]
        print()
        print(f"{name}: T = {period:.2f} s, control period {dt * 1e3:.0f} ms, drive "
              f"{crane.trolley.drive.kind} (lag {crane.trolley.drive.time_constant} s, speed steps "
              f"{crane.trolley.drive.speed_steps})")
        print(hdr)
        for cond in args.conditions:
            rope_factor = 1.2 if cond == "rope+20%" else 1.0
            base = {}
            n_cond = args.sessions if cond == "nominal" else min(args.sessions, args.condition_sessions)
            for i, (rows, t_end) in enumerate(sessions[:n_cond]):  # the unshaped, open-loop baseline of each session
                ctl, tr = run_session(name, rows, t_end, "none", False, rope_factor,
                                      _gust(crane, rows, period) if cond == "gust" else None)
                base[i] = release_figures(ctl, tr, period)
            combos = [("none", False)] + [(s, False) for s in args.shapers] + [(s, True) for s in args.feedback_shapers]
            if cond != "nominal":
                combos = [("none", False), ("zvd", False)] + [(s, True) for s in args.feedback_shapers]
            floor = standstill_floor(name, period, rope_factor) if any(fb for _, fb in combos) else math.nan
            for shaper, fb in combos:
                figs, ratios, lags = [], [], []
                for i, (rows, t_end) in enumerate(sessions[:n_cond]):
                    if shaper == "none" and not fb:
                        f = base[i]
                    else:
                        ctl, tr = run_session(name, rows, t_end, shaper, fb, rope_factor,
                                              _gust(crane, rows, period) if cond == "gust" else None)
                        f = release_figures(ctl, tr, period)
                        lags += speed_lag(rows, tr, crane)
                    figs += f
                    for a, b in zip(f, base[i]):
                        ratios.append(a["residual"] / max(b["residual"], 1e-9))
                        if args.per_release and shaper != "none":
                            _print_release(name, cond, shaper, fb, i, a, b, floor if fb else math.nan)
                if not figs:
                    continue
                res = np.degrees([f["residual"] for f in figs])
                rest = 1e3 * np.array([f["at_rest"] for f in figs])
                ot = np.array([f["overtravel"] for f in figs])
                otv = np.array([f["overtravel"] / f["speed"] for f in figs if f["steady"] and f["speed"] > 1e-6]
                               or [math.nan])
                ok = np.mean([(r <= 0.3 and q <= 0.1 and m <= 10.0)
                              for r, q, m in zip(res, ratios or [1.0] * len(res), rest)]) if shaper != "none" else 0.0
                print(f"{name:24s} {cond:9s} {shaper:6s} {'on' if fb else 'off':3s} {len(figs):3d} {res.max():8.3f} "
                      f"{np.median(res):8.3f} {max(ratios):11.3f} {np.median(ratios):11.3f} {rest.max():11.1f} "
                      f"{np.median(rest):11.1f} {np.median(otv):7.2f} {ot.max():8.3f} "
                      f"{(np.mean(lags) if lags else 0.0):6.2f} {100 * ok:6.0f}% "
                      f"{math.degrees(floor) if fb else math.nan:7.4f}", flush=True)
    print(f"\nwall time {time.time() - t_wall:.0f} s")


def _print_release(name, cond, shaper, fb, session, f, base, floor=math.nan) -> None:
    """One release's figures and the bounds it misses (residual ≤ 0.3° and ≤ 10 % of the unshaped; at rest within
    ±10 mm from one period after the stop); a 10 % bound below the feedback's standstill floor is said so."""
    res, ratio, rest = math.degrees(f["residual"]), f["residual"] / max(base["residual"], 1e-9), 1e3 * f["at_rest"]
    miss = [m for m, bad in (("res>0.3°", res > 0.3), ("res>10%", ratio > 0.1), ("rest>10mm", rest > 10.0)) if bad]
    if ratio > 0.1 and 0.1 * base["residual"] < floor:
        miss.append(f"(its 10 % bound {0.1 * math.degrees(base['residual']):.4f}° is below the feedback's "
                    f"standstill floor {math.degrees(floor):.4f}°)")
    print(f"  {name} {cond} {shaper} fb={'on' if fb else 'off'} session {session} release t={f['t']:.1f} s: "
          f"residual {res:.3f}° (unshaped {math.degrees(base['residual']):.3f}°, {100 * ratio:.1f} %), "
          f"at rest {rest:.1f} mm, peak at {f['t_peak']:.1f} s; {'misses ' + ', '.join(miss) if miss else 'in bounds'}",
          flush=True)


def _gust(crane, rows, period: float) -> tuple:
    """A 1 − cos gust on the load half a period before the first release: 5 % of the load's weight for 1 s along
    the trolley (the demo's hoang_lab gust: 0.4 N for 1 s on 0.85 kg)."""
    t_rel = next(r["t"] for r in rows[1:] if r["trolley"] == 0.0)
    f = 0.05 * crane.payload.mass * crane.gravity
    return (max(0.5, t_rel - 0.5 * period), 1.0, f, 0.0, 0.0)


if __name__ == "__main__":
    main()
