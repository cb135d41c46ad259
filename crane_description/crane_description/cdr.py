"""Serialized messages without rclpy's Python message objects: a CDR codec for the loop's flat message types.

rclpy converts every message it publishes or takes between a C struct and Python objects (one constructor per
nested message, a numpy array per fixed array); on this project's machines that conversion is ~40 % of a
message's CPU cost (docs/performance.md, "Idle stack"). A node that publishes ``bytes`` and subscribes with
``raw=True`` skips it: :class:`Codec` packs and unpacks the CDR payload (the bytes ``rclpy.serialization``
gives, encapsulation header included) with precompiled :mod:`struct` formats. The bytes are rclpy's but for
the padding bytes' content (zero here) and trailing padding, tested against ``serialize_message`` and
``deserialize_message`` for every type the nodes use, so any subscriber, the recorder and ``ros2 bag`` see the
same messages.

Values are flat, in field order: nested messages are expanded, a fixed array is its elements one by one,
a string is a ``str``, a sequence is a list (of numbers or of strings). ``Codec(T).names`` lists them
(``header.stamp.sec``, ``orientation_covariance[0]``, ``name``, ...). Supported: booleans, integers, floats,
strings, fixed arrays, sequences of those, nested messages of those; not byte/char fields nor sequences of
messages (``TypeError`` at construction). Decoding reads little-endian plain CDR (XCDR1: what ROS 2's DDS implementations
send on this hardware); any other encapsulation is decoded by ``rclpy.serialization.deserialize_message``.
"""
from __future__ import annotations

import importlib
import re
import struct
from typing import Any, Sequence

#: CDR type codes (struct) of the ROS IDL primitives (not byte/octet/char: rclpy gives them as bytes or str)
PRIMITIVES = {"boolean": "?", "uint8": "B", "int8": "b", "uint16": "H", "int16": "h", "uint32": "I", "int32": "i", "uint64": "Q", "int64": "q",
              "float": "f", "double": "d"}
ENCAPSULATION_LE = b"\x00\x01\x00\x00"  #: CDR_LE, no options (the options bytes are ignored when decoding)
_U32 = struct.Struct("<I")
_ARRAY = re.compile(r"^(.+)\[(\d+)\]$")
_SEQUENCE = re.compile(r"^sequence<([^,>]+)(?:,\s*\d+)?>$")
_STRING = re.compile(r"^string(<=\d+)?$")


def _message_class(name: str):
    pkg, _, typ = name.partition("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), typ)


class _Fixed:
    """A run of fixed-size primitives: one struct format per alignment of its start (offset mod 8)."""

    def __init__(self) -> None:
        self.codes: list[str] = []
        self._formats: dict[int, struct.Struct] = {}

    def format(self, start: int) -> struct.Struct:
        key = start % 8
        st = self._formats.get(key)
        if st is None:
            off, fmt = key, "<"
            for c in self.codes:
                size = struct.calcsize(c)
                pad = -off % size
                fmt += "x" * pad + c
                off += pad + size
            st = self._formats[key] = struct.Struct(fmt)
        return st


class Codec:
    """CDR encoder/decoder of one message type (see the module docstring)."""

    def __init__(self, msg_type: Any) -> None:
        self.msg_type = msg_type
        self.names: list[str] = []
        self._ops: list[Any] = []  # _Fixed, or ("string",), ("seq", code), ("strseq",)
        self._add(msg_type, "")
        self.names = list(self.names)
        self._sizes = [len(op.codes) if isinstance(op, _Fixed) else 1 for op in self._ops]

    # ---- layout ------------------------------------------------------------------------------------------
    def _leaf(self, kind: Any, name: str) -> None:
        if isinstance(kind, str):  # a fixed primitive
            if not self._ops or not isinstance(self._ops[-1], _Fixed):
                self._ops.append(_Fixed())
            self._ops[-1].codes.append(kind)
        else:
            self._ops.append(kind)
        self.names.append(name)

    def _add(self, msg_type: Any, prefix: str) -> None:
        for field, typ in msg_type.get_fields_and_field_types().items():
            self._add_field(typ, prefix + field)

    def _add_field(self, typ: str, name: str) -> None:
        m = _ARRAY.match(typ)
        if m:
            for k in range(int(m.group(2))):
                self._add_field(m.group(1), f"{name}[{k}]")
            return
        m = _SEQUENCE.match(typ)
        if m:
            inner = m.group(1)
            if inner in PRIMITIVES:
                self._leaf(("seq", PRIMITIVES[inner]), name)
            elif _STRING.match(inner):
                self._leaf(("strseq",), name)
            else:
                raise TypeError(f"{name}: sequences of {inner} are not supported by the CDR codec")
            return
        if typ in PRIMITIVES:
            self._leaf(PRIMITIVES[typ], name)
        elif _STRING.match(typ):
            self._leaf(("string",), name)
        elif "/" in typ:
            self._add(_message_class(typ), name + ".")
        else:
            raise TypeError(f"{name}: type {typ} is not supported by the CDR codec")

    # ---- encoding ----------------------------------------------------------------------------------------
    def encode(self, values: Sequence[Any]) -> bytes:
        """The serialized message (little-endian CDR, with its encapsulation header) of the flat ``values``."""
        if len(values) != len(self.names):
            raise ValueError(f"{self.msg_type.__name__}: {len(self.names)} values expected, got {len(values)}")
        parts, off, i = [ENCAPSULATION_LE], 0, 0
        for op, n in zip(self._ops, self._sizes):
            if isinstance(op, _Fixed):
                st = op.format(off)
                parts.append(st.pack(*values[i:i + n]))
                off += st.size
            elif op[0] == "string":
                off = _put_string(parts, off, values[i])
            elif op[0] == "seq":
                seq, code = values[i], op[1]
                pad = -off % 4
                parts.append(b"\0" * pad + _U32.pack(len(seq)))
                off += pad + 4
                if seq:  # (an empty sequence's elements are not aligned, as in Fast CDR)
                    size = struct.calcsize(code)
                    pad = -off % size
                    parts.append(b"\0" * pad + struct.pack(f"<{len(seq)}{code}", *seq))
                    off += pad + size * len(seq)
            else:  # sequence of strings
                seq = values[i]
                pad = -off % 4
                parts.append(b"\0" * pad + _U32.pack(len(seq)))
                off += pad + 4
                for s in seq:
                    off = _put_string(parts, off, s)
            i += n
        return b"".join(parts)

    # ---- decoding ----------------------------------------------------------------------------------------
    def decode(self, data: bytes) -> list[Any]:
        """The flat values of a serialized message (``raw=True`` subscription data)."""
        if data[:2] != ENCAPSULATION_LE[:2]:
            return self._decode_slow(data)
        out: list[Any] = []
        off, base = 0, 4
        for op in self._ops:
            if isinstance(op, _Fixed):
                st = op.format(off)
                out.extend(st.unpack_from(data, base + off))
                off += st.size
            elif op[0] == "string":
                s, off = _get_string(data, base, off)
                out.append(s)
            else:
                off += -off % 4
                (count,) = _U32.unpack_from(data, base + off)
                off += 4
                if op[0] == "seq":
                    if count:
                        size = struct.calcsize(op[1])
                        off += -off % size
                        out.append(list(struct.unpack_from(f"<{count}{op[1]}", data, base + off)))
                        off += size * count
                    else:
                        out.append([])
                else:
                    seq = []
                    for _ in range(count):
                        s, off = _get_string(data, base, off)
                        seq.append(s)
                    out.append(seq)
        return out

    def _decode_slow(self, data: bytes) -> list[Any]:
        from rclpy.serialization import deserialize_message

        return self.flatten(deserialize_message(bytes(data), self.msg_type))

    def flatten(self, msg: Any) -> list[Any]:
        """The flat values of a message object (the order of :attr:`names`)."""
        out = []
        for name, op in zip(self.names, self._leaf_ops()):
            v = msg
            for part in name.split("."):
                field, _, idx = part.partition("[")
                v = getattr(v, field)
                if idx:
                    v = v[int(idx[:-1])]
            if op == "seq":
                v = list(v)
            elif op == "strseq":
                v = [str(s) for s in v]
            out.append(v.item() if hasattr(v, "item") else v)
        return out

    def _leaf_ops(self) -> list[str]:
        kinds = []
        for op in self._ops:
            kinds += ["fixed"] * len(op.codes) if isinstance(op, _Fixed) else [op[0]]
        return kinds


def _put_string(parts: list[bytes], off: int, s: str) -> int:
    raw = s.encode()
    pad = -off % 4
    parts.append(b"\0" * pad + _U32.pack(len(raw) + 1) + raw + b"\0")
    return off + pad + 4 + len(raw) + 1


def _get_string(data: bytes, base: int, off: int) -> tuple[str, int]:
    off += -off % 4
    (n,) = _U32.unpack_from(data, base + off)
    start = base + off + 4
    s = bytes(data[start:start + max(n - 1, 0)]).decode()
    return s, off + 4 + n
