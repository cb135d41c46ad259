"""Sway identification from the hook IMU (beyond [imu2020]): natural frequencies, damping, effective rope length
and a planner recommendation. ROS-free (numpy/scipy); :mod:`crane_estimator.identify_cli` reads the bag.

1. Signal: the hook sway rates from the gyro, x–z: −ω_y, y–z: ω_x (crane_sim's hook frame), on the IMU stamps.
2. Segment: the free swing after the last travel-axis motion in joint_states (the whole record without one).
3. Welch's PSD (two Hann windows, 50 % overlap, zero-padded) of each plane's rate; peaks by prominence in
   log-PSD (at most ``max_modes``), refined by parabolic interpolation.
4. Parametric fit of [imu2020] eq. 20's structure: the free response of Π (s² + 2ζ_i ω_i s + ω_i²) is a sum of
   damped cosines  y(t) = c + Σ A_i e^{−ζ_i ω_i t} cos(ω_i sqrt(1−ζ_i²) t + φ_i)  (c: gyro bias); nonlinear least
   squares (scipy) from the Welch peaks gives ω_i, ζ_i.
5. Effective rope length l_eff = g / ω_1² (single pendulum); recommendation: the shortest input shaper of
   crane_planner whose worst residual over the identified band (ω_1 × (1 ± band)) and at the other modes stays
   within the residual tolerance.

:func:`factor_model` factors an identified transfer function such as [imu2020] eq. 21 into modes and zeros.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, signal


@dataclass(frozen=True)
class Mode:
    frequency: float  #: rad/s, undamped natural frequency ω_i
    damping: float  #: ζ_i
    amplitude: float  #: rad/s, initial amplitude of the fitted rate response
    welch_frequency: float  #: rad/s, the PSD peak it started from

    @property
    def frequency_hz(self) -> float:
        return self.frequency / (2 * math.pi)


@dataclass
class Identification:
    plane: str  #: "x" or "y": the plane with the larger swing
    modes: list[Mode]
    effective_rope_length: float  #: m, g / ω_1²
    freqs_hz: np.ndarray  #: Welch grid
    psd: dict[str, np.ndarray]  #: plane -> PSD of the sway rate ((rad/s)²/Hz)
    segment: tuple[float, float]  #: s, the analysed window
    sample_rate: float  #: Hz
    fit_rms: float  #: rad/s, residual of the parametric fit
    recommendation: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"plane": self.plane, "modes": [{"frequency": m.frequency, "frequency_hz": m.frequency_hz,
                                                  "damping": m.damping, "amplitude": m.amplitude,
                                                  "welch_frequency": m.welch_frequency} for m in self.modes],
                "natural_frequency": self.modes[0].frequency if self.modes else None,
                "effective_rope_length": self.effective_rope_length, "segment": list(self.segment),
                "sample_rate": self.sample_rate, "fit_rms": self.fit_rms, "recommendation": self.recommendation}


class IdentificationError(ValueError):
    pass


def sway_rates(gyro: np.ndarray) -> dict[str, np.ndarray]:
    """Hook-frame gyro (N, 3) -> sway rates per plane."""
    return {"x": -gyro[:, 1], "y": gyro[:, 0]}


def free_segment(joint_t: np.ndarray, joint_pos: np.ndarray, t_end: float, settle_s: float = 0.5,
                 tolerance_m: float = 2e-4) -> float:
    """Start (s) of the free swing: after the last travel-axis position change (beyond ``tolerance_m``)."""
    if joint_t.size < 2:
        return -math.inf
    moved = np.any(np.abs(joint_pos - joint_pos[-1]) > tolerance_m, axis=1)
    if not moved.any():
        return -math.inf
    last = joint_t[np.nonzero(moved)[0][-1]]
    return min(last + settle_s, t_end)


def welch_peaks(x: np.ndarray, fs: float, max_modes: int = 2, min_rel: float = 1e-4,
                min_prominence: float = 2.0) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """(f Hz, PSD, peak frequencies rad/s ascending). Welch with two Hann segments (50 % overlap) zero-padded
    8x; peaks: local maxima of ln PSD with a prominence of at least ``min_prominence`` (a factor e² ≈ 7) and
    above ``min_rel`` of the largest, the ``max_modes`` highest kept, refined by a parabola through ln PSD."""
    n = x.size
    nper = max(16, n // 2 if n >= 64 else n)
    f, p = signal.welch(x - x.mean(), fs=fs, window="hann", nperseg=nper, noverlap=nper // 2, nfft=8 * nper,
                        detrend="linear")
    lp = np.log(np.maximum(p, 1e-300))
    idx, _ = signal.find_peaks(lp, prominence=min_prominence)
    idx = [i for i in idx if p[i] >= min_rel * p.max() and f[i] > 0]
    keep: list[int] = []
    for i in sorted(idx, key=lambda i: -p[i]):  # a window sidelobe sits within a few bins of its main lobe
        if all(abs(f[i] - f[j]) > 4.0 * fs / nper for j in keep):
            keep.append(i)
    idx = keep[:max_modes]
    peaks = []
    for i in idx:
        if 0 < i < len(f) - 1:
            d = lp[i - 1] - 2 * lp[i] + lp[i + 1]
            off = 0.5 * (lp[i - 1] - lp[i + 1]) / d if d != 0 else 0.0
            peaks.append(2 * math.pi * (f[i] + off * (f[1] - f[0])))
        else:
            peaks.append(2 * math.pi * f[i])
    return f, p, sorted(peaks)


def fit_modes(t: np.ndarray, y: np.ndarray, guesses: list[float]) -> tuple[list[Mode], float]:
    """Least-squares damped-cosine fit (eq. 20 structure) from the frequency guesses (rad/s)."""
    t = t - t[0]
    k = len(guesses)
    if k == 0:
        raise IdentificationError("no sway peak in the PSD (no swing in the record?)")
    x0, lo, hi = [float(np.median(y))], [-np.inf], [np.inf]
    amp = float(np.std(y)) * math.sqrt(2)
    for w in guesses:
        x0 += [w, 0.01, amp, 0.0]  # ω, ζ, a (cos), b (sin)
        lo += [0.5 * w, 0.0, -np.inf, -np.inf]
        hi += [1.5 * w, 0.5, np.inf, np.inf]

    def model(p):
        out = np.full_like(t, p[0])
        for i in range(k):
            w, z, a, b = p[1 + 4 * i: 5 + 4 * i]
            wd = w * math.sqrt(max(1 - z * z, 1e-9))
            env = np.exp(-z * w * t)
            out += env * (a * np.cos(wd * t) + b * np.sin(wd * t))
        return out

    # linear amplitudes first (frequencies fixed) so the nonlinear fit starts close
    cols = [np.ones_like(t)] + [f(w * t) for w in guesses for f in (np.cos, np.sin)]
    coef, *_ = np.linalg.lstsq(np.stack(cols, axis=1), y, rcond=None)
    x0[0] = coef[0]
    for i in range(k):
        x0[3 + 4 * i], x0[4 + 4 * i] = coef[1 + 2 * i], coef[2 + 2 * i]
    res = optimize.least_squares(lambda p: model(p) - y, x0, bounds=(lo, hi), x_scale="jac", max_nfev=2000)
    p = res.x
    modes = [Mode(float(p[1 + 4 * i]), float(p[2 + 4 * i]), float(math.hypot(p[3 + 4 * i], p[4 + 4 * i])),
                  float(guesses[i])) for i in range(k)]
    modes.sort(key=lambda m: m.frequency)
    return modes, float(np.sqrt(np.mean(res.fun**2)))


def identify(imu_t: np.ndarray, gyro: np.ndarray, joint_t: np.ndarray | None = None,
             joint_pos: np.ndarray | None = None, gravity: float = 9.81, max_modes: int = 2,
             min_duration_s: float = 5.0) -> Identification:
    """Identify the sway modes from IMU stamps (N,) s and gyro (N, 3) rad/s (hook frame)."""
    imu_t, gyro = np.asarray(imu_t, float), np.asarray(gyro, float)
    ok = np.all(np.isfinite(gyro), axis=1) & np.isfinite(imu_t)
    imu_t, gyro = imu_t[ok], gyro[ok]
    if imu_t.size < 64:
        raise IdentificationError(f"too few IMU samples ({imu_t.size}); need at least 64")
    order = np.argsort(imu_t)
    imu_t, gyro = imu_t[order], gyro[order]
    fs = 1.0 / float(np.median(np.diff(imu_t)))
    t0 = float(imu_t[0])
    if joint_t is not None and joint_pos is not None and len(joint_t):
        start = free_segment(np.asarray(joint_t, float), np.asarray(joint_pos, float), float(imu_t[-1]))
        if imu_t[-1] - start >= min_duration_s:
            t0 = max(t0, start)
    if imu_t[-1] - t0 < min_duration_s:
        raise IdentificationError(f"free swing of {imu_t[-1] - t0:.1f} s; need at least {min_duration_s} s")
    sel = imu_t >= t0
    t = imu_t[sel]
    # uniform grid (dropouts are bridged by interpolation)
    grid = np.arange(t[0], t[-1], 1.0 / fs)
    rates = {k: np.interp(grid, t, v[sel]) for k, v in sway_rates(gyro).items()}
    plane = max(rates, key=lambda k: float(np.var(rates[k])))
    f, _, peaks = welch_peaks(rates[plane], fs, max_modes)
    psd = {k: welch_peaks(v, fs, max_modes)[1] for k, v in rates.items()}
    modes, rms = fit_modes(grid, rates[plane], peaks)
    modes = [m for m in modes if m.amplitude > 0.02 * max(mm.amplitude for mm in modes)]
    l_eff = gravity / modes[0].frequency**2
    return Identification(plane, modes, l_eff, f, psd, (float(grid[0]), float(grid[-1])), fs, rms)


def recommend(modes: list[Mode], residual_tolerance: float = 0.05, band: float = 0.1) -> dict:
    """Shortest crane_planner input shaper whose residual stays within ``residual_tolerance`` (fraction of the
    unshaped) over ω_1 × [1 − band, 1 + band] and at every further mode."""
    from crane_planner.shapers import build_shaper, residual_vibration

    if not modes:
        raise IdentificationError("no modes to design for")
    w1, z1 = modes[0].frequency, min(modes[0].damping, 0.3)
    grid = np.linspace(w1 * (1 - band), w1 * (1 + band), 41)
    others = np.array([m.frequency for m in modes[1:]])
    tried = []
    for name in ("zv", "mzv", "zvd", "ei", "zvdd", "ei2", "ei3"):
        seq = build_shaper(name, w1, z1, residual_tolerance)
        worst = float(np.max(residual_vibration(seq, grid, z1)))
        worst_other = float(np.max(residual_vibration(seq, others, z1))) if others.size else 0.0
        duration = float(seq.times[-1])
        tried.append({"method": name, "worst_residual": worst, "residual_other_modes": worst_other,
                      "duration_s": duration})
        if worst <= residual_tolerance and worst_other <= residual_tolerance:
            return {"method": name, "design_frequency": w1, "damping": z1, "band": band,
                    "residual_tolerance": residual_tolerance, "worst_residual": worst,
                    "residual_other_modes": worst_other, "shaper_duration_s": duration,
                    "design_modes": [m.frequency for m in modes], "tried": tried}
    return {"method": "auto", "design_frequency": w1, "damping": z1, "band": band,
            "residual_tolerance": residual_tolerance, "design_modes": [m.frequency for m in modes],
            "note": "no single-mode shaper meets the tolerance; let crane_planner's auto search with design_modes",
            "tried": tried}


def factor_model(num: list[float], den: list[float]) -> dict:
    """Modes (ω, ζ) of the denominator and zeros of the numerator of an identified s-domain model
    (coefficients highest power first; den monic or not)."""
    def pairs(roots):
        out = []
        for r in roots:
            if r.imag > 1e-12:
                w = abs(r)
                out.append((float(w), float(-r.real / w)))
        return sorted(out)

    return {"modes": pairs(np.roots(den)), "zeros": pairs(np.roots(num))}


#: [imu2020] eq. 21: sΘ1/V = (b4 s⁴ + … + b0)/(s⁴ + a3 s³ + … + a0), θ = [b4..b0, a3..a0]
IMU2020_EQ21 = (-5.88e-5, 1.08e-4, -4.12e-3, -1.75e-4, -3.46e-4, 0.0921, 45.1, 0.51, 127.0)


def imu2020_eq21() -> dict:
    th = IMU2020_EQ21
    return factor_model(list(th[:5]), [1.0, *th[5:]])
