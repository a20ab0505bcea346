"""Message definitions shared by ros/ and bag/: one rosbags typestore with the standard ROS 2 Jazzy
types plus our drill_twin_msgs types read from msg_defs/msg/*.msg (the single source).

API (typenames may be written ``pkg/msg/Name``, ``pkg/Name`` or ``pkg::msg::Name``):

- ``typestore()``                  the cached rosbags ``Typestore`` (Jazzy + drill_twin_msgs)
- ``normalize(typename)``          -> ``'pkg/msg/Name'``
- ``msgdef(typename)``             ros2msg text with dependencies, as rosbag2 writes MCAP schemas
- ``type_hash(typename)``          ``'RIHS01_<sha256 hex>'`` (REP-2011 type description hash)
- ``dds_typename(typename)``       ``'pkg::msg::dds_::Name_'`` (the DDS type name ROS 2 uses)
- ``fields(typename)``             [(name, FieldDesc)] as rosbags parses them
- ``constants(typename)``          {NAME: value}
- ``from_dict(typename, d)``       a rosbags message; missing fields get ROS defaults (0, '', [])
- ``to_dict(msg)``                 nested dict of plain Python values (works on rosbags and DDS messages)
- ``serialize(msg, typename)``     CDR little-endian bytes with the 4-byte encapsulation header;
                                   ``msg`` may be a rosbags message, a dict, or any object whose
                                   attributes carry the fields (e.g. our DDS-layer messages)
- ``deserialize(data, typename)``  a rosbags message
"""

from __future__ import annotations

import dataclasses
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from drill_twin.errors import InputError

PACKAGE = "drill_twin_msgs"
"""ROS interface package built from msg_defs/ (package.xml name)."""

_NUMPY_DTYPES = {
    "bool": np.bool_, "byte": np.uint8, "char": np.uint8, "int8": np.int8, "uint8": np.uint8,
    "int16": np.int16, "uint16": np.uint16, "int32": np.int32, "uint32": np.uint32,
    "int64": np.int64, "uint64": np.uint64, "float32": np.float32, "float64": np.float64,
}


def msg_dir() -> Path:
    """Directory holding drill_twin_msgs' .msg files: the repo checkout, else the installed share."""
    here = Path(__file__).resolve().parents[2] / "msg_defs" / "msg"
    if here.is_dir():
        return here
    for prefix in (sys.prefix, sys.base_prefix):
        p = Path(prefix) / "share" / "drill_twin" / "msg_defs" / "msg"
        if p.is_dir():
            return p
    raise InputError(f"msg_defs/msg not found next to the package ({here}) nor under {sys.prefix}/share/drill_twin")


def own_types() -> list[str]:
    """Normalised names of our drill_twin_msgs types, e.g. 'drill_twin_msgs/msg/DrillState'."""
    return sorted(f"{PACKAGE}/msg/{p.stem}" for p in msg_dir().glob("*.msg"))


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """The shared typestore: rosbags' ROS 2 Jazzy types plus drill_twin_msgs from msg_defs/msg."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict = {}
    for path in sorted(msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"{PACKAGE}/msg/{path.stem}"))
    store.register(types)
    return store


def normalize(typename: str) -> str:
    """'pkg/Name', 'pkg/msg/Name', 'pkg::msg::Name' or 'pkg::msg::dds_::Name_' -> 'pkg/msg/Name'."""
    parts = [p for p in typename.replace("::", "/").split("/") if p]
    if len(parts) == 4 and parts[2] == "dds_" and parts[3].endswith("_"):
        parts = [parts[0], parts[1], parts[3][:-1]]
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    name = "/".join(parts)
    if len(parts) != 3 or name not in typestore().fielddefs:
        raise InputError(f"unknown message type {typename!r}")
    return name


def dds_typename(typename: str) -> str:
    """DDS type name used by ROS 2 rmw layers: 'std_msgs::msg::dds_::Float64_'."""
    pkg, sub, name = normalize(typename).split("/")
    return f"{pkg}::{sub}::dds_::{name}_"


def fields(typename: str) -> list[tuple[str, Any]]:
    """Field list [(name, (Nodetype, args))] exactly as rosbags parsed the definition."""
    return list(typestore().fielddefs[normalize(typename)][1])


def constants(typename: str) -> dict[str, Any]:
    """Constants declared in the definition, e.g. StickSlip.STATE_SEVERE."""
    return {name: value for name, _typ, value in typestore().fielddefs[normalize(typename)][0]}


@lru_cache(maxsize=None)
def msgdef(typename: str) -> str:
    """ros2msg schema text with dependencies (the '====\\nMSG: pkg/Name' form rosbag2 puts in MCAP)."""
    text, _md5 = typestore().generate_msgdef(normalize(typename), ros_version=2)
    return text


def _char_as_uint8(desc):
    kind, args = desc
    if kind == Nodetype.BASE:
        return (kind, ("uint8", *args[1:])) if args[0] == "char" else desc
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return (kind, (_char_as_uint8(args[0]), args[1]))
    return desc


@lru_cache(maxsize=1)
def _ros_hash_view():
    """The typestore's field definitions as ROS 2's type description sees them: rosidl maps `char` to
    FIELD_TYPE_UINT8, rosbags hashes it with a char type id of its own (rmw_dds_common/Gid, std_msgs/Char,
    service_msgs/ServiceEventInfo would get other hashes than ROS gives them)."""
    from types import SimpleNamespace

    defs = {name: (consts, [(f, _char_as_uint8(d)) for f, d in flds])
            for name, (consts, flds) in typestore().fielddefs.items()}
    return SimpleNamespace(fielddefs=defs)


@lru_cache(maxsize=None)
def type_hash(typename: str) -> str:
    """REP-2011 RIHS01 hash of the type description, as ROS 2 Jazzy puts in USER_DATA and bags (rosbags'
    algorithm over the definitions with char as uint8, as rosidl_generator_type_description does)."""
    return Typestore.hash_rihs01(_ros_hash_view(), normalize(typename))


def _default(desc) -> Any:
    kind, args = desc
    if kind == Nodetype.BASE:
        base = args[0]
        if base == "string":
            return ""
        if base == "bool":
            return False
        if base in ("float32", "float64"):
            return 0.0
        return 0
    if kind == Nodetype.NAME:
        return from_dict(args, {})
    sub, count = args
    if sub[0] == Nodetype.BASE and sub[1][0] in _NUMPY_DTYPES:
        n = count if kind == Nodetype.ARRAY else 0
        return np.zeros(n, dtype=_NUMPY_DTYPES[sub[1][0]])
    if kind == Nodetype.ARRAY:
        return [_default(sub) for _ in range(count)]
    return []


def _convert(desc, value) -> Any:
    kind, args = desc
    if kind == Nodetype.BASE:
        return value
    if kind == Nodetype.NAME:
        return from_dict(args, value)
    sub, _count = args
    if sub[0] == Nodetype.BASE and sub[1][0] in _NUMPY_DTYPES:
        return np.asarray(value, dtype=_NUMPY_DTYPES[sub[1][0]])
    return [_convert(sub, v) for v in value]


def from_dict(typename: str, data: Any = None) -> Any:
    """Build a rosbags message of `typename` from a dict (or object with attributes); missing
    fields take ROS defaults. Nested messages may be dicts or objects too."""
    name = normalize(typename)
    cls = typestore().types[name]
    if isinstance(data, cls):
        return data
    kwargs = {}
    for fname, desc in typestore().fielddefs[name][1]:
        if data is None:
            present, value = False, None
        elif isinstance(data, dict):
            present, value = fname in data, data.get(fname)
        else:
            present, value = hasattr(data, fname), getattr(data, fname, None)
        kwargs[fname] = _convert(desc, value) if present else _default(desc)
    return cls(**kwargs)


def to_dict(msg: Any) -> Any:
    """Nested dict/list/scalar view of a message (rosbags or DDS-layer dataclass)."""
    if dataclasses.is_dataclass(msg) and not isinstance(msg, type):
        rosbags_type = getattr(msg, "__msgtype__", None)   # rosbags lists constants as fields too
        skip = set(constants(rosbags_type)) if isinstance(rosbags_type, str) else set()
        return {f.name: to_dict(getattr(msg, f.name)) for f in dataclasses.fields(msg)
                if f.name != "__msgtype__" and f.name not in skip}
    if isinstance(msg, np.ndarray):
        return msg.tolist()
    if isinstance(msg, (list, tuple)):
        return [to_dict(v) for v in msg]
    if isinstance(msg, np.generic):
        return msg.item()
    return msg


def serialize(msg: Any, typename: str) -> bytes:
    """CDR (little endian, XCDR1 'CDR_LE' header 00 01 00 00) bytes of `msg` as `typename`."""
    name = normalize(typename)
    return bytes(typestore().serialize_cdr(from_dict(name, msg), name))


def deserialize(data: bytes | memoryview, typename: str) -> Any:
    """rosbags message decoded from CDR bytes (with encapsulation header)."""
    return typestore().deserialize_cdr(data, normalize(typename))
