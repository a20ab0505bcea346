"""rclpy.duration.Duration (signed nanoseconds)."""

from __future__ import annotations


class Duration:
    __slots__ = ("_ns",)

    def __init__(self, *, seconds: float = 0, nanoseconds: int = 0):
        self._ns = int(round(seconds * 1e9)) + int(nanoseconds)

    @property
    def nanoseconds(self) -> int:
        return self._ns

    def to_msg(self):
        from .msg import message_class
        sec, ns = divmod(self._ns, 1_000_000_000)
        return message_class("builtin_interfaces/msg/Duration")(sec=sec, nanosec=ns)

    @classmethod
    def from_msg(cls, msg) -> "Duration":
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec)

    def __eq__(self, other):
        return isinstance(other, Duration) and self._ns == other._ns

    def __lt__(self, other):
        return self._ns < other._ns

    def __le__(self, other):
        return self._ns <= other._ns

    def __gt__(self, other):
        return self._ns > other._ns

    def __ge__(self, other):
        return self._ns >= other._ns

    def __hash__(self):
        return hash(self._ns)

    def __repr__(self):
        return f"Duration(nanoseconds={self._ns})"
