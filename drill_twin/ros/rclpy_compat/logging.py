"""rclpy.logging subset: named loggers printing rcutils' default format to stderr."""

from __future__ import annotations

import sys
import time
from enum import IntEnum


class LoggingSeverity(IntEnum):
    UNSET = 0
    DEBUG = 10
    INFO = 20
    WARN = 30
    ERROR = 40
    FATAL = 50


_levels: dict[str, LoggingSeverity] = {}
_default_level = LoggingSeverity.INFO


def set_default_level(level) -> None:
    global _default_level
    _default_level = LoggingSeverity(level)


class RcutilsLogger:
    """Logger with rclpy's call signature (once=, throttle_duration_sec=, skip_first=)."""

    def __init__(self, name: str = ""):
        self.name = name
        self._once: set = set()
        self._last: dict = {}
        self._first_skipped: set = set()

    def get_child(self, name: str) -> "RcutilsLogger":
        return RcutilsLogger(f"{self.name}.{name}" if self.name else name)

    def set_level(self, level) -> None:
        _levels[self.name] = LoggingSeverity(level)

    def get_effective_level(self) -> LoggingSeverity:
        name = self.name
        while name:
            if name in _levels and _levels[name] != LoggingSeverity.UNSET:
                return _levels[name]
            name = name.rpartition(".")[0]
        return _default_level

    def is_enabled_for(self, severity) -> bool:
        return severity >= self.get_effective_level()

    def log(self, message, severity, *, once=False, throttle_duration_sec=None, skip_first=False,
            throttle_time_source_type=None) -> bool:
        severity = LoggingSeverity(severity)
        if not self.is_enabled_for(severity):
            return False
        caller = sys._getframe(2)
        key = (caller.f_code.co_filename, caller.f_lineno)
        if once:
            if key in self._once:
                return False
            self._once.add(key)
        if skip_first and key not in self._first_skipped:
            self._first_skipped.add(key)
            return False
        if throttle_duration_sec:
            now = time.monotonic()
            if now - self._last.get(key, -1e18) < throttle_duration_sec:
                return False
            self._last[key] = now
        print(f"[{severity.name}] [{time.time():.9f}] [{self.name}]: {message}", file=sys.stderr, flush=True)
        return True

    def debug(self, message, **kw):
        return self.log(message, LoggingSeverity.DEBUG, **kw)

    def info(self, message, **kw):
        return self.log(message, LoggingSeverity.INFO, **kw)

    def warning(self, message, **kw):
        return self.log(message, LoggingSeverity.WARN, **kw)

    warn = warning

    def error(self, message, **kw):
        return self.log(message, LoggingSeverity.ERROR, **kw)

    def fatal(self, message, **kw):
        return self.log(message, LoggingSeverity.FATAL, **kw)


def get_logger(name: str) -> RcutilsLogger:
    return RcutilsLogger(name)
