"""When the estimator node processes an IMU sample and when it answers a step (ROS-free; ``now`` is any monotonic
wall clock in seconds, injected, so the policy is tested without DDS).

The time protocol is described once, in docs/architecture.md ("Time"). The estimator's part:

- **Hold for joints.** An IMU sample measured at t_m = stamp − latency is processed once the joint readings
  (joint_states, the encoders the suspension-point acceleration comes from) cover t_m, so the result is the same
  whatever order DDS delivers the two topics in. A sample is released without them once it is ``hold_limit_s``
  of *sample time* older than the newest sample received (joint_states stopped: a realtime stack whose encoders
  died still estimates).
- **Answer each step.** Each joint_states stamp t_k is a step. The step is answered — one estimate stamped t_k,
  the filter's state after every IMU sample stamped ≤ t_k — once every sample up to t_k has been received: a
  sample stamped less than one IMU period before t_k, or later (the period is learned from the stamps: in
  lockstep that is the sample at t_k itself; behind a drive bridge, any sample of the last period). In a
  step whose samples never come (an IMU dropout) that is known only by waiting: the step is answered after
  ``step_wait_s`` of wall time without them, and while the IMU stays silent the next steps are answered at once
  (a dropout costs one wait, not one per step) until a sample comes again. Steps are answered in order.
- **Reset.** joint_states going back in time is a reset (the node restarts the filter and calls :meth:`reset`).
  The IMU is another topic, so samples of the old timeline can still arrive after the new timeline's first
  joint_states. Such a sample is stamped ahead of the new joints by more than the IMU can lead them (two
  joint periods) yet not past where the old timeline ended (plus that lead): it is dropped (``stale_timeline``); held, it would
  block the new timeline's samples behind it until the new joints caught up with the old stamps.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

EPS = 1e-6  #: s, stamp comparison tolerance (stamps are integer nanoseconds)


@dataclass
class Released:
    """What became ready, in the order to handle it: ``events`` of ("sample", payload) and ("step", stamp) — a
    step comes after every sample stamped at or before it and before any later one."""

    events: list[tuple[str, Any]] = field(default_factory=list)
    without_joints: int = 0  #: of the samples, how many were released without their joint readings
    steps_without_samples: int = 0  #: of the steps, how many were answered after step_wait_s
    stale_timeline: int = 0  #: samples dropped as the old timeline's, after a reset

    @property
    def samples(self) -> list[Any]:
        return [p for kind, p in self.events if kind == "sample"]

    @property
    def steps(self) -> list[float]:
        return [p for kind, p in self.events if kind == "step"]


class StepSync:
    """The estimator node's hold/answer policy (see the module docstring)."""

    def __init__(self, latency_s: float, hold_limit_s: float, step_wait_s: float, nominal_period_s: float,
                 hold_for_joints: bool = True, wait: bool = True) -> None:
        self.latency_s, self.hold_limit_s, self.step_wait_s = latency_s, hold_limit_s, step_wait_s
        self.period_s = nominal_period_s
        self.hold_for_joints = hold_for_joints
        self.wait = wait  #: False (realtime): a step is answered at once, with the samples in so far
        self._held: deque[tuple[float, Any]] = deque()
        self._steps: deque[tuple[float, float]] = deque()  #: (step stamp, wall time it arrived)
        self.joint_stamp: float | None = None  #: newest joint reading
        self.newest_rx: float | None = None  #: newest IMU stamp received
        self._answered = -math.inf
        self.silent = False  #: a step was answered without its samples and none has come since
        self.joint_period_s: float | None = None  #: smallest step between joint readings, learned
        self._fence: float | None = None  #: after a reset: the newest stamp of the old timeline

    def reset(self) -> None:
        """Time went back (a sim reset): forget everything held; drop the old timeline's late samples."""
        old = [s for s in (self.joint_stamp, self.newest_rx) if s is not None]
        self._fence = max(old) + self._lead() if old else None
        self._held.clear()
        self._steps.clear()
        self.joint_stamp = self.newest_rx = None
        self._answered = -math.inf
        self.silent = False

    # ---- inputs ------------------------------------------------------------------------------------------
    def imu(self, stamp: float, payload: Any, now: float) -> Released:
        if self._fence is not None and self._from_old_timeline(stamp):
            return Released(stale_timeline=1)
        if self.newest_rx is not None and stamp > self.newest_rx + EPS:
            self.period_s = min(self.period_s, stamp - self.newest_rx)  # the IMU's period, learned
        self.newest_rx = stamp if self.newest_rx is None else max(self.newest_rx, stamp)
        self.silent = False
        self._held.append((stamp, payload))
        return self.poll(now)

    def _from_old_timeline(self, stamp: float) -> bool:
        if self.joint_stamp is not None and self.joint_stamp > self._fence + EPS:
            self._fence = None  # the new timeline has passed the old one: nothing left to tell apart
            return False
        ahead = stamp - (self.joint_stamp if self.joint_stamp is not None else 0.0)
        return ahead > self._lead() + EPS and stamp <= self._fence + EPS

    def _lead(self) -> float:
        """How far the IMU's stamps may lead the newest joint reading: two joint steps (its samples of step k
        come before joint_states k)."""
        return 2.0 * max(self.joint_period_s, self.period_s) if self.joint_period_s is not None else self.hold_limit_s

    def joints(self, stamp: float, now: float) -> Released:
        if self.joint_stamp is not None and stamp > self.joint_stamp + EPS:
            step = stamp - self.joint_stamp
            self.joint_period_s = step if self.joint_period_s is None else min(self.joint_period_s, step)
        self.joint_stamp = stamp if self.joint_stamp is None else max(self.joint_stamp, stamp)
        if stamp > self._answered + EPS and all(abs(stamp - s) > EPS for s, _ in self._steps):
            self._steps.append((stamp, now))
        return self.poll(now)

    # ---- decisions ---------------------------------------------------------------------------------------
    def poll(self, now: float) -> Released:
        """Everything ready at wall time ``now`` (also call it from a timer: waits that ran out)."""
        out = Released()
        ready: list[tuple[float, Any]] = []
        while self._held:
            stamp, payload = self._held[0]
            covered = (not self.hold_for_joints
                       or (self.joint_stamp is not None and stamp - self.latency_s <= self.joint_stamp + EPS))
            if not covered:
                if self.newest_rx - stamp <= self.hold_limit_s + EPS:
                    break
                out.without_joints += 1
            self._held.popleft()
            ready.append((stamp, payload))
        while self._steps:
            t, since = self._steps[0]
            if self._held and self._held[0][0] <= t + EPS:
                break  # a sample of this step still waits for its joint readings
            have = self.newest_rx is not None and self.newest_rx > t - self.period_s + EPS
            if not have and (not self.wait or (self.newest_rx is None and t < self.period_s - EPS)):
                have = True  # before the first IMU output instant nothing can have come (t = 0 of a run)
            if not have:  # (realtime: never reached)
                if now - since < self.step_wait_s and not self.silent:
                    break
                out.steps_without_samples += 1
                self.silent = True
            self._steps.popleft()
            self._answered = t
            while ready and ready[0][0] <= t + EPS:  # the step's samples first, then the step
                out.events.append(("sample", ready.pop(0)[1]))
            out.events.append(("step", t))
        out.events += [("sample", p) for _, p in ready]
        return out

    def waiting(self) -> bool:
        """A step waits for samples (the node polls again after a while)."""
        return bool(self._steps)
