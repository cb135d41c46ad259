"""Sway from crane_estimator's pure filter for library closed loops (the `pendulum` EKF fed with the simulated
hook IMU and encoders, exactly what estimator_node does per message)."""
from __future__ import annotations

from crane_controller.types import Sway


class EstimatorSway:
    """``sway_source`` for :func:`crane_testing.closed_loop.run`; invalid (converging) estimates are
    returned as they are, ``valid`` says whether the last one was valid. Each plane's :class:`Sway` carries the
    EKF's external force per unit load mass (``external_accel``, 0 without the disturbance state), as
    estimator_node's SwayEstimate does."""

    #: the step's samples through :meth:`Estimator.imu_batch` (one compiled call); False: :meth:`Estimator.imu`
    #: per sample, the reference it is tested against (crane_sweep/test/test_sweep_fastpath.py)
    batch = True

    def __init__(self, crane, method: str = "pendulum") -> None:
        import dataclasses

        from crane_estimator.core import Estimator, config_for_crane

        cfg = config_for_crane(crane)
        self.est = Estimator(cfg if method == cfg.method else dataclasses.replace(cfg, method=method))
        self.frame = crane.imu.frame_id
        self.last = None

    @property
    def valid(self) -> bool:
        return bool(self.last is not None and self.last.valid)

    def __call__(self, sim, imu, joints) -> dict[str, Sway]:
        self.est.joints(sim.t, list(joints), [j.position for j in joints.values()])
        if self.batch:
            if imu:
                e = self.est.imu_batch([s.stamp for s in imu], [s.accel for s in imu], [s.gyro for s in imu],
                                       self.frame)
                if e is not None:
                    self.last = e
        else:
            for s in imu:
                e = self.est.imu(s.stamp, s.accel, s.gyro, self.frame)
                if e is not None:
                    self.last = e
        e = self.last
        if e is None:
            return {"x": Sway(), "y": Sway()}
        ux, uy = (0.0, 0.0) if e.disturbance is None else e.disturbance.tolist()  # external force per unit mass
        (sx, sy), (rx, ry) = e.sway.tolist(), e.rate.tolist()
        return {"x": Sway(sx, rx, float(ux)), "y": Sway(sy, ry, float(uy))}


class RopeIdSway(EstimatorSway):
    """:class:`EstimatorSway` with the rope identified from the hook IMU, as the nodes run it with estimator_node
    ``identify_rope`` and controller_node ``use_identified_rope``: each step's samples go to a
    :class:`crane_estimator.rope_id.RopeFeed` after the filter took them (the EKF gets the identified rope), and a
    newly applied rope goes to ``controller.retune_rope`` (the node gives it at the next estimate: one step
    later than here at most). ``ropes`` lists (t, rope) as applied. Single-pendulum cranes without a hoist joint
    only (:func:`crane_estimator.rope_id.refusal`'s reason as a ValueError otherwise)."""

    def __init__(self, crane, controller, method: str = "pendulum") -> None:
        from crane_estimator.rope_id import RopeFeed, refusal

        why = refusal(crane, method)
        if why:
            raise ValueError(f"rope identification: {why}")
        super().__init__(crane, method)
        self.feed, self.controller = RopeFeed(crane), controller
        self.ropes: list[tuple[float, float]] = []

    def __call__(self, sim, imu, joints) -> dict[str, Sway]:
        out = super().__call__(sim, imu, joints)
        for s in imu:
            rope = self.feed.sample(self.est, s.stamp, s.accel, s.gyro)
            if rope is not None:
                self.ropes.append((float(sim.t), rope))
                self.controller.retune_rope(rope)
        return out
