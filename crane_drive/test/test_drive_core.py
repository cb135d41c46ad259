"""The bridge core against a fake PLC link and an injected clock: lifecycle, control words, command handling,
ramp to zero, heartbeat, link loss with back-off, reset, IMU stamps."""
import math

import pytest

from crane_drive import registers as R
from crane_drive.core import AxisSpec, BridgeConfig, BridgeCore
from crane_drive.imu_clock import ImuClock
from crane_drive.link import LinkError

TROLLEY = AxisSpec("trolley", 0.5, 0.5)


class FakePlc:
    """Registers per unit; the axis answers as a drive that follows its reference at once."""

    def __init__(self, rated=0.5, action=R.CommLossAction.RAMP_TRIP, imu_rate=100.0):
        self.regs = {1: [0] * 40, R.IMU_UNIT: [0] * 130}
        a = self.regs[1]
        a[10] = int(R.StatusWord.READY_TO_SWITCH_ON | R.StatusWord.REMOTE)
        a[16], a[17], a[18] = int(action), 200, int(round(rated * 1000))
        imu = self.regs[R.IMU_UNIT]
        imu[14] = int(imu_rate * 10)
        imu[15], imu[16] = R.float_to_words(1e-4)
        imu[17], imu[18] = R.float_to_words(2e-6)
        self.writes: list[tuple[int, list[int]]] = []
        self.fail: LinkError | None = None
        self.connects = 0
        self.requests = 0
        self.fifo: list[list[int]] = []
        self.clock: list[float] | None = None  #: the bridge's clock: LATCH_TIME = its ms, sample_age before now
        self.sample_age = 0.0

    # Link protocol
    def connect(self):
        self.connects += 1
        if self.fail is not None:
            raise self.fail

    def close(self):
        pass

    def transact(self, unit, write_address, values, read_address, count):
        if self.fail is not None:
            raise self.fail
        self.requests += 1
        if unit != R.IMAGE_UNIT:
            self._write(unit, write_address, values)
            return self.regs[unit][read_address:read_address + count]
        for off, u, a, n in R.image_spans(write_address, len(values)):  # the image: the units' registers
            if u in self.regs:
                self._write(u, a, values[off:off + n])
        return [w for _, u, a, n in R.image_spans(read_address, count)
                for w in (self.regs[u][a:a + n] if u in self.regs else [0] * n)]

    def _write(self, unit, write_address, values):
        r = self.regs[unit]
        r[write_address:write_address + len(values)] = list(values)
        self.writes.append((unit, list(values)))
        if unit == 1:
            r[11] = r[1]  # actual speed = reference
            r[15] = r[2]
            if self.clock is not None:
                r[19] = R.time_to_word(self.clock[0] - self.sample_age)
        else:
            ack = r[0]
            self.fifo = [s for s in self.fifo if R.counter_after(s[0], ack)]
            r[12] = len(self.fifo)
            window = [w for s in self.fifo[:R.FIFO_WINDOW] for w in s]
            r[20:20 + len(window)] = window

    def push_imu(self, n):
        newest = self.regs[R.IMU_UNIT][11]
        for _ in range(n):
            newest = (newest + 1) & 0xFFFF
            self.fifo.append(R.encode_imu_sample(newest, (0.0, 0.0, 9.81), (0.0, 0.01, 0.0)))
        self.regs[R.IMU_UNIT][11] = newest

    def axis_writes(self):
        return [v for u, v in self.writes if u == 1]


def make(plc=None, **kw):
    plc = plc or FakePlc()
    clock = [1000.0]
    plc.clock = clock
    core = BridgeCore(BridgeConfig(axes=(TROLLEY,), **kw), plc, lambda: clock[0])
    return core, plc, clock


def test_configure_refuses_a_drive_without_a_stopping_comm_loss_action_and_a_wrong_rated_speed():
    core, _, _ = make(FakePlc(action=R.CommLossAction.NONE))
    ok, msg = core.configure(0.0)
    assert not ok and "COMM_LOSS_ACTION is NONE" in msg and core.state == "unconfigured"
    core, _, _ = make(FakePlc(rated=0.67))
    ok, msg = core.configure(0.0)
    assert not ok and "RATED_SPEED is 0.67 m/s, the crane's max_velocity 0.5 m/s" in msg
    core, _, _ = make(FakePlc(action=R.CommLossAction.NONE), require_safe_comm_loss=False)
    assert core.configure(0.0)[0]


def test_control_word_follows_the_lifecycle_and_deactivate_ramps_down_first():
    core, plc, _ = make()
    assert core.configure(0.0)[0]
    core.cycle(0.04)
    assert plc.axis_writes()[-1][0] == int(R.ControlWord.ON | R.ControlWord.OFF2_N | R.ControlWord.OFF3_N)
    assert core.on_cmd(True, {"trolley": 0.2}, 0.05, 0.05).startswith("bridge inactive")
    assert core.counters.refused_inactive == 1
    assert core.activate(0.08)[0]
    t = 0.08
    for _ in range(5):
        t += 0.04
        assert core.on_cmd(True, {"trolley": 0.4}, t, t) == ""
        res = core.cycle(t)
    assert plc.axis_writes()[-1][0] == R.ControlWord.enabled()
    assert R.ref_to_speed(plc.axis_writes()[-1][1], 0.5) == pytest.approx(0.4)
    assert res.axes["trolley"].velocity == pytest.approx(0.4)
    assert core.deactivate(t)[0]
    refs, words = [], []
    for _ in range(30):
        t += 0.04
        core.cycle(t)
        refs.append(R.ref_to_speed(plc.axis_writes()[-1][1], 0.5))
        words.append(plc.axis_writes()[-1][0])
    # ramp at max_acceleration 0.5 m/s² over 0.04 s cycles: 0.02 m/s per cycle, 20 cycles to zero
    assert refs[0] == pytest.approx(0.38, abs=1e-4) and refs[19] == pytest.approx(0.0, abs=1e-4)
    assert all(w == R.ControlWord.enabled() for w in words[:20])  # RUN held while ramping down
    assert words[-1] & R.ControlWord.RUN == 0  # then disabled


def test_commands_refused_clamped_dropped_counted_and_no_cmd_ramps_to_zero():
    core, plc, _ = make(cmd_timeout_s=0.2)
    core.configure(0.0)
    core.activate(0.0)
    assert "velocity mode" in core.on_cmd(False, {"trolley": 1.0}, 0.0, 0.0)
    assert "non-finite value trolley = nan" in core.on_cmd(True, {"trolley": math.nan}, 0.0, 0.0)
    assert "old" in core.on_cmd(True, {"trolley": 0.1}, 0.0, 0.5)  # stamp 0.5 s old
    assert core.on_cmd(True, {"trolley": 3.0}, 1.0, 1.0) == ""  # clamped to rated 0.5
    c = core.counters
    assert (c.refused_mode, c.refused_nonfinite, c.stale_dropped, c.clamped) == (1, 1, 1, 1)
    core.cycle(1.04)
    assert R.from_s16(plc.axis_writes()[-1][1]) == 20000
    refs = []
    t = 1.04
    for _ in range(40):  # no further cmd: after cmd_timeout_s the reference ramps down at 0.5 m/s²
        t += 0.04
        core.cycle(t)
        refs.append(R.ref_to_speed(plc.axis_writes()[-1][1], 0.5))
    assert refs[2] == pytest.approx(0.5)  # t = 1.16: still within 0.2 s of the cmd
    assert refs[4] < 0.5 and refs[-1] == 0.0
    steps = [a - b for a, b in zip(refs, refs[1:]) if a > 0]
    assert max(steps) == pytest.approx(0.02, abs=1e-4)


@pytest.mark.parametrize("layout", ["image", "units"])
def test_heartbeat_changes_every_cycle_in_one_request_of_the_image(layout):
    core, plc, _ = make(layout=layout)
    core.configure(0.0)
    n = plc.requests
    for k in range(5):
        plc.push_imu(4)
        core.cycle(0.04 * (k + 1))
    beats = [w[2] for w in plc.axis_writes()[1:]]
    assert len(set(beats)) == len(beats) == 5
    assert plc.requests - n == 5 * (1 if layout == "image" else 2)  # units: the trolley's, the IMU's


def test_a_bad_layout_is_refused():
    with pytest.raises(ValueError, match="layout: 'plc' is not one of image, units"):
        BridgeConfig(axes=(TROLLEY,), layout="plc")


def test_link_loss_backs_off_and_reconnects():
    core, plc, _ = make(reconnect_min_s=0.1, reconnect_max_s=0.4)
    core.configure(0.0)
    core.activate(0.0)
    core.on_cmd(True, {"trolley": 0.3}, 0.0, 0.0)
    plc.fail = LinkError("connect", "unit 1: connection lost")
    assert not core.cycle(0.04).ok and "connection lost" in core.last_error
    attempts = []
    t = 0.04
    while t < 1.5:
        t += 0.01
        n = plc.connects
        core.cycle(t)
        if plc.connects > n:
            attempts.append(round(t, 2))
    gaps = [b - a for a, b in zip([0.04] + attempts, attempts)]
    assert gaps[:4] == pytest.approx([0.1, 0.2, 0.4, 0.4], abs=0.011)
    plc.fail = None
    t += 0.5
    res = core.cycle(t)
    assert res.ok and core.counters.reconnects == 1 and core.link_up
    assert R.from_s16(plc.axis_writes()[-1][1]) == 0  # the old cmd is stale: ramped from standstill


def test_a_trip_clears_run_reports_the_fault_and_needs_a_reset():
    core, plc, _ = make()
    core.configure(0.0)
    core.activate(0.0)
    plc.regs[1][10] = int(R.StatusWord.TRIPPED | R.StatusWord.REMOTE)
    plc.regs[1][14] = int(R.FaultCode.END_STOP)
    res = core.cycle(0.04)
    assert res.axes["trolley"].status_text() == "tripped: fault 2 end stop" and core.counters.trips == 1
    core.on_cmd(True, {"trolley": 0.3}, 0.05, 0.05)
    core.cycle(0.08)
    assert plc.axis_writes()[-1][0] & R.ControlWord.RUN == 0 and plc.axis_writes()[-1][1] == 0
    ok, msg = core.request_reset()
    assert ok and "trolley (tripped: fault 2 end stop)" in msg
    core.cycle(0.12)
    assert plc.axis_writes()[-1][0] & R.ControlWord.RESET
    plc.regs[1][10], plc.regs[1][14] = int(R.StatusWord.READY | R.StatusWord.REMOTE), 0
    core.cycle(0.16)
    assert not plc.axis_writes()[-1][0] & R.ControlWord.RESET  # one cycle: a rising edge
    core.cycle(0.2)
    assert plc.axis_writes()[-1][0] == R.ControlWord.enabled()


@pytest.mark.parametrize("layout", ["image", "units"])
def test_imu_fifo_drained_and_stamped_at_the_imu_rate(layout):
    core, plc, clock = make(layout=layout)
    core.configure(0.0)
    got = []
    t = 0.0
    for k in range(30):
        t += 0.04
        clock[0] = t
        plc.push_imu(4 if k != 10 else 40)  # one burst longer than a FIFO window
        got += core.cycle(t).imu
    assert len(got) == 30 * 4 + 36
    stamps = [s.stamp for s in got]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    assert all(s <= t + 1e-9 for s in stamps)
    assert got[0].accel == (0.0, 0.0, 9.81) and got[0].gyro[1] == pytest.approx(0.01)


def test_imu_clock_follows_the_earliest_arrival_and_limits_the_lag():
    clk = ImuClock(100.0, max_lag_s=0.1)
    assert clk.stamps([1, 2, 3, 4], 10.05) == pytest.approx([10.02, 10.03, 10.04, 10.05])
    # next read arrives early relative to the anchor: the anchor moves back to it
    assert clk.stamps([5, 6, 7, 8], 10.085)[-1] == pytest.approx(10.085)
    # the counter wraps through 0 without a jump
    clk2 = ImuClock(100.0, 0.1)
    s = clk2.stamps([65534, 65535, 0, 1], 5.0)
    assert s == pytest.approx([4.97, 4.98, 4.99, 5.0])
    # a reader that stalled 1 s (one late read of a backlog): the samples keep their own time
    s = clk2.stamps([2, 3], 6.0)
    assert s == pytest.approx([5.01, 5.02])
    # an IMU 10 % slower than nominal (every read later than predicted): once a whole window of reads is more
    # than max_lag_s late, the lag is held at max_lag_s
    clk3 = ImuClock(100.0, 0.1, window=5)
    t, n = 0.0, 0
    lags = []
    for _ in range(40):
        t += 0.04
        n += 4 * 0.9  # 3.6 samples per 40 ms
        lags.append(t - clk3.stamps([int(n)], t)[-1])
    assert max(lags) <= 0.1 + 5 * 0.04 * 0.1 + 0.011 and lags[-1] >= 0.1 - 0.011  # held, not growing


def test_joint_readings_are_stamped_with_the_plc_sample_time_by_the_earliest_arrival():
    """The PLC latched the encoders ``sample_age`` before the read: the stamp is that instant (after the first
    young sample has anchored the millisecond counter), never later than the read, and strictly increasing."""
    core, plc, clock = make()
    assert core.configure(clock[0])[0] and core.activate(clock[0])[0]
    errors, stamps = [], []
    for age in (0.009, 0.004, 0.0, 0.007, 0.002, 0.009, 0.0005, 0.006):
        clock[0] += 0.04
        plc.sample_age = age
        res = core.cycle(clock[0])
        assert res.ok and res.read_time <= clock[0]
        errors.append(res.read_time - (clock[0] - age))
        stamps.append(res.read_time)
    assert errors[0] == pytest.approx(0.009, abs=1e-6)  # the first read anchors at its arrival: 9 ms late
    assert errors[1] == pytest.approx(0.004, abs=6e-4)  # a younger sample moves the anchor back
    assert max(abs(e) for e in errors[2:]) <= 6e-4  # from the youngest (age 0) on: the sample time, to the ms
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
