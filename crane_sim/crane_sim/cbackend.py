"""Optional compiled fast path: the same derived equations, printed to C by sympy and integrated there.

:func:`crane_sim.integrate.simulate` uses this when a C compiler is available (``cc``) and no Python callback
(generalized disturbance force) is needed; otherwise the numpy path runs. Both integrate the identical
M(q), h(q, q') from :func:`crane_sim.derivation.derive` with the same RK4 step, the same partitioned solve for
prescribed accelerations and the same input interpolation (a test checks they agree). Set
``CRANE_SIM_BACKEND=numpy`` to disable it. Shared objects are cached in ``$CRANE_SIM_CACHE`` (default
``~/.cache/crane_sim``), keyed by a hash of the generated source.
"""
from __future__ import annotations

import ctypes
import functools
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from crane_description.ccache import backend_disabled, cache_dir, compiled_library

from . import model_cache
from .compiled_model import CompiledModel

MOTOR_PARAMS, MOTOR_STATE = 26, 12  #: per-axis induction-motor arrays (see the C motor_update)
_MODES = {"force": 0, "acceleration": 1, "velocity": 2, "drive": 3, "motor": 4}
#: -fno-math-errno lets the compiler fuse sin/cos pairs (no effect on the values); no fast-math
_CFLAGS = ("-O3", "-fno-math-errno", "-shared", "-fPIC")

_SOLVER = r"""
/* Gaussian elimination with partial pivoting on the free block; returns 0 on success. */
static int solve_free(int n, const double *M, const double *rhs, const int *isfree, double *out) {
    int idx[NQ], m = 0, i, j, k;
    double A[NQ][NQ + 1];
    for (i = 0; i < n; ++i) if (isfree[i]) idx[m++] = i;
    for (i = 0; i < m; ++i) { for (j = 0; j < m; ++j) A[i][j] = M[idx[i] * n + idx[j]]; A[i][m] = rhs[idx[i]]; }
    for (k = 0; k < m; ++k) {
        int piv = k; double best = fabs(A[k][k]);
        for (i = k + 1; i < m; ++i) if (fabs(A[i][k]) > best) { best = fabs(A[i][k]); piv = i; }
        if (best == 0.0) return 1;
        if (piv != k) for (j = k; j <= m; ++j) { double t = A[k][j]; A[k][j] = A[piv][j]; A[piv][j] = t; }
        for (i = k + 1; i < m; ++i) { double f = A[i][k] / A[k][k]; for (j = k; j <= m; ++j) A[i][j] -= f * A[k][j]; }
    }
    for (i = m - 1; i >= 0; --i) { double s = A[i][m]; for (j = i + 1; j < m; ++j) s -= A[i][j] * out[idx[j]]; out[idx[i]] = s / A[i][i]; }
    return 0;
}

/* q'' for axis inputs u (n_axes) in modes (0 force, 1 acceleration, 2 velocity with lag tau; 3 = drive, already
   resolved to 1 by the caller) plus extra generalized forces tes; axis forces out. */
static int accel_core(const double *q, const double *qd, const double *p, int na, const int *aidx, const int *mode,
                      const double *u, const double *tau, const double *tes, double *qdd, double *force) {
    double M[NQ * NQ], h[NQ], rhs[NQ]; int isfree[NQ], i, j, a;
    eval_M(q, p, M); eval_h(q, qd, p, h);
    for (i = 0; i < NQ; ++i) { rhs[i] = tes[i] - h[i]; isfree[i] = 1; }
    for (a = 0; a < na; ++a) {
        i = aidx[a];
        if (mode[a] == 0) rhs[i] += u[a];
        else { isfree[i] = 0; qdd[i] = mode[a] == 2 ? (u[a] - qd[i]) / tau[a] : u[a]; }
    }
    for (i = 0; i < NQ; ++i) if (!isfree[i]) for (j = 0; j < NQ; ++j) if (isfree[j]) rhs[j] -= M[j * NQ + i] * qdd[i];
    if (solve_free(NQ, M, rhs, isfree, qdd)) return 1;
    for (a = 0; a < na; ++a) {
        i = aidx[a];
        if (mode[a] == 0) { force[a] = u[a]; continue; }
        double s = h[i] - tes[i]; for (j = 0; j < NQ; ++j) s += M[i * NQ + j] * qdd[j];
        for (j = 0; j < na; ++j) if (aidx[j] == i && mode[j] == 0) s -= u[j];
        force[a] = s;
    }
    return 0;
}

/* End stops (crane_sim.end_stops): es = ne x (index, lo, hi, k, c, fmax). Buffer forces act on free/force
   coordinates; a prescribed axis in contact becomes force-driven by its clipped drive force + the buffer. */
static int accel_ext(const double *q, const double *qd, const double *p, int na, const int *aidx, const int *mode,
                     const double *u, const double *tau, int ne, const double *es, const double *gext, double *qdd,
                     double *force) {
    double tes[NQ], fes[NQ], u2[NA]; int m2[NA], contact[NQ], pres[NQ], i, a, e, any = 0, anyp = 0;
    for (i = 0; i < NQ; ++i) { tes[i] = gext ? gext[i] : 0.0; fes[i] = 0.0; contact[i] = 0; pres[i] = 0; }
    for (a = 0; a < na; ++a) if (mode[a] != 0) pres[aidx[a]] = 1;
    for (e = 0; e < ne; ++e) {
        const double *E = es + 6 * e; int k = (int)E[0]; double x = q[k], v = qd[k], f = 0.0;
        if (x < E[1]) { f = E[3] * (E[1] - x) - E[4] * v; if (f < 0.0) f = 0.0; }
        else if (x > E[2]) { f = -(E[3] * (x - E[2]) + E[4] * v); if (f > 0.0) f = 0.0; }
        if (f != 0.0) { any = 1; fes[k] += f; contact[k] = 1; if (pres[k]) anyp = 1; else tes[k] += f; }
    }
    if (accel_core(q, qd, p, na, aidx, mode, u, tau, tes, qdd, force)) return 1;
    if (!any || !anyp) return 0;
    for (a = 0; a < na; ++a) {
        m2[a] = mode[a]; u2[a] = u[a];
        i = aidx[a];
        if (mode[a] != 0 && contact[i]) {
            double fmax = 0.0;
            for (e = 0; e < ne; ++e) if ((int)es[6 * e] == i) fmax = es[6 * e + 5];
            double d = force[a] > fmax ? fmax : (force[a] < -fmax ? -fmax : force[a]);
            m2[a] = 0; u2[a] = d + fes[i]; force[a] = d;
        }
    }
    double fk[NA];
    if (accel_core(q, qd, p, na, aidx, m2, u2, tau, tes, qdd, fk)) return 1;
    for (a = 0; a < na; ++a) if (m2[a] != 0 || mode[a] == 0) force[a] = fk[a];
    return 0;
}

/* accel_ext without extra generalized forces */
static int accel(const double *q, const double *qd, const double *p, int na, const int *aidx, const int *mode,
                 const double *u, const double *tau, int ne, const double *es, double *qdd, double *force) {
    return accel_ext(q, qd, p, na, aidx, mode, u, tau, ne, es, 0, qdd, force);
}

/* One scenario: vals (steps+1, na) at step boundaries; linear: interpolate at RK4 stages (else hold).
   Mode 3 (digital velocity drive): a = sat_amax((v_ref - v)/tau) at the step start, held over the step. */
int simulate(int steps, double dt, const double *p, const double *q0, const double *qd0, int na, const int *aidx,
             const int *mode_in, const double *vals, const double *tau, const double *amax, int ne, const double *es,
             int linear, int every, double *Q, double *QD, double *QDD, double *F) {
    double fk[NA];
    double q[NQ], v[NQ], a1[NQ], a2[NQ], a3[NQ], a4[NQ], qs[NQ], vs[NQ], u[NA], fdum[NA], u0[NA], u1[NA];
    int mode[NA], i, k, a;
    for (i = 0; i < NQ; ++i) { q[i] = q0[i]; v[i] = qd0[i]; }
    for (k = 0; k <= steps; ++k) {
        const double *w0 = vals + k * na, *w1 = vals + (k < steps ? k + 1 : k) * na;
        for (a = 0; a < na; ++a) {
            mode[a] = mode_in[a]; u0[a] = w0[a]; u1[a] = w1[a];
            if (mode_in[a] == 3) {
                double acc = (w0[a] - v[aidx[a]]) / tau[a];
                if (acc > amax[a]) acc = amax[a]; else if (acc < -amax[a]) acc = -amax[a];
                mode[a] = 1; u0[a] = u1[a] = acc;
            }
        }
        if (accel(q, v, p, na, aidx, mode, u0, tau, ne, es, a1, fk)) return k + 1;
        if (k % every == 0) {
            long r = k / every;
            for (i = 0; i < NQ; ++i) { Q[r * NQ + i] = q[i]; QD[r * NQ + i] = v[i]; QDD[r * NQ + i] = a1[i]; }
            for (a = 0; a < na; ++a) F[r * na + a] = fk[a];
        }
        if (k == steps) break;
        for (a = 0; a < na; ++a) u[a] = linear ? 0.5 * (u0[a] + u1[a]) : u0[a];
        for (i = 0; i < NQ; ++i) { qs[i] = q[i] + 0.5 * dt * v[i]; vs[i] = v[i] + 0.5 * dt * a1[i]; }
        if (accel(qs, vs, p, na, aidx, mode, u, tau, ne, es, a2, fdum)) return k + 1;
        for (i = 0; i < NQ; ++i) { qs[i] = q[i] + 0.5 * dt * (v[i] + 0.5 * dt * a1[i]); vs[i] = v[i] + 0.5 * dt * a2[i]; }
        if (accel(qs, vs, p, na, aidx, mode, u, tau, ne, es, a3, fdum)) return k + 1;
        for (i = 0; i < NQ; ++i) { qs[i] = q[i] + dt * (v[i] + 0.5 * dt * a2[i]); vs[i] = v[i] + dt * a3[i]; }
        for (a = 0; a < na; ++a) u[a] = linear ? u1[a] : u0[a];
        if (accel(qs, vs, p, na, aidx, mode, u, tau, ne, es, a4, fdum)) return k + 1;
        for (i = 0; i < NQ; ++i) {
            double v2 = v[i] + 0.5 * dt * a1[i], v3 = v[i] + 0.5 * dt * a2[i], v4 = v[i] + dt * a3[i];
            q[i] += dt / 6.0 * (v[i] + 2.0 * v2 + 2.0 * v3 + v4);
            v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    return 0;
}


/* Induction-motor speed drive (crane_sim.induction_motor.InductionMotorDrive.update, same operations):
   P = Ls Lr Lm sigma a1 a2 a3 a4 a5 pole_pairs Rr gear_ratio wheel_radius kp_i ki_i kp_v ki_v moving_mass
       max_acc max_vel max_torque force_per_torque u_max h i_d_ref psi_r_ref;
   S = psi_sd psi_sq psi_rd psi_rq psi_r_est int_d int_q int_v v_set torque u_d u_q. Returns the axis force. */
#define MP 26
#define MS 12
static void flux_deriv(const double *s, double ud, double uq, double wk, double wr, const double *P, double *d) {
    double ws = wk - wr;
    d[0] = ud - P[4] * s[0] + P[5] * s[2] + wk * s[1];
    d[1] = uq - P[4] * s[1] + P[5] * s[3] - wk * s[0];
    d[2] = -P[6] * s[2] + P[7] * s[0] + ws * s[3];
    d[3] = -P[6] * s[3] + P[7] * s[1] - ws * s[2];
}

static double motor_update(double *S, const double *P, double vcmd, double v, double dt) {
    double Ls = P[0], Lr = P[1], Lm = P[2], sg = P[3], pp = P[9], Rr = P[10], fpt = P[21];
    if (vcmd > P[19]) vcmd = P[19]; else if (vcmd < -P[19]) vcmd = -P[19];
    double lim = P[18] * dt, dv = vcmd - S[8];
    if (dv > lim) dv = lim; else if (dv < -lim) dv = -lim;
    S[8] += dv;
    double err = S[8] - v, fmax = P[20] * fpt;
    double f = P[15] * err + P[16] * S[7] + P[17] * dv / dt;
    if (fabs(f) < fmax || f * err < 0.0) S[7] += err * dt;
    if (f > fmax) f = fmax; else if (f < -fmax) f = -fmax;
    double t_ref = f / fpt, w_r = pp * P[11] * v / P[12];
    int n = (int)ceil(dt / P[23] - 1e-9), i, j;
    if (n < 1) n = 1;
    double h = dt / n, k_t = 1.5 * pp * Lm / Lr, t_sum = 0.0, ud = 0.0, uq = 0.0, kr = Lm / Lr;
    for (i = 0; i < n; ++i) {
        double psi_r = S[4] > 1e-3 * P[25] ? S[4] : 1e-3 * P[25];
        double i_q_ref = t_ref / (k_t * psi_r);
        double w_k = w_r + Rr * Lm * i_q_ref / (Lr * psi_r);
        double i_d = (S[0] - kr * S[2]) / (sg * Ls), i_q = (S[1] - kr * S[3]) / (sg * Ls);
        double e_d = P[24] - i_d, e_q = i_q_ref - i_q;
        ud = P[13] * e_d + P[14] * S[5] - w_k * sg * Ls * i_q;
        uq = P[13] * e_q + P[14] * S[6] + w_k * (sg * Ls * i_d + kr * psi_r);
        double mag = hypot(ud, uq);
        if (mag > P[22]) { ud = ud * P[22] / mag; uq = uq * P[22] / mag; }
        else { S[5] += e_d * h; S[6] += e_q * h; }
        double k1[4], k2[4], k3[4], k4[4], tmp[4];
        flux_deriv(S, ud, uq, w_k, w_r, P, k1);
        for (j = 0; j < 4; ++j) tmp[j] = S[j] + h / 2 * k1[j];
        flux_deriv(tmp, ud, uq, w_k, w_r, P, k2);
        for (j = 0; j < 4; ++j) tmp[j] = S[j] + h / 2 * k2[j];
        flux_deriv(tmp, ud, uq, w_k, w_r, P, k3);
        for (j = 0; j < 4; ++j) tmp[j] = S[j] + h * k3[j];
        flux_deriv(tmp, ud, uq, w_k, w_r, P, k4);
        for (j = 0; j < 4; ++j) S[j] = S[j] + h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
        double i_d_new = (S[0] - kr * S[2]) / (sg * Ls);
        S[4] += h * Rr / Lr * (Lm * i_d_new - S[4]);
        t_sum += P[8] * (S[1] * S[2] - S[0] * S[3]);
    }
    S[9] = t_sum / n; S[10] = ud; S[11] = uq;
    return S[9] * fpt;
}

/* Advance one scenario in place by `steps` steps holding the inputs u (modes as simulate, 3 = sampled drive);
   qdd and force get the solution at the final state (the inputs resolved there). */
static int advance_held(int steps, double dt, const double *p, double *q, double *v, int na, const int *aidx,
                        const int *mode_in, const double *uin, const double *tau, const double *amax, int ne,
                        const double *es, double *MSt, const double *MPa, double *qdd, double *force,
                        const double *gext) {
    double a1[NQ], a2[NQ], a3[NQ], a4[NQ], qs[NQ], vs[NQ], u[NA], fdum[NA];
    int mode[NA], i, k, a;
    for (k = 0; k <= steps; ++k) {
        for (a = 0; a < na; ++a) {
            mode[a] = mode_in[a]; u[a] = uin[a];
            if (mode_in[a] == 3) {
                double acc = (uin[a] - v[aidx[a]]) / tau[a];
                if (acc > amax[a]) acc = amax[a]; else if (acc < -amax[a]) acc = -amax[a];
                mode[a] = 1; u[a] = acc;
            } else if (mode_in[a] == 4) {  /* induction motor: updated at each step start; the final state's
                                              solution uses the held force (no update) */
                mode[a] = 0;
                u[a] = k == steps ? MSt[a * MS + 9] * MPa[a * MP + 21]
                                  : motor_update(MSt + a * MS, MPa + a * MP, uin[a], v[aidx[a]], dt);
            }
        }
        if (accel_ext(q, v, p, na, aidx, mode, u, tau, ne, es, gext, a1, force)) return k + 1;
        if (k == steps) { for (i = 0; i < NQ; ++i) qdd[i] = a1[i]; break; }
        for (i = 0; i < NQ; ++i) { qs[i] = q[i] + 0.5 * dt * v[i]; vs[i] = v[i] + 0.5 * dt * a1[i]; }
        if (accel_ext(qs, vs, p, na, aidx, mode, u, tau, ne, es, gext, a2, fdum)) return k + 1;
        for (i = 0; i < NQ; ++i) { qs[i] = q[i] + 0.5 * dt * (v[i] + 0.5 * dt * a1[i]); vs[i] = v[i] + 0.5 * dt * a2[i]; }
        if (accel_ext(qs, vs, p, na, aidx, mode, u, tau, ne, es, gext, a3, fdum)) return k + 1;
        for (i = 0; i < NQ; ++i) { qs[i] = q[i] + dt * (v[i] + 0.5 * dt * a2[i]); vs[i] = v[i] + dt * a3[i]; }
        if (accel_ext(qs, vs, p, na, aidx, mode, u, tau, ne, es, gext, a4, fdum)) return k + 1;
        for (i = 0; i < NQ; ++i) {
            double v2 = v[i] + 0.5 * dt * a1[i], v3 = v[i] + 0.5 * dt * a2[i], v4 = v[i] + dt * a3[i];
            q[i] += dt / 6.0 * (v[i] + 2.0 * v2 + 2.0 * v3 + v4);
            v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    return 0;
}

/* exported under this name for ScalarStepper.advance; called inside through advance_held (a call to `advance`
   here would bind to libc's legacy regexp advance()) */
int advance(int steps, double dt, const double *p, double *q, double *v, int na, const int *aidx,
            const int *mode_in, const double *uin, const double *tau, const double *amax, int ne, const double *es,
            double *MSt, const double *MPa, double *qdd, double *force) {
    return advance_held(steps, dt, p, q, v, na, aidx, mode_in, uin, tau, amax, ne, es, MSt, MPa, qdd, force, 0);
}

/* advance() with extra generalized forces gext (NQ) held over the steps (a force hook: wind, a gust) */
int advance_forced(int steps, double dt, const double *p, double *q, double *v, int na, const int *aidx,
                   const int *mode_in, const double *uin, const double *tau, const double *amax, int ne,
                   const double *es, double *MSt, const double *MPa, double *qdd, double *force, const double *gext) {
    return advance_held(steps, dt, p, q, v, na, aidx, mode_in, uin, tau, amax, ne, es, MSt, MPa, qdd, force, gext);
}

/* advance() over consecutive chunks of `chunks[c]` steps with the inputs held (one call per control period),
   the ideal hook IMU (specific force, angular rate; hook frame, at the mount offset r) at the end of each chunk
   into imu[6 c ...] from the final solution's accelerations (what the sensor model sees at a sample instant). */
int advance_sampled(int nchunks, const int *chunks, double dt, const double *p, double *q, double *v, int na,
                    const int *aidx, const int *mode_in, const double *uin, const double *tau, const double *amax,
                    int ne, const double *es, double *MSt, const double *MPa, double *qdd, double *force,
                    const double *r, double grav, double *imu) {
    int c, rc;
    for (c = 0; c < nchunks; ++c) {
        rc = advance_held(chunks[c], dt, p, q, v, na, aidx, mode_in, uin, tau, amax, ne, es, MSt, MPa, qdd, force,
                          0);
        if (rc) return rc;
        imu_ideal(q, v, qdd, p, r, grav, imu + 6 * c);
    }
    return 0;
}

int simulate_batch(int B, int steps, double dt, const double *P, int np_, const double *Q0, const double *QD0, int na,
                   const int *aidx, const int *mode, const double *vals, const double *tau, const double *amax,
                   int ne, const double *es, int linear, int every, double *Q, double *QD, double *QDD, double *F) {
    int b, r;
    long K = steps / every + 1;
    for (b = 0; b < B; ++b) {
        r = simulate(steps, dt, P + (long)b * np_, Q0 + (long)b * NQ, QD0 + (long)b * NQ, na, aidx, mode,
                     vals + (long)b * (steps + 1) * na, tau, amax, ne, es, linear, every, Q + (long)b * K * NQ,
                     QD + (long)b * K * NQ, QDD + (long)b * K * NQ, F + (long)b * K * na);
        if (r) return r;
    }
    return 0;
}
"""


def generate_source(cm: CompiledModel) -> str:
    """The whole C source of ``cm``'s library: its equations (:mod:`crane_sim.csource`, through the model cache)
    and the integrator."""
    return model_cache.c_functions(cm) + "\n" + _SOLVER


@functools.lru_cache(maxsize=None)
def _library(cm: CompiledModel) -> ctypes.CDLL | None:
    if backend_disabled("CRANE_SIM_BACKEND"):
        return None
    lib = compiled_library(cm.name, generate_source(cm), tuple(_CFLAGS),
                           cache_dir("CRANE_SIM_CACHE", "crane_sim"))
    if lib is None:
        return None
    lib.simulate_batch.restype = ctypes.c_int
    return lib


def available(cm: CompiledModel) -> bool:
    return _library(cm) is not None


def _threads() -> int:
    """Worker threads for large batches: $CRANE_SIM_THREADS, default the number of cores."""
    try:
        return max(1, int(os.environ.get("CRANE_SIM_THREADS", "") or (os.cpu_count() or 1)))
    except ValueError:
        return 1


def _ptr(a: np.ndarray, ctype):
    return a.ctypes.data_as(ctypes.POINTER(ctype))


def simulate_c(cm: CompiledModel, params: list, q0: np.ndarray, qd0: np.ndarray, dt: float, steps: int,
               axes: list[str], modes: list[str], values: np.ndarray, taus: list[float], linear: bool,
               every: int = 1, end_stops=(), max_accelerations: list[float] | None = None):
    """values (steps+1, ..., na). Returns Q, QD, QDD (K, ..., n) and F (K, ..., na) at every ``every``-th step
    boundary (K = steps // every + 1; ``every`` must divide ``steps``), or None."""
    lib = _library(cm)
    if lib is None or len(axes) > 8:
        return None
    n, na = cm.n, len(axes)
    batch = np.broadcast_shapes(q0.shape[:-1], values.shape[1:-1], *(np.shape(p) for p in params))
    B = int(np.prod(batch)) if batch else 1
    P = np.ascontiguousarray(np.stack([np.broadcast_to(np.asarray(p, float), batch).reshape(B)
                                       for p in params], axis=-1))
    Q0 = np.ascontiguousarray(np.broadcast_to(q0, batch + (n,)).reshape(B, n))
    QD0 = np.ascontiguousarray(np.broadcast_to(qd0, batch + (n,)).reshape(B, n))
    V = np.broadcast_to(values, (steps + 1,) + batch + (na,)).reshape(steps + 1, B, na)
    V = np.ascontiguousarray(np.moveaxis(V, 0, 1))
    aidx = np.array([cm.info.actuated[a] for a in axes], dtype=np.intc)
    mode = np.array([_MODES[m] for m in modes], dtype=np.intc)
    tau = np.array(taus, float)
    amax = np.array(max_accelerations if max_accelerations is not None else [0.0] * na, float)
    es = np.array([[e.index, e.position_min, e.position_max, e.stiffness, e.damping, e.max_force]
                   for e in end_stops], float).reshape(-1)
    if es.size == 0:
        es = np.zeros(6)
    if every < 1 or steps % every:
        raise ValueError("every must divide steps")
    K = steps // every + 1
    Q = np.empty((B, K, n))
    QD, QDD = np.empty_like(Q), np.empty_like(Q)
    F = np.empty((B, K, na))
    dp, ip = ctypes.c_double, ctypes.c_int

    def run(b0: int, b1: int) -> int:  # scenarios [b0, b1): contiguous slices along the batch axis
        return lib.simulate_batch(ip(b1 - b0), ip(steps), dp(dt), _ptr(P[b0:b1], dp), ip(P.shape[1]),
                                  _ptr(Q0[b0:b1], dp), _ptr(QD0[b0:b1], dp), ip(na), _ptr(aidx, ctypes.c_int),
                                  _ptr(mode, ctypes.c_int), _ptr(V[b0:b1], dp), _ptr(tau, dp), _ptr(amax, dp),
                                  ip(len(end_stops)), _ptr(es, dp), ip(int(linear)),
                                  ip(every), _ptr(Q[b0:b1], dp), _ptr(QD[b0:b1], dp), _ptr(QDD[b0:b1], dp),
                                  _ptr(F[b0:b1], dp))

    workers = min(_threads(), max(1, B // 16))
    if workers > 1:  # ctypes releases the GIL during the call: scenarios run in parallel on the cores
        bounds = np.linspace(0, B, workers + 1).astype(int)
        with ThreadPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(run, bounds[:-1], bounds[1:]))
        r = next((x for x in results if x), 0)
    else:
        r = run(0, B)
    if r:
        raise FloatingPointError(f"singular mass matrix in the compiled {cm.name} model at step {r - 1}")
    shape = lambda X, m: np.moveaxis(X, 1, 0).reshape((K,) + batch + (m,))  # noqa: E731
    return shape(Q, n), shape(QD, n), shape(QDD, n), shape(F, na)


class ScalarStepper:
    """Low-overhead compiled stepping of ONE scenario (the sim node's plant): preallocated buffers, state updated
    in place by the C ``advance`` (the same RK4 step, end stops and sampled drives as :func:`simulate_c`).

    ``advance(q, qd, steps, dt, modes, values, taus, amax)`` -> (q, qd, qdd, forces) with the inputs held; the
    axes (fixed at construction) are the input axes followed by the model's locked axes."""

    def __init__(self, cm: CompiledModel, params: list, axes: list[str], end_stops=()) -> None:
        lib = _library(cm)
        if lib is None or len(axes) > 8 or any(np.ndim(p) for p in params):
            raise RuntimeError("the compiled backend is not available for this model")
        self.lib, self.cm, self.axes = lib, cm, list(axes)
        n, na = cm.n, len(axes)
        dp, ip = ctypes.c_double, ctypes.c_int
        self._p = np.array([float(p) for p in params])
        self.q, self.qd, self.qdd = np.zeros(n), np.zeros(n), np.zeros(n)
        self.force = np.zeros(max(na, 1))
        self.aidx = np.array([cm.info.actuated[a] for a in axes] or [0], dtype=np.intc)
        self.mode = np.zeros(max(na, 1), dtype=np.intc)
        self.u, self.tau, self.amax = np.zeros(max(na, 1)), np.zeros(max(na, 1)), np.zeros(max(na, 1))
        es = np.array([[e.index, e.position_min, e.position_max, e.stiffness, e.damping, e.max_force]
                       for e in end_stops], float).reshape(-1)
        self._es = es if es.size else np.zeros(6)
        self._ne, self._na = len(end_stops), na
        self.motor_state = np.zeros((max(na, 1), MOTOR_STATE))
        self.motor_params = np.zeros((max(na, 1), MOTOR_PARAMS))
        lib.advance.restype = ctypes.c_int
        lib.advance.argtypes = [ip, dp] + [ctypes.c_void_p] * 3 + [ip] + [ctypes.c_void_p] * 5 + [ip] \
            + [ctypes.c_void_p] * 5
        lib.advance_forced.restype = ctypes.c_int
        lib.advance_forced.argtypes = lib.advance.argtypes + [ctypes.c_void_p]
        self._gext = np.zeros(n)
        self._gext_ptr = self._gext.ctypes.data
        lib.advance_sampled.restype = ctypes.c_int
        lib.advance_sampled.argtypes = [ip, ctypes.c_void_p, dp] + [ctypes.c_void_p] * 3 + [ip] \
            + [ctypes.c_void_p] * 5 + [ip] + [ctypes.c_void_p] * 6 + [dp, ctypes.c_void_p]
        self._r = np.zeros(3)
        self._held: tuple | None = None  #: (modes, taus, amax) in the buffers
        self._chunk_buffers(8)
        self._ptrs = [a.ctypes.data for a in (self._p, self.q, self.qd)], \
            [a.ctypes.data for a in (self.aidx, self.mode, self.u, self.tau, self.amax)], \
            [a.ctypes.data for a in (self._es, self.motor_state, self.motor_params, self.qdd, self.force)]

    def _chunk_buffers(self, n: int) -> None:
        """Room for ``n`` chunks; the buffers' addresses are taken once (numpy's ``.ctypes`` costs µs per use)."""
        self._chunks, self._imu = np.zeros(n, dtype=np.intc), np.zeros((n, 6))
        self._chunk_list: list[int] = []  #: what _chunks holds
        self._cptrs = (self._chunks.ctypes.data, self._r.ctypes.data, self._imu.ctypes.data)

    def _set_inputs(self, q, qd, modes, values, taus, amax, motors) -> None:
        self.q[:], self.qd[:] = q, qd
        na = len(modes)
        held = (list(modes), list(taus), list(amax))
        if held != self._held:  # modes, time constants and limits mostly stay from one period to the next
            self.mode[:na] = [_MODES[m] for m in modes]
            self.tau[:na], self.amax[:na] = taus, amax
            self._held = held
        self.u[:na] = values
        for i, drive in (motors or {}).items():
            self.motor_params[i] = drive.c_parameters()
            self.motor_state[i] = drive.c_state()

    def advance_sampled(self, q: np.ndarray, qd: np.ndarray, chunks: list[int], dt: float, modes: list[str],
                        values: list[float], taus: list[float], amax: list[float], motors: dict | None,
                        imu_offset, gravity: float):
        """:meth:`advance` over consecutive chunks of steps in one call, plus the ideal hook IMU (specific force,
        angular rate, hook frame) at each chunk's end: (q, qd, qdd, forces, imu (len(chunks), 6))."""
        self._set_inputs(q, qd, modes, values, taus, amax, motors)
        nc = len(chunks)
        if self._chunks.size < nc:
            self._chunk_buffers(nc)
        if chunks != self._chunk_list:
            self._chunks[:nc] = self._chunk_list = list(chunks)
        self._r[:] = imu_offset
        p0, p1, p2 = self._ptrs
        chunks_ptr, r_ptr, imu_ptr = self._cptrs
        r = self.lib.advance_sampled(nc, chunks_ptr, float(dt), *p0, self._na, *p1, self._ne, *p2, r_ptr,
                                     float(gravity), imu_ptr)
        if r:
            raise FloatingPointError(f"singular mass matrix in the compiled {self.cm.name} model")
        for i, drive in (motors or {}).items():
            drive.set_c_state(self.motor_state[i])
        return self.q.copy(), self.qd.copy(), self.qdd.copy(), dict(zip(self.axes, self.force.tolist())), \
            self._imu[:nc].copy()

    def advance(self, q: np.ndarray, qd: np.ndarray, steps: int, dt: float, modes: list[str], values: list[float],
                taus: list[float], amax: list[float], motors: dict | None = None, generalized=None):
        """``motors``: axis index -> InductionMotorDrive for "motor" mode axes (state copied in and back);
        ``generalized``: extra generalized forces (n,) held over the steps (None: none)."""
        self._set_inputs(q, qd, modes, values, taus, amax, motors)
        p0, p1, p2 = self._ptrs
        if generalized is None:
            r = self.lib.advance(int(steps), float(dt), *p0, self._na, *p1, self._ne, *p2)
        else:
            self._gext[:] = generalized
            r = self.lib.advance_forced(int(steps), float(dt), *p0, self._na, *p1, self._ne, *p2,
                                        self._gext_ptr)
        if r:
            raise FloatingPointError(f"singular mass matrix in the compiled {self.cm.name} model")
        for i, drive in (motors or {}).items():
            drive.set_c_state(self.motor_state[i])
        return self.q.copy(), self.qd.copy(), self.qdd.copy(), dict(zip(self.axes, self.force.tolist()))
