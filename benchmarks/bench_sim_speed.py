"""Offline plant speed (sim seconds per wall second at 1 ms physics) and a side-by-side with cranebench.

Run: ./crane shell -c "python benchmarks/bench_sim_speed.py"
Targets (issue): >= 200x planar, >= 30x gantry_3d and double_pendulum, batch of 1000 planar scenarios
>= 10,000 scenario-seconds per wall second. Prints figures; never fails on timing.
"""
from __future__ import annotations

import os
import time

import numpy as np

from crane_sim.integrate import simulate
from crane_sim.registry import make_model
from crane_sim.offline import run_acceleration_profile, run_commands
from crane_sim.plant import Plant


def timed(fn, repeat: int = 3) -> float:
    fn()  # warm up (derivation, compile)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def profile(T: float):
    t = np.arange(0.0, T + 1e-9, 0.01)
    return t, np.where(t < 2.0, 0.2, np.where(t < 4.0, -0.2, 0.0))


def single(crane: str, model: str, T: float, backend: str) -> float:
    m = make_model(crane, model)
    q, qd = m.rest_state()
    n = int(T / 1e-3)
    axes = [a for a in m.axes if a not in m.locked_axes]
    vals = {a: np.where(np.arange(n + 1) < 2000, 0.2, 0.0) for a in axes}
    w = timed(lambda: simulate(m, q, qd, 1e-3, n, {a: "acceleration" for a in axes}, vals, backend=backend))
    return T / w


def main() -> None:
    print("offline speed, 1 ms physics, RK4 (sim s / wall s)")
    for crane, model, target in (("hoang_lab", "planar", 200), ("container_gantry_45t", "gantry_3d", 30),
                                 ("industrial_overhead_5t", "double_pendulum", 30),
                                 ("yusop_lab", "planar_hoist", None)):
        c = single(crane, model, 60.0, "c")
        py = single(crane, model, 2.0, "numpy")
        tgt = f"(target >= {target}x)" if target else ""
        print(f"  {model:16s} compiled {c:10.0f}x   numpy path {py:6.1f}x  {tgt}")
    t, a = profile(10.0)
    lengths = np.linspace(0.5, 5.0, 1000)
    w = timed(lambda: run_acceleration_profile("hoang_lab", t, a, overrides={"l": lengths}), repeat=2)
    print(f"  batch of 1000 planar (rope-length sweep, 10 s each): {1000 * 10.0 / w:,.0f} scenario-s / wall s "
          f"(target >= 10,000)")
    m = make_model("hoang_lab", "planar")
    w = timed(lambda: _plant_run(m, 10.0), repeat=2)
    print(f"  Plant.step at 100 Hz control, planar, no hooks: {10.0 / w:.0f}x real time")
    cranebench_side_by_side()


def _plant_run(m, T):
    p = Plant(m)
    for _ in range(int(T / 0.01)):
        p.step(0.01, {"trolley": 1.0})


def cranebench_side_by_side() -> None:
    try:
        from cranebench.integrate import rk4
        from cranebench.plants import planar as cb
    except ImportError:
        print("  cranebench not installed: side-by-side skipped")
        return
    from crane_description import load

    P = cb.PlanarParams(c_theta=0.0, u_max=np.array([1e9, 1e9]), l0=8.0)
    plant = cb.PlanarCrane(P)
    ours = make_model(load("yusop_lab"), "planar_hoist", overrides=dict(
        m_t=P.m_trolley, m_h=P.m_winch, m_p=P.m_payload, c_x=P.b_x, c_l=P.b_l, g=cb.G))
    T, dt = 20.0, 1e-3
    n = int(T / dt)
    t = np.arange(n + 1) * dt
    Fx = 2e4 * np.sin(1.3 * t) * (t < 10)
    Fl = -P.m_payload * cb.G + 3e3 * np.cos(0.7 * t)

    def run_cb():
        x = np.array([0.0, 8.0, 0.05, 0.0, 0.0, 0.0])
        X = [x]
        for k in range(n):
            x = rk4(plant.dynamics, t[k], x, dt, np.array([Fx[k], Fl[k]]), np.zeros(3))
            X.append(x)
        return np.array(X)

    t0 = time.perf_counter()
    X = run_cb()
    w_cb = time.perf_counter() - t0
    run = lambda: run_commands(ours, t, {"trolley": ("force", Fx), "hoist": ("force", Fl)},  # noqa: E731
                               initial=(np.array([0.0, 8.0, 0.05]), np.zeros(3)), interpolation="zoh")
    w_ours = timed(run)
    r = run()
    err = np.abs(r.q - X[:, :3]).max(axis=0)
    print(f"  cranebench PlanarCrane (hoisting), {T:.0f} s force run at 1 ms: cranebench {T / w_cb:.1f}x, "
          f"crane_sim {T / w_ours:.0f}x  -> speed ratio {w_cb / w_ours:.0f}")
    print(f"  trajectory agreement max |dq| (x, l, theta): {err[0]:.2e} m, {err[1]:.2e} m, {err[2]:.2e} rad")
    print(f"  (backend env CRANE_SIM_BACKEND={os.environ.get('CRANE_SIM_BACKEND', 'auto')})")


if __name__ == "__main__":
    main()
