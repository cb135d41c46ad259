"""The simulated crane PLC: crane_sim's :class:`~crane_sim.simulator.CraneSimulator` behind the register map of
:mod:`crane_drive.registers` (ROS-free, no network; :mod:`crane_drive_sim.server` puts it on Modbus TCP).

Each :meth:`CranePlc.step` takes every axis's speed demand from its :class:`DriveChannel` (zero unless the control
word enables it and no fault is active), commands the plant in velocity mode — the crane description's drive model
(lag, acceleration ramp, speed quantiser, or the induction motor) does the rest — steps one control period,
supervises the trips and pushes the IMU samples into the FIFO. :meth:`advance_to` steps as many periods as wall
time requires (realtime). All access is serialised by one lock (the server thread reads and writes while the node
thread steps).
"""
from __future__ import annotations

import threading
from typing import Sequence

from crane_drive import registers as R
from crane_sim.simulator import CraneSimulator

from .drive_model import DriveChannel, DriveSettings, SampleFifo

ILLEGAL_DATA_ADDRESS = 2
SERVER_DEVICE_BUSY = 6

_warm: set[tuple[str, str]] = set()


def warm_up(sim: CraneSimulator) -> None:
    """Step a copy of the plant once (once per crane and model in this process): the first step of a model can
    take 0.2 s and more (the compiled backend is built), which would stall the PLC past the drives' comm-loss
    timeout while the bridge is already writing."""
    key = (sim.config.crane, sim.model_name)
    if key not in _warm:
        CraneSimulator(sim.config).step()
        _warm.add(key)


class CranePlc:
    def __init__(self, sim: CraneSimulator, comm_loss_action: R.CommLossAction = R.CommLossAction.RAMP_TRIP,
                 comm_loss_timeout_s: float = 0.2, overspeed_factor: float = 1.2, fifo_capacity: int = 256) -> None:
        warm_up(sim)
        self.sim = sim
        self.lock = threading.Lock()
        self.axes = tuple(a for a in sim.axes if a in R.AXIS_UNITS)
        self.units = {R.AXIS_UNITS[a]: a for a in self.axes}
        self.channels = {a: DriveChannel(DriveSettings(sim.crane.axis(a).limits.max_velocity, comm_loss_action,
                                                       comm_loss_timeout_s, overspeed_factor))
                         for a in self.axes}
        self.fifo = SampleFifo(fifo_capacity)
        self.local_control = False  #: the crane switched to its pendant: fieldbus writes refused (busy)
        self.trip_log: list[tuple[float, str, R.FaultCode]] = []  #: (sim t, axis, fault)
        self._speeds = {a: 0.0 for a in self.axes}
        self._positions = {a: 0.0 for a in self.axes}
        self._sample_t = 0.0  #: plant time of the latched speeds and positions (the LATCH_TIME register)
        self._acc_var, self._gyro_var = sim.imu_covariances()
        for s in sim.take_imu():  # the sample of t = 0, when there is one
            self.fifo.push(s.accel, s.gyro)
        self._readout()

    # ---- plant ---------------------------------------------------------------------------------------------
    def _readout(self) -> None:
        truth = self.sim.truth()
        joints = self.sim.joints()
        for a in self.axes:
            self._speeds[a] = float(truth["rope_rate" if a == "hoist" else f"{a}_velocity"])
            self._positions[a] = joints[a].position
        self._sample_t = self.sim.t

    def step(self, now: float) -> None:
        """One control period of the plant; ``now``: wall seconds of the comm-loss supervision."""
        with self.lock:
            self.sim.command("velocity", {a: ch.speed_demand() for a, ch in self.channels.items()})
            out = self.sim.step()
            for s in out.imu:
                self.fifo.push(s.accel, s.gyro)
            self._readout()
            for a, ch in self.channels.items():
                fault = ch.supervise(now, self._speeds[a], a in out.end_stop_hits)
                if fault is not None:
                    self.trip_log.append((self.sim.t, a, fault))

    # ---- registers -----------------------------------------------------------------------------------------
    def _axis_block(self, a: str) -> list[int]:
        ch = self.channels[a]
        v = self._speeds[a]
        hi, lo = R.position_to_words(self._positions[a])
        status = ch.status_word(v) & ~(0 if not self.local_control else int(R.StatusWord.REMOTE))
        read = [status, R.speed_to_ref(v, ch.s.rated_speed), hi, lo, int(ch.fault), ch.heartbeat or 0,
                int(ch.s.comm_loss_action), int(round(ch.s.comm_loss_timeout_s * 1000)),
                int(round(ch.s.rated_speed * 1000)), R.time_to_word(self._sample_t)]
        write = [ch.control, ch.ref_word, ch.heartbeat or 0]
        return write + [0] * (R.AXIS_READ_START - len(write)) + read

    def _imu_block(self) -> list[int]:
        f = self.fifo
        ah, al = R.float_to_words(self._acc_var)
        gh, gl = R.float_to_words(self._gyro_var)
        status = 1 | (2 if f.overflows else 0)
        head = [status, f.newest, len(f), f.overflows, int(round(self.sim.imu.rate * 10)), ah, al, gh, gl]
        head += [0] * (R.IMU_FIFO_START - R.IMU_READ_START - len(head))
        return [0] * R.IMU_READ_START + head + f.window()

    def _block(self, unit: int) -> list[int] | None:
        if unit in self.units:
            return self._axis_block(self.units[unit])
        if unit == R.IMU_UNIT:
            return self._imu_block()
        if unit in R.AXIS_UNITS.values():  # an image slot of an axis this crane does not have
            return [0] * (R.AXIS_READ_START + R.AXIS_READ_COUNT)
        return None

    def read(self, unit: int, address: int, count: int) -> list[int] | int:
        """Registers ``address`` .. ``address + count − 1`` of ``unit`` (a device, or the image unit), or a Modbus
        exception code."""
        with self.lock:
            if unit == R.IMAGE_UNIT:
                spans = R.image_spans(address, count)
                if spans is None:
                    return ILLEGAL_DATA_ADDRESS
                out: list[int] = []
                for _, u, a, n in spans:
                    out += self._block(u)[a:a + n]  # type: ignore[index]
                return out
            block = self._block(unit) if unit in self.units or unit == R.IMU_UNIT else None
            if block is None:
                return ILLEGAL_DATA_ADDRESS
            if address < 0 or count < 1 or address + count > len(block):
                return ILLEGAL_DATA_ADDRESS
            return block[address:address + count]

    def write(self, unit: int, address: int, values: Sequence[int], now: float) -> int | None:
        """Write the write block of ``unit`` (a device, or the image unit's write blocks); None, or a Modbus
        exception code (read-only register, pendant)."""
        with self.lock:
            if unit == R.IMAGE_UNIT:
                spans = R.image_spans(address, len(values))
                if spans is None or any(a >= R.AXIS_READ_START for _, _, a, _ in spans):
                    return ILLEGAL_DATA_ADDRESS
                if self.local_control:
                    return SERVER_DEVICE_BUSY
                for off, u, a, n in spans:
                    if u in self.units or u == R.IMU_UNIT:  # an absent axis's slot is ignored
                        self._write(u, a, values[off:off + n], now)
                return None
            if unit in self.units:
                limit = R.AXIS_WRITE_COUNT
            elif unit == R.IMU_UNIT:
                limit = R.IMU_WRITE_COUNT
            else:
                return ILLEGAL_DATA_ADDRESS
            if address < 0 or address + len(values) > limit:
                return ILLEGAL_DATA_ADDRESS
            if self.local_control:
                return SERVER_DEVICE_BUSY
            self._write(unit, address, values, now)
            return None

    def _write(self, unit: int, address: int, values: Sequence[int], now: float) -> None:
        if unit == R.IMU_UNIT:
            self.fifo.ack(int(values[0]))
        else:
            self.channels[self.units[unit]].write(address, [int(v) for v in values], now)
