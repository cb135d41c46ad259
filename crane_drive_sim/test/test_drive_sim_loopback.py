"""drive_bridge's core against vfd_sim's PLC over real Modbus TCP on 127.0.0.1 (no DDS): the plant follows the
bridge's references, every IMU sample arrives, encoders match the truth; a Modbus exception is named; garbage
from the PLC is an error, garbage to the PLC does not stop it; an end-stop trip and its reset."""
import math
import socket
import threading
import time

import pytest

from crane_drive import registers as R
from crane_drive.bridge_node import axis_specs
from crane_drive.core import BridgeConfig, BridgeCore
from crane_drive.link import ModbusLink
from crane_drive_sim.plc import CranePlc
from crane_drive_sim.server import PlcServer
from crane_sim.simulator import CraneSimulator, SimConfig

CRANE = "industrial_overhead_5t"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def rig(request):
    """(sim, plc, bridge core, pushed IMU samples, port); ``request.param``: the bridge's layout (default image)."""
    sim = CraneSimulator(SimConfig(crane=CRANE, control_period=0.01, imu_noise=False))
    plc = CranePlc(sim)
    pushed = []
    push = plc.fifo.push
    plc.fifo.push = lambda a, g: (pushed.append((a, g)), push(a, g))
    port = free_port()
    server = PlcServer(plc, port)
    server.start()
    layout = getattr(request, "param", "image")
    core = BridgeCore(BridgeConfig(axis_specs(CRANE), layout=layout), ModbusLink("127.0.0.1", port, 0.5), time.time)
    yield sim, plc, core, pushed, port
    core.cleanup()
    server.stop()


def cycle(core, plc, t, cmd=None):
    """One 40 ms bridge cycle at bridge time t, then 40 ms of plant."""
    if cmd is not None:
        assert core.on_cmd(True, cmd, t, t) == ""
    res = core.cycle(t)
    for _ in range(4):
        plc.step(time.monotonic())
    return res


@pytest.mark.parametrize("rig", ["image", "units"], indirect=True)
def test_bridge_drives_the_plant_and_gets_every_imu_sample(rig):
    sim, plc, core, pushed, _ = rig
    ok, msg = core.configure(0.0)
    assert ok, msg
    assert core.imu_rate == 100.0 and core.imu_variances[0] == pytest.approx(sim.imu_covariances()[0], rel=1e-6)
    start = len(pushed)  # samples before configure are skipped (the bridge starts from the newest)
    assert core.activate(0.0)[0]
    imu, t = [], 0.0
    for _ in range(50):
        t += 0.04
        res = cycle(core, plc, t, {"trolley": 0.3, "bridge": -0.2})
        assert res.ok, res.error
        imu += res.imu
    truth = sim.truth()
    assert truth["trolley_velocity"] == pytest.approx(0.3, abs=2e-3)  # 50 ms lag + 0.5 m/s² ramp: settled
    assert truth["bridge_velocity"] == pytest.approx(-0.2, abs=2e-3)
    res = cycle(core, plc, t + 0.04, {"trolley": 0.3, "bridge": -0.2})
    imu += res.imu
    # encoders: the reading taken before the last 40 ms of plant
    assert res.axes["trolley"].velocity == pytest.approx(0.3, abs=2e-3)
    assert abs(res.axes["trolley"].position - (truth["trolley"])) < 2e-4
    # every sample the PLC pushed after configure reached the bridge, in order, values within one LSB
    # (but the 4 of the 40 ms of plant after the last read)
    assert len(imu) == len(pushed) - start - 4
    for got, (a, g) in zip(imu, pushed[start:]):
        assert max(abs(x - y) for x, y in zip(got.accel, a)) <= R.ACCEL_LSB / 2 + 1e-9
        assert max(abs(x - y) for x, y in zip(got.gyro, g)) <= R.GYRO_LSB / 2 + 1e-9
    assert all(b.stamp > a.stamp for a, b in zip(imu, imu[1:]))


def test_a_refused_write_is_named_with_its_modbus_exception(rig):
    _, plc, core, _, _ = rig
    assert core.configure(0.0)[0]
    plc.local_control = True  # the crane switched to its pendant: the PLC answers writes with exception 6
    res = core.cycle(0.04)
    assert not res.ok and not core.link_up
    assert "Modbus exception 6 SERVER_DEVICE_BUSY" in core.last_error and f"unit {R.IMAGE_UNIT}" in core.last_error
    plc.local_control = False
    t = 0.04
    while not core.link_up and t < 2:
        t += 0.04
        core.cycle(t)
    assert core.link_up and core.counters.reconnects == 1


def test_garbage_from_the_plc_is_an_error_not_a_crash():
    port = free_port()
    srv = socket.socket()
    srv.bind(("127.0.0.1", port))
    srv.listen(1)

    def answer():
        conn, _ = srv.accept()
        with conn:
            conn.recv(256)
            conn.sendall(b"\xde\xad\xbe\xef" * 8)
            time.sleep(1.0)

    th = threading.Thread(target=answer, daemon=True)
    th.start()
    core = BridgeCore(BridgeConfig(axis_specs(CRANE)), ModbusLink("127.0.0.1", port, 0.3), time.time)
    ok, msg = core.configure(0.0)
    srv.close()
    assert not ok and f"unit {R.IMAGE_UNIT}: invalid response" in msg and "deadbeef" in msg


def test_garbage_to_the_plc_does_not_stop_it(rig):
    _, plc, core, _, port = rig
    for junk in (b"\x00" * 3, b"\xff" * 300, bytes(range(256))):
        with socket.create_connection(("127.0.0.1", port)) as s:
            s.sendall(junk)
            time.sleep(0.05)
    ok, msg = core.configure(0.0)
    assert ok, msg
    assert cycle(core, plc, 0.04).ok


def test_end_stop_trip_is_reported_and_reset_clears_it(rig):
    sim, plc, core, _, _ = rig
    core.configure(0.0)
    core.activate(0.0)
    t, res = 0.0, None
    for _ in range(150):  # from 1 m toward the rail end at 0 m
        t += 0.04
        res = cycle(core, plc, t, {"trolley": -0.5, "bridge": 0.0})
        if res.axes["trolley"].tripped:
            break
    assert res.axes["trolley"].status_text() == "tripped: fault 2 end stop"
    assert core.counters.trips == 1
    assert sim.truth()["trolley"] < 0.05
    ok, msg = core.request_reset()
    assert ok and "trolley (tripped: fault 2 end stop)" in msg
    for _ in range(3):
        t += 0.04
        res = cycle(core, plc, t)
    assert not res.axes["trolley"].tripped
    for _ in range(40):  # and it drives away from the stop again
        t += 0.04
        res = cycle(core, plc, t, {"trolley": 0.2, "bridge": 0.0})
    assert res.axes["trolley"].velocity == pytest.approx(0.2, abs=0.01) and not math.isnan(res.axes["trolley"].position)


def test_a_port_in_use_is_refused_and_a_killed_servers_port_is_free_again():
    sim = CraneSimulator(SimConfig(crane=CRANE, control_period=0.01, imu_noise=False))
    plc = CranePlc(sim)
    port = free_port()
    first = PlcServer(plc, port)
    first.start()
    try:
        core = BridgeCore(BridgeConfig(axis_specs(CRANE)), ModbusLink("127.0.0.1", port, 0.5), time.time)
        assert core.configure(0.0)[0]  # a connection: the server's side ends in TIME_WAIT when it closes first
        with pytest.raises(ValueError, match=f"port: cannot bind 127.0.0.1:{port}"):
            PlcServer(plc, port).start()
    finally:
        first.stop()
    again = PlcServer(plc, port)  # TIME_WAIT connections are no listener (vfd_sim restarted after a kill)
    again.start()
    again.stop()
    core.cleanup()


def test_a_planned_speed_profile_through_the_bridge_moves_the_planned_distance(rig):
    """No distance goes missing between the command and the encoder (issue 18): a 1 m ZVD plan's speeds, written
    every 40 ms through the ±20000 = rated scaling, the drive's lag and ramp, move the trolley what they
    integrate to — within the speed reference's rounding over the move (≤ 0.5 count of 25 µm/s for 7 s: 0.09 mm)
    — and the encoder reads it within one 0.1 mm count. Measured (2 m): 2.00001 m."""
    import numpy as np
    from crane_description import load
    from crane_planner.api import plan
    from crane_planner.request import PlanRequest

    sim, plc, core, _, _ = rig
    assert core.configure(0.0)[0] and core.activate(0.0)[0]
    x0 = sim.truth()["trolley"]
    p = plan(PlanRequest.move(1.0, start=x0, method="zvd"), load(CRANE))
    tr = p.axes["trolley"]
    t, res = 0.0, None
    while t < p.duration + 1.0:
        v = float(np.interp(t, tr.t, tr.velocity)) if t < p.duration else 0.0
        res = cycle(core, plc, t, {"trolley": v, "bridge": 0.0})
        t += 0.04
    moved = sim.truth()["trolley"] - x0
    commanded = sum(float(np.interp(k * 0.04, tr.t, tr.velocity)) * 0.04 for k in range(int(p.duration / 0.04) + 1))
    assert moved == pytest.approx(commanded, abs=1e-4) and commanded == pytest.approx(1.0, abs=1e-3)
    assert res.axes["trolley"].position - x0 == pytest.approx(moved, abs=1.5e-4)


def test_the_server_speaks_functions_3_6_16_23_and_refuses_the_rest(rig):
    """A standard client (pymodbus) reads and writes the map with every function the map names; an unknown
    function is exception 1, a read beyond 125 registers exception 3, a read-only register exception 2."""
    from pymodbus.client import ModbusTcpClient

    _, plc, _, _, port = rig
    client = ModbusTcpClient("127.0.0.1", port=port, timeout=1.0, retries=0)
    assert client.connect()
    try:
        assert client.write_register(R.AXIS_WRITE_START + 2, 4242, device_id=1).function_code == 6
        assert client.read_holding_registers(R.AXIS_READ_START + 5, count=1, device_id=1).registers == [4242]
        assert client.write_registers(R.AXIS_WRITE_START, [int(R.ControlWord.ON), 0, 7], device_id=2).function_code == 16
        assert plc.read(2, 0, 3) == [int(R.ControlWord.ON), 0, 7]
        rw = client.readwrite_registers(read_address=R.IMAGE_READ_START, read_count=R.IMAGE_READ_COUNT,
                                        write_address=R.IMAGE_WRITE_START, values=[0] * R.IMAGE_WRITE_COUNT,
                                        device_id=R.IMAGE_UNIT)
        assert rw.registers == plc.read(R.IMAGE_UNIT, R.IMAGE_READ_START, R.IMAGE_READ_COUNT)
        assert client.write_register(R.AXIS_READ_START, 1, device_id=1).exception_code == 2
    finally:
        client.close()
    with socket.create_connection(("127.0.0.1", port), timeout=1.0) as s:
        s.sendall(bytes([0, 9, 0, 0, 0, 6, 1, 4, 0, 10, 0, 1]))  # function 4 (input registers): not in the map
        assert s.recv(64) == bytes([0, 9, 0, 0, 0, 3, 1, 0x84, 1])
        s.sendall(bytes([0, 10, 0, 0, 0, 6, 1, 3, 0, 0, 0, 126]))  # 126 registers: beyond Modbus's 125
        assert s.recv(64) == bytes([0, 10, 0, 0, 0, 3, 1, 0x83, 3])
