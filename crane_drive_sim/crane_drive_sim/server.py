"""The Modbus TCP face of a :class:`~crane_drive_sim.plc.CranePlc` (pymodbus 3.16's SimDevice server).

One :class:`pymodbus.simulator.SimDevice` per unit id (the drives, the hook IMU and the PLC image), each a plain block of holding registers whose ``action``
hands every request to the PLC: a read fills the registers from the PLC's live values, a write goes to the PLC
first (which may refuse it with a Modbus exception code). The server runs its own asyncio loop in a daemon thread
and binds 127.0.0.1 only.
"""
from __future__ import annotations

import asyncio
import logging
import socket
import threading
import time
from functools import partial

from crane_drive import registers as R

from .plc import CranePlc

HOST = "127.0.0.1"


class PlcServer:
    def __init__(self, plc: CranePlc, port: int, host: str = HOST) -> None:
        if host != HOST:
            raise ValueError(f"host: vfd_sim binds {HOST} only, got {host!r}")
        self.plc, self.host, self.port = plc, host, port
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server = None
        self._thread: threading.Thread | None = None
        self._error: BaseException | None = None
        self.requests = 0

    async def _action(self, unit: int, function_code: int, start_address: int, address: int, count: int,
                      registers: list[int], set_values) -> object:
        from pymodbus.constants import ExcCodes

        self.requests += 1
        if set_values is not None:
            code = self.plc.write(unit, address, list(set_values), time.monotonic())
            return ExcCodes(code) if code else None
        values = self.plc.read(unit, address, count)
        if isinstance(values, int):
            return ExcCodes(values)
        registers[address - start_address:address - start_address + count] = values
        return None

    def _devices(self) -> list:
        from pymodbus.simulator import DataType, SimData, SimDevice

        size = max(R.AXIS_READ_START + R.AXIS_READ_COUNT, R.IMU_READ_START + R.IMU_READ_COUNT,
                   R.IMAGE_READ_START + R.IMAGE_READ_COUNT)
        units = [*self.plc.units, R.IMU_UNIT, R.IMAGE_UNIT]
        return [SimDevice(id=u, simdata=SimData(address=0, count=size, datatype=DataType.REGISTERS),
                          action=partial(self._action, u)) for u in units]

    def _run(self) -> None:
        from pymodbus.server import ModbusTcpServer

        # no per-frame dumps, no per-connection chatter, no "Cancel send, because not connected!" + frame dump when
        # a client that timed out has closed its socket before the answer (the bridge reports that side)
        logging.getLogger("pymodbus").setLevel(logging.CRITICAL)

        async def main() -> None:
            self._server = ModbusTcpServer(self._devices(), address=(self.host, self.port))
            await self._server.serve_forever()

        self._loop = asyncio.new_event_loop()
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(main())
        except BaseException as exc:  # noqa: BLE001 - reported by start()
            self._error = exc

    def start(self, timeout_s: float = 5.0) -> None:
        """Start serving; ValueError when the port cannot be bound (in use)."""
        probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        # as the server's own socket (asyncio sets it): a port whose last server was killed has its connections in
        # TIME_WAIT, which is no server listening; a listening one still refuses the bind
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((self.host, self.port))
        except OSError as exc:
            raise ValueError(f"port: cannot bind {self.host}:{self.port}: {exc.strerror}") from None
        finally:
            probe.close()
        self._thread = threading.Thread(target=self._run, name="vfd_sim-modbus", daemon=True)
        self._thread.start()
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self._error is not None or not self._thread.is_alive():
                raise ValueError(f"port: Modbus server on {self.host}:{self.port} failed: {self._error}")
            try:
                with socket.create_connection((self.host, self.port), timeout=0.2):
                    return
            except OSError:
                time.sleep(0.02)
        raise ValueError(f"port: Modbus server on {self.host}:{self.port} did not start within {timeout_s} s")

    def stop(self) -> None:
        if self._loop is not None and self._server is not None and self._loop.is_running():
            fut = asyncio.run_coroutine_threadsafe(self._server.shutdown(), self._loop)
            try:
                fut.result(timeout=2.0)
            except Exception:  # noqa: BLE001 - best effort at shutdown
                pass
        if self._thread is not None:
            self._thread.join(timeout=2.0)
