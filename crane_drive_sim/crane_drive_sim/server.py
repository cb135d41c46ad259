"""The Modbus TCP face of a :class:`~crane_drive_sim.plc.CranePlc`: a small asyncio server of the four function
codes the register map uses (3 read holding registers, 6 write single register, 16 write multiple registers,
23 read/write multiple registers, write before read), on 127.0.0.1 only, in its own event-loop thread.

Each request is answered in the ``data_received`` call that completes it: parse the MBAP header and the PDU,
hand the write and then the read to the PLC (which may refuse either with a Modbus exception code), send the
answer — no task, no future, no framer between the socket and the PLC. (pymodbus's SimDevice server did the same
in ~0.3 ms of Python per request against ~0.15 ms here, in-process on loopback, and far more at the tail.)

Protocol errors: an unknown function code is answered with exception 1 ILLEGAL_FUNCTION, a malformed PDU (counts
out of Modbus's limits, a byte count that does not match) with 3 ILLEGAL_DATA_VALUE; a frame whose MBAP header is
garbage (protocol id not 0, length outside 2..254) closes that connection — the server and other connections go
on.
"""
from __future__ import annotations

import asyncio
import socket
import struct
import threading
import time

from .plc import CranePlc

HOST = "127.0.0.1"
ILLEGAL_FUNCTION, ILLEGAL_DATA_VALUE = 1, 3
MAX_READ, MAX_WRITE, MAX_RW_WRITE = 125, 123, 121  #: Modbus's register limits of functions 3, 16 and 23
_MBAP = struct.Struct(">HHHB")  # transaction id, protocol id, length (unit id + PDU), unit id


class _Connection(asyncio.Protocol):
    def __init__(self, server: PlcServer) -> None:
        self.server = server
        self.transport: asyncio.Transport | None = None
        self.buffer = b""

    def connection_made(self, transport) -> None:
        self.transport = transport
        self.server.connections.add(self)

    def connection_lost(self, exc) -> None:
        self.server.connections.discard(self)

    def data_received(self, data: bytes) -> None:
        self.buffer += data
        while len(self.buffer) >= _MBAP.size:
            tid, protocol, length, unit = _MBAP.unpack_from(self.buffer)
            if protocol != 0 or not 2 <= length <= 254:
                self.buffer = b""
                self.transport.close()  # type: ignore[union-attr]
                return
            if len(self.buffer) < 6 + length:
                return
            pdu, self.buffer = self.buffer[_MBAP.size:6 + length], self.buffer[6 + length:]
            body = self.server.answer(unit, pdu)
            self.transport.write(_MBAP.pack(tid, 0, len(body) + 1, unit) + body)  # type: ignore[union-attr]


class PlcServer:
    def __init__(self, plc: CranePlc, port: int, host: str = HOST) -> None:
        if host != HOST:
            raise ValueError(f"host: vfd_sim binds {HOST} only, got {host!r}")
        self.plc, self.host, self.port = plc, host, port
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server: asyncio.base_events.Server | None = None
        self._thread: threading.Thread | None = None
        self._error: BaseException | None = None
        self.requests = 0
        self.connections: set[_Connection] = set()

    # ---- one request -------------------------------------------------------------------------------------------
    def answer(self, unit: int, pdu: bytes) -> bytes:
        """The response PDU to request ``pdu`` for ``unit`` (an exception response when refused)."""
        self.requests += 1
        fc = pdu[0]
        try:
            if fc == 3:
                address, count = struct.unpack_from(">HH", pdu, 1)
                return self._read(fc, unit, address, count, 1 <= count <= MAX_READ and len(pdu) == 5)
            if fc == 6:
                address, value = struct.unpack_from(">HH", pdu, 1)
                return self._write(fc, unit, address, [value], pdu, len(pdu) == 5)
            if fc == 16:
                address, count, nbytes = struct.unpack_from(">HHB", pdu, 1)
                values = list(struct.unpack_from(f">{count}H", pdu, 6)) if len(pdu) == 6 + 2 * count else []
                ok = 1 <= count <= MAX_WRITE and nbytes == 2 * count and len(values) == count
                return self._write(fc, unit, address, values, pdu[:5], ok)
            if fc == 23:
                read_at, read_count, write_at, write_count, nbytes = struct.unpack_from(">HHHHB", pdu, 1)
                ok = (1 <= read_count <= MAX_READ and 1 <= write_count <= MAX_RW_WRITE and nbytes == 2 * write_count
                      and len(pdu) == 10 + nbytes)
                if not ok:
                    return bytes((fc | 0x80, ILLEGAL_DATA_VALUE))
                values = struct.unpack_from(f">{write_count}H", pdu, 10)
                code = self.plc.write(unit, write_at, values, time.monotonic())
                if code:
                    return bytes((fc | 0x80, code))
                return self._read(fc, unit, read_at, read_count, True)
        except struct.error:  # a PDU shorter than its function's fields
            return bytes((fc | 0x80, ILLEGAL_DATA_VALUE))
        return bytes((fc | 0x80, ILLEGAL_FUNCTION))

    def _read(self, fc: int, unit: int, address: int, count: int, ok: bool) -> bytes:
        if not ok:
            return bytes((fc | 0x80, ILLEGAL_DATA_VALUE))
        regs = self.plc.read(unit, address, count)
        if isinstance(regs, int):
            return bytes((fc | 0x80, regs))
        return struct.pack(f">BB{count}H", fc, 2 * count, *regs)

    def _write(self, fc: int, unit: int, address: int, values: list[int], echo: bytes, ok: bool) -> bytes:
        if not ok:
            return bytes((fc | 0x80, ILLEGAL_DATA_VALUE))
        code = self.plc.write(unit, address, values, time.monotonic())
        return bytes((fc | 0x80, code)) if code else echo  # 6 echoes the request, 16 its address and count

    # ---- the server thread -------------------------------------------------------------------------------------
    def _run(self) -> None:
        async def main() -> None:
            loop = asyncio.get_running_loop()
            self._server = await loop.create_server(lambda: _Connection(self), self.host, self.port,
                                                    reuse_address=True)
            await self._server.serve_forever()

        self._loop = asyncio.new_event_loop()
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(main())
        except asyncio.CancelledError:
            pass  # stop()
        except BaseException as exc:  # noqa: BLE001 - reported by start()
            self._error = exc
        finally:
            self._loop.close()

    def start(self, timeout_s: float = 5.0) -> None:
        """Start serving; ValueError when the port cannot be bound (in use)."""
        probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        # as the server's own socket: a port whose last server was killed has its connections in TIME_WAIT, which
        # is no server listening; a listening one still refuses the bind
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
            if self._server is not None and self._server.is_serving():
                return
            time.sleep(0.01)
        raise ValueError(f"port: Modbus server on {self.host}:{self.port} did not start within {timeout_s} s")

    def stop(self) -> None:
        loop, server = self._loop, self._server
        if loop is not None and server is not None and loop.is_running():
            def close() -> None:
                server.close()
                for conn in list(self.connections):
                    conn.transport.close()  # type: ignore[union-attr]
                for task in asyncio.all_tasks(loop):
                    task.cancel()
            loop.call_soon_threadsafe(close)
        if self._thread is not None:
            self._thread.join(timeout=2.0)
