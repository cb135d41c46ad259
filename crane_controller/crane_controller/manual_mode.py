"""The MANUAL state of :class:`crane_controller.controller.Controller` (a mixin, ROS-free): enter / stick / exit,
and the step that feeds the operator's shaped reference (:class:`crane_controller.manual.ManualReference`) to
the control laws exactly as a plan's samples are fed in TRACKING (sway feedback around the predicted sway where
the estimate is valid; stops, watchdog and soft limits as in TRACKING)."""
from __future__ import annotations

from .discrete_step import FAULT, IDLE, MANUAL, STATE_NAMES, STOPPING, TRACKING
from .manual import ManualConfig, ManualReference, StickInput
from .reference import hold
from .types import AxisMeas, AxisRef, StopCause


class ManualMode:
    """Mixin of :class:`Controller`: uses its crane, axes, limits, dt, state, reference, rope_now, lqg, mode."""

    _manual: ManualReference | None = None
    _manual_cfg: ManualConfig | None = None
    _manual_pending: tuple | None = None  #: (stick, antisway) given before the first manual step
    _manual_hoist_note = ""
    _hoist_cmd = 0.0  #: m/s, the hoist speed last commanded (MANUAL on a velocity-driven hoist)
    _manual_resting: set = frozenset()
    rope_identified: float | None = None  #: m, an identified rope (:meth:`DiscreteLawStep.retune_rope`)
    _retune_pending: float | None = None  #: m, an identified rope whose lqr redesign waits for the rest

    def enter_manual(self, t: float, config: ManualConfig | None = None) -> str:
        """Enter MANUAL: "" when entered (or already in it), else the refusal reason."""
        if self.state == MANUAL:
            return ""
        if self.state == TRACKING:
            return "a move is running (TRACKING): cancel it first"
        if self.state == STOPPING:
            return "a controlled stop is running (STOPPING): wait until it is IDLE"
        if self.state == FAULT:
            return f"in FAULT ({self.message}): acknowledge first"
        cfg = config or ManualConfig()
        try:
            cfg.check()
        except ValueError as e:
            return str(e)
        self._manual_cfg, self._manual = cfg, None  # built at the first update (it needs the measured positions)
        self._manual_pending = (None, True)
        self.state, self.message, self.cause = MANUAL, "manual operation", StopCause.NONE
        self._stop_watch = None
        if self.cfg.law == "pole_placement":
            from . import pole_placement
            acc = [self.crane.axis(a).limits.max_acceleration if a in self.axes else 1.0 for a in ("trolley", "bridge")]
            self.rank1 = pole_placement.design(self.crane, acc, self.rope_length)
        return ""

    def set_stick(self, stick: StickInput | None, antisway: bool = True) -> None:
        """The operator's input for the next update (None = released). Ignored outside MANUAL."""
        if self.state != MANUAL:
            return
        if self._manual is None:
            self._manual_pending = (stick, antisway)
        elif not self._manual.exiting:
            self._manual.set_stick(0.0, stick, antisway)

    def exit_manual(self, t: float) -> None:
        """Leave MANUAL: the shaped ramp to rest if moving (no inching / return), then IDLE."""
        if self.state != MANUAL:
            return
        if self._manual is None:
            self._end_manual(None)
        else:
            self._manual.release_all()

    def manual_status(self) -> dict:
        if self._manual is None:
            return {"state": STATE_NAMES[self.state], "active": self.state == MANUAL}
        st = self._manual.status()
        st.update(state=STATE_NAMES[self.state], active=self.state == MANUAL, hoist_note=self._manual_hoist_note)
        return st

    @property
    def manual_active(self) -> bool:
        return self.state == MANUAL

    # ---- inside update() -------------------------------------------------------------------------------
    def _manual_step(self, t: float, meas: dict[str, AxisMeas]) -> tuple[dict[str, AxisRef], dict[str, AxisRef]]:
        """This step's and the next step's reference in MANUAL; ends MANUAL (→ IDLE, holding the stop point)
        once the stick is released and everything is at rest."""
        if self._manual is None:
            hoist = None
            self._manual_hoist_note = ""
            if self.crane.hoist is not None:
                if self.mode == "velocity":
                    hoist = self.crane.hoist.limits
                else:
                    self._manual_hoist_note = "hoist stick ignored: the crane's drives take force commands"
            pos = {a: meas[a].position for a in self.axes}
            self._manual = ManualReference(self.crane, self.axes, self.limits, self.dt, pos, self._manual_cfg,
                                           self.rope_now, hoist, feedback=self.needs_sway)
            stick, antisway = self._manual_pending or (None, True)
            self._manual.set_stick(t, stick, antisway)
            self._manual_pending = None
            self.reference, self.t_start = hold(pos), t
            # lqr: the speed-holding design while the reference moves (antisway_smc keeps the design its surface
            # was checked on)
            self._operator_lqg = self.cfg.lqg.for_operator() if self.cfg.law == "lqr" else self.cfg.lqg
            for a, L in self.lqg.items():
                L.rebase(pos[a], 0.0)
            self._nominal_ref, self._nominal_at_rest = self.reference, True
            self._manual_resting = set()  #: axes whose reference reported rest at t + dt last step
        m = self._manual
        if self.rope_identified is not None:
            m.set_rope_scale(self.rope_identified / self.rope_length)
        if self._retune_pending is not None and all(m.rested.values()):
            rope, self._retune_pending = self._retune_pending, None
            self.retune_rope(rope)  # deferred mid-motion (DiscreteLawStep.retune_rope)
        refs, nxt = m.step(t, self.rope_now)
        came_to_rest, self._manual_resting = self._manual_resting, set(m.just_rested)
        for a, L in self.lqg.items():
            # the discrete laws: while the operator's reference moves, the speed-holding design
            # (LqgWeights.for_operator); once it is at rest the axis is held where the feedback stopped it
            if a in came_to_rest and m.rested[a]:
                # the step after the one that reported rest at t + dt: the nominal has taken the last deceleration
                # step, so it is put at rest here, its sway (the model's residual, ~0) zeroed so the feedback
                # removes what is left, and the position the feedback made is accepted. (Put at rest one step
                # early, the last deceleration step was applied on top of it: a force drive's nominal crept at
                # −a·dt for the rest of the session and swung in the model — 0.9 mm/s and 0.014° on hoang_lab after
                # a microspeed release — which the feedback then put into the load.)
                L.rebase(refs[a].position, 0.0)
                L.accept_position()
            L.use_weights(self.cfg.lqg if m.rested[a] and a not in self._manual_resting else self._operator_lqg)
        if m.stick is None and m.at_rest(t):
            stop = m.positions()
            stop.update({a: L.nominal[0] for a, L in self.lqg.items() if a in stop})  # where the axis was accepted
            self._end_manual(stop)
            refs = nxt = {a: AxisRef(p) for a, p in stop.items()}
        return refs, nxt

    def _end_manual(self, positions: dict[str, float] | None) -> None:
        for L in self.lqg.values():
            L.use_weights(self.cfg.lqg)
        if positions is not None:
            self.reference = hold(positions)
            self._start_at_next_update = True
            for a, L in self.lqg.items():
                L.rebase(positions[a], 0.0)
            self._nominal_ref, self._nominal_at_rest = self.reference, True
        self.state, self.message = IDLE, ""

    def _manual_antisway(self) -> bool:
        """False in MANUAL with the operator's anti-sway switch off (unshaped reference, no sway feedback)."""
        return self.state != MANUAL or self._manual is None or self._manual.antisway

    def _hoist_value(self, values: dict[str, float]) -> None:
        """The hoist's speed command: the operator's in MANUAL; after it (stop, fault, exit) a ramp to zero, so a
        moving hoist never keeps its last command."""
        if self.crane.hoist is None or self.mode != "velocity":
            return
        if self.state == MANUAL and self._manual is not None:
            self._hoist_cmd = self._manual.hoist_speed
            values["hoist"] = self._hoist_cmd
        elif self._hoist_cmd != 0.0:
            da = self.crane.hoist.limits.max_acceleration * self.dt
            self._hoist_cmd = max(0.0, abs(self._hoist_cmd) - da) * (1.0 if self._hoist_cmd > 0 else -1.0)
            values["hoist"] = self._hoist_cmd

    def _manual_abandon(self) -> None:
        """A stop / fault took over: the session is over (the operator enters MANUAL again after it)."""
        if self._manual is not None:
            self._manual.hoist_speed = 0.0
        self._manual = None
        for L in self.lqg.values():
            L.use_weights(self.cfg.lqg)
