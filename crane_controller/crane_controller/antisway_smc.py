"""Anti-sway sliding-mode control in discrete time (ROS-free).

The sliding surface couples the sway with the trolley motion, as in Ngo & Hong, "Sliding-mode antisway control of
an offshore container crane", IEEE/ASME Trans. Mechatronics 17(2), 2012 ("a sliding surface designed in such a
way that the longitudinal sway of the load is incorporated with the trolley dynamics"); here in deviation from
the plan's nominal (:mod:`crane_controller.lqg`) and on the discretised, delay-augmented model, so it is designed
for the control period and the drive's latency and lag it runs at.

Surface by the optimal-surface construction (Utkin & Young, "Methods for constructing discontinuity planes in
multidimensional variable structure systems", Autom. Remote Control 39, 1978, here in discrete time): with the
discrete LQR gain K and its closed loop Φ_cl = Φ − Γ K, take a real closed-loop pole λ_r and its left eigenvector
c (c Φ_cl = λ_r c, scaled so c Γ = 1). Then σ = c z weighs position, speed, sway, sway rate and the commands in
flight, and

    σ_{k+1} = λ_r σ_k − ε h sat(σ_k / φ)        (the discrete reaching law of Gao, Wang & Homaifa, IEEE Trans.
                                                   Ind. Electron. 42(2), 1995, with a boundary layer φ)
    ⇒ δu_k = (λ_r c − c Φ) z_k − ε h sat(σ_k / φ)

On the surface the motion follows the other LQR closed-loop poles (well damped by construction), the reaching
pole is λ_r; the switching term ε adds the robustness to a bounded matched disturbance (a drive error, a friction
step) that the linear law lacks. :func:`sliding_poles` returns the linear part's poles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lqg import LqgDesign


@dataclass(frozen=True)
class AntiswaySmcGains:
    switching: float = 0.1  #: ε as a fraction of the input scale per second
    boundary: float = 0.02  #: φ as a fraction of the input scale

    def __post_init__(self) -> None:
        for name in ("switching", "boundary"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"antisway_smc {name}: must be a finite number >= 0, got {v!r}")


def _linear_gain(d: LqgDesign) -> np.ndarray:
    """K, or — when every LQR closed-loop pole is complex — the gain placing the same poles with the fastest
    complex pair split into two real poles of the same magnitude ×(0.9, 1.1) (scipy.signal.place_poles)."""
    from scipy import signal  # lazy: importing scipy.signal costs a node ~1 s of start-up CPU
    p = np.linalg.eigvals(d.Phi - d.Gamma @ d.K)
    if np.any((np.abs(p.imag) < 1e-9) & (np.abs(p) > 1e-6)):
        return d.K
    cpx = p[p.imag > 1e-9]
    fast = cpx[np.argmin(np.abs(cpx))]
    rest = [x for x in p if abs(x - fast) > 1e-9 and abs(x - np.conj(fast)) > 1e-9]
    new = np.array(rest + [abs(fast) ** 0.9, abs(fast) ** 1.1])
    new = np.where(np.abs(new) < 1e-6, 1e-3 * (1 + np.arange(len(new))), new)  # distinct poles for place_poles
    return np.atleast_2d(signal.place_poles(d.Phi, d.Gamma, new).gain_matrix)


def surface(d: LqgDesign) -> tuple[np.ndarray, float]:
    """(c, λ_r): the left eigenvector of Φ − Γ K for its slowest real pole that is not a pure delay (|λ| > 1e-6),
    scaled so c Γ = 1."""
    Acl = d.Phi - d.Gamma @ _linear_gain(d)
    lam, W = np.linalg.eig(Acl.T)
    ok = [i for i in range(len(lam)) if abs(lam[i].imag) < 1e-9 and 1e-6 < abs(lam[i]) < 1.0
          and abs(float(W[:, i].real @ d.Gamma[:, 0])) > 1e-9]
    if not ok:
        raise ValueError("antisway_smc: the LQR closed loop has no real pole to slide on")
    i = max(ok, key=lambda j: abs(lam[j]))
    c = W[:, i].real
    return c / float(c @ d.Gamma[:, 0]), float(lam[i].real)


def sliding_poles(d: LqgDesign) -> np.ndarray:
    """Poles of the linear part: Φ − Γ (c Φ − λ_r c) (the LQR's by construction, or their real split)."""
    c, lam = surface(d)
    return np.linalg.eigvals(d.Phi - d.Gamma @ (c @ d.Phi - lam * c)[None, :])


class AntiswaySmc:
    """δu from the deviation estimate of an :class:`crane_controller.lqg.LqgAxis`."""

    def __init__(self, gains: AntiswaySmcGains, dt: float, input_scale: float) -> None:
        self.g, self.dt = gains, dt
        self.eps = gains.switching * input_scale
        self.phi = max(gains.boundary * input_scale, 1e-9)
        self._surfaces: dict[int, tuple[np.ndarray, float]] = {}

    def check(self, d: LqgDesign) -> None:
        """Compute (and cache) the surface of ``d``; refuses an unstable sliding motion."""
        if id(d) not in self._surfaces:
            p = sliding_poles(d)
            if np.max(np.abs(p)) >= 1.0:
                raise ValueError(f"antisway_smc: sliding motion unstable at rope {d.rope_length:.3g} m")
            self._surfaces[id(d)] = surface(d)

    def sigma(self, d: LqgDesign, z: np.ndarray) -> float:
        self.check(d)
        return float(self._surfaces[id(d)][0] @ z)

    def command(self, d: LqgDesign, z: np.ndarray) -> float:
        self.check(d)
        c, lam = self._surfaces[id(d)]
        sigma = float(c @ z)
        sat = max(-1.0, min(1.0, sigma / self.phi))
        return float((lam * c - c @ d.Phi) @ z) - self.eps * self.dt * sat
