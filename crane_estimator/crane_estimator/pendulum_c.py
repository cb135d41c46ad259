"""Compiled per-sample step of the pendulum EKF: the same model and filter equations as
:class:`crane_estimator.pendulum.PendulumEKF`'s numpy methods (``_accel_plane``, ``_jacobian_plane``,
``_propagate_plane``, ``_tangential``, ``predict``, ``update``), written once more in C and called once per IMU
sample through ctypes for both planes: predict, the gyro and the tangential-accelerometer updates with the gate,
and the output state propagated over the latency. numpy costs ~1 µs per call whatever the size, so the batch
form spends ~70 µs per sample in call overhead on 4×4 matrices; this kernel takes ~2 µs.

The numpy methods stay the reference (and the path when no C compiler is found, or with
``CRANE_ESTIMATOR_BACKEND=numpy``); crane_estimator/test/test_estimator_fastpath.py checks both give the same
estimates (to the rounding level: summation order differs). The shared object is built with ``cc`` on first use
and cached in ``$CRANE_ESTIMATOR_CACHE`` (default ``~/.cache/crane_estimator``), keyed by a hash of the source.
"""
from __future__ import annotations

import array
import ctypes
import functools

from crane_description.ccache import backend_disabled, cache_dir, compiled_library

NX = 8  #: states per plane the kernel holds at most
#: io slots (doubles): inputs then outputs of one call
IO_DT, IO_A, IO_GZ, IO_FZ, IO_HAS_F, IO_RG, IO_RA, IO_AHEAD, IO_L, IO_RR = 0, 1, 3, 5, 7, 8, 9, 10, 11, 12
IO_NIS, IO_REJ, IO_ANG, IO_RATE = 13, 15, 16, 18
IO_SIZE = 20
BATCH_ROW = 12  #: doubles per sample of :func:`pendulum_steps`' input rows (see its C comment)
BATCH_OUT = 15
_PTR = "Q" if ctypes.sizeof(ctypes.c_void_p) == 8 else "I"  #: array typecode of a pointer
#: icfg: n, double, adaptive, disturbance, i_dist, i_bias, i_rate, gate_recovery; dcfg: g, h, m1, m2, l2, gate²
_FLAGS = ("-O2", "-ffp-contract=off", "-shared", "-fPIC")

SOURCE = r"""
#include <math.h>
#define NX 8
#define BATCH_ROW 12
typedef struct { int n, dbl, adaptive, dist, iu, ib, irate, gate_rec; } ICfg;
typedef struct { double g, h, m1, m2, l2, gate2; } DCfg;

/* (theta1'', theta2'') of one plane: PendulumEKF._accel_plane */
static void accel_plane(const ICfg *c, const DCfg *d, double l, double rr, const double *xs, double a,
                        double *d0, double *d1) {
    double g = d->g, u = c->dist ? xs[c->iu] : 0.0;
    if (!c->dbl) {
        double le = c->adaptive ? l / xs[3] : l, t = xs[0];
        *d0 = -(g * sin(t) + (a - u) * cos(t)) / le - 2.0 * rr / l * xs[1];
        *d1 = 0.0;
        return;
    }
    double m1 = d->m1, m2 = d->m2, l2 = d->l2;
    double t1 = xs[0], t2 = xs[1], w1 = xs[2], w2 = xs[3];
    double s12 = sin(t1 - t2), c12 = cos(t1 - t2);
    double r1 = -m2 * l2 * w2 * w2 * s12 - (m1 + m2) * (g * sin(t1) + a * cos(t1)) + m2 * u * cos(t1);
    double r2 = l * w1 * w1 * s12 - g * sin(t2) - (a - u) * cos(t2);
    double a11 = (m1 + m2) * l, a12 = m2 * l2 * c12, a21 = l * c12, a22 = l2;
    double det = a11 * a22 - a12 * a21;
    *d0 = (a22 * r1 - a12 * r2) / det;
    *d1 = (a11 * r2 - a21 * r1) / det;
}

/* A = d xdot / dx of one plane, dense n x n: PendulumEKF._jacobian_plane */
static void jacobian_plane(const ICfg *c, const DCfg *d, double l, double rr, const double *xs, double a,
                           double A[NX][NX]) {
    int n = c->n, i, j, iu = c->iu;
    double g = d->g, u = c->dist ? xs[iu] : 0.0;
    for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) A[i][j] = 0.0;
    if (!c->dbl) {
        double k = c->adaptive ? xs[3] : 1.0, st = sin(xs[0]), ct = cos(xs[0]), ae = a - u;
        A[0][1] = 1.0;
        A[1][0] = -k * (g * ct - ae * st) / l;
        A[1][1] = -2.0 * rr / l;
        if (c->adaptive) A[1][3] = -(g * st + ae * ct) / l;
        if (c->dist) A[1][iu] = k * ct / l;
        return;
    }
    double m1 = d->m1, m2 = d->m2, l2 = d->l2;
    double s1 = sin(xs[0]), c1 = cos(xs[0]), s2 = sin(xs[1]), c2 = cos(xs[1]);
    double k1 = -(m1 + m2) * (g * c1 - a * s1) - m2 * u * s1;
    double k2 = -(g * c2 - (a - u) * s2);
    double a11 = (m1 + m2) * l, a12 = m2 * l2, a21 = l, a22 = l2;
    double det = a11 * a22 - a12 * a21;
    A[0][2] = A[1][3] = 1.0;
    A[2][0] = a22 * k1 / det; A[2][1] = -a12 * k2 / det;
    A[3][0] = -a21 * k1 / det; A[3][1] = a11 * k2 / det;
    if (c->dist) {
        A[2][iu] = (a22 * m2 * c1 - a12 * c2) / det;
        A[3][iu] = (a11 * c2 - a21 * m2 * c1) / det;
    }
}

/* Heun step of one plane with a held: PendulumEKF._propagate_plane */
static void propagate_plane(const ICfg *c, const DCfg *d, double l, double rr, const double *xs, double a,
                            double dt, double *out) {
    int i = c->irate, k;
    double p0, p1, q0, q1;
    for (k = 0; k < c->n; ++k) out[k] = xs[k];
    accel_plane(c, d, l, rr, xs, a, &p0, &p1);
    out[0] = xs[0] + xs[i] * dt + 0.5 * p0 * dt * dt;
    out[i] = xs[i] + p0 * dt;
    if (c->dbl) { out[1] = xs[1] + xs[3] * dt + 0.5 * p1 * dt * dt; out[3] = xs[3] + p1 * dt; }
    accel_plane(c, d, l, rr, out, a, &q0, &q1);
    out[i] = xs[i] + 0.5 * (p0 + q0) * dt;
    if (c->dbl) out[3] = xs[3] + 0.5 * (p1 + q1) * dt;
}

/* predicted tangential specific force and its Jacobian row: PendulumEKF._tangential (one plane) */
static double tangential(const ICfg *c, const DCfg *d, double l, double rr, const double *xs, double a,
                         double *H) {
    int i = c->irate, k, sa = c->adaptive && !c->dbl;
    double A[NX][NX], d0, d1, h = d->h;
    accel_plane(c, d, l, rr, xs, a, &d0, &d1);
    jacobian_plane(c, d, l, rr, xs, a, A);
    double le = sa ? l / xs[3] : l, st = sin(xs[0]), ct = cos(xs[0]);
    double z = a * ct + (le - h) * d0 + 2.0 * rr * xs[i] + d->g * st;
    for (k = 0; k < c->n; ++k) H[k] = (le - h) * A[i][k];
    H[0] += -a * st + d->g * ct;
    H[i] += 2.0 * rr;
    if (sa) H[3] += -l / (xs[3] * xs[3]) * d0;
    return z;
}

/* scalar update with the gate (PendulumEKF._scalar_update, one plane); returns the NIS taken (0 if not) */
static double scalar_update(const ICfg *c, const DCfg *d, double *x, double P[NX][NX], const double *H,
                            double z, double zhat, double r, int *streak, int *rejected) {
    int n = c->n, i, j, ok;
    double PH[NX], S = 0.0, y, nis, w, gain;
    for (i = 0; i < n; ++i) { double s = 0.0; for (j = 0; j < n; ++j) s += P[i][j] * H[j]; PH[i] = s; }
    for (i = 0; i < n; ++i) S += PH[i] * H[i];
    S += r;
    y = z - zhat;
    ok = isfinite(y);
    nis = ok ? y * y / S : 0.0;
    if (ok && d->gate2 > 0) {
        if (nis > d->gate2) {
            *streak += 1;
            if (*streak < c->gate_rec) { ok = 0; *rejected += 1; }
        } else *streak = 0;
    }
    w = ok ? 1.0 / S : 0.0;
    gain = ok ? y / S : 0.0;
    for (i = 0; i < n; ++i) x[i] = x[i] + PH[i] * gain;
    for (i = 0; i < n; ++i) { double pw = PH[i] * w; for (j = 0; j < n; ++j) P[i][j] = P[i][j] - pw * PH[j]; }
    return ok ? nis : 0.0;
}

/* One IMU sample on both planes. x: 2 x n, P: 2 x n x n (row-major), Q: n x n, streak: [kind][plane]. */
int pendulum_step(const int *icfg, const double *dcfg, double *x, double *P, const double *Q, int *streak,
                  double *io) {
    ICfg c = {icfg[0], icfg[1], icfg[2], icfg[3], icfg[4], icfg[5], icfg[6], icfg[7]};
    DCfg d = {dcfg[0], dcfg[1], dcfg[2], dcfg[3], dcfg[4], dcfg[5]};
    int n = c.n, p, i, j, k, rejected = 0;
    double dt = io[0], l = io[11], rr = io[12], ahead = io[10];
    if (n > NX) return 1;
    for (p = 0; p < 2; ++p) {
        double *xs = x + p * n, a = io[1 + p], Pp[NX][NX], H[NX], nis;
        for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) Pp[i][j] = P[(p * n + i) * n + j];
        if (dt > 0.0) {
            double A[NX][NX], A2[NX][NX], F[NX][NX], FP[NX][NX], FPF[NX][NX], xn[NX], hh = 0.5 * dt * dt;
            jacobian_plane(&c, &d, l, rr, xs, a, A);
            for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) {
                double s = 0.0; for (k = 0; k < n; ++k) s += A[i][k] * A[k][j]; A2[i][j] = s;
            }
            for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) F[i][j] = ((i == j ? 1.0 : 0.0) + A[i][j] * dt) + A2[i][j] * hh;
            propagate_plane(&c, &d, l, rr, xs, a, dt, xn);
            for (i = 0; i < n; ++i) xs[i] = xn[i];
            for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) {
                double s = 0.0; for (k = 0; k < n; ++k) s += F[i][k] * Pp[k][j]; FP[i][j] = s;
            }
            for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) {
                double s = 0.0; for (k = 0; k < n; ++k) s += FP[i][k] * F[j][k]; FPF[i][j] = s;
            }
            for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) Pp[i][j] = 0.5 * (FPF[i][j] + FPF[j][i]) + Q[i * n + j];
        }
        double sgn = p == 0 ? -1.0 : 1.0;
        for (i = 0; i < n; ++i) H[i] = 0.0;
        H[c.irate] = sgn; H[c.ib] = 1.0;
        nis = scalar_update(&c, &d, xs, Pp, H, io[3 + p], sgn * xs[c.irate] + xs[c.ib], io[8], &streak[p],
                            &rejected);
        if (io[7] != 0.0) {
            double zhat = tangential(&c, &d, l, rr, xs, a, H);
            nis = nis + scalar_update(&c, &d, xs, Pp, H, io[5 + p], zhat, io[9], &streak[2 + p], &rejected);
        }
        io[13 + p] = nis;
        for (i = 0; i < n; ++i) for (j = 0; j < n; ++j) P[(p * n + i) * n + j] = Pp[i][j];
        if (ahead > 0.0) {
            double xo[NX];
            propagate_plane(&c, &d, l, rr, xs, a, ahead, xo);
            io[16 + p] = xo[0]; io[18 + p] = xo[c.irate];
        } else { io[16 + p] = xs[0]; io[18 + p] = xs[c.irate]; }
    }
    io[15] = rejected;
    return 0;
}

/* True when a sample's output fails Estimator._diverged: a non-finite hook angle/rate (io outputs) or hook
   covariance entry (P[0][0], P[j][j], P[0][j] of each plane), or |angle| beyond max_angle. */
static int diverged(const ICfg *c, const double *P, const double *io, double max_angle) {
    int n = c->n, j = c->irate, p, k;
    for (k = 16; k < 20; ++k) if (!isfinite(io[k])) return 1;
    for (p = 0; p < 2; ++p) {
        const double *Pp = P + p * n * n;
        if (!isfinite(Pp[0]) || !isfinite(Pp[j * n + j]) || !isfinite(Pp[j]) || !isfinite(Pp[j * n])) return 1;
    }
    return fabs(io[16]) > max_angle || fabs(io[17]) > max_angle;
}

/* m IMU samples in turn (pendulum_step each): rows of BATCH_ROW doubles (dt, a_x, a_y, gyro per plane (2),
   tangential specific force per plane (2), gyro var, accel var, ahead, l, l'), Q: one pointer per sample (NULL
   when dt <= 0). Stops after the first sample whose output diverged. out: [0] NIS sum in/out (+= nis_x + nis_y
   per sample, in order), [1] outliers rejected, [2..3] last NIS per plane, [4..7] last angle (2), rate (2),
   [8] 1 when the last sample processed diverged, [9..14] per plane the hook angle variance, rate variance and
   their covariance after it. Returns the number of samples processed (-1: bad config). */
int pendulum_steps(const int *icfg, const double *dcfg, double *x, double *P, int *streak, int m,
                   const double *rows, const double *const *Q, double max_angle, double *out) {
    ICfg c = {icfg[0], icfg[1], icfg[2], icfg[3], icfg[4], icfg[5], icfg[6], icfg[7]};
    double io[20], nis_sum = out[0];
    int k, i, rejected = 0, bad = 0;
    for (k = 0; k < m && !bad; ++k) {
        const double *r = rows + BATCH_ROW * k;
        for (i = 0; i < 7; ++i) io[i] = r[i];
        io[7] = 1.0;
        for (i = 7; i < BATCH_ROW; ++i) io[i + 1] = r[i];
        if (pendulum_step(icfg, dcfg, x, P, r[0] > 0.0 ? Q[k] : 0, streak, io)) return -1;
        rejected += (int)io[15];
        nis_sum = nis_sum + (io[13] + io[14]);
        bad = diverged(&c, P, io, max_angle);
    }
    out[0] = nis_sum; out[1] = rejected; out[2] = io[13]; out[3] = io[14];
    for (i = 0; i < 4; ++i) out[4 + i] = io[16 + i];
    out[8] = bad;
    for (i = 0; i < 2; ++i) {  /* the hook covariance entries: P[0][0], P[j][j], P[0][j] per plane */
        const double *Pp = P + i * c.n * c.n;
        int j = c.irate;
        out[9 + 3 * i] = Pp[0]; out[10 + 3 * i] = Pp[j * c.n + j]; out[11 + 3 * i] = Pp[j];
    }
    return k;
}
"""


@functools.lru_cache(maxsize=None)
def library() -> ctypes.CDLL | None:
    """The compiled kernel, or None (no compiler, or ``CRANE_ESTIMATOR_BACKEND=numpy``)."""
    if backend_disabled("CRANE_ESTIMATOR_BACKEND"):
        return None
    lib = compiled_library("pendulum", SOURCE, _FLAGS, cache_dir("CRANE_ESTIMATOR_CACHE", "crane_estimator"))
    if lib is None:
        return None
    lib.pendulum_step.restype = ctypes.c_int
    lib.pendulum_step.argtypes = [ctypes.c_void_p] * 7
    lib.pendulum_steps.restype = ctypes.c_int
    lib.pendulum_steps.argtypes = [ctypes.c_void_p] * 5 + [ctypes.c_int] + [ctypes.c_void_p] * 2 \
        + [ctypes.c_double, ctypes.c_void_p]
    return lib



def steps(ekf, rows: list, qptrs: list, max_angle: float, nis_sum: float) -> tuple:
    """Run the samples ``rows`` (a flat list, BATCH_ROW floats per sample, see ``pendulum_steps``) through the
    compiled :class:`PendulumEKF` ``ekf`` in one call, with one process-noise pointer per sample in ``qptrs``
    (0 when dt <= 0; the Q arrays must stay alive). Returns (samples processed, the last one diverged, NIS sum
    after them (from ``nis_sum``), outliers rejected, last NIS per plane, last angle (2), last rate (2), the
    hook covariance entries (angle variance, rate variance, covariance) of plane x then y);
    ``ekf.rejected`` is not touched."""
    out = ekf.__dict__.get("_batch_out")
    if out is None:
        out = ekf._batch_out = (ctypes.c_double * BATCH_OUT)()
        ekf._batch_out_ptr = ctypes.addressof(out)
    r, q = array.array("d", rows), array.array(_PTR, qptrs)
    out[0] = nis_sum
    m = ekf._lib.pendulum_steps(*ekf._ptrs, ekf._streak_ptr, len(r) // BATCH_ROW, r.buffer_info()[0],
                                q.buffer_info()[0], max_angle, ekf._batch_out_ptr)
    if m < 0:
        raise ValueError(f"the compiled pendulum step takes at most {NX} states per plane")
    o = out[:]
    return m, bool(o[8]), o[0], int(o[1]), (o[2], o[3]), o[4:6], o[6:8], o[9:15]


if __name__ == "__main__":
    import sys

    if sys.argv[1:] != ["--warm"]:
        print("usage: python -m crane_estimator.pendulum_c --warm", file=sys.stderr)
        sys.exit(2)
    print(f"crane_estimator: compiled EKF kernel {'ready' if library() is not None else 'not available'}")

