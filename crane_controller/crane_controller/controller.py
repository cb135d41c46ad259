"""The controller core (ROS-free): a control law per travel axis + the reference + supervision.

``Controller.update(t, meas, sway, sway_fresh, state_fresh)`` is called once per control step and returns the
command in the mode the crane's drives take (force for ``drive.kind: force``, else velocity). States as
crane_msgs/ControllerStatus: IDLE (hold position, sway feedback on), TRACKING (follow the reference),
STOPPING (controlled stop at the deceleration limit), FAULT (watchdog tripped and stopped: zero velocity),
MANUAL (the operator's stick through a shaped, causal reference: :mod:`crane_controller.manual_mode`,
:meth:`Controller.enter_manual` / :meth:`set_stick` / :meth:`exit_manual`).

Laws (``law``):
- ``feedforward`` — the shaped reference open loop (v = v_ref; force: (m_t+m_p) a_ref + f11 v_ref).
- ``smc`` — [hoang2014] eq. 29/30 (:mod:`crane_controller.smc`), trolley feedback only.
- ``partial_state`` — feedforward of the plan + [imu2020] sway feedback around the plan's predicted sway,
  with a slow position loop v_sp = v_ref − k_p (x − x_ref) (our addition so moves end at the goal),
  on both travel axes (:mod:`crane_controller.partial_state`).
- ``pole_placement`` — [alfares] rank-1 sway feedback on force-driven two-axis cranes (:mod:`.pole_placement`).
- ``lqr`` — discrete LQG at the control period with the drive's latency and lag, around the plan's nominal
  (:mod:`crane_controller.lqg`), gains scheduled on the rope length (``rope_length`` of :meth:`Controller.update`).
- ``antisway_smc`` — discrete sliding mode whose surface includes the sway (:mod:`crane_controller.antisway_smc`).

Stops (cancel, stop service, watchdog, soft limit) follow a ZV/ZVD-shaped deceleration at the current rope
(:mod:`crane_controller.stops`); a FAULT holds until :meth:`Controller.acknowledge`; ``Output.cause`` says why
(:class:`crane_controller.types.StopCause`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import linear_models, partial_state, pole_placement, stops, supervisor
from .antisway_smc import AntiswaySmc, AntiswaySmcGains
from .discrete_step import (FAULT, IDLE, MANUAL, STATE_NAMES, STOPPING, TRACKING, DiscreteLawStep,  # noqa: F401
                            StopSupervision, _interval_average)
from .manual_mode import ManualMode
from .lqg import LqgAxis, LqgWeights
from .reference import Reference, hold, with_held_sway
from .smc import SlidingModeLaw, SmcGains, SmcPlant
from .types import FORCE, SWAY_OF, TRAVEL_AXES, VELOCITY, AxisMeas, AxisRef, StopCause, Sway

LAWS = ("partial_state", "smc", "feedforward", "pole_placement", "lqr", "antisway_smc")
DISCRETE_LAWS = ("lqr", "antisway_smc")  #: laws designed on the discretised, delay-augmented model


@dataclass(frozen=True)
class ControllerConfig:
    law: str = "partial_state"
    control_period: float = 0.01  #: s
    rope_length: float = 0.0  #: m, design rope length (0 = the crane's nominal)
    omega_d: float = 0.0  #: rad/s, partial_state Butterworth radius (0 = [imu2020]'s ratio 1.8/1.737 × ω1)
    design: str = "design2"  #: partial_state design1 | design2
    notch: bool = True  #: partial_state: [imu2020] eq. 26 notch (double-pendulum cranes)
    position_gain: float = 0.0  #: 1/s, partial_state outer position loop (0 = 0.3 ω_d)
    velocity_gain: float = 0.0  #: 1/s, force cranes: speed loop of acceleration laws (0 = 4 ω_d)
    smc: SmcGains = field(default_factory=SmcGains)
    soft_limit_margin: float = 0.05  #: m
    command_latency: float = 0.0  #: s, the drive's dead time the discrete laws (lqr, antisway_smc) are designed for
    stop_shaper: str = "zv"  #: controlled stops: zv | zvd | none (the plain ramp at the deceleration limit)
    lqg: LqgWeights = field(default_factory=LqgWeights)
    antisway: AntiswaySmcGains = field(default_factory=AntiswaySmcGains)


@dataclass
class Output:
    mode: str  #: velocity | force
    values: dict[str, float]
    saturated: bool
    state: int
    message: str
    position_error: float
    sway: dict[str, float]
    cause: int = StopCause.NONE  #: why STOPPING / FAULT (crane_msgs/ControllerStatus CAUSE_*)


class Controller(DiscreteLawStep, StopSupervision, ManualMode):
    def __init__(self, crane, config: ControllerConfig = ControllerConfig()) -> None:
        if config.law not in LAWS:
            raise ValueError(f"control_law: unknown '{config.law}'; valid: {', '.join(LAWS)}")
        self.crane, self.cfg = crane, config
        self.axes = tuple(a for a in TRAVEL_AXES if any(ax.name == a for ax in crane.axes))
        self.mode = FORCE if crane.trolley.drive.kind == "force" else VELOCITY
        l = config.rope_length or crane.rope.length
        if not crane.rope.contains(l):
            raise ValueError(f"rope_length: {l} m is outside the crane's range "
                             f"[{crane.rope.min_length}, {crane.rope.max_length}] m")
        self.rope_length = l
        self.dt = config.control_period
        self.limits = {a: supervisor.AxisLimits.from_crane(crane, a, config.soft_limit_margin) for a in self.axes}
        self.model = linear_models.for_crane(crane, l)
        self.omega_d = config.omega_d or partial_state.default_omega_d(self.model)
        self.gains = None
        if config.law == "partial_state":
            double = self.model.A.shape[0] == 5
            if config.design == "design1" or not double:
                self.gains = partial_state.design1(self.model, self.omega_d)
            elif config.design == "design2":
                notch = partial_state.second_mode_notch(self.model) if config.notch else None
                self.gains = partial_state.design2(self.model, self.omega_d, notch)
            else:
                raise ValueError(f"design: must be design1 or design2, got '{config.design}'")
        self.kp = config.position_gain or 0.3 * self.omega_d
        self.kv = config.velocity_gain or 4.0 * self.omega_d
        self.smc = {a: SlidingModeLaw(SmcPlant.from_crane(crane, a), config.smc, self.mode) for a in self.axes}
        self.mass = {a: self.smc[a].plant.moving_mass for a in self.axes}
        self.payload = crane.payload.mass + (crane.hook.mass if crane.hook is not None else 0.0)
        self.rank1 = None
        if config.law == "pole_placement":
            if self.mode != FORCE or "bridge" not in self.axes:
                raise ValueError("control_law: pole_placement ([alfares]) needs a two-axis crane with force drives")
        if config.stop_shaper not in stops.STOP_SHAPERS:
            raise ValueError(f"stop_shaper: must be one of {', '.join(stops.STOP_SHAPERS)}, "
                             f"got '{config.stop_shaper}'")
        self.lqg: dict[str, LqgAxis] = {}
        self.asmc: dict[str, AntiswaySmc] = {}
        if config.law in DISCRETE_LAWS:
            kind = "force" if self.mode == FORCE else "velocity"
            for a in self.axes:
                self.lqg[a] = LqgAxis(crane, a, kind, self.dt, config.command_latency, config.lqg, l)
                lim = crane.axis(a).limits
                scale = config.lqg.input_fraction * (lim.max_acceleration if self.mode == FORCE else lim.max_velocity)
                if config.law == "antisway_smc":
                    self.asmc[a] = AntiswaySmc(config.antisway, self.dt, scale)
                    self.asmc[a].check(self.lqg[a].d)
        self.rope_now = l  #: m, the rope length the gains and the stop shaper use (scheduled from the hoist)
        self.cause = StopCause.NONE
        self._nominal_ref: Reference | None = None  #: the reference the LQG nominal was based on
        self._nominal_at_rest = False
        self._last_sway_ok, self._last_why_not = True, ""
        self._stop_watch: list | None = None  #: [t_end, window s, max |sway| estimated, any estimate seen, complete]
        self.state, self.message = IDLE, ""
        self.reference: Reference | None = None
        self._start_at_next_update = False
        self.t_start = 0.0
        self.v_int = {a: 0.0 for a in self.axes}
        self.v_prev = {a: 0.0 for a in self.axes}
        self.notch = {a: partial_state.DiscreteNotch(self.gains.notch if self.gains else None, self.dt)
                      for a in self.axes}
        self._initialised = False
        self._fault_hold: dict[str, float] | None = None  #: FAULT on a force drive: hold here (m)
        self._fault_after_stop = False  #: the running stop ends in FAULT (set by :meth:`stop`)

    # ---- commands from outside ---------------------------------------------------------------------------
    def start(self, reference: Reference, t: float | None = None) -> None:
        """Begin tracking ``reference`` (times relative to ``t``; None: from the next :meth:`update`, so the
        plan's first interval is the first command applied — a node that starts a move between two steps
        would otherwise skip it, and open loop that missing a_0·dt of speed stays a position error).
        Raises RuntimeError in MANUAL (a goal and manual operation exclude each other), in FAULT and during a stop
        that ends in FAULT (a move must not skip the acknowledgement)."""
        if self.state == MANUAL:
            raise RuntimeError("manual operation is active (MANUAL): exit it first")
        if self.state == FAULT or self.fault_pending:
            raise RuntimeError(f"the controller is in FAULT or stopping into it ({self.message}): acknowledge it first")
        if self.cfg.law == "feedforward" and self.mode == FORCE:
            reference = with_held_sway(reference, self.rope_length, self.crane.gravity)
        self.reference, self.t_start = reference, t
        self._start_at_next_update = t is None
        self.state, self.message, self.cause = TRACKING, "", StopCause.NONE
        self._stop_watch = None
        if self.cfg.law == "pole_placement":
            acc = [float(np.max(np.abs(reference.axes[a]["acceleration"]))) if a in reference.axes else 0.0
                   for a in ("trolley", "bridge")]
            self.rank1 = pole_placement.design(self.crane, acc if any(acc) else (1.0, 1.0), self.rope_length)

    def stop(self, t: float, meas: dict[str, AxisMeas], why: str, fault: bool = False,
             cause: int = StopCause.STOP_REQUESTED) -> bool:
        """Controlled stop from the current motion: the deceleration limit's ramp shaped by ``stop_shaper`` at the
        current rope (sway-free without an estimate, :mod:`crane_controller.stops`); then IDLE, or FAULT with
        ``fault`` (held until :meth:`acknowledge`). ``cause``: a :class:`StopCause`. Returns False, changing
        nothing, in FAULT and during a stop into FAULT (a later stop would otherwise clear the fault: the first
        cause stays); True when the stop began."""
        if self.state == FAULT or self.fault_pending:
            return False
        vel = {a: (self.v_int[a] if self.mode == VELOCITY else meas[a].velocity) for a in self.axes}
        if self.state == MANUAL:
            self._manual_abandon()
        ref = stops.shaped_stop_reference({a: meas[a].position for a in self.axes}, vel, self.limits, self.dt,
                                          self.frequency_at(self.rope_now), self.cfg.stop_shaper, self.rope_now,
                                          self.crane.gravity, self._second_mode(self.rope_now))
        self.reference, self.t_start, self._start_at_next_update = ref, t, False
        self.state, self.message, self.cause = STOPPING, why, StopCause(cause)
        self._fault_after_stop = fault
        for L in self.lqg.values():
            L.align_motion()
        self._stop_watch = None
        return True

    @property
    def fault_pending(self) -> bool:
        """A controlled stop is running that ends in FAULT (the watchdog's)."""
        return self.state == STOPPING and self._fault_after_stop

    def finish(self) -> None:
        """End of a move: hold the reference's end and go IDLE."""
        if self.reference is not None:
            self.reference = hold(self.reference.goal)
        self.state, self.message = IDLE, ""

    @property
    def model_frequency(self) -> float:
        """rad/s, the first sway mode at the design rope length (the metrics' pendulum period)."""
        if self.model.A.shape[0] == 5:
            return float(linear_models.modes(self.model)[0][0])
        return math.sqrt(-self.model.A[1, 0])

    @property
    def moving(self) -> bool:
        return self.state in (TRACKING, STOPPING)

    # ---- the control step --------------------------------------------------------------------------------
    def update(self, t: float, meas: dict[str, AxisMeas], sway: dict[str, Sway] | None, sway_ok: bool = True,
               why_not: str = "", rope_length: float | None = None) -> Output:
        """``sway`` None: no valid estimate this step (feedback off, no stop); ``sway_ok`` False: the watchdog
        verdict (controlled stop, then FAULT). ``rope_length``: the hoist joint's rope (m), when known — the
        discrete laws' gains and the stop shaper follow it."""
        self._last_sway_ok, self._last_why_not = sway_ok, why_not
        if rope_length is not None and math.isfinite(rope_length) and self.crane.rope.contains(rope_length):
            self.rope_now = float(rope_length)
            for L in self.lqg.values():
                L.schedule(self.rope_now)
        if not self._initialised:
            for a in self.axes:
                self.v_int[a] = self.v_prev[a] = meas[a].velocity
            self._initialised = True
            for a, L in self.lqg.items():
                L.reset(meas[a].position, meas[a].velocity)
        if self.reference is None:
            self.reference = hold({a: meas[a].position for a in self.axes})
            self.t_start = t
        if self._start_at_next_update:
            self.t_start, self._start_at_next_update = t, False
        if not sway_ok and self.needs_sway and self.state in (IDLE, TRACKING, MANUAL):
            self.stop(t, meas, why_not or "sway estimate missing", fault=True, cause=StopCause.SWAY_ESTIMATE_LOST)
        if self.state in (TRACKING, MANUAL):
            for a in self.axes:
                v = self.v_prev[a] if self.mode == VELOCITY else meas[a].velocity
                if supervisor.soft_limit_velocity(v, meas[a].position, self.limits[a], self.dt)[1]:
                    self.stop(t, meas, f"{a} at its soft limit ({meas[a].position:.3f} m)", cause=StopCause.SOFT_LIMIT)
                    break
        tau = t - self.t_start
        refs = self.reference.sample(tau)
        manual_next = None
        if self.state == MANUAL:  # the operator's shaped reference (this step and the next)
            refs, manual_next = self._manual_step(t, meas)
        if self.state == STOPPING and tau >= self.reference.duration:
            if self._fault_after_stop:
                self.state = FAULT
            else:
                self.state, self.message = IDLE, self.message
            self.reference = hold({a: refs[a].position for a in self.axes})
            self.t_start = t
            self._stop_watch = [t, 3 * 2 * math.pi / self.frequency_at(self.rope_now), 0.0, False, False]
            if self.mode == FORCE:
                for a in self.axes:
                    self.v_int[a] = meas[a].velocity
        self._watch_stop(t, sway if sway_ok else None)
        # a controlled stop tracks the shaped deceleration; the sway feedback resumes when the axis is at rest
        # (the discrete laws keep it during the stop: they act around the stop's own nominal swing)
        blocked = (FAULT,) if self.cfg.law in DISCRETE_LAWS else (FAULT, STOPPING)
        use_sway = sway_ok and self.state not in blocked and sway is not None and self._manual_antisway()
        sway = sway or {}
        values, sat = {}, False
        if self.state != FAULT:
            self._fault_hold = None
        elif self._fault_hold is None:  # where the axis is when the fault begins (however it was entered)
            self._fault_hold = {a: meas[a].position for a in self.axes}
        if self.state == FAULT:
            for a in self.axes:
                self.v_int[a] = 0.0
                values[a] = 0.0 if self.mode == VELOCITY else self._fault_brake(a, self._fault_hold[a], meas[a])
        elif self.cfg.law == "pole_placement" and self.state in (TRACKING, MANUAL) and use_sway:
            values, sat = self._pole_placement(refs, meas, sway)
        else:
            # force feedforward: the plan averaged over this control period (the force is held for one period)
            ff_force = self.cfg.law == "feedforward" and self.mode == FORCE
            ahead = ((manual_next or self.reference.sample(tau + self.dt))
                     if ff_force and self.state in (TRACKING, MANUAL) else {})
            if self.lqg:
                if manual_next is None:
                    self._rebase_nominal(tau, refs, meas)
                for a in self.axes:
                    ref = refs.get(a) or AxisRef(meas[a].position)
                    nxt = (manual_next or self.reference.sample(tau + self.dt)).get(a, ref)
                    s = sway.get(SWAY_OF[a], Sway()) if use_sway else None
                    values[a], s_ = self._discrete_axis(a, ref, nxt, meas[a], s)
                    sat = sat or s_
            for a in (self.axes if not self.lqg else ()):
                ref = refs.get(a) or AxisRef(meas[a].position)
                if a in ahead:
                    ref = _interval_average(ref, ahead[a], self.dt)
                s = sway.get(SWAY_OF[a], Sway()) if use_sway else None
                v, s_ = self._axis(a, ref, meas[a], s)
                values[a], sat = v, sat or s_
        self._hoist_value(values)
        err = max((abs(meas[a].position - refs[a].position) for a in refs if a in meas), default=0.0)
        sw = {k: (v.angle if use_sway else 0.0) for k, v in sway.items()}
        return Output(self.mode, values, sat, self.state, self.message, err, sw, int(self.cause))

    @property
    def needs_sway(self) -> bool:
        return self.cfg.law in ("partial_state", "pole_placement") + DISCRETE_LAWS

    def _axis(self, a: str, ref: AxisRef, m: AxisMeas, s: Sway | None) -> tuple[float, bool]:
        law, lim = self.cfg.law, self.limits[a]
        if law == "smc":
            u = self.smc[a].command(ref, m)
            return self._limit(a, u, m)
        if law == "feedforward" or s is None or self.gains is None:
            if self.mode == VELOCITY:
                # open loop: the planned speed (+ hold/stop tracking through the position when not a plan)
                v = ref.velocity if law == "feedforward" else ref.velocity - self.kp * (m.position - ref.position)
                return self._limit(a, v, m)
            if law == "feedforward":
                return self._limit(a, self._feedforward_force(a, ref), m)
            # hold / stop tracking without sway: PD on the reference, acceleration within the axis limit
            acc = ref.acceleration + self.kv * (ref.velocity - m.velocity) + self.kp * self.kv * (ref.position - m.position)
            acc_c = max(-lim.max_acceleration, min(lim.max_acceleration, acc))
            u, sat = self._limit(a, self._force_for(a, acc_c, m, None, 0.0), m)
            return u, sat or acc_c != acc
        g = self.gains
        d_theta, d_rate = s.angle - ref.sway, s.rate - ref.sway_rate
        sway_part = self.notch[a](-g.k1 * d_theta - g.k2 * d_rate)
        v_sp = ref.velocity - self.kp * (m.position - ref.position)
        acc = ref.acceleration + sway_part - g.k3 * (self.v_int[a] - v_sp)
        v_new = self.v_int[a] + acc * self.dt
        if self.mode == VELOCITY:
            v, sat = supervisor.limit_velocity(v_new, self.v_prev[a], m.position, self.dt, lim)
            self.v_int[a] = self.v_prev[a] = v  # anti-windup: the integrator holds what was commanded
            return v, sat
        self.v_int[a] = max(-lim.max_velocity, min(lim.max_velocity, v_new))
        acc_total = acc + self.kv * (self.v_int[a] - m.velocity)
        acc_c = max(-lim.max_acceleration, min(lim.max_acceleration, acc_total))
        u, sat = self._limit(a, self._force_for(a, acc_c, m, {SWAY_OF[a]: s}, 0.0), m)
        return u, sat or acc_c != acc_total

    def _feedforward_force(self, a: str, ref: AxisRef) -> float:
        """N: the open-loop force that makes the trolley follow the planned acceleration on the coupled
        trolley–pendulum ([hoang2014] eqs 1–2 solved for u along the plan: the plan's predicted sway θ_ref,
        θ̇_ref and velocity v_ref in place of measurements).

        The rigid-body force (m_t + m_p) a_ref is not enough on a force-driven crane: the swinging payload pushes
        back on the trolley (m_t ẍ = u − f11 ẋ + m_p g θ, linearised), so the trolley's acceleration departs from
        the plan and the pendulum sees a force input whose zero-residual frequency is ω √(1 + m_p/m_t), not the
        ω the plan cancels (hoang_lab: 19 % higher; a time-optimal plan, exact at ω only, then leaves ~6°)."""
        s = Sway(ref.sway, ref.sway_rate)
        return self._force_for(a, ref.acceleration, AxisMeas(ref.position, ref.velocity), {SWAY_OF[a]: s}, 0.0)

    def _fault_brake(self, a: str, hold_at: float, m: AxisMeas) -> float:
        """Force drive in FAULT: hold the axis where the controlled stop ended, as a drive's brake would — a
        critically damped spring on the rigid axis (damping m kv, stiffness m kv²/4), no friction compensation
        and no sway terms (the estimate is stale or missing: a frozen angle would be a constant push). The
        payload's swing still moves the axis by its reaction m_p g θ over the brake's impedance."""
        mt = self.mass[a] - self.payload
        u = -mt * self.kv * m.velocity - mt * self.kv**2 / 4.0 * (m.position - hold_at)
        return self._limit(a, u, m)[0]

    def _force_for(self, a: str, acc: float, m: AxisMeas, sway, speed_loop: float) -> float:
        """Force realising the acceleration ``acc`` on the trolley–pendulum ([hoang2014] eqs 1–2 solved for u)."""
        s = sway.get(SWAY_OF[a], Sway()) if sway else Sway()
        th, thd = s.angle, s.rate
        mt = self.mass[a] - self.payload
        mp = self.payload
        u = ((mt + mp * math.sin(th) ** 2) * (acc + speed_loop) - mp * self.crane.gravity * math.sin(th) * math.cos(th)
             - mp * self.rope_length * thd**2 * math.sin(th) + self.smc[a].plant.viscous * m.velocity)
        return u

    def _limit(self, a: str, u: float, m: AxisMeas) -> tuple[float, bool]:
        lim = self.limits[a]
        if self.mode == VELOCITY:
            v, sat = supervisor.limit_velocity(u, self.v_prev[a], m.position, self.dt, lim)
            self.v_prev[a] = self.v_int[a] = v
            return v, sat
        return supervisor.limit_force(u, m.position, m.velocity, self.mass[a], lim)

    def _pole_placement(self, refs, meas, sway) -> tuple[dict[str, float], bool]:
        sx, sy = sway.get("x", Sway()), sway.get("y", Sway())
        g = self.crane.gravity
        ax, ay = refs["trolley"].acceleration, refs["bridge"].acceleration
        X = np.array([sx.angle + ax / g, sy.angle + ay / g, sx.rate, sy.rate])  # [alfares] eq. 24 nominal
        F = self.rank1.forces(X)
        out, sat = {}, False
        for i, a in enumerate(("trolley", "bridge")):
            r = refs[a]
            u = self.mass[a] * r.acceleration + self.smc[a].plant.viscous * meas[a].velocity + F[i]
            out[a], s = self._limit(a, u, meas[a])
            sat = sat or s
        return out, sat
