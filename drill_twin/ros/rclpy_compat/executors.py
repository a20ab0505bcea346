"""rclpy.executors subset: a single-threaded executor over a Cyclone WaitSet."""

from __future__ import annotations

import time as _time

from cyclonedds.core import GuardCondition, WaitSet

from .context import Context, get_default_context

_MAX_WAIT_NS = 100_000_000   # wake at least every 100 ms so Python signal handlers run promptly


class ExternalShutdownException(Exception):
    """Context was shut down (rclpy.shutdown() or SIGINT/SIGTERM) while spinning."""


class ShutdownException(Exception):
    pass


class SingleThreadedExecutor:
    """Runs due timers and subscription callbacks of its nodes in the calling thread."""

    def __init__(self, *, context: Context | None = None):
        self._context = context or get_default_context()
        self._nodes: list = []
        self._waitset = None
        self._guard = None
        self._attached_version = None
        self._is_shutdown = False
        self._context._executors.append(self)

    @property
    def context(self) -> Context:
        return self._context

    def add_node(self, node) -> bool:
        if node in self._nodes:
            return False
        self._nodes.append(node)
        node._executors.append(self)
        self._attached_version = None
        self.wake()
        return True

    def remove_node(self, node) -> None:
        if node in self._nodes:
            self._nodes.remove(node)
            node._executors.remove(self)
            self._attached_version = None

    def get_nodes(self) -> list:
        return list(self._nodes)

    def wake(self) -> None:
        if self._guard is not None:
            try:
                self._guard.set(True)
            except Exception:  # noqa: BLE001 - participant already gone during shutdown
                pass

    def _sync_waitset(self) -> None:
        version = tuple((id(n), n.graph_version) for n in self._nodes)
        if self._waitset is not None and version == self._attached_version:
            return
        participant = self._context.dds.participant
        self._waitset = WaitSet(participant)
        self._guard = GuardCondition(participant)
        self._waitset.attach(self._guard)
        for node in self._nodes:
            for sub in node.subscriptions:
                self._waitset.attach(sub.condition)
        self._attached_version = version

    def _execute_ready(self) -> bool:
        did = False
        for node in list(self._nodes):
            for timer in list(node.timers):
                if timer.is_ready():
                    timer._call()
                    did = True
            for sub in list(node.subscriptions):
                for msg in sub.take():
                    sub.callback(msg)
                    did = True
        return did

    def _next_timer_wait_ns(self) -> int | None:
        best = None
        for node in self._nodes:
            for timer in node.timers:
                if timer.uses_sim_time:      # woken by the /clock subscription instead
                    continue
                left = timer.time_until_next_call()
                if left is not None and (best is None or left < best):
                    best = left
        return best

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Wait (up to timeout_sec; None = until work) for due timers or data, then run them."""
        deadline = None if timeout_sec is None else _time.monotonic_ns() + int(max(timeout_sec, 0) * 1e9)
        while True:
            if not self._context.ok():
                raise ExternalShutdownException()
            if self._is_shutdown:
                return
            self._sync_waitset()
            if self._execute_ready():
                return
            now = _time.monotonic_ns()
            wait = _MAX_WAIT_NS
            t = self._next_timer_wait_ns()
            if t is not None:
                wait = min(wait, t)
            if deadline is not None:
                if now >= deadline:
                    return
                wait = min(wait, deadline - now)
            if wait > 0:
                self._waitset.wait(wait)
            self._guard.set(False)

    def spin(self) -> None:
        while not self._is_shutdown:
            self.spin_once()

    def spin_until_future_complete(self, future, timeout_sec=None):
        raise NotImplementedError("futures are not supported by the DDS layer")

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        self._is_shutdown = True
        for node in list(self._nodes):
            self.remove_node(node)
        if self in self._context._executors:
            self._context._executors.remove(self)
        self._waitset = None
        self._guard = None
        return True


Executor = SingleThreadedExecutor
