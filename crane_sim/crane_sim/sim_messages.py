"""The ROS messages sim_node publishes, built from a :class:`crane_sim.simulator.CraneSimulator`.

Per-step messages are built once and refilled (the publisher serializes at ``publish``, so reuse is safe): the
JointState's names, the Imu's frame and covariances and the CraneState's frame are set at construction only.
The ``*_bytes`` builders give the same messages serialized (:mod:`crane_description.cdr`; sim_node publishes
them: no Python message object per message, docs/performance.md "Idle stack").
"""
from __future__ import annotations

from builtin_interfaces.msg import Time
from crane_description.cdr import Codec
from crane_description.ros_common import NS, stamp_ns
from geometry_msgs.msg import Point
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from visualization_msgs.msg import Marker, MarkerArray

from crane_msgs.msg import CraneState

from .simulator import CraneSimulator

TRUTH_FIELDS = ("trolley", "trolley_velocity", "bridge", "bridge_velocity", "rope_length", "rope_rate",
                "sway_x", "sway_y", "sway_x_rate", "sway_y_rate", "twist", "payload_mass",
                "load_sway_x", "load_sway_y", "load_sway_x_rate", "load_sway_y_rate")


IMU_CDR, JOINTS_CDR, TRUTH_CDR, CLOCK_CDR = Codec(Imu), Codec(JointState), Codec(CraneState), Codec(Clock)
_GYRO, _ACCEL = IMU_CDR.names.index("angular_velocity.x"), IMU_CDR.names.index("linear_acceleration.x")
_TRUTH_AT = {n: TRUTH_CDR.names.index(n) for n in TRUTH_FIELDS}
_HAS_LOAD = TRUTH_CDR.names.index("has_load_pendulum")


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
        self._markers: tuple[MarkerArray, float] | None = None  #: built at the first markers() call
        self._imu_values = IMU_CDR.flatten(self._imu)  # templates of the serialized forms: stamps and readings
        self._truth_values = TRUTH_CDR.flatten(self._truth)  # are filled in per message

    # ---- serialized (what sim_node publishes) ------------------------------------------------------------
    def imu_bytes(self, sample) -> bytes:
        v = self._imu_values
        v[0], v[1] = divmod(stamp_ns(sample.stamp), NS)
        v[_GYRO:_GYRO + 3] = sample.gyro
        v[_ACCEL:_ACCEL + 3] = sample.accel
        return IMU_CDR.encode(v)

    def joints_bytes(self, t: float) -> bytes:
        readings = self.sim.joints()
        names = self._joints.name
        return JOINTS_CDR.encode([*divmod(stamp_ns(t), NS), "", names, [readings[a].position for a in names],
                                  [readings[a].velocity for a in names], []])

    def truth_bytes(self, t: float) -> bytes:
        s = self.sim.truth()
        v = self._truth_values
        v[0], v[1] = divmod(stamp_ns(t), NS)
        for name, i in _TRUTH_AT.items():
            if name in s:
                v[i] = float(s[name])
        v[_HAS_LOAD] = "load_sway_x" in s
        return TRUTH_CDR.encode(v)

    @staticmethod
    def clock_bytes(t: float) -> bytes:
        return CLOCK_CDR.encode(divmod(stamp_ns(t), NS))

    # ---- message objects ---------------------------------------------------------------------------------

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
        """The crane as markers: built once (the shapes), the poses and points refilled per call."""
        g = self.sim.geometry()
        if self._markers is None:
            self._markers = self._build_markers("load" in g)
        arr, size = self._markers
        by_ns = {m.ns: m for m in arr.markers}
        tr, hook = g["trolley"], g["hook"]
        load = g.get("load", hook)
        for m in arr.markers:
            m.header.stamp = stamp
        _set(by_ns["girder"].pose.position, None, tr[1], None)
        _set(by_ns["trolley"].pose.position, tr[0], tr[1], 0.0)
        _set(by_ns["rope"].points[0], tr[0], tr[1], 0.0)
        _set(by_ns["rope"].points[1], hook[0], hook[1], hook[2])
        _set(by_ns["hook"].pose.position, hook[0], hook[1], hook[2])
        if "sling" in by_ns:
            _set(by_ns["sling"].points[0], hook[0], hook[1], hook[2])
            _set(by_ns["sling"].points[1], load[0], load[1], load[2])
        _set(by_ns["load"].pose.position, load[0], load[1], float(load[2]) - size)
        return arr

    def _build_markers(self, with_load: bool) -> tuple[MarkerArray, float]:
        c = self.sim.crane
        lim = c.trolley.limits
        arr = MarkerArray()

        def marker(mid: int, ns: str, kind: int, scale, rgba) -> Marker:
            m = Marker()
            m.header.frame_id = self.world_frame
            m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
            m.pose.orientation.w = 1.0
            m.scale.x, m.scale.y, m.scale.z = scale
            m.color.r, m.color.g, m.color.b, m.color.a = rgba
            arr.markers.append(m)
            return m

        size = max(0.05, 0.05 * c.rope.length)
        girder = marker(0, "girder", Marker.CUBE, (lim.position_max - lim.position_min, size / 2, size / 2),
                        (0.5, 0.5, 0.5, 1.0))
        girder.pose.position = Point(x=(lim.position_max + lim.position_min) / 2, y=0.0, z=size / 2)
        marker(1, "trolley", Marker.CUBE, (size * 2, size * 1.5, size), (0.9, 0.6, 0.1, 1.0))
        marker(2, "rope", Marker.LINE_STRIP, (size / 10, 0.0, 0.0), (0.1, 0.1, 0.1, 1.0)).points = [Point(), Point()]
        marker(3, "hook", Marker.SPHERE, (size, size, size), (0.8, 0.1, 0.1, 1.0))
        if with_load:
            sling = marker(5, "sling", Marker.LINE_STRIP, (size / 10, 0.0, 0.0), (0.1, 0.1, 0.1, 1.0))
            sling.points = [Point(), Point()]
        marker(4, "load", Marker.CUBE, (size * 2, size * 2, size * 1.5), (0.1, 0.3, 0.8, 1.0))
        return arr, size


def _set(point, x, y, z) -> None:
    """Set a geometry_msgs/Point's coordinates (None: keep that one)."""
    if x is not None:
        point.x = float(x)
    if y is not None:
        point.y = float(y)
    if z is not None:
        point.z = float(z)
