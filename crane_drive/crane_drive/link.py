"""The Modbus TCP link of the bridge: function-23 requests (Read/Write Multiple Registers: one per cycle to the PLC
image, or one per device), every failure turned into a :class:`LinkError` that names what went wrong.

:class:`ModbusLink` wraps pymodbus's synchronous ``ModbusTcpClient`` (3.10+ API: ``device_id=``, not ``slave=``);
the bridge core only sees the :class:`Link` protocol, so its tests inject a fake.
"""
from __future__ import annotations

import logging
import socket
from typing import Protocol, Sequence

#: Modbus exception codes (Modbus Application Protocol V1.1b3, section 7)
EXCEPTION_NAMES = {1: "ILLEGAL_FUNCTION", 2: "ILLEGAL_DATA_ADDRESS", 3: "ILLEGAL_DATA_VALUE",
                   4: "SERVER_DEVICE_FAILURE", 5: "ACKNOWLEDGE", 6: "SERVER_DEVICE_BUSY",
                   8: "MEMORY_PARITY_ERROR", 10: "GATEWAY_PATH_UNAVAILABLE",
                   11: "GATEWAY_TARGET_DEVICE_FAILED_TO_RESPOND"}


class LinkError(Exception):
    """A failed request. ``kind``: connect | timeout | exception | garbage | closed."""

    def __init__(self, kind: str, detail: str, code: int = 0) -> None:
        super().__init__(detail)
        self.kind, self.detail, self.code = kind, detail, code


class Link(Protocol):
    def connect(self) -> None: ...  # raises LinkError("connect", ...)

    def close(self) -> None: ...

    def transact(self, unit: int, write_address: int, values: Sequence[int], read_address: int,
                 count: int) -> list[int]: ...  # write then read (function 23); raises LinkError


class ModbusLink:
    """Modbus TCP client of one PLC (``host``:``port``), ``timeout_s`` per request, no retries (the bridge's
    cycle is the retry)."""

    def __init__(self, host: str, port: int, timeout_s: float) -> None:
        self.host, self.port, self.timeout_s = host, port, timeout_s
        self._client = None
        self.requests = 0  #: requests sent since construction
        self._received = b""  # raw bytes of the current request's answer (to tell garbage from silence)

    def _trace(self, sending: bool, data: bytes) -> bytes:
        if not sending:
            self._received += data
        return data

    def connect(self) -> None:
        from pymodbus.client import ModbusTcpClient

        logging.getLogger("pymodbus").setLevel(logging.CRITICAL)  # failures come back as LinkError, named once

        self.close()
        self._client = ModbusTcpClient(self.host, port=self.port, timeout=self.timeout_s, retries=0,
                                       reconnect_delay=0.0, reconnect_delay_max=0.0, trace_packet=self._trace)
        try:
            ok = self._client.connect()
        except Exception as exc:  # noqa: BLE001 - any socket error is a failed connect
            ok, why = False, str(exc)
        else:
            why = "connection refused or unreachable"
        if not ok:
            self.close()
            raise LinkError("connect", f"cannot connect to {self.host}:{self.port}: {why}")
        try:  # a request is one small frame answered at once: never hold it back for coalescing
            self._client.socket.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        except (AttributeError, OSError):
            pass

    def close(self) -> None:
        if self._client is not None:
            try:
                self._client.close()
            except Exception:  # noqa: BLE001 - closing a broken socket
                pass
            self._client = None

    def transact(self, unit: int, write_address: int, values: Sequence[int], read_address: int,
                 count: int) -> list[int]:
        from pymodbus.exceptions import ModbusException

        if self._client is None:
            raise LinkError("closed", "not connected")
        self._received = b""
        self.requests += 1
        try:
            r = self._client.readwrite_registers(read_address=read_address, read_count=count,
                                                 write_address=write_address, values=list(values), device_id=unit)
        except ModbusException as exc:
            if self._received:
                raise LinkError("garbage", f"unit {unit}: invalid response ({len(self._received)} bytes, "
                                f"starting {self._received[:8].hex()}): {exc}") from None
            if not self._client.connected:
                raise LinkError("connect", f"unit {unit}: connection lost: {exc}") from None
            raise LinkError("timeout", f"unit {unit}: no response within {self.timeout_s} s") from None
        except OSError as exc:
            raise LinkError("connect", f"unit {unit}: socket error: {exc}") from None
        if r.isError():
            code = int(getattr(r, "exception_code", 0) or 0)
            name = EXCEPTION_NAMES.get(code, f"code {code}")
            raise LinkError("exception", f"unit {unit}: Modbus exception {code} {name} (write {write_address}+"
                            f"{len(values)}, read {read_address}+{count})", code)
        regs = list(r.registers)
        if len(regs) != count:
            raise LinkError("garbage", f"unit {unit}: {len(regs)} registers in the answer, asked {count}")
        return regs
