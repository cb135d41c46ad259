"""CPU cost of the per-sample and per-step hot paths, fast path vs its reference in the same process
(docs/performance.md "Closed-loop point"): the estimator's samples/s (Estimator.imu on a recorded hoang_lab
move; compiled pendulum step vs ``backend="numpy"``) and its CPU per control step (Estimator.imu_batch vs imu
per sample), the simulator's control steps/s (CraneSimulator.step at
20 ms, 1 kHz physics, 200 Hz IMU; compiled period with the IMU vs ``fast_imu = False``), and the same with a gust
(a force hook: compiled hook steps vs ``Plant.compiled_hooks = False``). CPU time of this process
(time.process_time), so the figures hold on a loaded machine better than wall time. Never fails on timing.

    ./crane shell -c "nice -n 5 python benchmarks/bench_perf_paths.py [--seconds 20] [--json out.json]"
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time


def _record(seconds: float):
    from crane_sim.simulator import CraneSimulator, SimConfig

    sim = CraneSimulator(SimConfig(crane="hoang_lab", control_period=0.02, seed=1))
    imu, joints, steps = list(sim.take_imu()), [], []
    for k in range(int(seconds / 0.02)):
        sim.command("force", {"trolley": 2.0 if k < 50 else (-2.0 if k < 100 else 0.0)})
        out = sim.step().imu
        imu += out
        j = sim.joints()
        joints.append((sim.t, list(j), [r.position for r in j.values()]))
        steps.append((joints[-1], out))  # as a closed loop hands them over: the state t_k, the step's samples
    _record.steps = steps
    return sim.crane, imu, joints


def estimator_step_cost(seconds: float, batch: bool) -> float:
    """µs of CPU per 20 ms control step (its joint reading and its 4 IMU samples): Estimator.imu_batch (one
    compiled call, one Estimate per step) or Estimator.imu per sample (the reference)."""
    from crane_estimator.core import Estimator, config_for_crane

    crane, _, _ = _record(seconds)
    steps, frame = _record.steps, crane.imu.frame_id
    est = Estimator(config_for_crane(crane))
    t0 = time.process_time()
    for joints, samples in steps:
        est.joints(*joints)
        if batch:
            est.imu_batch([s.stamp for s in samples], [s.accel for s in samples], [s.gyro for s in samples], frame)
        else:
            for s in samples:
                est.imu(s.stamp, s.accel, s.gyro, frame)
    return 1e6 * (time.process_time() - t0) / len(steps)


def estimator_rate(seconds: float, backend: str) -> float:
    """IMU samples per CPU second through Estimator.imu (joints fed as the node does)."""
    from crane_estimator.core import Estimator, config_for_crane
    from crane_estimator.pendulum import PendulumEKF

    crane, imu, joints = _record(seconds)
    est = Estimator(config_for_crane(crane))
    est.pend = PendulumEKF(est.cfg.pendulum, backend=backend)
    j = 0
    t0 = time.process_time()
    for s in imu:
        while j < len(joints) and joints[j][0] <= s.stamp:
            est.joints(*joints[j])
            j += 1
        est.imu(s.stamp, s.accel, s.gyro, crane.imu.frame_id)
    return len(imu) / (time.process_time() - t0)


def sim_rate(seconds: float, fast: bool, gust: bool) -> float:
    """Control steps (20 ms) per CPU second of CraneSimulator.step, force commands (hoang_lab's drive)."""
    from crane_sim.plant import Plant
    from crane_sim.simulator import CraneSimulator, SimConfig

    extra = {"wind_gusts": ((1.0, 1.0, 0.4, 0.0, 0.0),)} if gust else {}
    CraneSimulator.fast_imu, Plant.compiled_hooks = fast, fast
    try:
        sim = CraneSimulator(SimConfig(crane="hoang_lab", control_period=0.02, seed=1, **extra))
        n = int(seconds / 0.02)
        sim.step()
        t0 = time.process_time()
        for k in range(n):
            sim.command("force", {"trolley": 2.0 if k < 50 else 0.0})
            sim.step()
            sim.truth()
        return n / (time.process_time() - t0)
    finally:
        CraneSimulator.fast_imu, Plant.compiled_hooks = True, True


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per measurement")
    ap.add_argument("--json", default="")
    args = ap.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.2f} (1 min)")
    est_rate_fast = estimator_rate(args.seconds, "auto")
    est_rate_ref = estimator_rate(args.seconds, "numpy")
    out = {"estimator_samples_per_cpu_s": {"compiled": est_rate_fast, "numpy_reference": est_rate_ref}}
    print(f"estimator (hoang_lab pendulum EKF, Estimator.imu): {est_rate_fast:,.0f} samples/CPU-s compiled, "
          f"{est_rate_ref:,.0f} numpy reference ({est_rate_fast / est_rate_ref:.1f}x)")
    step_batch, step_each = estimator_step_cost(args.seconds, True), estimator_step_cost(args.seconds, False)
    out["estimator_us_per_control_step"] = {"imu_batch": step_batch, "imu_per_sample": step_each}
    print(f"estimator per 20 ms step (joints + 4 IMU samples): {step_batch:.0f} µs imu_batch, {step_each:.0f} µs "
          f"imu per sample ({step_each / step_batch:.1f}x)")
    for gust in (False, True):
        fast, ref = sim_rate(args.seconds, True, gust), sim_rate(min(args.seconds, 4.0) if gust else args.seconds,
                                                                  False, gust)
        key = "simulator_steps_per_cpu_s" + ("_gust" if gust else "")
        out[key] = {"fast": fast, "reference": ref}
        print(f"simulator (hoang_lab, 20 ms steps, step + truth{', gust force hook' if gust else ''}): "
              f"{fast:,.0f} steps/CPU-s fast, {ref:,.0f} reference ({fast / ref:.1f}x; real time is 50 steps/s)")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
