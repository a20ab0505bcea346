"""rclpy.context.Context: --ros-args parsing, DDS participant ownership, shutdown and signals."""

from __future__ import annotations

import signal
import threading
from typing import Any

import yaml

from drill_twin.errors import ConfigError

from . import logging as _logging


def _parse_value(text: str, name: str = "") -> Any:
    """`-p name:=value` values are YAML scalars/lists, as rcl parses them (`~` is the string "~", `[]` is
    not set, a list of mixed types or an empty value is an error)."""
    from .parameter import RclValueError, parse_rcl_yaml, rcl_value

    if not text.strip():
        raise ConfigError(f"-p {name}:=", "rcl cannot parse this parameter override: no value")
    try:
        return rcl_value(parse_rcl_yaml(text), name)
    except yaml.YAMLError:
        return text
    except RclValueError as exc:
        raise ConfigError(f"-p {name}:={text}", f"rcl cannot parse this parameter override: {exc}") from None


def parse_ros_args(args: list[str] | None) -> dict:
    """Split ``--ros-args ... [--]`` sections into params files, -p overrides, remaps, log level."""
    out = {"params_files": [], "params": {}, "remaps": [], "log_level": None, "non_ros": []}
    if not args:
        return out
    it = iter(args)
    in_ros = False
    for a in it:
        if a == "--ros-args":
            in_ros = True
        elif in_ros and a == "--":
            in_ros = False
        elif not in_ros:
            out["non_ros"].append(a)
        elif a == "--params-file":
            out["params_files"].append(next(it))
        elif a in ("-p", "--param"):
            name, _, value = next(it).partition(":=")
            out["params"][name] = _parse_value(value, name)
        elif a in ("-r", "--remap"):
            src, _, dst = next(it).partition(":=")
            out["remaps"].append((src, dst))
        elif a == "--log-level":
            out["log_level"] = next(it)
        else:
            raise ValueError(f"unsupported ROS argument {a!r}")
    return out


class Context:
    """One ROS context: parsed arguments, the DDS participant (created with the first node),
    a shutdown flag and a wake-up hook for executors."""

    def __init__(self):
        self._lock = threading.RLock()
        self._ok = False
        self._needs_cleanup = False   # shut down by a signal, DDS entities not yet released
        self.args = parse_ros_args(None)
        self.domain_id = 0
        self._dds = None
        self._executors: list = []
        self._on_shutdown: list = []

    def init(self, args=None, *, domain_id=None):
        from ._dds import domain_id_from_env
        with self._lock:
            if self._ok:
                raise RuntimeError("Context.init() must only be called once")
            self.args = parse_ros_args(list(args) if args is not None else None)
            from .parameter import load_parameter_file
            for path in self.args["params_files"]:   # rcl_init parses every params file (errors here)
                load_parameter_file(path, None)
            self.domain_id = domain_id if domain_id is not None else domain_id_from_env()
            level = self.args["log_level"]
            if level:
                _logging.set_default_level(_logging.LoggingSeverity[level.upper().replace("WARNING", "WARN")])
            self._ok = True
            self._needs_cleanup = True

    def ok(self) -> bool:
        return self._ok

    @property
    def dds(self):
        """The context's DdsParticipant, created on first use."""
        from ._dds import DdsParticipant
        with self._lock:
            if self._dds is None:
                self._dds = DdsParticipant(self.domain_id)
            return self._dds

    def on_shutdown(self, callback) -> None:
        self._on_shutdown.append(callback)

    def _wake(self) -> None:
        for ex in list(self._executors):
            ex.wake()

    def shutdown(self) -> None:
        with self._lock:
            if not self._needs_cleanup:
                raise RuntimeError("Context must be initialized before it can be shutdown")
            self._ok = False
            self._needs_cleanup = False
            callbacks, self._on_shutdown = self._on_shutdown, []
        for cb in callbacks:
            cb()
        self._wake()
        with self._lock:
            if self._dds is not None:
                self._dds.close()
                self._dds = None

    def try_shutdown(self) -> None:
        if self._needs_cleanup:
            self.shutdown()

    def request_shutdown(self) -> None:
        """Signal-safe: mark the context shut down and wake executors; cleanup follows in shutdown()."""
        self._ok = False
        self._wake()

    def get_domain_id(self) -> int:
        return self.domain_id


_default_context = Context()
_installed: dict[int, Any] = {}


def get_default_context() -> Context:
    return _default_context


def _signal_handler(signum, frame):
    """SIGINT/SIGTERM: shut the default context down so spin() returns (rclpy raises
    ExternalShutdownException there); SIGINT then chains to the previous handler (KeyboardInterrupt)."""
    _default_context.request_shutdown()
    prev = _installed.get(signum)
    if signum == signal.SIGINT and callable(prev):
        prev(signum, frame)


def install_signal_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in (signal.SIGINT, signal.SIGTERM):
        if sig not in _installed:
            _installed[sig] = signal.signal(sig, _signal_handler)


def uninstall_signal_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for sig, prev in list(_installed.items()):
        signal.signal(sig, prev if prev is not None else signal.SIG_DFL)
        del _installed[sig]
