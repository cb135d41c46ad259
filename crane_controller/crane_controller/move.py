"""Progress and result of one execute_move goal, per the project's metrics (docs/architecture.md "Metrics"):
move time = first time after which every axis stays within the position tolerance of its goal; residual sway =
max |sway| over the 3 pendulum periods after the planned move ends; final position error at the end."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class MoveResult:
    success: bool
    message: str
    final_position_error: float  #: m
    residual_sway: float  #: rad
    move_time: float  #: s (nan if never settled)


class MoveMonitor:
    def __init__(self, goal: dict[str, float], tolerance: float, duration: float, period: float, timeout: float,
                 t0: float) -> None:
        self.goal, self.tol, self.duration, self.period = goal, tolerance, duration, period
        self.timeout, self.t0 = timeout, t0
        self.k = 0
        self.cancel_started = False
        self.residual = 0.0
        self.error = math.inf
        self.settled_since: float | None = None

    def record(self, t: float, meas, sway: dict[str, float]) -> None:
        self.k += 1
        tau = t - self.t0
        self.error = max(abs(meas[a].position - g) for a, g in self.goal.items())
        if self.error <= self.tol:
            if self.settled_since is None:
                self.settled_since = tau
        else:
            self.settled_since = None
        if self.duration <= tau <= self.duration + 3 * self.period + 1e-9:
            self.residual = max(self.residual, math.hypot(sway.get("x", 0.0), sway.get("y", 0.0)))

    def finished(self, t: float) -> bool:
        return t - self.t0 >= self.duration + 3 * self.period - 1e-9

    def timed_out(self, t: float) -> bool:
        return t - self.t0 > self.timeout

    def result(self) -> MoveResult:
        ok = self.error <= self.tol
        mt = self.settled_since if self.settled_since is not None else math.nan
        msg = (f"at the goal within {self.tol} m (error {self.error:.4f} m), residual sway "
               f"{math.degrees(self.residual):.3f} deg" if ok else
               f"final position error {self.error:.4f} m exceeds the tolerance {self.tol} m")
        return MoveResult(ok, msg, self.error, self.residual, mt)
