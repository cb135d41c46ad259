"""The ROS messages sim_node publishes, built from a :class:`crane_sim.simulator.CraneSimulator`.

Per-step messages are built once and refilled (the publisher serializes at ``publish``, so reuse is safe): the
JointState's names, the Imu's frame and covariances and the CraneState's frame are set at construction only.
"""
from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import Marker, MarkerArray

from crane_msgs.msg import CraneState

from .simulator import CraneSimulator

TRUTH_FIELDS = ("trolley", "trolley_velocity", "bridge", "bridge_velocity", "rope_length", "rope_rate",
                "sway_x", "sway_y", "sway_x_rate", "sway_y_rate", "twist", "payload_mass",
                "load_sway_x", "load_sway_y", "load_sway_x_rate", "load_sway_y_rate")


class StateMessages:
    """Message builders for one simulator (rebuild after nothing: reset keeps the crane and the axes)."""

    def __init__(self, sim: CraneSimulator, world_frame: str) -> None:
        self.sim, self.world_frame = sim, world_frame
        self._joints = JointState()
        self._joints.name = list(sim.axes)
        acc_var, gyro_var = sim.imu_covariances()
        self._imu = Imu()
        self._imu.header.frame_id = sim.crane.imu.frame_id
        self._imu.orientation_covariance[0] = -1.0  # no orientation estimate (sensor_msgs/Imu convention)
        self._imu.linear_acceleration_covariance = [acc_var, 0.0, 0.0, 0.0, acc_var, 0.0, 0.0, 0.0, acc_var]
        self._imu.angular_velocity_covariance = [gyro_var, 0.0, 0.0, 0.0, gyro_var, 0.0, 0.0, 0.0, gyro_var]
        self._truth = CraneState()
        self._truth.header.frame_id = world_frame

    def joints(self, stamp: Time) -> JointState:
        m = self._joints
        m.header.stamp = stamp
        readings = self.sim.joints()
        m.position = [readings[a].position for a in m.name]
        m.velocity = [readings[a].velocity for a in m.name]
        return m

    def imu(self, sample, stamp: Time) -> Imu:
        m = self._imu
        m.header.stamp = stamp
        a, w = m.linear_acceleration, m.angular_velocity
        a.x, a.y, a.z = (float(v) for v in sample.accel)
        w.x, w.y, w.z = (float(v) for v in sample.gyro)
        return m

    def truth(self, stamp: Time) -> CraneState:
        s = self.sim.truth()
        m = self._truth
        m.header.stamp = stamp
        for name in TRUTH_FIELDS:
            if name in s:
                setattr(m, name, float(s[name]))
        m.has_load_pendulum = "load_sway_x" in s
        return m

    def markers(self, stamp: Time) -> MarkerArray:
        g = self.sim.geometry()
        c = self.sim.crane
        tr = g["trolley"]
        lim = c.trolley.limits
        arr = MarkerArray()

        def marker(mid: int, ns: str, kind: int, scale, rgba) -> Marker:
            m = Marker()
            m.header.stamp, m.header.frame_id = stamp, self.world_frame
            m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
            m.pose.orientation.w = 1.0
            m.scale.x, m.scale.y, m.scale.z = scale
            m.color.r, m.color.g, m.color.b, m.color.a = rgba
            arr.markers.append(m)
            return m

        size = max(0.05, 0.05 * c.rope.length)
        girder = marker(0, "girder", Marker.CUBE, (lim.position_max - lim.position_min, size / 2, size / 2),
                        (0.5, 0.5, 0.5, 1.0))
        girder.pose.position = Point(x=(lim.position_max + lim.position_min) / 2, y=float(tr[1]), z=size / 2)
        trolley = marker(1, "trolley", Marker.CUBE, (size * 2, size * 1.5, size), (0.9, 0.6, 0.1, 1.0))
        trolley.pose.position = Point(x=float(tr[0]), y=float(tr[1]), z=0.0)
        rope = marker(2, "rope", Marker.LINE_STRIP, (size / 10, 0.0, 0.0), (0.1, 0.1, 0.1, 1.0))
        rope.points = [Point(x=float(tr[0]), y=float(tr[1]), z=0.0),
                       Point(x=float(g["hook"][0]), y=float(g["hook"][1]), z=float(g["hook"][2]))]
        hook = marker(3, "hook", Marker.SPHERE, (size, size, size), (0.8, 0.1, 0.1, 1.0))
        hook.pose.position = rope.points[1]
        load_pos = g.get("load", g["hook"])
        if "load" in g:
            sling = marker(5, "sling", Marker.LINE_STRIP, (size / 10, 0.0, 0.0), (0.1, 0.1, 0.1, 1.0))
            sling.points = [rope.points[1], Point(x=float(load_pos[0]), y=float(load_pos[1]), z=float(load_pos[2]))]
        load = marker(4, "load", Marker.CUBE, (size * 2, size * 2, size * 1.5), (0.1, 0.3, 0.8, 1.0))
        load.pose.position = Point(x=float(load_pos[0]), y=float(load_pos[1]), z=float(load_pos[2]) - size)
        return arr
