"""Operator mode (ROS-free): the operator's master switch turned into a causal, shaped reference per axis.

Most cranes are driven by hand; industrial anti-sway modules shape the operator's speed reference in the drive,
scheduled on the hoist height. Here (:class:`ManualReference`, one :class:`~crane_controller.manual_axis.ShapedAxis`
per travel axis):

1. the stick deflection × the axis' rated speed (× ``microspeed_fraction``) is the speed request;
2. it passes the axis' drive limits (max_velocity, max_acceleration): the unshaped ramp u, x_u;
3. an impulse shaper at the *current* rope convolves it causally (Sorensen & Singhose, Automatica 44, 2008;
   hoisting: Singhose et al., Control Eng. Pract. 8(10), 2000 — the shaper's delays follow the hoist joint's rope,
   measured in the pendulum's phase ∫ω dt while the rope changes, :mod:`crane_controller.hoist_phase`);
   a double pendulum gets the chosen shaper at mode 1 convolved with a ZV at mode 2 (modes of
   :func:`crane_controller.linear_models.modes` at the current rope);
4. the shaped position/velocity/acceleration and the linear sway they predict (the nominal the sway feedback acts
   around, as :mod:`crane_controller.reference` does for plans: the ZOH-discretised linear model of
   :func:`crane_controller.linear_models.for_crane` at the current rope) are the :class:`AxisRef` the laws track.

Damping at stop: when the stick returns to 0 the unshaped ramp goes to zero and the shaped one follows; the load
stops under the trolley (residual = the shaper's V(ω) × the unshaped ramp's). The overtravel beyond the unshaped
stop is v·Σ Aᵢtᵢ ("Reducing overshoot in human-operated flexible systems", ASME JDSMC 133(1) 011010): ZV T/4, ZVD T/2, UM-ZVD
(the reduced-overtravel one, :data:`crane_description.shapers.REDUCED_OVERTRAVEL`) 0.366 T. Operator trials on
shaped cranes: Khalid, Huey, Singhose et al., ASME JDSMC 128(4), 2006. The half-period delay filter on the speed
reference of US 5,960,969 is the ZV shaper of this table.

Options (:class:`ManualConfig`): ``return_to_release`` (after release the crane comes back to where the stick was
released, a shaped move); inching (a tap shorter than ``inching_tap_s`` moves ``inching_distance``, shaped so
sway-free); soft approach (the unshaped speed is capped by the braking curve to the rails' soft limits minus
``approach_margin`` and to blocked zones, so the shaped motion — which ends where the unshaped one does — stops
sway-free before them). The hoist (velocity drives only) follows its stick rate-limited, inside the rope range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from crane_description import shapers

from . import linear_models
from .manual_axis import ShapedAxis, braking_speed
from .types import AxisRef


#: fraction of the acceleration limit a negative shaper's ramp uses under sway feedback or an operator's hoist
FEEDBACK_HEADROOM = 0.7


@dataclass(frozen=True)
class StickInput:
    """The operator's master switch at one instant, deadman held: deflection in [-1, 1] per axis = fraction of
    the axis' rated speed (limits.max_velocity); microspeed scales it by ManualConfig.microspeed_fraction."""

    trolley: float = 0.0
    bridge: float = 0.0
    hoist: float = 0.0  #: + = rope longer (lowering), as the hoist joint
    microspeed: bool = False

    def __post_init__(self) -> None:
        for k in ("trolley", "bridge", "hoist"):
            v = getattr(self, k)
            try:
                x = float(v)
            except (TypeError, ValueError):
                x = math.nan
            if not (math.isfinite(x) and -1.0 - 1e-6 <= x <= 1.0 + 1e-6):
                raise ValueError(f"stick.{k}: deflection must be a finite number in [-1, 1], got {v!r}")

    def deflection(self, axis: str) -> float:
        return max(-1.0, min(1.0, float(getattr(self, axis))))


@dataclass(frozen=True)
class BlockedZone:
    """A keep-out box of the crane description (m): the load may not enter trolley × bridge ranges (a range of
    None = the whole rail). Soft approach stops the axes sway-free before its faces."""

    trolley: tuple[float, float] | None = None
    bridge: tuple[float, float] | None = None


@dataclass(frozen=True)
class ManualConfig:
    shaper: str = "zvd"  #: none | zv | zvd | ei | umzvd (reduced overtravel) | … (crane_description.shapers)
    microspeed_fraction: float = 0.1
    inching_distance: float = 0.0  #: m, 0 = off: a tap shorter than inching_tap_s moves this far, sway-free
    inching_tap_s: float = 0.3
    return_to_release: bool = False  #: after release, come back to where the stick was released
    soft_approach: bool = True  #: limit the shaped speed near the rail ends / blocked zones
    approach_margin: float = 0.02  #: m, soft approach stops this far inside the soft limits
    blocked_zones: tuple[BlockedZone, ...] = field(default_factory=tuple)
    #: the shaper's delays follow the pendulum's phase while the rope changes (:mod:`crane_controller.hoist_phase`;
    #: False: the sequence's times at the current rope, as before it: up to 40 mm at rest hoisting while travelling)
    hoist_phase: bool = True

    def check(self) -> None:
        """Raise ValueError naming the bad field."""
        if self.shaper not in shapers.SHAPER_NAMES:
            raise ValueError(f"manual_shaper: unknown '{self.shaper}'; valid: {', '.join(shapers.SHAPER_NAMES)}")
        rules = {"microspeed_fraction": (lambda v: 0.0 < v <= 1.0, "in (0, 1]"),
                 "inching_distance": (lambda v: v >= 0.0, ">= 0 m"),
                 "inching_tap_s": (lambda v: v > 0.0, "> 0 s"),
                 "approach_margin": (lambda v: v >= 0.0, ">= 0 m")}
        for k, (ok, what) in rules.items():
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and ok(v)):
                raise ValueError(f"{k}: must be {what}, got {v!r}")
        if not isinstance(self.hoist_phase, bool):
            raise ValueError(f"hoist_phase: must be true or false, got {self.hoist_phase!r}")
        for i, z in enumerate(self.blocked_zones):
            for ax in ("trolley", "bridge"):
                r = getattr(z, ax)
                if r is not None and not (len(r) == 2 and all(math.isfinite(x) for x in r) and r[0] < r[1]):
                    raise ValueError(f"blocked_zones[{i}].{ax}: must be (min, max) with min < max, got {r!r}")


@dataclass
class Release:
    """One release of the stick on one axis (for the overtravel and at-rest figures)."""

    axis: str
    t: float  #: s, when the stick returned to 0
    position: float  #: m, the shaped reference (the crane) at release
    speed: float  #: m/s, its speed then
    unshaped_stop: float  #: m, where the plain ramp at the deceleration limit from there would stop
    direction: float = 1.0  #: the sign of the stick's last deflection
    steady: bool = True  #: released from a steady speed (the shaped speed had reached the unshaped one)
    stop: float | None = None  #: m, where the shaped reference came to rest
    t_stop: float | None = None

    @property
    def overtravel(self) -> float | None:
        """m beyond the unshaped ramp's stop, in the direction the stick was deflected."""
        if self.stop is None:
            return None
        return (self.stop - self.unshaped_stop) * self.direction


class ManualReference:
    """The multi-axis operator reference of one MANUAL session."""

    def __init__(self, crane, axes: tuple[str, ...], limits: dict, dt: float, positions: dict[str, float],
                 config: ManualConfig, rope_length: float, hoist_limits=None, feedback: bool = False) -> None:
        config.check()
        self.crane, self.axes, self.limits, self.dt, self.cfg = crane, axes, limits, dt, config
        self.rope = rope_length
        self._modes_cache: dict[int, tuple[float, float]] = {}
        self._model_cache: dict[int, tuple[np.ndarray, np.ndarray, int, int]] = {}
        self._seq_cache: dict[tuple[str, int], shapers.ImpulseSequence] = {}
        longest = max(self._sequence(config.shaper, crane.rope.max_length).duration,
                      self._sequence(config.shaper, crane.rope.min_length).duration)
        # a unity-magnitude shaper uses the whole acceleration limit all through its window: with sway feedback
        # its ramp leaves FEEDBACK_HEADROOM of the limit to the feedback (else it saturates: the 'overcurrenting'
        # of negative shapers: "Negative input shaping: eliminating overcurrenting problems…", ASME JDSMC 130(6)
        # 061012, 2008), and so it does under an operator's hoist: the phase-true delays drift while the rope
        # changes, so the limit's check (the delays held) runs over and the drive clips the ±1 impulses' sum
        # (container_gantry_45t UM-ZVD raising 20 → 12 m at full trolley speed: 0.058°, 12 mm → 0.010°, 2 mm)
        frac = FEEDBACK_HEADROOM if ((feedback or hoist_limits is not None)
                                     and shapers.shaper(config.shaper).negative) else 1.0
        self.ax = {a: ShapedAxis(limits[a].max_velocity, frac * limits[a].max_acceleration, dt, positions[a],
                                 1.05 * longest) for a in axes}
        self.sway_state = {a: None for a in axes}
        self.now = {a: AxisRef(positions[a]) for a in axes}
        self.hoist_limits = hoist_limits
        self.hoist_speed = 0.0
        self.antisway = True
        self.stick: StickInput | None = None
        self._pressed: dict[str, tuple[float, float, float] | None] = {a: None for a in axes}  # t, x_u, |defl| max
        self._prev_defl = {a: 0.0 for a in axes}
        self.releases: list[Release] = []
        self.exiting = False
        self.rested = {a: True for a in axes}  #: the axis' shaped reference is at rest
        self.just_rested: list[str] = []  #: axes that came to rest this step (the laws' nominal goes to rest)
        self.seq = self._sequence(config.shaper, rope_length)
        self._rope_scale, self._scale_pending = 1.0, None

    def followed_error(self, omega: float) -> float:
        """rad: the swing this motion's shaper (on the rope it started with) leaves on a pendulum of ``omega`` —
        its residual V(ω) × the swing of a speed step, v ω/g, at the larger of the unshaped speed and the stick's
        request (what an lqr designed at ``omega`` would follow instead of damping, until the rest)."""
        v = 0.0
        for a, s in self.ax.items():
            defl = 0.0 if self.stick is None else self.stick.deflection(a)
            v = max(v, abs(s.u), abs(s.vs), abs(self._speed(a, defl, self.limits[a].max_velocity)))
        res = float(np.max(shapers.residual_vibration(self.seq, [omega])))
        return res * v * omega / self.crane.gravity

    def set_rope_scale(self, scale: float) -> None:
        """An identified rope as a factor on the one given to :meth:`step` (a crane whose rope no joint measures).
        It takes effect at the next press of the stick from rest (every axis at rest): a shaper whose delays change
        inside its window leaves the load swinging (hoang_lab, the rope told 20 % short, the shaper switched to the
        true rope 1.5–2 s into a microspeed press: 0.07–0.12° left, 3–5× the unchanged shaper's), and switched
        at the rest itself its longer window takes the axis out of rest again (the rest's nominal handling runs
        twice: 0.0056 → 0.059° after a microspeed release)."""
        if math.isfinite(scale) and scale > 0 and scale != self._rope_scale:
            self._scale_pending = scale

    # ---- shaper at the current rope ------------------------------------------------------------------------
    def modes(self, rope: float) -> tuple[float, float]:
        key = int(round(rope * 1000))
        if key not in self._modes_cache:
            m = linear_models.for_crane(self.crane, key / 1000.0)
            if m.A.shape[0] == 5:
                w = linear_models.modes(m)[0]
                self._modes_cache[key] = (float(w[0]), float(w[1]))
            else:
                self._modes_cache[key] = (math.sqrt(-m.A[1, 0]), 0.0)
        return self._modes_cache[key]

    def _sequence(self, name: str, rope: float) -> shapers.ImpulseSequence:
        key = (name, int(round(rope * 1000)))  # one object per rope mm: the axes cache their window on it
        if key not in self._seq_cache:
            if len(self._seq_cache) > 256:
                self._seq_cache.clear()
            self._seq_cache[key] = shapers.multi_mode(name, self.modes(rope))
        return self._seq_cache[key]

    def _discrete_model(self, rope: float):
        key = int(round(rope * 1000))
        if key not in self._model_cache:
            m = linear_models.for_crane(self.crane, key / 1000.0)
            n = m.A.shape[0]
            M = np.zeros((n + 1, n + 1))
            M[:n, :n], M[:n, n] = m.A * self.dt, m.B[:, 0] * self.dt
            from scipy.linalg import expm  # lazy (see lqg.py)

            E = expm(M)
            if len(self._model_cache) > 256:
                self._model_cache.clear()
            self._model_cache[key] = (E[:n, :n], E[:n, n], m.theta, m.theta_rate)
        return self._model_cache[key]

    # ---- inputs --------------------------------------------------------------------------------------------
    def set_stick(self, t: float, stick: StickInput | None, antisway: bool) -> None:
        self.stick, self.antisway = stick, bool(antisway)

    def release_all(self) -> None:
        """Exit: no stick, no pending inching/return goals — the shaped ramp to rest, then the session ends."""
        self.exiting, self.stick = True, None
        for s in self.ax.values():
            s.cancel_goal()

    # ---- one control step ----------------------------------------------------------------------------------
    def _speed(self, axis: str, defl: float, rated: float) -> float:
        scale = self.cfg.microspeed_fraction if (self.stick is not None and self.stick.microspeed) else 1.0
        return defl * rated * scale

    def _walls(self, a: str) -> tuple[float, float]:
        if not self.cfg.soft_approach:
            return -math.inf, math.inf
        lim, m = self.limits[a], self.cfg.approach_margin
        lo, hi = lim.soft_min + m, lim.soft_max - m
        for z in self.cfg.blocked_zones:
            rng = getattr(z, a)
            others = [o for o in self.axes if o != a]
            inside_other = True
            for o in others:
                r = getattr(z, o)
                if r is not None:
                    s = self.ax[o]
                    span = (min(s.xs, s.x, s.stop_point()), max(s.xs, s.x, s.stop_point()))
                    inside_other = inside_other and span[1] >= r[0] - m and span[0] <= r[1] + m
            if rng is None or not inside_other:
                continue
            x = self.ax[a].x
            if x <= rng[0]:
                hi = min(hi, rng[0] - m)
            elif x >= rng[1]:
                lo = max(lo, rng[1] + m)
        return lo, hi

    def step(self, t: float, rope: float) -> tuple[dict[str, AxisRef], dict[str, AxisRef]]:
        """The reference at t (this step) and at t + dt (the next), after taking this step's stick."""
        if self._scale_pending is not None and all(self.rested.values()) and (
                self.stick is not None and any(self.stick.deflection(a) for a in self.axes)):
            self._rope_scale, self._scale_pending = self._scale_pending, None  # at the press from rest only
        if math.isfinite(rope) and rope > 0:
            self.rope = rope * self._rope_scale
        name = self.cfg.shaper if self.antisway else "none"
        self.seq = self._sequence(name, self.rope)
        nxt: dict[str, AxisRef] = {}
        Phi, Gam, ith, ird = self._discrete_model(self.rope)
        omega = self.modes(self.rope)[0] if self.cfg.hoist_phase else None  # delays in phase (hoist_phase)
        self.just_rested = []
        for a in self.axes:
            s = self.ax[a]
            lim = self.limits[a]
            defl = 0.0 if self.stick is None else self.stick.deflection(a)
            request = self._event(t, a, s, defl, self._speed(a, defl, lim.max_velocity))
            v_before = s.vs
            xs, vs = s.step(t + self.dt, request, self.seq, self._walls(a), omega)
            acc = (vs - v_before) / self.dt
            z = self.sway_state[a]
            if z is None or z.shape[0] != Phi.shape[0]:
                z = np.zeros(Phi.shape[0])
            now = self.now[a]
            self.now[a] = AxisRef(now.position, now.velocity, acc, now.sway, now.sway_rate)
            z = Phi @ z + Gam * acc
            resting = s.at_rest(t + self.dt, self.seq)
            if resting and not self.rested[a]:  # the motion is over: the nominal sway is zero from here (the
                z = np.zeros_like(z)            # feedback removes what is left instead of following the model's)
                self.just_rested.append(a)
            self.rested[a] = resting
            self.sway_state[a] = z
            nxt[a] = AxisRef(xs, vs, 0.0, float(z[ith]), float(z[ird]))
            for r in self.releases:
                if r.axis == a and r.stop is None and s.at_rest(t + self.dt, self.seq):
                    r.stop, r.t_stop = xs, t + self.dt
        now = self.now
        self.now = nxt
        self._hoist(defl_h=0.0 if self.stick is None else self.stick.deflection("hoist"))
        return now, nxt

    def _event(self, t: float, a: str, s: ShapedAxis, defl: float, speed: float) -> float | None:
        """Stick events of one axis: press (inching candidate), release (return / inching goal); → speed request
        for this step (None: follow the axis' goal or ramp to rest)."""
        prev, self._prev_defl[a] = self._prev_defl[a], defl
        if defl != 0.0:
            if prev == 0.0:
                s.cancel_goal()
                self._pressed[a] = (t, s.x, abs(speed))
            elif self._pressed[a] is not None:
                t0, x0, sp = self._pressed[a]
                self._pressed[a] = (t0, x0, max(sp, abs(speed)))
            return speed
        if prev != 0.0:  # released this step
            pressed, self._pressed[a] = self._pressed[a], None
            a_lim = self.limits[a].max_acceleration
            steady = abs(s.vs - s.u) <= 0.01 * s.v_max
            self.releases.append(Release(a, t, s.xs, s.vs, s.xs + s.vs * abs(s.vs) / (2 * a_lim),
                                         math.copysign(1.0, prev), steady))
            del self.releases[:-50]
            tap = pressed is not None and t - pressed[0] < self.cfg.inching_tap_s
            if self.cfg.inching_distance > 0 and tap and not self.exiting:
                t0, x0, sp = pressed
                goal = x0 + math.copysign(self.cfg.inching_distance, prev)
                beyond = (s.stop_point() - goal) * math.copysign(1.0, prev) > 0
                if not beyond:
                    s.goto(goal, sp)
            elif self.cfg.return_to_release and not self.exiting:
                s.goto(s.xs, max(abs(s.vs), self.cfg.microspeed_fraction * s.v_max))
        return None

    def _hoist(self, defl_h: float) -> None:
        lim = self.hoist_limits
        if lim is None:
            self.hoist_speed = 0.0
            return
        scale = self.cfg.microspeed_fraction if (self.stick is not None and self.stick.microspeed) else 1.0
        target = defl_h * lim.max_velocity * scale
        lo = max(lim.position_min, self.crane.rope.min_length) + self.cfg.approach_margin
        hi = min(lim.position_max, self.crane.rope.max_length) - self.cfg.approach_margin
        u = self.hoist_speed
        if target > 0:
            target = min(target, braking_speed(hi - self.rope, lim.max_acceleration, self.dt, u))
        elif target < 0:
            target = max(target, -braking_speed(self.rope - lo, lim.max_acceleration, self.dt, -u))
        da = lim.max_acceleration * self.dt
        self.hoist_speed = max(u - da, min(u + da, target))

    # ---- state ---------------------------------------------------------------------------------------------
    def at_rest(self, t: float) -> bool:
        """Every axis at rest, the hoist stopped, no stick deflected."""
        defl = self.stick is not None and any(self.stick.deflection(a) for a in self.axes + ("hoist",))
        return (not defl and self.hoist_speed == 0.0 and all(s.at_rest(t, self.seq) for s in self.ax.values()))

    def positions(self) -> dict[str, float]:
        return {a: s.xs for a, s in self.ax.items()}

    def status(self) -> dict:
        return {"shaper": self.cfg.shaper if self.antisway else "none", "antisway": self.antisway,
                "rope_length": self.rope, "frequencies": self.modes(self.rope), "shaper_duration": self.seq.duration,
                "overtravel_time": shapers.overtravel_time(self.seq),
                "speed_reference": {a: s.vs for a, s in self.ax.items()},
                "unshaped_speed": {a: s.u for a, s in self.ax.items()},
                "hoist_speed": self.hoist_speed,
                "limited_steps": {a: s.limited_steps for a, s in self.ax.items()},
                "releases": [dict(vars(r), overtravel=r.overtravel) for r in self.releases[-10:]]}
