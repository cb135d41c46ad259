"""vfd_sim's PLC without a network: the control-word state machine against crane_sim's plant, the drive model's
ramp and quantised reference, trips (end stop, overspeed, comm loss) and reset, the IMU FIFO."""
import pytest

from crane_drive import registers as R
from crane_drive_sim.drive_model import SampleFifo
from crane_drive_sim.plc import SERVER_DEVICE_BUSY, CranePlc
from crane_sim.simulator import CraneSimulator, SimConfig

ENABLED = R.ControlWord.enabled()
READY = int(R.ControlWord.ON | R.ControlWord.OFF2_N | R.ControlWord.OFF3_N)


def plc_for(crane="ornl_overhead", **kw):
    sim = CraneSimulator(SimConfig(crane=crane, control_period=0.01, imu_noise=False))
    return CranePlc(sim, **kw)


def speed(plc, unit=1):
    regs = plc.read(unit, 10, R.AXIS_READ_COUNT)
    return R.ref_to_speed(regs[1], plc.channels[plc.units[unit]].s.rated_speed), regs


def run(plc, seconds, control, ref_mps, t0=0.0, heartbeat=True):
    """Step the plant ``seconds`` writing the block every 10 ms (with a changing heartbeat)."""
    rated = plc.channels["trolley"].s.rated_speed
    t = t0
    for k in range(int(round(seconds / 0.01))):
        if heartbeat:
            assert plc.write(1, 0, [control, R.speed_to_ref(ref_mps, rated), (k + int(t0 * 100)) & 0xFFFF], t) is None
        plc.step(t)
        t += 0.01
    return t


def test_no_motion_unless_enabled_then_the_drive_ramps_at_its_acceleration_limit():
    plc = plc_for()  # ornl_overhead: ideal velocity drive, max_acceleration 1 m/s², rated 1 m/s
    t = run(plc, 0.5, READY, 0.8)  # ON but not RUN: reference ignored
    v, regs = speed(plc)
    assert v == 0.0 and regs[0] & R.StatusWord.RUNNING == 0 and regs[0] & R.StatusWord.READY
    t = run(plc, 0.4, ENABLED, 0.8, t)
    v, regs = speed(plc)
    assert v == pytest.approx(0.4, abs=0.011)  # 1 m/s² for 0.4 s
    t = run(plc, 0.6, ENABLED, 0.8, t)
    v, regs = speed(plc)
    assert v == pytest.approx(0.8, abs=1e-3) and regs[0] & R.StatusWord.AT_SETPOINT
    assert R.words_to_position(regs[2], regs[3]) > 0.3
    assert regs[8] == 1000 and regs[6] == R.CommLossAction.RAMP_TRIP and regs[7] == 200


def test_the_reference_is_quantised_to_rated_over_20000():
    plc = plc_for()
    run(plc, 1.0, ENABLED, 0.0)
    ch = plc.channels["trolley"]
    ch.write(1, [R.speed_to_ref(0.123456789, 1.0)], 1.0)
    assert ch.speed_demand() == pytest.approx(0.12345, abs=1e-12)  # 2469 counts of 1/20000 m/s


def test_comm_loss_ramps_to_zero_and_trips_after_0_2_s():
    plc = plc_for()
    t = run(plc, 1.2, ENABLED, 0.8)
    # the bridge dies: writes stop; the same block repeated without a heartbeat change counts as silence too
    t_lost = t
    stopped_at = tripped_at = None
    while t < t_lost + 2.0:
        plc.step(t)
        v, regs = speed(plc)
        if regs[0] & R.StatusWord.TRIPPED and tripped_at is None:
            assert regs[4] == R.FaultCode.COMM_LOSS
            tripped_at = t
        t += 0.01
        if abs(v) < 1e-3 and stopped_at is None:
            stopped_at = t
    # the last write was at t_lost - 0.01: the trip comes 0.2 s later (one 10 ms step of resolution)
    assert tripped_at - (t_lost - 0.01) == pytest.approx(0.2, abs=0.011)
    assert stopped_at is not None and stopped_at - t_lost <= 0.2 + 0.8 / 1.0 + 0.05  # timeout + ramp 0.8 m/s / 1 m/s²
    assert plc.trip_log[-1][1:] == ("trolley", R.FaultCode.COMM_LOSS)


def test_comm_loss_action_none_keeps_running_and_hold_is_reported():
    plc = plc_for(comm_loss_action=R.CommLossAction.NONE)
    t = run(plc, 1.0, ENABLED, 0.5)
    for _ in range(50):
        plc.step(t)
        t += 0.01
    v, regs = speed(plc)
    assert v == pytest.approx(0.5, abs=1e-3) and not regs[0] & R.StatusWord.TRIPPED
    assert regs[6] == R.CommLossAction.NONE  # what the bridge checks and refuses


def test_end_stop_trips_and_reset_clears():
    plc = plc_for("industrial_overhead_5t")  # trolley starts at 1 m, rail end at 0 m
    t = run(plc, 4.0, ENABLED, -0.5)
    v, regs = speed(plc)
    assert regs[0] & R.StatusWord.TRIPPED and regs[4] == R.FaultCode.END_STOP
    assert abs(v) < 0.05
    t = run(plc, 0.2, ENABLED, 0.3, t)  # RUN still set: a tripped drive does not move
    assert abs(speed(plc)[0]) < 0.05
    t = run(plc, 0.05, ENABLED | R.ControlWord.RESET, 0.3, t)  # rising edge of RESET
    t = run(plc, 1.0, ENABLED, 0.3, t)
    v, regs = speed(plc)
    assert not regs[0] & R.StatusWord.TRIPPED and regs[4] == 0 and v == pytest.approx(0.3, abs=0.01)


def test_overspeed_trips():
    plc = plc_for()
    run(plc, 0.5, ENABLED, 0.5)
    plc.sim.plant.set_state(trolley_rate=1.5)  # e.g. a runaway load: above 1.2 x rated 1 m/s
    plc.step(1.0)
    v, regs = speed(plc)
    assert regs[4] == R.FaultCode.OVERSPEED


def test_writes_outside_the_write_block_and_in_local_control_are_refused():
    plc = plc_for()
    assert plc.write(1, 10, [1], 0.0) == 2  # STATUS_WORD is read-only: ILLEGAL_DATA_ADDRESS
    assert plc.write(1, 2, [1, 2], 0.0) == 2  # past the write block
    assert plc.read(3, 10, 9) == 2  # no hoist on this crane
    assert plc.read(1, 10, 200) == 2
    plc.local_control = True
    assert plc.write(1, 0, [ENABLED], 0.0) == SERVER_DEVICE_BUSY
    assert not plc.read(1, 10, 1)[0] & R.StatusWord.REMOTE


def test_imu_fifo_keeps_every_sample_until_acknowledged():
    plc = plc_for()
    for k in range(10):
        plc.step(k * 0.01)
    regs = plc.read(R.IMU_UNIT, 10, R.IMU_READ_COUNT)
    assert regs[4] == 1000  # 100 Hz in 0.1 Hz counts
    assert regs[2] == regs[1] and 10 <= regs[1] <= 11  # 0.1 s at 100 Hz, all still in the FIFO
    c, a, g = R.decode_imu_sample(regs[10:17])
    assert c == 1 and a[2] == pytest.approx(10.0, abs=0.01)  # at rest: +g (ornl uses g = 10)
    assert R.words_to_float(regs[5], regs[6]) == pytest.approx(plc.sim.imu_covariances()[0], rel=1e-6)
    plc.write(R.IMU_UNIT, 0, [5], 0.1)
    regs = plc.read(R.IMU_UNIT, 10, R.IMU_READ_COUNT)
    assert regs[2] == regs[1] - 5 and regs[10] == 6  # 1..5 acknowledged and gone
    fifo = SampleFifo(4)
    for _ in range(6):
        fifo.push((0, 0, 0), (0, 0, 0))
    assert len(fifo) == 4 and fifo.overflows == 2 and fifo.window()[0] == 3


def test_the_plc_image_is_the_units_registers_in_one_block():
    """Unit 255 reads every device's write and read block side by side (README map) and its writes are the units'
    writes; a crane without a hoist reads zeros in the hoist's slot; the image's read registers are not writable."""
    plc = plc_for("industrial_overhead_5t")  # trolley + bridge, no hoist drive
    rated = {a: ch.s.rated_speed for a, ch in plc.channels.items()}
    words = [ENABLED, R.speed_to_ref(0.3, rated["trolley"]), 7, ENABLED, R.speed_to_ref(-0.2, rated["bridge"]), 7,
             99, 99, 99, 0]
    assert plc.write(R.IMAGE_UNIT, R.IMAGE_WRITE_START, words, 0.0) is None
    t = 0.0
    for k in range(100):
        t += 0.01
        words[2] = words[5] = (8 + k) & 0xFFFF
        assert plc.write(R.IMAGE_UNIT, R.IMAGE_WRITE_START, words, t) is None
        plc.step(t)
    assert speed(plc, 1)[0] == pytest.approx(0.3, abs=1e-3) and speed(plc, 2)[0] == pytest.approx(-0.2, abs=1e-3)
    image = plc.read(R.IMAGE_UNIT, 0, R.IMAGE_READ_START + R.IMAGE_READ_COUNT)
    for unit, axis in ((1, "trolley"), (2, "bridge")):
        at = R.IMAGE_AXIS_READ[axis]
        assert image[at:at + R.AXIS_READ_COUNT] == plc.read(unit, R.AXIS_READ_START, R.AXIS_READ_COUNT)
        at = R.IMAGE_AXIS_WRITE[axis]
        assert image[at:at + R.AXIS_WRITE_COUNT] == plc.read(unit, R.AXIS_WRITE_START, R.AXIS_WRITE_COUNT)
    hoist = R.IMAGE_AXIS_READ["hoist"]
    assert image[R.IMAGE_AXIS_WRITE["hoist"]:R.IMAGE_FIFO_ACK] == [0, 0, 0]  # the ignored writes of no drive
    assert image[hoist:hoist + R.AXIS_READ_COUNT] == [0] * R.AXIS_READ_COUNT
    imu = plc.read(R.IMU_UNIT, R.IMU_READ_START, R.IMU_READ_COUNT)
    assert image[R.IMAGE_IMU_READ_START:] == imu[:R.IMU_HEAD_COUNT + R.IMAGE_FIFO_WINDOW * R.IMU_SAMPLE_WORDS]
    assert imu[2] > R.IMAGE_FIFO_WINDOW  # 100 samples waiting: the image holds the oldest 12
    newest_12 = imu[R.IMU_HEAD_COUNT + 11 * R.IMU_SAMPLE_WORDS]
    assert plc.write(R.IMAGE_UNIT, R.IMAGE_FIFO_ACK, [newest_12], t) is None  # FIFO_ACK through the image
    assert plc.read(R.IMU_UNIT, R.IMU_READ_START, 3)[2] == imu[2] - 12
    assert plc.write(R.IMAGE_UNIT, R.IMAGE_READ_START, [0], t) == 2  # ILLEGAL_DATA_ADDRESS
    assert plc.read(R.IMAGE_UNIT, R.IMAGE_READ_START, R.IMAGE_READ_COUNT + 1) == 2
