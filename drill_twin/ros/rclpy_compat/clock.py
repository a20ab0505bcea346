"""rclpy.clock.Clock / ROSClock: system, steady, or ROS time that follows /clock with use_sim_time."""

from __future__ import annotations

import time as _time

from .time import ClockType, Time

__all__ = ["Clock", "ClockType", "ROSClock"]


class Clock:
    def __init__(self, *, clock_type=ClockType.SYSTEM_TIME):
        self._clock_type = ClockType(clock_type)
        self._ros_time_override: int | None = None   # set while sim time is active

    @property
    def clock_type(self) -> ClockType:
        return self._clock_type

    @property
    def ros_time_is_active(self) -> bool:
        return self._ros_time_override is not None

    def _set_ros_time_override(self, ns: int | None) -> None:
        self._ros_time_override = ns

    def now(self) -> Time:
        if self._clock_type == ClockType.STEADY_TIME:
            ns = _time.monotonic_ns()
        elif self._ros_time_override is not None:
            ns = self._ros_time_override
        else:
            ns = _time.time_ns()
        return Time(nanoseconds=ns, clock_type=self._clock_type)

    def __repr__(self):
        return f"Clock(clock_type={self._clock_type.name})"


class ROSClock(Clock):
    def __init__(self):
        super().__init__(clock_type=ClockType.ROS_TIME)
