"""The pendulum's phase while the rope changes: the delays of an operator shaper on a hoisting crane (ROS-free).

While the hoist moves, the sway is a pendulum of slowly varying frequency. In the load's horizontal offset from
the trolley, d = l θ, the linearised pendulum with the trolley acceleration a is (the rope rate's Coriolis term
2 l̇ θ̇ is part of d̈)

    d̈ + ω(t)² d = −a,   ω(t)² = (g − l̈)/l(t) ≈ g/l(t),

whose free response after a speed step at τ is, to first order in the slow change (WKB),
d(t) ∝ sin(φ(t) − φ(τ)) / sqrt(ω(τ) ω(t)) with the phase φ(t) = ∫ ω dt. An impulse shaper cancels the sway
because its impulses arrive at phases 0, ω t₁, ω t₂, … apart; on a changing rope that holds when the delays are
measured in phase, not in time: impulse i fires when φ(t) − φ(t − τᵢ) = ω tᵢ (the frequency integrated over
the shaped sequence, as Singhose, Porter, Kenison & Kriikku, "Effects of hoisting on the input shaping control
of gantry cranes", Control Eng. Pract. 8(10), 2000, analyse the shaper's delays under hoisting). Delays taken
at the rope of the instant the impulse fires (the shaper at the *current* rope) miss that phase by about
pᵢ × (half the relative change of ω over the delay): quadratic in the impulse's phase pᵢ, so not a frequency
error ZVD's zero derivative absorbs — ZVD then leaves V ≈ π Δω/(8 ω) of the unshaped sway, Δω the change over
its window (container_gantry_45t, 20 m rope, hoist at 0.5 m/s: Δω/ω ≈ 0.1 over T, 4 % left; measured 0.3–5.4 %).
The amplitude factor 1/sqrt(ω(τ)) varies linearly across a window to first order, which ZVD's symmetric
amplitudes (1, 2, 1)/4 cancel; a ZV is left with about a quarter of Δω/ω.

:class:`PhaseHistory` keeps φ at the control samples, in step with the ring buffers of
:class:`crane_controller.manual_axis.ShapedAxis`, and gives the phase-true delays of a sequence; while ω has not
changed over the sequence's window it gives None and the caller uses the sequence's own times (so a crane whose
rope does not change, or changes only while the axis is at rest, runs exactly as before). For a double pendulum
the warp follows mode 1 (its second mode's ZV is warped in proportion).
"""
from __future__ import annotations

import math

import numpy as np


class PhaseHistory:
    """φ_k = φ_{k−1} + (ω_{k−1} + ω_k) dt/2 at the samples of a ring buffer of ``n`` samples, ``dt`` apart."""

    def __init__(self, n: int, dt: float) -> None:
        if not (n >= 4 and dt > 0):
            raise ValueError(f"PhaseHistory: needs n >= 4 samples and dt > 0, got {n}, {dt}")
        self.n, self.dt = int(n), float(dt)
        self.phi = np.zeros(self.n)
        self.omega: float | None = None  #: rad/s, the last ω pushed
        self.same = 0  #: steps over which ω has not changed (up to n)
        self._back = np.arange(self.n)

    def forget(self) -> None:
        """The past's phase no longer matters (the axis was at rest): the next :meth:`push` starts a history at
        its frequency, so a rope changed at rest (an identified rope taken at the press from rest) gives the
        sequence's own times, exactly as before."""
        self.omega = None

    def push(self, k: int, omega: float) -> None:
        """The sample at ring index ``k`` (the newest), at the pendulum frequency ``omega`` (rad/s)."""
        if not (math.isfinite(omega) and omega > 0):
            raise ValueError(f"PhaseHistory: omega must be > 0 rad/s, got {omega!r}")
        n = self.n
        if self.omega is None:  # no history: the past at this frequency
            self.phi[(k - self._back) % n] = -omega * self.dt * self._back
            self.same = n
        else:
            self.phi[k] = self.phi[(k - 1) % n] + 0.5 * (self.omega + omega) * self.dt
            self.same = min(n, self.same + 1) if omega == self.omega else 0
        self.omega = float(omega)

    def delays(self, k: int, times: np.ndarray, duration: float) -> np.ndarray | None:
        """s: the delays τᵢ with φ_k − φ(t_k − τᵢ) = ω tᵢ (ω the newest frequency, ``times`` the sequence's tᵢ
        at it), linear between samples; None while ω has been constant over ``duration`` (then τᵢ = tᵢ)."""
        if self.omega is None or self.same * self.dt > duration + 2.0 * self.dt:
            return None
        psi = self.phi[k] - self.phi[(k - self._back) % self.n]  # phase back to each sample: increasing
        return np.interp(self.omega * np.asarray(times), psi, self._back.astype(float)) * self.dt
