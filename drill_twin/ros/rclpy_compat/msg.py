"""ROS message classes for the DDS layer, built at run time from the shared typestore.

Each class is a cyclonedds ``IdlStruct`` dataclass named like rmw's DDS type
(``std_msgs::msg::dds_::Float64_``), final extensibility, so its XCDR1 bytes equal ROS 2's CDR.
Like rclpy messages, every field has a default, constants are class attributes and assignments
are type-checked (float fields take only float, ints are range-checked), so node code that runs
here also runs on real rclpy.

Import like real message modules (the package modules are registered on import of this module)::

    from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64
    from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import DrillState

or ``message_class('std_msgs/msg/Float64')``.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import types as _pytypes
from functools import lru_cache
from typing import Any

from cyclonedds.idl import IdlMeta, IdlStruct
from cyclonedds.idl import types as T
from rosbags.interfaces import Nodetype

from drill_twin import interfaces

_IDL_BASE = {
    "bool": bool, "byte": T.byte, "char": T.uint8, "int8": T.int8, "uint8": T.uint8,
    "int16": T.int16, "uint16": T.uint16, "int32": T.int32, "uint32": T.uint32,
    "int64": T.int64, "uint64": T.uint64, "float32": T.float32, "float64": T.float64,
}
_INT_RANGE = {
    "byte": (0, 255), "char": (0, 255), "int8": (-128, 127), "uint8": (0, 255),
    "int16": (-2**15, 2**15 - 1), "uint16": (0, 2**16 - 1), "int32": (-2**31, 2**31 - 1),
    "uint32": (0, 2**32 - 1), "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1),
}
_FLOAT_MAX = {"float32": 3.4028234663852886e38, "float64": 1.7976931348623157e308}


class RosMessage:
    """Mixin giving DDS-layer messages rclpy-like field checks and helpers."""

    __slots__ = ()
    _checks: dict = {}
    _ros_typename: str = ""

    def __setattr__(self, name: str, value: Any) -> None:
        check = self._checks.get(name)
        if check is None:
            if name == "sample_info":        # cyclonedds attaches the DDS SampleInfo on take()
                object.__setattr__(self, name, value)
                return
            raise AttributeError(f"{type(self).__name__} has no field {name!r}")
        object.__setattr__(self, name, check(name, value))

    @classmethod
    def get_fields_and_field_types(cls) -> dict[str, str]:
        """Field names and ROS type strings, as rclpy messages offer."""
        return dict(cls._field_types)


def _check_base(base: str, bound: int):
    if base == "bool":
        def check(name, v):
            assert isinstance(v, bool), f"The '{name}' field must be of type 'bool'"
            return v
    elif base in _FLOAT_MAX:
        fmax = _FLOAT_MAX[base]

        def check(name, v):
            assert isinstance(v, float), f"The '{name}' field must be of type 'float'"
            assert not (v < -fmax or v > fmax) or math.isinf(v), \
                f"The '{name}' field must be a {base} in [-{fmax}, {fmax}]"
            return v
    elif base == "string":
        def check(name, v):
            assert isinstance(v, str), f"The '{name}' field must be of type 'str'"
            assert not bound or len(v) <= bound, f"The '{name}' field must be at most {bound} characters"
            return v
    else:
        lo, hi = _INT_RANGE[base]

        def check(name, v):
            assert isinstance(v, int) and not isinstance(v, bool) or hasattr(v, "__index__"), \
                f"The '{name}' field must be of type 'int'"
            v = int(v)
            assert lo <= v <= hi, f"The '{name}' field must be an integer in [{lo}, {hi}]"
            return v
    return check


def _element_check(desc):
    kind, args = desc
    if kind == Nodetype.BASE:
        return _check_base(args[0], args[1])
    cls = message_class(args)

    def check(name, v):
        assert isinstance(v, cls), f"The '{name}' field must be a sub message of type '{cls.__name__}'"
        return v
    return check


def _field_spec(desc):
    """(idl annotation, default factory, checker, ROS type string) for one rosbags field desc."""
    kind, args = desc
    if kind == Nodetype.BASE:
        base, bound = args
        if base == "string":
            idl = T.bounded_str[bound] if bound else str
            rtype = f"string<={bound}" if bound else "string"
        else:
            idl, rtype = _IDL_BASE[base], base
        default = "" if base == "string" else False if base == "bool" else \
            0.0 if base in _FLOAT_MAX else 0
        return idl, (lambda d=default: d), _check_base(base, bound), rtype
    if kind == Nodetype.NAME:
        cls = message_class(args)
        return cls, cls, _element_check(desc), args.replace("/msg/", "/")
    sub, count = args
    sub_idl, sub_default, _sub_check, sub_rtype = _field_spec(sub)
    elem = _element_check(sub)
    if kind == Nodetype.ARRAY:
        idl = T.array[sub_idl, count]

        def factory():
            return [sub_default() for _ in range(count)]
        rtype = f"{sub_rtype}[{count}]"
    else:
        idl = T.sequence[sub_idl, count] if count else T.sequence[sub_idl]

        def factory():
            return []
        rtype = f"sequence<{sub_rtype}, {count}>" if count else f"sequence<{sub_rtype}>"

    def check(name, v):
        v = list(v)
        if kind == Nodetype.ARRAY:
            assert len(v) == count, f"The '{name}' field must have exactly {count} elements"
        else:
            assert not count or len(v) <= count, f"The '{name}' field must have at most {count} elements"
        return [elem(name, x) for x in v]
    return idl, factory, check, rtype


@lru_cache(maxsize=None)
def message_class(typename: str) -> type:
    """The DDS-layer message class for `typename` ('std_msgs/msg/Float64', 'std_msgs/Float64')."""
    name = interfaces.normalize(typename)
    if name != typename:
        return message_class(name)
    pkg, _sub, short = name.split("/")
    bases = (IdlStruct, RosMessage)   # IdlStruct first: XTypes builder reads __base__
    ns = IdlMeta.__prepare__(short, bases, typename=interfaces.dds_typename(name))
    checks, ftypes = {}, {}
    fdescs = interfaces.fields(name) or [("structure_needs_at_least_one_member", (Nodetype.BASE, ("uint8", 0)))]
    for fname, desc in fdescs:
        idl, factory, check, rtype = _field_spec(desc)
        ns["__annotations__"][fname] = idl
        ns[fname] = dataclasses.field(default_factory=factory)
        checks[fname], ftypes[fname] = check, rtype
    ns["__module__"] = f"{__name__}s.{pkg}"
    ns["__qualname__"] = short
    cls = dataclasses.dataclass(IdlMeta(short, bases, ns))
    type.__setattr__(cls, "_checks", checks)
    type.__setattr__(cls, "_field_types", ftypes)
    type.__setattr__(cls, "_ros_typename", name)
    for cname, value in interfaces.constants(name).items():
        type.__setattr__(cls, cname, value)
    return cls


def from_dict(msg_type: type | str, data: Any = None):
    """DDS-layer message built from a nested dict (or rosbags message); missing fields keep defaults."""
    cls = message_class(msg_type) if isinstance(msg_type, str) else msg_type
    if data is None:
        return cls()
    kwargs = {}
    for fname, desc in interfaces.fields(cls._ros_typename):
        if isinstance(data, dict):
            if fname not in data:
                continue
            value = data[fname]
        elif hasattr(data, fname):
            value = getattr(data, fname)
        else:
            continue
        kwargs[fname] = _from_value(desc, value)
    return cls(**kwargs)


def _from_value(desc, value):
    kind, args = desc
    if kind == Nodetype.BASE:
        base = args[0]
        if base in _FLOAT_MAX:
            return float(value)
        if base == "bool":
            return bool(value)
        return value if base == "string" else int(value)
    if kind == Nodetype.NAME:
        return from_dict(args, value)
    return [_from_value(args[0], v) for v in value]


def ros_typename(msg_type: type) -> str:
    """'pkg/msg/Name' of a DDS-layer message class."""
    name = getattr(msg_type, "_ros_typename", "")
    if not name:
        raise TypeError(f"{msg_type!r} is not a drill_twin rclpy_compat message class")
    return name


class _PackageModule(_pytypes.ModuleType):
    """``drill_twin.ros.rclpy_compat.msgs.<pkg>``: message classes built on first attribute access."""

    def __getattr__(self, attr: str):
        if attr.startswith("__"):
            raise AttributeError(attr)
        pkg = self.__name__.rsplit(".", 1)[1]
        try:
            cls = message_class(f"{pkg}/msg/{attr}")
        except Exception as exc:
            raise AttributeError(f"module {self.__name__!r} has no message {attr!r}") from exc
        setattr(self, attr, cls)
        return cls


def _register_package_modules() -> _pytypes.ModuleType:
    root_name = __name__ + "s"
    root = sys.modules.get(root_name)
    if root is None:
        root = _pytypes.ModuleType(root_name, "Message packages of the DDS layer (std_msgs, drill_twin_msgs, ...).")
        root.__path__ = []
        sys.modules[root_name] = root
    for pkg in sorted({k.split("/")[0] for k in interfaces.typestore().fielddefs}):
        mod_name = f"{root_name}.{pkg}"
        if mod_name not in sys.modules:
            mod = _PackageModule(mod_name, f"{pkg} messages for the DDS layer")
            sys.modules[mod_name] = mod
            setattr(root, pkg, mod)
    return root


msgs = _register_package_modules()
