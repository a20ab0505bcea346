"""Fast ROS 2 CDR (XCDR1 little endian) for flat messages: nested structs of primitives and strings, no
arrays (Float64, DrillState, StickSlip, Clock). Built once per type from the shared typestore's field
list; about ten times cheaper than a generic serializer, so the live view's worker thread holds the GIL
briefly. Other types (DiagnosticArray) go through the generic serializer (`encoder()` returns None)."""
from __future__ import annotations

import struct
from collections.abc import Callable
from functools import lru_cache

from rosbags.interfaces import Nodetype

from drill_twin import interfaces

_FORMATS = {"bool": "?", "byte": "B", "char": "B", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
            "int32": "i", "uint32": "I", "int64": "q", "uint64": "Q", "float32": "f", "float64": "d"}
HEADER = b"\x00\x01\x00\x00"    # CDR_LE encapsulation


def _flatten(typename: str, prefix: tuple) -> list[tuple[tuple, str]] | None:
    out = []
    for name, (kind, args) in interfaces.fields(typename):
        path = prefix + (name,)
        if kind == Nodetype.BASE:
            base = args[0]
            if base == "string":
                out.append((path, "string"))
            elif base in _FORMATS:
                out.append((path, base))
            else:
                return None
        elif kind == Nodetype.NAME:
            sub = _flatten(args, path)
            if sub is None:
                return None
            out.extend(sub)
        else:   # arrays and sequences: the generic serializer
            return None
    return out


def _get(msg, path):
    for p in path:
        msg = msg[p] if isinstance(msg, dict) else getattr(msg, p)
    return msg


@lru_cache(maxsize=None)
def encoder(typename: str) -> Callable[[object], bytes] | None:
    """msg (object with the fields as attributes, or a dict) -> CDR bytes with the encapsulation header;
    None for a type with arrays."""
    plan = _flatten(interfaces.normalize(typename), ())
    if plan is None:
        return None
    steps = [(path, None if kind == "string" else struct.Struct("<" + _FORMATS[kind])) for path, kind in plan]
    u32 = struct.Struct("<I")

    def encode(msg) -> bytes:
        buf = bytearray(HEADER)
        for path, fmt in steps:
            v = _get(msg, path)
            size = 4 if fmt is None else fmt.size
            pad = (-(len(buf) - 4)) % size
            if pad:
                buf += b"\x00" * pad
            if fmt is None:
                data = str(v).encode()
                buf += u32.pack(len(data) + 1)
                buf += data
                buf += b"\x00"
            else:
                buf += fmt.pack(v)
        return bytes(buf)
    return encode
