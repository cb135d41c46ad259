"""Translation between crane_msgs/srv/PlanMove and the ROS-free planner (:class:`PlanRequest`, :class:`Plan`).

Field semantics (crane_msgs/srv/PlanMove.srv): an optional number left at 0 means "not given"; negative, NaN or
infinite values are passed on so that validation rejects them with a message naming the field.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from builtin_interfaces.msg import Duration
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from .options import OPTIONS, ignored_options, request_kwargs_from_msg
from .plan import AXES, Plan
from .request import PlanRequest


def request_from_msg(req: Any, current: Mapping[str, float], nominal_rope_length: float | None = None) -> PlanRequest:
    """A PlanMove request as a PlanRequest. ``current`` holds the measured axis positions (joint_states) used
    when ``use_start`` is false; the caller checks it is not empty."""
    goal = {"trolley": float(req.goal_trolley)}
    if req.use_start:
        start = {"trolley": float(req.start_trolley)}
        if req.move_bridge:
            start["bridge"] = float(req.start_bridge)
    else:
        start = {a: float(current[a]) for a in ("trolley", "bridge") if a in current}
    if req.move_bridge:
        goal["bridge"] = float(req.goal_bridge)
    else:
        start.pop("bridge", None)
    if req.hoist:
        goal["hoist"] = float(req.goal_rope_length)
    skip = ("vibration_tolerance",) if req.method == "auto" else ()  # auto: a fraction, api.with_auto_tolerance
    kw = request_kwargs_from_msg(req, skip)
    if not req.use_start and "hoist" in current and "rope_length" not in kw:
        start["hoist"] = float(current["hoist"])  # design for the measured rope length
    return PlanRequest(method=req.method, goal=goal, start=start, **kw)


def unused_options(req: Any) -> list[str]:
    """Notes for PlanMove option fields the requested method ignores (a set option is never silently dropped)."""
    from .methods import option_users  # noqa: PLC0415

    given = {o.field: getattr(req, o.srv) for o in OPTIONS if o.srv is not None and hasattr(req, o.srv)}
    return ignored_options(req.method, given, option_users)


def plan_to_trajectory(plan: Plan, frame_id: str = "") -> JointTrajectory:
    """Joints in AXES order (trolley, bridge, hoist) for the axes the plan moves; one point per sample."""
    traj = JointTrajectory()
    traj.header.frame_id = frame_id
    names = [a for a in AXES if a in plan.axes]
    traj.joint_names = names
    axes = [plan.axes[a] for a in names]
    n = min(len(ax.t) for ax in axes)
    pos = np.column_stack([ax.position[:n] for ax in axes]).tolist()
    vel = np.column_stack([ax.velocity[:n] for ax in axes]).tolist()
    acc = np.column_stack([ax.acceleration[:n] for ax in axes]).tolist()
    ns = np.round(np.asarray(axes[0].t[:n], float) * 1e9).astype(np.int64).tolist()
    traj.points = [JointTrajectoryPoint(positions=pos[i], velocities=vel[i], accelerations=acc[i],
                                        time_from_start=Duration(sec=ns[i] // 1_000_000_000,
                                                                 nanosec=ns[i] % 1_000_000_000))
                   for i in range(n)]
    return traj
