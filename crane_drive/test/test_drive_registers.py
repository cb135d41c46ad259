"""The register map: scaling round trips, the stated 32-bit word order, IMU sample encoding, map consistency."""
import math

import pytest

from crane_drive import registers as R


def test_speed_scaling_is_20000_counts_at_rated_speed():
    assert R.speed_to_ref(0.5, 0.5) == 20000
    assert R.from_s16(R.speed_to_ref(-0.5, 0.5)) == -20000
    assert R.speed_to_ref(-0.5, 0.5) == 0x10000 - 20000  # two's complement on the wire
    for v in (0.0, 0.123456, -0.3333, 0.49999):
        back = R.ref_to_speed(R.speed_to_ref(v, 0.5), 0.5)
        assert abs(back - v) <= 0.5 / R.SPEED_SCALE / 2 + 1e-15  # half a count of rated/20000
    assert R.from_s16(R.speed_to_ref(10.0, 0.5)) == 32767  # saturates, never wraps to negative
    assert R.from_s16(R.speed_to_ref(-10.0, 0.5)) == -32767
    with pytest.raises(ValueError, match="not finite"):
        R.speed_to_ref(math.nan, 0.5)


def test_position_is_s32_high_word_first():
    assert R.position_to_words(65536 * R.POSITION_RESOLUTION) == (1, 0)  # bit 16 set: the high word is first
    assert R.position_to_words(-R.POSITION_RESOLUTION) == (0xFFFF, 0xFFFF)
    for x in (0.0, 1.23456, -5.0, 99.9999, 150000.0):
        back = R.words_to_position(*R.position_to_words(x))
        assert x - R.POSITION_RESOLUTION < back <= x + 1e-9  # floor, like an incremental encoder
    with pytest.raises(ValueError, match="32 bits"):
        R.position_to_words(1e6)


def test_float32_words_and_imu_samples():
    hi, lo = R.float_to_words(1.0)
    assert (hi, lo) == (0x3F80, 0x0000)  # IEEE-754 1.0 = 0x3F800000, high word first
    assert R.words_to_float(*R.float_to_words(2.5e-5)) == pytest.approx(2.5e-5, rel=1e-7)
    words = R.encode_imu_sample(70000, (0.1234, -9.81, 40.0), (0.01234, math.nan, -5.0))
    c, a, g = R.decode_imu_sample(words)
    assert c == 70000 & 0xFFFF
    assert a[0] == pytest.approx(0.123, abs=R.ACCEL_LSB / 2) and a[1] == pytest.approx(-9.81, abs=R.ACCEL_LSB)
    assert a[2] == pytest.approx(32.767)  # saturates at full scale
    assert g[0] == pytest.approx(0.0123, abs=R.GYRO_LSB) and math.isnan(g[1]) and g[2] == pytest.approx(-3.2767)


def test_counter_after_wraps():
    assert R.counter_after(1, 0) and R.counter_after(0, 65535) and R.counter_after(5, 65530)
    assert not R.counter_after(3, 3) and not R.counter_after(2, 3) and not R.counter_after(65530, 5)


def test_map_is_consistent():
    for device in ("axis", "imu"):
        used: set[int] = set()
        for r in (r for r in R.REGISTERS if r.device == device):
            span = set(range(r.address, r.address + r.words))
            assert not used & span, f"{device} {r.name} overlaps"
            used |= span
    assert R.IMU_READ_COUNT <= 125 and R.AXIS_READ_COUNT <= 125  # Modbus limit of one read
    assert R.register("axis", "LATCH_TIME").address == R.AXIS_READ_START + R.AXIS_READ_COUNT - 1
    last = R.register("imu", f"SAMPLE_{R.FIFO_WINDOW - 1}_WZ").address
    assert last == R.IMU_READ_START + R.IMU_READ_COUNT - 1
    assert R.ControlWord.enabled() == 0b1111
    md = R.markdown()
    assert "| 1, 2, 3 (trolley/bridge/hoist) | 12–13 | `POSITION` | m |" in md


def test_the_plc_image_maps_every_device_block_once_within_one_request():
    pieces = R.IMAGE_PIECES
    assert [p.address for p in pieces] == [0, 3, 6, 9, 10, 20, 30, 40]  # contiguous: no gaps, no overlaps
    assert all(a.address + a.words == b.address for a, b in zip(pieces, pieces[1:]))
    assert R.IMAGE_WRITE_COUNT == 10 and R.IMAGE_READ_START == 10 and R.IMAGE_READ_COUNT == 124 <= 125
    assert R.IMAGE_READ_COUNT == 3 * R.AXIS_READ_COUNT + R.IMU_HEAD_COUNT + 12 * R.IMU_SAMPLE_WORDS
    # POSITION of the bridge (unit 2, registers 12-13) is at image 22-23; a range across pieces splits
    assert R.image_spans(22, 2) == [(0, 2, 12, 2)]
    assert R.image_spans(8, 3) == [(0, 3, 2, 1), (1, 4, 0, 1), (2, 1, 10, 1)]
    assert R.image_spans(130, 10) is None and R.image_spans(0, 0) is None
    assert "| 255 (PLC image) | 9 | `FIFO_ACK` | | unit 4 (hook IMU) 0 | W |" in R.markdown()
