"""The crane PLC's Modbus register map — the one table both ends use (ROS-free, no pymodbus).

One Modbus unit id per axis drive (trolley 1, bridge 2, hoist 3) and one for the hook IMU (4), as a PLC that
aggregates the crane's drives and sensors exposes them. Every register is a 16-bit holding register (function
codes 3, 6, 16 and 23), addresses 0-based as on the wire. Each device has a *write block* (what the bridge writes
every cycle) and a *read block* (what it reads back), so one cycle is one Read/Write Multiple Registers request
(function 23: the write is applied before the read) per device.

Drive profile (the PROFIdrive/ABB fieldbus profile reduced to what a crane bridge needs): control word bits ON
(OFF1 released), OFF2 released (no coast stop), OFF3 released (no quick stop), RUN (enable operation) and RESET
(fault acknowledge on the rising edge); status word bits READY_TO_SWITCH_ON, READY, RUNNING, TRIPPED, AT_SETPOINT,
REMOTE. Speeds are signed 16-bit integers with ``SPEED_SCALE`` = 20000 = the axis's rated speed (ABB ACS880's
fieldbus convention; the rated speed is the crane description's ``limits.max_velocity`` and the drive reports its
own in ``RATED_SPEED`` so the bridge can refuse a mismatch). Positions are signed 32-bit counts of
``POSITION_RESOLUTION`` m, **high word first** (the word at the lower address holds bits 31..16, "big-endian
word order", Modbus's own byte order inside each word).

**The PLC image** (unit ``IMAGE_UNIT`` = 255, "the PLC itself" of Modbus TCP): the same registers again, every
device's write block and read block side by side (:data:`IMAGE_PIECES`), so one cycle is *one* function-23
request for all drives and the hook IMU (its FIFO window is ``IMAGE_FIFO_WINDOW`` = 12 samples there: the read
stays within 125 registers). The per-device units stay for a gateway that exposes only them.

The README's table is :func:`markdown` of :data:`REGISTERS` and :data:`IMAGE_PIECES` (a test keeps them equal).
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from enum import IntEnum, IntFlag
from typing import Sequence

#: Modbus unit ids
AXIS_UNITS: dict[str, int] = {"trolley": 1, "bridge": 2, "hoist": 3}
IMU_UNIT = 4

SPEED_SCALE = 20000  #: speed reference / actual speed integer of the rated speed (ACS880 convention)
POSITION_RESOLUTION = 1e-4  #: m per encoder count in the POSITION registers
LATCH_TIME_LSB = 1e-3  #: s per count of LATCH_TIME (the PLC's millisecond clock, u16, wraps every 65.536 s)
ACCEL_LSB = 1e-3  #: m/s² per count of the IMU specific-force registers (±32.767 m/s²)
GYRO_LSB = 1e-4  #: rad/s per count of the IMU angular-rate registers (±3.2767 rad/s)
INVALID_SAMPLE = -32768  #: an IMU value register holding this is "no valid value" (NaN on the ROS side)
FIFO_WINDOW = 15  #: IMU samples one read returns (7 registers each: the read block stays within 125 registers)
IMU_SAMPLE_WORDS = 7  #: counter, fx, fy, fz, wx, wy, wz


class ControlWord(IntFlag):
    """Axis control word bits (written by the bridge)."""

    ON = 1 << 0  #: 1 = OFF1 released (0: stop along the ramp, then switch off)
    OFF2_N = 1 << 1  #: 1 = no coast stop (0: coast stop)
    OFF3_N = 1 << 2  #: 1 = no quick stop (0: quick stop)
    RUN = 1 << 3  #: enable operation: follow the speed reference
    RESET = 1 << 7  #: fault acknowledge on the rising edge

    @classmethod
    def enabled(cls) -> int:
        return int(cls.ON | cls.OFF2_N | cls.OFF3_N | cls.RUN)


class StatusWord(IntFlag):
    """Axis status word bits (read by the bridge)."""

    READY_TO_SWITCH_ON = 1 << 0
    READY = 1 << 1  #: switched on, ready to operate
    RUNNING = 1 << 2  #: operation enabled: following the reference
    TRIPPED = 1 << 3  #: a fault is active (FAULT_CODE says which); needs RESET
    AT_SETPOINT = 1 << 8  #: actual speed within 1 % of rated of the reference
    REMOTE = 1 << 9  #: the drive takes its commands from the fieldbus


class FaultCode(IntEnum):
    """FAULT_CODE values (0 = none)."""

    NONE = 0
    COMM_LOSS = 1  #: no heartbeat change for the comm-loss timeout while running
    END_STOP = 2  #: the axis ran into its end stop (rail buffer / limit switch)
    OVERSPEED = 3  #: |actual speed| above the overspeed limit
    EXTERNAL = 4  #: any other drive fault


class CommLossAction(IntEnum):
    """COMM_LOSS_ACTION values: what the drive does when the fieldbus goes silent."""

    NONE = 0  #: keep going (the default of many drives — the bridge refuses to run with it)
    RAMP_TRIP = 1  #: ramp to zero and trip with COMM_LOSS
    TRIP = 2  #: trip at once (coast / brake)
    HOLD_SPEED = 3  #: keep the last speed (the bridge refuses to run with it)


SAFE_COMM_LOSS_ACTIONS = (CommLossAction.RAMP_TRIP, CommLossAction.TRIP)


@dataclass(frozen=True)
class Register:
    """One register (or a 32-bit pair: ``words`` = 2) of a device."""

    device: str  #: "axis" (each of the units 1..3) or "imu" (unit 4)
    address: int
    name: str
    unit: str
    scaling: str
    access: str  #: "W" written by the bridge every cycle, "R" read, "R/W" readable and writable
    words: int = 1
    signed: bool = False


def _imu_fifo() -> list[Register]:
    out = []
    for k in range(FIFO_WINDOW):
        base = IMU_FIFO_START + k * IMU_SAMPLE_WORDS
        out.append(Register("imu", base, f"SAMPLE_{k}_COUNTER", "–", "sample counter (u16, wraps)", "R"))
        for j, (axis, kind) in enumerate((("X", "F"), ("Y", "F"), ("Z", "F"), ("X", "W"), ("Y", "W"), ("Z", "W"))):
            if kind == "F":
                out.append(Register("imu", base + 1 + j, f"SAMPLE_{k}_F{axis}", "m/s²",
                                    f"{ACCEL_LSB:g} per count; {INVALID_SAMPLE} = invalid", "R", signed=True))
            else:
                out.append(Register("imu", base + 1 + j, f"SAMPLE_{k}_W{axis}", "rad/s",
                                    f"{GYRO_LSB:g} per count; {INVALID_SAMPLE} = invalid", "R", signed=True))
    return out


AXIS_WRITE_START, AXIS_READ_START = 0, 10
IMU_WRITE_START, IMU_READ_START, IMU_FIFO_START = 0, 10, 20

#: the map: axis units 1..3 share the axis layout
REGISTERS: tuple[Register, ...] = (
    Register("axis", 0, "CONTROL_WORD", "–", "bits: 0 ON, 1 OFF2_N, 2 OFF3_N, 3 RUN, 7 RESET (edge)", "W"),
    Register("axis", 1, "SPEED_REF", "m/s", f"{SPEED_SCALE} = rated speed (s16)", "W", signed=True),
    Register("axis", 2, "HEARTBEAT", "–", "changes every bridge cycle (u16 counter)", "W"),
    Register("axis", 10, "STATUS_WORD", "–", "bits: 0 READY_TO_SWITCH_ON, 1 READY, 2 RUNNING, 3 TRIPPED, "
             "8 AT_SETPOINT, 9 REMOTE", "R"),
    Register("axis", 11, "ACTUAL_SPEED", "m/s", f"{SPEED_SCALE} = rated speed (s16)", "R", signed=True),
    Register("axis", 12, "POSITION", "m", f"{POSITION_RESOLUTION:g} m per count (s32, high word first)", "R",
             words=2, signed=True),
    Register("axis", 14, "FAULT_CODE", "–", "0 none, 1 comm loss, 2 end stop, 3 overspeed, 4 external", "R"),
    Register("axis", 15, "HEARTBEAT_ECHO", "–", "the last HEARTBEAT the drive received", "R"),
    Register("axis", 16, "COMM_LOSS_ACTION", "–", "0 none, 1 ramp to zero + trip, 2 trip, 3 hold speed "
             "(drive setting)", "R"),
    Register("axis", 17, "COMM_LOSS_TIMEOUT", "s", "1 ms per count (drive setting)", "R"),
    Register("axis", 18, "RATED_SPEED", "m/s", "1 mm/s per count (drive setting)", "R"),
    Register("axis", 19, "LATCH_TIME", "s", "PLC clock when POSITION and ACTUAL_SPEED were latched: 1 ms per "
             "count (u16, wraps)", "R"),
    Register("imu", 0, "FIFO_ACK", "–", "counter of the last sample received; the FIFO drops it and older", "W"),
    Register("imu", 10, "IMU_STATUS", "–", "bits: 0 OK, 1 FIFO overflowed since start", "R"),
    Register("imu", 11, "NEWEST_COUNTER", "–", "counter of the newest sample (u16, wraps; first sample 1)", "R"),
    Register("imu", 12, "FIFO_COUNT", "–", "samples after FIFO_ACK still in the FIFO", "R"),
    Register("imu", 13, "FIFO_OVERFLOWS", "–", "samples lost to a full FIFO (u16, wraps)", "R"),
    Register("imu", 14, "SAMPLE_RATE", "Hz", "0.1 Hz per count", "R"),
    Register("imu", 15, "ACCEL_VARIANCE", "(m/s²)²", "IEEE-754 float32, high word first", "R", words=2),
    Register("imu", 17, "GYRO_VARIANCE", "(rad/s)²", "IEEE-754 float32, high word first", "R", words=2),
    *_imu_fifo(),
)

AXIS_WRITE_COUNT = 3
AXIS_READ_COUNT = 10  #: STATUS_WORD .. LATCH_TIME
IMU_WRITE_COUNT = 1
IMU_READ_COUNT = IMU_FIFO_START - IMU_READ_START + FIFO_WINDOW * IMU_SAMPLE_WORDS  #: 115 (≤ 125 per request)
IMU_HEAD_COUNT = IMU_FIFO_START - IMU_READ_START  #: IMU_STATUS .. GYRO_VARIANCE + 1 spare: the FIFO follows

# ---- the PLC image: every device in one request --------------------------------------------------------------
IMAGE_UNIT = 255
IMAGE_FIFO_WINDOW = 12  #: IMU samples in the image's read block (10 + 3 x 10 + 10 + 12 x 7 = 134 ≤ 10 + 125)


@dataclass(frozen=True)
class ImagePiece:
    """``words`` registers of ``unit`` from ``unit_address`` on, at ``address`` of the image unit."""

    address: int
    unit: int
    unit_address: int
    words: int


def _image_pieces() -> tuple[ImagePiece, ...]:
    axes = list(AXIS_UNITS.values())  # slot k: unit k + 1 (a crane without the axis leaves its slot 0)
    write = [ImagePiece(k * AXIS_WRITE_COUNT, u, AXIS_WRITE_START, AXIS_WRITE_COUNT) for k, u in enumerate(axes)]
    write.append(ImagePiece(len(axes) * AXIS_WRITE_COUNT, IMU_UNIT, IMU_WRITE_START, IMU_WRITE_COUNT))
    start = write[-1].address + IMU_WRITE_COUNT
    read = [ImagePiece(start + k * AXIS_READ_COUNT, u, AXIS_READ_START, AXIS_READ_COUNT) for k, u in enumerate(axes)]
    read.append(ImagePiece(start + len(axes) * AXIS_READ_COUNT, IMU_UNIT, IMU_READ_START,
                           IMU_HEAD_COUNT + IMAGE_FIFO_WINDOW * IMU_SAMPLE_WORDS))
    return (*write, *read)


#: the image unit's layout: write blocks of units 1, 2, 3, 4, then their read blocks (unit 4's head + 12 samples)
IMAGE_PIECES: tuple[ImagePiece, ...] = _image_pieces()
IMAGE_WRITE_START = 0
IMAGE_WRITE_COUNT = IMAGE_PIECES[len(AXIS_UNITS)].address + IMU_WRITE_COUNT  #: 10
IMAGE_READ_START = IMAGE_WRITE_COUNT
IMAGE_READ_COUNT = IMAGE_PIECES[-1].address + IMAGE_PIECES[-1].words - IMAGE_READ_START  #: 124 (≤ 125)
IMAGE_AXIS_WRITE = {a: p.address for a, p in zip(AXIS_UNITS, IMAGE_PIECES)}  #: axis → its write block's address
IMAGE_AXIS_READ = {a: p.address for a, p in zip(AXIS_UNITS, IMAGE_PIECES[len(AXIS_UNITS) + 1:])}
IMAGE_FIFO_ACK = IMAGE_PIECES[len(AXIS_UNITS)].address  #: 9
IMAGE_IMU_READ_START = IMAGE_PIECES[-1].address  #: 40: unit 4's IMU_STATUS .., then the FIFO window


def image_spans(address: int, count: int) -> list[tuple[int, int, int, int]] | None:
    """The unit registers behind image registers ``address`` .. ``address + count − 1``: a list of (offset in the
    request, unit, unit address, words); None when a register of the range is not in the image."""
    out = []
    a, end = address, address + count
    for p in IMAGE_PIECES:
        if a >= end:
            break
        if p.address <= a < p.address + p.words:
            n = min(end, p.address + p.words) - a
            out.append((a - address, p.unit, p.unit_address + a - p.address, n))
            a += n
    return out if a == end and count > 0 else None


def register(device: str, name: str) -> Register:
    for r in REGISTERS:
        if r.device == device and r.name == name:
            return r
    raise KeyError(f"{device} register {name}")


def _span(address: int, words: int) -> str:
    return f"{address}–{address + words - 1}" if words > 1 else str(address)


def markdown() -> str:
    """The README table: address, device, name, unit, scaling, R/W (IMU FIFO samples 1.. elided), then the PLC
    image's pieces."""
    lines = ["| unit | address | name | unit | scaling | R/W |", "|---|---|---|---|---|---|"]
    for r in REGISTERS:
        if r.device == "imu" and r.address >= IMU_FIFO_START + IMU_SAMPLE_WORDS:  # FIFO samples 1..: one row
            continue
        unit_id = (f"{', '.join(str(u) for u in AXIS_UNITS.values())} ({'/'.join(AXIS_UNITS)})"
                   if r.device == "axis" else f"{IMU_UNIT} (hook IMU)")
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in (
            unit_id, _span(r.address, r.words), f"`{r.name}`", r.unit, r.scaling, r.access)) + " |")
    last = IMU_FIFO_START + FIFO_WINDOW * IMU_SAMPLE_WORDS - 1
    lines.append(f"| {IMU_UNIT} (hook IMU) | {IMU_FIFO_START + IMU_SAMPLE_WORDS}–{last} | `SAMPLE_1_*` … "
                 f"`SAMPLE_{FIFO_WINDOW - 1}_*` | | as SAMPLE_0, {IMU_SAMPLE_WORDS} registers each, oldest first | R |")
    names = {u: a for a, u in AXIS_UNITS.items()} | {IMU_UNIT: "hook IMU"}
    for p in IMAGE_PIECES:
        first = [r for r in REGISTERS if r.device == ("imu" if p.unit == IMU_UNIT else "axis")
                 and p.unit_address <= r.address < p.unit_address + p.words]
        if p.unit == IMU_UNIT and p.unit_address == IMU_READ_START:
            what = (f"`{first[0].name}` … `{register('imu', 'GYRO_VARIANCE').name}`, then `SAMPLE_0_*` … "
                    f"`SAMPLE_{IMAGE_FIFO_WINDOW - 1}_*`")
        else:
            what = f"`{first[0].name}` … `{first[-1].name}`" if len(first) > 1 else f"`{first[0].name}`"
        lines.append(f"| {IMAGE_UNIT} (PLC image) | {_span(p.address, p.words)} | {what} | | unit {p.unit} "
                     f"({names[p.unit]}) {_span(p.unit_address, p.words)} | {first[0].access} |")
    return "\n".join(lines)


# ---- scaling ---------------------------------------------------------------------------------------------------
def to_u16(value: int) -> int:
    """A signed integer as the 16-bit register value (two's complement); ValueError outside −32768..65535."""
    if not -32768 <= value <= 65535:
        raise ValueError(f"{value} does not fit a 16-bit register")
    return value & 0xFFFF


def from_s16(word: int) -> int:
    return word - 0x10000 if word & 0x8000 else word


def speed_to_ref(speed: float, rated: float) -> int:
    """m/s → the SPEED_REF register (s16, rounded, saturated at ±32767 counts); rated > 0 m/s."""
    if not math.isfinite(speed):
        raise ValueError(f"speed {speed} is not finite")
    counts = int(round(speed / rated * SPEED_SCALE))
    return to_u16(max(-32767, min(32767, counts)))


def ref_to_speed(word: int, rated: float) -> float:
    """The SPEED_REF / ACTUAL_SPEED register → m/s."""
    return from_s16(word) * rated / SPEED_SCALE


def position_to_words(position: float) -> tuple[int, int]:
    """m → (high, low) words of the s32 POSITION count (floor, like an incremental encoder)."""
    counts = math.floor(position / POSITION_RESOLUTION + 1e-9)
    if not -(2 ** 31) <= counts < 2 ** 31:
        raise ValueError(f"position {position} m does not fit 32 bits at {POSITION_RESOLUTION} m/count")
    u = counts & 0xFFFFFFFF
    return u >> 16, u & 0xFFFF


def words_to_position(high: int, low: int) -> float:
    u = (high << 16) | low
    return (u - (1 << 32) if u & 0x80000000 else u) * POSITION_RESOLUTION


def time_to_word(t: float) -> int:
    """s of the PLC clock → the LATCH_TIME register (ms, rounded, wrapping at 2^16)."""
    return int(round(t / LATCH_TIME_LSB)) & 0xFFFF


def float_to_words(value: float) -> tuple[int, int]:
    """IEEE-754 float32 → (high, low) words."""
    raw = struct.unpack(">I", struct.pack(">f", value))[0]
    return raw >> 16, raw & 0xFFFF


def words_to_float(high: int, low: int) -> float:
    return struct.unpack(">f", struct.pack(">I", (high << 16) | low))[0]


def _imu_value(x: float, lsb: float) -> int:
    if not math.isfinite(x):
        return to_u16(INVALID_SAMPLE)
    return to_u16(max(-32767, min(32767, int(round(x / lsb)))))


def _imu_decode(word: int, lsb: float) -> float:
    v = from_s16(word)
    return math.nan if v == INVALID_SAMPLE else v * lsb


def encode_imu_sample(counter: int, accel: Sequence[float], gyro: Sequence[float]) -> list[int]:
    """One FIFO entry: counter, specific force x/y/z, angular rate x/y/z (saturating; NaN → INVALID_SAMPLE)."""
    return [counter & 0xFFFF, *(_imu_value(float(a), ACCEL_LSB) for a in accel),
            *(_imu_value(float(w), GYRO_LSB) for w in gyro)]


def decode_imu_sample(words: Sequence[int]) -> tuple[int, tuple[float, float, float], tuple[float, float, float]]:
    """(counter, accel m/s², gyro rad/s) of one FIFO entry."""
    c = words[0]
    a = tuple(_imu_decode(w, ACCEL_LSB) for w in words[1:4])
    g = tuple(_imu_decode(w, GYRO_LSB) for w in words[4:7])
    return c, a, g  # type: ignore[return-value]


def counter_after(counter: int, ack: int) -> bool:
    """True when 16-bit ``counter`` comes after ``ack`` (wrapping; a half-range window)."""
    return 0 < (counter - ack) & 0xFFFF < 0x8000
