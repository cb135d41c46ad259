"""Sway identification from the hook IMU (beyond [imu2020]): natural frequencies, damping, effective rope length
and a planner recommendation. ROS-free (numpy/scipy); :mod:`crane_estimator.identify_cli` reads the bag.

1. Signal: the hook sway rates from the gyro, x–z: −ω_y, y–z: ω_x (crane_sim's hook frame), on the IMU stamps.
2. Segment: the free swing after the last change of the drive command (cmd), else after the last travel-axis
   motion in joint_states (the whole record without either).
3. Welch's PSD (two Hann windows, 50 % overlap, zero-padded) of each plane's rate; peaks by prominence in
   log-PSD (at most ``max_modes``), refined by parabolic interpolation.
4. Parametric fit of [imu2020] eq. 20's structure: the free response of Π (s² + 2ζ_i ω_i s + ω_i²) is a sum of
   damped cosines  y(t) = c + Σ A_i e^{−ζ_i ω_i t} cos(ω_i sqrt(1−ζ_i²) t + φ_i)  (c: gyro bias); nonlinear least
   squares (scipy) from the Welch peaks gives ω_i, ζ_i.
5. Quality (:class:`Quality`): free-swing length in periods, angle amplitude, fit residual, PSD/fit agreement;
   the identification is refused (:class:`IdentificationRefused`, or ``quality.problems``) when a limit of
   :class:`QualityLimits` is missed — a shaped move (no swing left), a closed loop (no free swing), noise only.
6. Effective rope length l_eff = g / ω_1² (single pendulum); recommendation: the shortest input shaper of
   crane_planner whose worst residual over the identified band (ω_1 × (1 ± band)) and at the other modes stays
   within the residual tolerance.

:func:`factor_model` factors an identified transfer function such as [imu2020] eq. 21 into modes and zeros.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from crane_description.physics import pendulum_period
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


@dataclass(frozen=True)
class QualityLimits:
    """When a record can identify the sway mode. The free swing must be long (periods), large (amplitude) and
    coherent (the damped-cosine fit explains it, and its frequency agrees with the PSD peak); ω_1 must be a
    pendulum's (rope g/ω² within [0.04, 110] m)."""

    min_periods: float = 3.0
    min_amplitude: float = math.radians(0.1)  #: rad, free-swing angle amplitude (rate amplitude / ω_1)
    max_fit_residual: float = 0.5  #: fraction of the signal RMS the fit leaves
    max_disagreement: float = 0.15  #: |ω_fit − ω_Welch| / ω_fit of mode 1
    frequency_range: tuple[float, float] = (0.3, 15.0)  #: rad/s
    max_trolley_motion: float = 0.05  #: travel-axis amplitude / load amplitude above which a warning is given


#: What to record instead when identification is refused (printed with the reasons).
ADVICE = ("record a free swing: an unshaped move (--method trapezoid, controller feedforward) or a push on the "
          "load, then the trolley standing still for at least {periods:.0f} pendulum periods "
          "(≈ {seconds:.0f} s for a {rope:.1f} m rope) with hook/imu and joint_states (and cmd) recorded")


@dataclass
class Quality:
    """How far the identification can be trusted ([imu2020]-style free-response fit)."""

    free_swing_s: float  #: s, length of the analysed free swing
    periods: float  #: free swing / the identified period 2π/ω_1
    amplitude: float  #: rad, angle amplitude of mode 1 at the start of the free swing
    fit_residual: float  #: RMS of the fit's residual / RMS of the sway rate (0 perfect, 1 nothing explained)
    psd_fit_agreement: float  #: |ω_fit − ω_Welch| / ω_fit of mode 1
    segment_source: str  #: what ended the driven motion: "command", "joint_states" or "whole record"
    problems: list[str] = field(default_factory=list)  #: why the mode cannot be trusted (empty: identified)
    dropped_modes: list[str] = field(default_factory=list)  #: PSD peaks the fit did not confirm
    trolley_motion: float = 0.0  #: travel-axis amplitude during the free swing / the load's swing amplitude
    warnings: list[str] = field(default_factory=list)  #: identified, but read this

    def as_dict(self) -> dict:
        return {"free_swing_s": self.free_swing_s, "periods": self.periods, "amplitude": self.amplitude,
                "amplitude_deg": math.degrees(self.amplitude), "fit_residual": self.fit_residual,
                "psd_fit_agreement": self.psd_fit_agreement, "segment_source": self.segment_source,
                "problems": list(self.problems), "dropped_modes": list(self.dropped_modes),
                "trolley_motion": self.trolley_motion, "warnings": list(self.warnings)}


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
    quality: Quality | None = None
    recommendation: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.quality is None or not self.quality.problems

    def as_dict(self) -> dict:
        return {"identified": self.ok, "plane": self.plane,
                "modes": [{"frequency": m.frequency, "frequency_hz": m.frequency_hz, "damping": m.damping,
                           "amplitude": m.amplitude, "welch_frequency": m.welch_frequency} for m in self.modes],
                "natural_frequency": self.modes[0].frequency if self.modes else None,
                "effective_rope_length": self.effective_rope_length, "segment": list(self.segment),
                "sample_rate": self.sample_rate, "fit_rms": self.fit_rms,
                "quality": self.quality.as_dict() if self.quality else None, "recommendation": self.recommendation}


class IdentificationError(ValueError):
    pass


class IdentificationRefused(IdentificationError):
    """The record cannot identify the mode: ``problems`` says why, ``advice`` what to record instead."""

    def __init__(self, problems: list[str], advice: str, quality: Quality | None = None):
        super().__init__("; ".join(problems))
        self.problems, self.advice, self.quality = problems, advice, quality


def advice(rope_length: float = 1.2, limits: QualityLimits = QualityLimits(), gravity: float = 9.81) -> str:
    period = pendulum_period(rope_length, gravity)
    return ADVICE.format(periods=limits.min_periods + 1, seconds=(limits.min_periods + 1) * period + 1,
                         rope=rope_length)


def sway_rates(gyro: np.ndarray) -> dict[str, np.ndarray]:
    """Hook-frame gyro (N, 3) -> sway rates per plane."""
    return {"x": -gyro[:, 1], "y": gyro[:, 0]}


def free_segment(joint_t: np.ndarray, joint_pos: np.ndarray, t_end: float, settle_s: float = 0.5,
                 moving_fraction: float = 0.1) -> float:
    """Start (s) of the free swing: ``settle_s`` after the last sample where a travel axis moves faster than
    ``moving_fraction`` of its peak speed (speeds from the positions; a force-driven trolley that the swing
    rocks at a few % of the move's speed is free). −inf when nothing moves."""
    if joint_t.size < 3:
        return -math.inf
    pos = joint_pos.reshape(joint_t.size, -1)
    speed = np.abs(np.gradient(pos, joint_t, axis=0))
    peak = speed.max(axis=0)
    moving = np.any((speed > moving_fraction * peak) & (peak > 1e-4), axis=1)
    if not moving.any():
        return -math.inf
    return min(float(joint_t[np.nonzero(moving)[0][-1]]) + settle_s, t_end)


def command_end(cmd_t: np.ndarray, cmd_u: np.ndarray, t_end: float, settle_s: float = 0.5,
                fraction: float = 0.02) -> float:
    """Start (s) of the free swing from the drive commands (N, axes): ``settle_s`` after the last sample whose
    command differs from the final one by more than ``fraction`` of the peak |command| (a closed loop keeps
    commanding: its free swing never starts). −inf when the command never changes."""
    if cmd_t.size < 2:
        return -math.inf
    u = cmd_u.reshape(cmd_t.size, -1)
    peak = np.abs(u).max(axis=0)
    active = np.any((np.abs(u - u[-1]) > fraction * peak) & (peak > 0), axis=1)
    if not active.any():
        return -math.inf
    return min(float(cmd_t[np.nonzero(active)[0][-1]]) + settle_s, t_end)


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


def _segment_start(imu_t, joint_t, joint_pos, cmd_t, cmd_u) -> tuple[float, str]:
    t_end = float(imu_t[-1])
    if cmd_t is not None and cmd_u is not None and len(cmd_t) > 1:
        return command_end(np.asarray(cmd_t, float), np.asarray(cmd_u, float), t_end), "command"
    if joint_t is not None and joint_pos is not None and len(joint_t):
        return free_segment(np.asarray(joint_t, float), np.asarray(joint_pos, float), t_end), "joint_states"
    return -math.inf, "whole record"


def identify(imu_t: np.ndarray, gyro: np.ndarray, joint_t: np.ndarray | None = None,
             joint_pos: np.ndarray | None = None, gravity: float = 9.81, max_modes: int = 2,
             min_duration_s: float = 5.0, *, cmd_t: np.ndarray | None = None, cmd_u: np.ndarray | None = None,
             limits: QualityLimits = QualityLimits()) -> Identification:
    """Identify the sway modes from IMU stamps (N,) s and gyro (N, 3) rad/s (hook frame), on the free swing
    after the last commanded change (``cmd_t``/``cmd_u``, the drive commands) or else the last travel-axis
    motion (``joint_t``/``joint_pos``). Raises :class:`IdentificationRefused` when the record has no free swing to
    fit; otherwise the result's ``quality.problems`` lists what makes the mode untrustworthy (empty: identified)."""
    imu_t, gyro = np.asarray(imu_t, float), np.asarray(gyro, float).reshape(-1, 3)
    ok = np.all(np.isfinite(gyro), axis=1) & np.isfinite(imu_t)
    imu_t, gyro = imu_t[ok], gyro[ok]
    if imu_t.size < 64:
        raise IdentificationRefused([f"too few IMU samples ({imu_t.size}); need at least 64"], advice(limits=limits))
    order = np.argsort(imu_t)
    imu_t, gyro = imu_t[order], gyro[order]
    fs = 1.0 / float(np.median(np.diff(imu_t)))
    start, source = _segment_start(imu_t, joint_t, joint_pos, cmd_t, cmd_u)
    t0 = max(float(imu_t[0]), start)
    if imu_t[-1] - t0 < min_duration_s:
        what = {"command": "the drive command changes", "joint_states": "the trolley moves"}.get(source, "")
        raise IdentificationRefused(
            [f"only {imu_t[-1] - t0:.1f} s of free swing: {what} until {t0 - imu_t[0]:.1f} s of the "
             f"{imu_t[-1] - imu_t[0]:.1f} s record (closed-loop control, or the record ends with the move); "
             f"need at least {min_duration_s:.0f} s"], advice(limits=limits))
    sel = imu_t >= t0
    t = imu_t[sel]
    # uniform grid (dropouts are bridged by interpolation)
    grid = np.arange(t[0], t[-1], 1.0 / fs)
    rates = {k: np.interp(grid, t, v[sel]) for k, v in sway_rates(gyro).items()}
    plane = max(rates, key=lambda k: float(np.var(rates[k])))
    f, _, peaks = welch_peaks(rates[plane], fs, max_modes)
    psd = {k: welch_peaks(v, fs, max_modes)[1] for k, v in rates.items()}
    if not peaks:
        raise IdentificationRefused(["no sway peak in the PSD of the free swing (no swing, or noise only)"],
                                    advice(limits=limits))
    modes, rms = fit_modes(grid, rates[plane], peaks)
    kept, dropped = [], []
    biggest = max(m.amplitude for m in modes)
    for m in modes:
        at_bound = m.damping >= 0.499 or not 0.501 * m.welch_frequency < m.frequency < 1.499 * m.welch_frequency
        if at_bound or m.amplitude <= 0.02 * biggest:
            dropped.append(f"PSD peak at {m.welch_frequency:.3f} rad/s not confirmed by the fit "
                           f"({'fit at its bound' if at_bound else 'amplitude < 2 % of the largest'})")
        else:
            kept.append(m)
    modes = kept or modes[:1]
    m1 = modes[0]
    l_eff = gravity / m1.frequency**2
    duration = float(grid[-1] - grid[0])
    signal_rms = float(np.std(rates[plane]))
    q = Quality(free_swing_s=duration, periods=duration * m1.frequency / (2 * math.pi),
                amplitude=m1.amplitude / m1.frequency, fit_residual=rms / signal_rms if signal_rms > 0 else 1.0,
                psd_fit_agreement=abs(m1.frequency - m1.welch_frequency) / m1.frequency, segment_source=source,
                dropped_modes=dropped)
    if joint_t is not None and joint_pos is not None and len(joint_t) > 2:
        jt = np.asarray(joint_t, float)
        inside = jt >= grid[0]
        if inside.sum() > 2:
            jp = np.asarray(joint_pos, float).reshape(jt.size, -1)[inside]
            travel = float(np.max(np.ptp(jp, axis=0))) / 2
            load_amp = l_eff * q.amplitude
            q.trolley_motion = travel / load_amp if load_amp > 0 else 0.0
            if q.trolley_motion > limits.max_trolley_motion:
                q.warnings.append(
                    f"the trolley is not held during the free swing: it rocks ±{travel * 100:.1f} cm with the load "
                    f"(±{load_amp * 100:.1f} cm), so ω1 is the trolley–load mode, above the held-trolley "
                    f"pendulum's √(g/l) (free trolley: ×√(1 + m_load/m_trolley)); for planning, record with the "
                    f"trolley held (brake or position control)")
    lo, hi = limits.frequency_range
    if not lo <= m1.frequency <= hi:
        q.problems.append(f"ω1 = {m1.frequency:.3g} rad/s is no pendulum's (rope g/ω² = {l_eff:.3g} m; expected "
                          f"{lo}-{hi} rad/s): the fit found noise or a structural vibration")
    if q.amplitude < limits.min_amplitude:
        q.problems.append(f"free-swing amplitude {math.degrees(q.amplitude):.3g}° is below "
                          f"{math.degrees(limits.min_amplitude):.2g}° (a shaped or damped move leaves too little swing)")
    if q.periods < limits.min_periods:
        q.problems.append(f"{q.periods:.1f} periods of free swing; need at least {limits.min_periods:.0f}")
    if q.fit_residual > limits.max_fit_residual:
        q.problems.append(f"the damped-cosine fit leaves {q.fit_residual:.0%} of the signal (more than "
                          f"{limits.max_fit_residual:.0%}): no coherent swing, mostly noise")
    if q.psd_fit_agreement > limits.max_disagreement:
        q.problems.append(f"PSD peak {m1.welch_frequency:.3f} and time fit {m1.frequency:.3f} rad/s disagree by "
                          f"{q.psd_fit_agreement:.0%} (more than {limits.max_disagreement:.0%})")
    return Identification(plane, modes, l_eff, f, psd, (float(grid[0]), float(grid[-1])), fs, rms, q)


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
