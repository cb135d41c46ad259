"""Minimum-time swing-free rest-to-rest move as a linear program (the project's reference; not from a seed paper).

Unknowns: the trolley acceleration a_k, piecewise constant on N intervals of length h (t_k = k h), and the
grid velocities v_1..v_{N−1} (v_0 = v_N = 0).  For a fixed N the constraints are linear and *exact* for
piecewise-constant acceleration:

    v_{k+1} − v_k − h a_k = 0                         (kinematics)
    Σ_{k=1}^{N−1} h v_k + (h²/2) Σ a_k = D            (final position; v_0 = 0)
    |a_k| ≤ a_max,   |v_k| ≤ v_max                     (v is piecewise linear: grid points are its extremes)
    Σ_k a_k ∫_{t_k}^{t_{k+1}} e^{jωt} dt = 0          (zero residual of θ'' + ω²θ = −a/l, [hoang2014] eq. 18 in
                                                        integral form: final θ = θ' = 0), one pair per design mode

Multi-mode: on a hook block + load crane the zero-residual pair is imposed at both double-pendulum modes.

Robust band (``robust_band`` B: rope lengths l(1 ± B)): the residual must stay below a tolerance V over the
whole band, not only at a few points. The residual of mode i is w_i |Σ_k a_k ∫ e^{jω_i t}| (w = ω/g for a
single pendulum; |b_i|/ω_i · max_j |V_ji| per mode of the double pendulum, :mod:`crane_planner.modal`), a
second-order cone in a; it is imposed as the inscribed polygon |Re(e^{−jφ_m} z)| ≤ V cos(π/2P), P directions
φ_m, at ``band_points`` rope lengths (EI-like |residual| ≤ V constraints, linear). After each solve the
residual is checked on a dense grid (``check_points``, ≥ 200); lengths where it exceeds V are added to the LP
and it is solved again (cutting planes), so the reported worst residual is the dense-grid maximum.

The duration is found by bisection on N with h fixed (feasibility is monotone in N: a feasible move padded
with a rest interval stays feasible), first on a coarse grid, then on grids refined by ``refine_factor`` just
below the previous answer (which stays feasible on the finer grid). Each feasibility test is one HiGHS LP.

Bounds used: the rigid-body time (no zero-residual move is shorter) and the ZV-shaped trapezoid,
rigid-body time + T/2 (always feasible without the band), the starting upper bound.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crane_description import Crane

from .. import modal
from ..plan import Plan, PlanningError
from ..profiles import StepProfile, rigid_body_time, trapezoid
from ..request import Move1D, PlanRequest, resolve_move, rope_band
from .common import plan_from_steps


@dataclass(frozen=True)
class LpSolution:
    """A feasible grid move: accelerations on intervals of length ``step``."""

    sample_period: float  #: s, the plan's sampling period
    multiple: int  #: h = multiple × sample_period
    accelerations: np.ndarray  #: m/s², a_k, k = 0..N−1
    lp_solves: int  #: feasibility LPs solved in the whole search

    @property
    def step(self) -> float:
        """s: the grid step h."""
        return self.multiple * self.sample_period

    @property
    def duration(self) -> float:
        return len(self.accelerations) * self.multiple * self.sample_period

    def profile(self) -> StepProfile:
        """The move as a step profile (increments at t_k, zero increments dropped). Step times are computed as
        (k·multiple)·sample_period, bit-identical to the plan's sample grid, so sampling is exact."""
        a = self.accelerations
        inc = np.diff(np.concatenate(([0.0], a, [0.0])))
        times = (np.arange(len(a) + 1) * self.multiple) * self.sample_period
        keep = np.abs(inc) > 1e-12 * max(1.0, float(np.max(np.abs(a))) if len(a) else 1.0)
        return StepProfile(times[keep], inc[keep])


def band_frequencies(omega: float, robust_band: float, band_points: int) -> np.ndarray:
    """rad/s: ω alone, or ``band_points`` (odd, ≥ 3) frequencies sqrt(g/l) of the rope lengths spread evenly
    over l(1 ± b) (ω ∝ l^-1/2)."""
    if robust_band <= 0.0:
        return np.array([omega])
    if not robust_band < 1.0:
        raise PlanningError(f"robust_band: must be in [0, 1), got {robust_band}")
    n = max(3, int(band_points) | 1)
    return omega / np.sqrt(np.linspace(1.0 - robust_band, 1.0 + robust_band, n))


@dataclass(frozen=True)
class BandConstraint:
    """|residual| ≤ tolerance on rows (ω_j, weight_j): weight_j |Σ_k a_k ∫_{t_k}^{t_k+1} e^{jω_j t} dt| ≤ V."""

    omegas: np.ndarray  #: rad/s
    weights: np.ndarray  #: rad per (m/s²·s): residual = weight × |∫ a e^{jωt} dt|
    tolerance: float  #: rad
    directions: int = 8  #: polygon sides P (inscribed: the bound used is V cos(π/2P))


def _phase_rows(w: float, h: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(Re, Im) of (1/h)∫ e^{jωt} over each interval k (rows scaled O(1))."""
    k = np.arange(n)
    t0, t1 = k * h, (k + 1) * h
    return (np.sin(w * t1) - np.sin(w * t0)) / (w * h), (np.cos(w * t0) - np.cos(w * t1)) / (w * h)


def _feasible(n: int, h: float, distance: float, v_max: float, a_max: float,
              omegas: np.ndarray, band: BandConstraint | None = None) -> np.ndarray | None:
    """Solve the feasibility LP for N = n intervals of length h; accelerations or None if infeasible."""
    from scipy import sparse  # lazy: scipy.optimize costs a node ~0.8 s of start-up CPU
    from scipy.optimize import linprog
    if n < 2:
        return None
    nv = n - 1  # v_1 .. v_{n-1}
    k = np.arange(n)
    # kinematics rows r = 0..n-1: v_{r+1} − v_r − h a_r = 0  (v_0 = v_n = 0 dropped)
    # v_r (r >= 1) is column n + r − 1; row r has −h a_r, −v_r (r >= 1) and +v_{r+1} (r + 1 <= n − 1)
    vals = [np.full(n, -h), np.full(n - 1, -1.0), np.full(n - 1, 1.0)]
    rows = [k, k[1:], k[:-1]]
    cols = [k, n + k[1:] - 1, n + k[:-1]]
    kin = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                            shape=(n, n + nv))
    dense = [np.concatenate((np.full(n, 0.5 * h * h), np.full(nv, h)))]
    zeros_v = np.zeros(nv)
    for w in omegas:
        re, im = _phase_rows(float(w), h, n)
        dense.append(np.concatenate((re, zeros_v)))
        dense.append(np.concatenate((im, zeros_v)))
    a_eq = sparse.vstack([kin, sparse.csr_matrix(np.array(dense))], format="csr")
    b_eq = np.zeros(a_eq.shape[0])
    b_eq[n] = distance
    a_ub = b_ub = None
    if band is not None and len(band.omegas):
        phis = np.pi * np.arange(band.directions) / band.directions
        ub_rows, ub_rhs = [], []
        for w, wt in zip(band.omegas, band.weights):
            re, im = _phase_rows(float(w), h, n)
            bound = band.tolerance * math.cos(math.pi / (2 * band.directions)) / (wt * h)
            for phi in phis:
                row = math.cos(phi) * re + math.sin(phi) * im
                ub_rows += [row, -row]
                ub_rhs += [bound, bound]
        a_ub = sparse.hstack([sparse.csr_matrix(np.array(ub_rows)), sparse.csr_matrix((len(ub_rows), nv))],
                             format="csr")
        b_ub = np.array(ub_rhs)
    bounds = np.empty((n + nv, 2))
    bounds[:n] = (-a_max, a_max)
    bounds[n:] = (-v_max, v_max)
    res = linprog(np.zeros(n + nv), A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=bounds,
                  method="highs-ipm" if n > 300 else "highs-ds",
                  options={"presolve": True, "primal_feasibility_tolerance": 1e-10})
    if res.status != 0:
        return None
    return np.asarray(res.x[:n])


def _smallest_feasible(lo: int, hi: int, h: float, args: tuple, solves: list[int],
                       best: np.ndarray | None = None) -> tuple[int, np.ndarray]:
    """Smallest feasible n in (lo, hi], given n = lo infeasible and n = hi feasible (its solution ``best``, or
    solved here)."""
    if best is None:
        best = _feasible(hi, h, *args)
        solves[0] += 1
        if best is None:
            raise RuntimeError(f"n = {hi} expected feasible")
    while hi - lo > 1:
        mid = (lo + hi) // 2
        sol = _feasible(mid, h, *args)
        solves[0] += 1
        if sol is None:
            lo = mid
        else:
            hi, best = mid, sol
    return hi, best


def solve(distance: float, v_max: float, a_max: float, omega: float, *, sample_period: float = 1e-3,
          extra_modes: tuple[float, ...] = (), band: BandConstraint | None = None, coarse_intervals: int = 100,
          refine_factor: int = 4, max_intervals: int = 1600, t_lower: float = 0.0) -> LpSolution:
    """Minimum-time rest-to-rest move of ``distance`` (m, signed) under the limits with zero residual at
    ``omega`` and every frequency of ``extra_modes`` (rad/s), and, with ``band``, |residual| ≤ V on its rows.

    Grid steps are integer multiples of ``sample_period`` (so the sampled plan is exact). The coarse search uses
    about ``coarse_intervals`` intervals; each refinement divides the step by ``refine_factor`` (the coarse answer
    stays feasible on the finer grid) and searches just below the previous answer, until the step is one sample
    period or the grid would exceed ``max_intervals``. ``t_lower`` (s): a duration known to be infeasible or
    optimal with fewer constraints (the cutting-plane rounds: adding band rows never shortens the move).
    """
    if not (v_max > 0 and a_max > 0 and omega > 0):
        raise PlanningError(f"limits: v_max, a_max and the pendulum frequency must be > 0 "
                            f"(got {v_max}, {a_max}, {omega})")
    if distance == 0.0:
        raise PlanningError("distance: must be non-zero")
    if refine_factor < 2:
        raise PlanningError(f"refine_factor: must be an integer >= 2, got {refine_factor}")
    sign = math.copysign(1.0, distance)
    # with a band the design frequencies are inside it: |residual| <= V there too, not necessarily 0 (EI-like)
    omegas = np.array([] if band is not None else [omega, *extra_modes], dtype=float)
    args = (abs(distance), v_max, a_max, omegas, band)
    t_rigid = rigid_body_time(distance, v_max, a_max)
    t_floor = max(t_rigid, t_lower)
    t_upper = t_rigid + math.pi / omega  # ZV-shaped trapezoid: always feasible without the band
    solves = [0]
    # coarse step: a multiple of the sample period, itself a power of refine_factor times a fine multiple
    m = max(1, round(t_upper / coarse_intervals / sample_period))
    levels = 0
    while m // refine_factor >= 1 and (t_upper / (m // refine_factor * sample_period)) <= max_intervals \
            and levels < 3:
        m, levels = m // refine_factor, levels + 1
    m *= refine_factor**levels
    h = m * sample_period
    hi = max(math.ceil(t_upper / h), math.ceil(t_floor / h)) + 1
    best = None
    for _ in range(4):  # up to 8× the ZV-shaped duration (beyond: a needlessly slow LP, the request is unreal)
        best = _feasible(hi, h, *args)
        solves[0] += 1
        if best is not None:
            break
        hi *= 2
    if best is None:
        raise PlanningError(f"time_optimal: no zero-residual move found up to {hi * h:.4g} s "
                            f"(band {'yes' if band is not None else 'no'})")
    lo = max(1, math.floor(t_floor / h * (1 - 1e-12)))
    if lo >= hi:
        lo = hi - 1
    n, best = _smallest_feasible(lo, hi, h, args, solves, best)
    for _ in range(levels):
        m_f = m // refine_factor
        h_f = m_f * sample_period
        hi_f = n * refine_factor  # same duration, finer grid: the coarse solution is feasible here
        best_f = np.repeat(best, refine_factor)
        lo_f = max(math.floor(t_floor / h_f * (1 - 1e-12)), hi_f - refine_factor)
        while lo_f > 1:  # lo_f must be infeasible; rarely the finer grid gains more than one coarse step
            solves[0] += 1
            if _feasible(lo_f, h_f, *args) is None:
                break
            lo_f = max(1, lo_f - refine_factor)
        n, best = _smallest_feasible(lo_f, hi_f, h_f, args, solves, best_f)
        m, h = m_f, h_f
    return LpSolution(sample_period, m, sign * np.clip(best, -a_max, a_max), solves[0])


def _int_option(options, name: str, default: int) -> int:
    value = options.get(name, default)
    if isinstance(value, bool) or int(value) != value or int(value) < 1:
        raise PlanningError(f"options.{name}: must be a positive integer, got {value!r}")
    return int(value)


def band_weights(move: Move1D, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ω, weight) rows of the band constraint for rope lengths ``lengths``: one per mode and length
    (residual of that mode's contribution = weight |∫ a e^{jωt} dt|, module docstring)."""
    ws, wts = [], []
    for length in np.asarray(lengths, float):
        model = modal.model_for(float(length), move.gravity, move.hook)
        for i, w in enumerate(model.omegas):
            ws.append(float(w))
            wts.append(float(np.max(np.abs(model.shapes[:, i])) * abs(model.gains[i]) / w))
    return np.array(ws), np.array(wts)


def dense_worst(profile: StepProfile, move: Move1D, lengths: np.ndarray) -> np.ndarray:
    """rad: the predicted residual (largest angle) at each rope length of ``lengths`` (linear model)."""
    return np.array([float(np.max(modal.residuals(modal.model_for(float(x), move.gravity, move.hook), profile)))
                     for x in lengths])


def plan_time_optimal(request: PlanRequest, crane: Crane) -> Plan:
    """Minimum-time zero-residual move (LP + bisection); with ``robust_band`` B the residual stays within the
    tolerance (``sway_tolerance`` rad, default 1 % of the unshaped trapezoid's residual at the design length)
    over rope lengths l(1 ± B), checked on ``options["check_points"]`` (default 201) lengths.
    ``request.options``: ``band_points`` (initial LP lengths, default 9), ``coarse_intervals`` (100), ``refine_factor``
    (4), ``max_intervals`` (1600; 400 with a band)."""
    move = resolve_move(request, crane)
    opts = request.options
    legacy = opts.get("robust_band")
    if legacy is not None and request.robust_band is None:
        try:
            request = request.with_changes(robust_band=float(legacy))
        except (TypeError, ValueError):
            raise PlanningError(f"robust_band: must be a number, got {legacy!r}") from None
    band, notes = rope_band(request, crane)
    common = dict(sample_period=request.dt, extra_modes=move.extra_modes,
                  coarse_intervals=_int_option(opts, "coarse_intervals", 100),
                  refine_factor=max(2, _int_option(opts, "refine_factor", 4)))
    params = {"v_max": move.v_max, "a_max": move.a_max, "zero_residual_frequencies": list(move.modes)}
    if band is None:
        sol = solve(move.distance, move.v_max, move.a_max, move.omega,
                    max_intervals=_int_option(opts, "max_intervals", 1600), **common)
    else:
        lo, hi = band
        check = np.geomspace(lo, hi, max(200, _int_option(opts, "check_points", 201)))
        if request.sway_tolerance is not None:
            tol = float(request.sway_tolerance)
        else:
            base = trapezoid(move.distance, move.v_max, move.a_max).steps()
            tol = 0.01 * float(np.max(modal.residuals(modal.model_for(move.rope_length, move.gravity, move.hook),
                                                      base)))
        if not tol >= 1e-9:
            raise PlanningError(f"sway_tolerance: {tol:.3g} rad is below what the LP resolves (1e-9 rad)")
        lengths = np.geomspace(lo, hi, max(3, _int_option(opts, "band_points", 9)))
        t_lower = 0.0
        for _ in range(6):  # cutting planes: add the dense-grid lengths that exceed the tolerance
            ws, wts = band_weights(move, lengths)
            sol = solve(move.distance, move.v_max, move.a_max, move.omega, band=BandConstraint(ws, wts, tol),
                        max_intervals=_int_option(opts, "max_intervals", 400), t_lower=t_lower, **common)
            t_lower = sol.duration - sol.sample_period
            worst = dense_worst(sol.profile(), move, check)
            bad = check[worst > tol * (1 + 1e-6)]
            if not len(bad):
                break
            lengths = np.union1d(lengths, bad[np.argsort(-worst[worst > tol * (1 + 1e-6)])[:8]])
        params.update(robust_band=[lo, hi], band_tolerance=tol, band_worst_residual=float(np.max(worst)),
                      band_check_points=len(check), band_lp_lengths=len(lengths))
        notes = notes + [f"robust over rope lengths [{lo:.4g}, {hi:.4g}] m: worst residual "
                         f"{math.degrees(float(np.max(worst))):.4g}° (tolerance {math.degrees(tol):.4g}°, "
                         f"{len(check)} lengths checked)"]
    prof = sol.profile()
    params.update(grid_step=sol.step, intervals=len(sol.accelerations), lp_solves=sol.lp_solves)
    msgs = (f"grid step {sol.step:.4g} s: the duration is optimal to within one step", *notes)
    return plan_from_steps("time_optimal", move, prof, request.dt, damping=request.damping, parameters=params,
                           messages=msgs, extra_mode_shaper=None)

