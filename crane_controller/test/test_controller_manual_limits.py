"""Operator mode: the unity-magnitude shaped reference stays within the drive's rated speed and acceleration for
any stick input, sway-free (ROS-free, no plant: the core's reference drives the crane's linear pendulum exactly).

Singhose's unity-magnitude shapers (+1, −1, +1, …) keep a single speed step inside [0, u], but a reversal released
inside the shaper's window sums the impulses to up to 2 u: before the step limit of
:meth:`crane_controller.manual_axis.ShapedAxis._admissible`, ornl_overhead's UM-ZVD asked for 1.57 × rated speed
and 3 × the acceleration limit on such a stick (the drive clipped it: 1.7° residual in bench_operator)."""
import math

import numpy as np
import pytest
from crane_description import load
from scipy.linalg import expm

from crane_controller import linear_models
from crane_controller.manual import ManualConfig, ManualReference, StickInput
from crane_controller.supervisor import AxisLimits

DT = {"ornl_overhead": 0.02, "industrial_overhead_5t": 0.04}


def _drive(name: str, shaper: str, stick_at, duration: float):
    """The trolley's shaped reference for the stick ``stick_at(t)`` and the sway it leaves on the crane's linear
    (single or double) pendulum driven by the reference's acceleration (ZOH, exact)."""
    crane = load(name)
    dt = DT[name]
    lim = {"trolley": AxisLimits.from_crane(crane, "trolley", 0.05)}
    ref = ManualReference(crane, ("trolley",), lim, dt, {"trolley": 0.0},
                          ManualConfig(shaper=shaper, soft_approach=False), crane.rope.length)
    m = linear_models.for_crane(crane)
    n = m.A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = m.A * dt, m.B[:, 0] * dt
    E = expm(M)
    z = np.zeros(n)
    rows = []
    for k in range(int(round(duration / dt))):
        t = k * dt
        stick = stick_at(t)
        ref.set_stick(t, None if stick is None else StickInput(trolley=stick), True)
        now, nxt = ref.step(t, crane.rope.length)
        acc = now["trolley"].acceleration  # the reference's acceleration over [t, t + dt]
        z = E[:n, :n] @ z + E[:n, n] * acc
        rows.append((t + dt, nxt["trolley"].position, nxt["trolley"].velocity, acc, z[m.theta]))
    r = np.array(rows)
    return ref, {"t": r[:, 0], "x": r[:, 1], "v": r[:, 2], "a": r[:, 3], "sway": r[:, 4]}


def _period(name: str) -> float:
    m = linear_models.for_crane(load(name))
    w = linear_models.modes(m)[0][0] if m.A.shape[0] == 5 else math.sqrt(-m.A[1, 0])
    return 2 * math.pi / w


@pytest.mark.parametrize("name", ["ornl_overhead", "industrial_overhead_5t"])
@pytest.mark.parametrize("back", [0.2, 0.3, 0.5])
def test_umzvd_reversal_released_inside_the_window_stays_within_rated_speed_and_sway_free(name, back):
    """Full speed, full reversal for ``back`` periods (inside UM-ZVD's 0.73 T window), release. Without the step
    limit this stick made ornl_overhead's reference 1.258 / 1.419 × rated speed and 2 × the acceleration limit
    (back 0.2 / 0.3) and industrial_overhead_5t's 1.5 × its acceleration limit (0.3, 0.5)."""
    T = _period(name)
    crane = load(name)
    v_max, a_max = crane.trolley.limits.max_velocity, crane.trolley.limits.max_acceleration
    t_rev, t_rel = 1.5 * T, 1.5 * T + back * T
    dur = t_rel + 2 * T + 3 * T

    def stick(t):
        return 1.0 if t < t_rev else -1.0 if t < t_rel else 0.0

    ref, tr = _drive(name, "umzvd", stick, dur)
    assert np.abs(tr["v"]).max() <= v_max * (1 + 1e-6)  # every sample within the rated speed
    assert np.abs(tr["a"]).max() <= a_max * (1 + 1e-6)  # and the acceleration limit
    after = tr["t"] >= dur - 3 * T  # 3 periods after the shaped motion is over
    assert abs(tr["v"][after]).max() == 0.0 and ref.at_rest(dur)
    _, tu = _drive(name, "none", stick, dur)
    res, res_u = np.abs(tr["sway"][after]).max(), np.abs(tu["sway"][after]).max()
    assert res_u > math.radians(1.0)  # the unshaped reversal and release throw the load
    assert res <= 0.01 * res_u, (math.degrees(res), math.degrees(res_u))
    # the shaped reference is the shaped signal of the (limited) unshaped one: it rests where that does
    assert tr["x"][-1] == pytest.approx(ref.ax["trolley"].x, abs=1e-9)


def test_the_step_limit_leaves_a_plain_press_and_release_untouched():
    """A press from rest and a release after the window: the unity-magnitude output is in range by itself, so
    nothing is limited and the reduced overtravel (0.366 T·v, ZVD: 0.5 T·v) is kept."""
    name = "ornl_overhead"
    T = _period(name)
    ref, tr = _drive(name, "umzvd", lambda t: 1.0 if t < 2 * T else 0.0, 6 * T)
    assert ref.ax["trolley"].limited_steps == 0
    assert np.abs(tr["v"]).max() == pytest.approx(1.0)
    assert ref.releases[0].overtravel == pytest.approx(0.366 * T, rel=0.02)
