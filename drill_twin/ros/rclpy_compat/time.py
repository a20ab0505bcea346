"""rclpy.time.Time: nanoseconds on a clock type, to/from builtin_interfaces/Time."""

from __future__ import annotations

from enum import IntEnum

from .duration import Duration


class ClockType(IntEnum):
    UNINITIALIZED = 0
    ROS_TIME = 1
    SYSTEM_TIME = 2
    STEADY_TIME = 3


class Time:
    __slots__ = ("_ns", "_clock_type")

    def __init__(self, *, seconds: float = 0, nanoseconds: int = 0, clock_type=ClockType.SYSTEM_TIME):
        ns = int(round(seconds * 1e9)) + int(nanoseconds)
        if ns < 0:
            raise ValueError("time cannot be negative")
        self._ns = ns
        self._clock_type = ClockType(clock_type)

    @property
    def nanoseconds(self) -> int:
        return self._ns

    @property
    def clock_type(self) -> ClockType:
        return self._clock_type

    def seconds_nanoseconds(self) -> tuple[int, int]:
        return divmod(self._ns, 1_000_000_000)

    def to_msg(self):
        from .msg import message_class
        sec, ns = self.seconds_nanoseconds()
        return message_class("builtin_interfaces/msg/Time")(sec=sec, nanosec=ns)

    @classmethod
    def from_msg(cls, msg, clock_type=ClockType.ROS_TIME) -> "Time":
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec, clock_type=clock_type)

    def _check(self, other):
        if not isinstance(other, Time) or other._clock_type != self._clock_type:
            raise TypeError("can only compare Time with Time of the same clock type")

    def __add__(self, other):
        if not isinstance(other, Duration):
            return NotImplemented
        return Time(nanoseconds=self._ns + other.nanoseconds, clock_type=self._clock_type)

    __radd__ = __add__

    def __sub__(self, other):
        if isinstance(other, Time):
            self._check(other)
            return Duration(nanoseconds=self._ns - other._ns)
        if isinstance(other, Duration):
            return Time(nanoseconds=self._ns - other.nanoseconds, clock_type=self._clock_type)
        return NotImplemented

    def __eq__(self, other):
        self._check(other)
        return self._ns == other._ns

    def __lt__(self, other):
        self._check(other)
        return self._ns < other._ns

    def __le__(self, other):
        self._check(other)
        return self._ns <= other._ns

    def __gt__(self, other):
        self._check(other)
        return self._ns > other._ns

    def __ge__(self, other):
        self._check(other)
        return self._ns >= other._ns

    def __hash__(self):
        return hash((self._ns, self._clock_type))

    def __repr__(self):
        return f"Time(nanoseconds={self._ns}, clock_type={self._clock_type.name})"
