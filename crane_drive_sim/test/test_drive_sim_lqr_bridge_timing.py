"""lqr through the drive bridge (issue 18): repeated moves must not build up a hook-load (second-mode) swing.

Through drive_bridge + vfd_sim the lqr's sway grew from move to move (bench_drive_cycles: 0.12°, 0.86°, 3.5°,
then FAULT) at 6.3-6.6 rad/s, industrial_overhead_5t's second (hook-load) mode. The cause was the LQG's Kalman
filter: its unknown load acceleration was spread as 1/l over both angle rates, which puts 80x less noise on the
second mode than on the first, so the filter trusted its own mode-2 prediction for minutes (pole ζ = 0.0008 at
6.45 rad/s) — every timing mismatch of the bridge loop left a mode-2 error that the feedback drove and no
measurement corrected. A force on the load turns the sling (θ̈ = M⁻¹ m2 (l1, l2) a = (0, 1/l2) a,
:func:`crane_controller.lqg.load_force_response`).

The closed loop here has the bridge's timing without DDS: the plant steps every 10 ms (vfd_sim), the bridge
cycle (40 ms) writes a command computed up to 20 ms before the newest and latches the joints and the IMU samples,
the controller ticks every 20 ms on the newest latched state and loses 5 % of its ticks (a loaded machine), the
PLC write costs 20 ms more; the lqr is designed for ``loop_dead_time`` as bridge_stack configures it.
"""
import math

import numpy as np
from crane_description import load
from crane_drive_sim.stack import loop_dead_time
from crane_estimator.core import Estimator, config_for_crane
from crane_planner.api import plan
from crane_planner.request import PlanRequest
from crane_sim.simulator import CraneSimulator, SimConfig

from crane_controller import lqg, reference
from crane_controller.controller import Controller, ControllerConfig
from crane_controller.types import AxisMeas, Sway

CRANE = load("industrial_overhead_5t")
PLANT_DT, TICK, CYCLE = 0.01, 2, 4  #: vfd_sim's step; controller tick and bridge cycle in plant steps


def test_the_deviation_filter_follows_a_hook_load_swing_it_did_not_predict():
    """A second-mode swing the filter's model did not produce (present from the start, no input) is seen only
    through the hook's angle and rate; within 1 s the filter must have the unmeasured sling angle, and so the
    feedback, of the real swing. Before the fix it took it for a first-mode swing: sling angle +0.11° for the
    true -0.58°, the feedback 2.7x what the true state asks for, for minutes."""
    dt = 0.02
    ax = lqg.LqgAxis(CRANE, "trolley", "velocity", dt, 0.0, rope_length=CRANE.rope.length)
    Phi, _, C, _ = lqg.discretise(lqg.axis_plant(CRANE, "trolley", CRANE.rope.length, "velocity"), dt, 0.0)
    M, K, _ = lqg.linear_models.double_pendulum_matrices(CRANE.hook.mass, CRANE.payload.mass, CRANE.rope.length,
                                                         CRANE.hook.sling_length, CRANE.gravity)
    w2, V = np.linalg.eig(np.linalg.solve(M, K))
    mode2 = V[:, np.argmax(w2)] / V[0, np.argmax(w2)]  # (θ1, θ2) of the hook-load mode, unit hook angle
    x = np.zeros(Phi.shape[0])
    x[2:4] = math.radians(0.1) * mode2  # hook 0.1°, sling -0.64°
    ax.reset(0.0)
    rows = []  # (estimated sling angle, true sling angle, feedback, feedback on the true state) from 1 s on
    for k in range(150):
        y = C @ x
        ax.correct(y[0], y[1], (y[2], y[3]))
        if k * dt >= 1.0:
            rows.append(((ax.z_nom + ax.z_dev)[3], x[3], ax.feedback(), float(-(ax.d.K @ x)[0])))
        ax.advance(0.0, 0.0)
        x = Phi @ x
    est, true, du, du_true = np.array(rows).T
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))  # noqa: E731
    assert rms(est - true) < 0.1 * rms(true), (math.degrees(rms(est - true)), math.degrees(rms(true)))
    assert rms(du - du_true) < 0.1 * rms(du_true), (rms(du - du_true), rms(du_true))


def _bridge_timed_moves(goals, seed=1):
    """(final error m, residual rad) per move, the moves back and forth under the bridge's timing."""
    rng = np.random.default_rng(seed)
    dead = loop_dead_time()
    sim = CraneSimulator(SimConfig(crane=CRANE.name, control_period=PLANT_DT, command_latency=0.02, seed=seed))
    ctl = Controller(CRANE, ControllerConfig(law="lqr", control_period=TICK * PLANT_DT, command_latency=dead))
    est = Estimator(config_for_crane(CRANE))
    cmds = [{"trolley": 0.0, "bridge": 0.0}]  # the newest command at each plant step
    imu = list(sim.take_imu())
    state: dict = {"meas": None, "t": 0.0, "sway": None, "est": None, "n": 0}

    def step() -> tuple[float, float]:
        n = state["n"]
        if n % CYCLE == 0:  # one bridge cycle: write a recent command, latch the joints, hand over the IMU
            sim.command("velocity", cmds[-1 - int(rng.integers(0, 3))] if len(cmds) > 2 else cmds[-1])
            j = sim.joints()
            state["meas"], state["t"] = {a: AxisMeas(j[a].position, j[a].velocity) for a in ctl.axes}, sim.t
            est.joints(sim.t, list(j), [x.position for x in j.values()])
            for s in imu:
                e = est.imu(s.stamp, s.accel, s.gyro, CRANE.imu.frame_id)
                state["est"] = e if e is not None else state["est"]
            imu.clear()
            e = state["est"]
            state["sway"] = ({"x": Sway(float(e.sway[0]), float(e.rate[0])), "y": Sway(float(e.sway[1]),
                              float(e.rate[1]))} if e is not None and e.valid else None)
        if n % TICK == 1 and state["meas"] is not None and rng.random() >= 0.05:
            cmds.append(dict(ctl.update(state["t"], state["meas"], state["sway"]).values))
        else:
            cmds.append(cmds[-1])
        del cmds[:-8]
        imu.extend(sim.step().imu)
        state["n"] = n + 1
        tr = sim.truth()
        return tr["trolley"], tr["sway_x"]

    period = 2 * math.pi / CRANE.natural_frequency()
    for _ in range(int(3.0 / PLANT_DT)):  # the estimator converges, the lqr holds
        step()
    out = []
    for g in goals:
        x0 = sim.joints()["trolley"].position
        p = plan(PlanRequest.move(g - x0, start=x0, method="zvd"), CRANE)
        ctl.start(reference.from_plan(p, CRANE))
        rows = [step() for _ in range(int(round((p.duration + 3 * period) / PLANT_DT)))]
        ctl.finish()
        after = rows[int(p.duration / PLANT_DT):]
        out.append((rows[-1][0] - g, max(abs(s) for _, s in after)))
    return out


def test_repeated_moves_under_the_bridges_timing_do_not_build_up_sway():
    rows = _bridge_timed_moves([2.0, 3.0, 2.0])
    finals = [1e3 * f for f, _ in rows]
    resid = [math.degrees(r) for _, r in rows]
    # before the fix: 0.12°, 0.51°, 0.69° (a fourth move 1.02°); after: ≤ 0.22° and ≤ 2 mm on every move
    assert max(resid) < 0.4 and resid[-1] < 2 * resid[0] + 0.05, resid
    assert max(abs(f) for f in finals) < 5.0, finals
