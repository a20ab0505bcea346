"""rclpy.node.Node subset over Cyclone DDS: parameters, publishers, subscriptions, timers, clock."""

from __future__ import annotations

import re
import time as _time
from typing import Any, Callable

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState

from . import logging as _logging
from .clock import Clock
from .context import Context, get_default_context
from .exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    NotInitializedException,
    ParameterAlreadyDeclaredException,
    ParameterImmutableException,
    ParameterNotDeclaredException,
)
from .msg import message_class, ros_typename
from .parameter import Parameter, load_parameter_file
from .qos import QoSProfile, ReliabilityPolicy, as_profile
from .time import ClockType

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_TOKEN_RE = re.compile(r"^[A-Za-z_{}~][A-Za-z0-9_{}/~]*$")


def _descriptor_cls():
    return message_class("rcl_interfaces/msg/ParameterDescriptor")


def _result(successful: bool, reason: str = ""):
    return message_class("rcl_interfaces/msg/SetParametersResult")(successful=successful, reason=reason)


class Publisher:
    """rclpy Publisher: ``publish(msg)`` writes one sample on ``rt<topic>``."""

    def __init__(self, node: "Node", msg_type: type, topic: str, qos: QoSProfile):
        self.msg_type, self.topic_name, self.qos_profile = msg_type, topic, qos
        self._node = node
        self._writer = node.context.dds.create_writer(topic, msg_type, qos)
        node.context.dds.associate(node.get_namespace(), node.get_name(), "writers", self._writer)

    @property
    def topic(self) -> str:
        return self.topic_name

    def publish(self, msg) -> None:
        if not isinstance(msg, self.msg_type):
            raise TypeError(f"Expected {self.msg_type.__name__}, got {type(msg).__name__}")
        self._writer.write(msg)

    def get_subscription_count(self) -> int:
        return self._writer.get_publication_matched_status().current_count

    @property
    def handle(self):
        return self._writer

    def destroy(self) -> None:
        if self._writer is not None:
            dds = self._node.context._dds
            if dds is not None:
                dds.dissociate(self._node.get_namespace(), self._node.get_name(), "writers", self._writer)
            self._writer.__del__()
            self._writer = None


class Subscription:
    """rclpy Subscription: the executor takes samples and calls ``callback(msg)`` for each."""

    def __init__(self, node: "Node", msg_type: type, topic: str, callback: Callable, qos: QoSProfile):
        self.msg_type, self.topic_name, self.callback, self.qos_profile = msg_type, topic, callback, qos
        self._node = node
        self._reader = node.context.dds.create_reader(topic, msg_type, qos)
        self.condition = ReadCondition(self._reader, SampleState.NotRead | ViewState.Any | InstanceState.Any)
        node.context.dds.associate(node.get_namespace(), node.get_name(), "readers", self._reader)

    @property
    def topic(self) -> str:
        return self.topic_name

    @property
    def handle(self):
        return self._reader

    def take(self, n: int = 64) -> list:
        """Valid samples waiting in the reader (disposals/no-writer notices are dropped)."""
        if self._reader is None:
            return []
        return [s for s in self._reader.take(N=n) if isinstance(s, self.msg_type)]

    def destroy(self) -> None:
        if self._reader is not None:
            dds = self._node.context._dds
            if dds is not None:
                dds.dissociate(self._node.get_namespace(), self._node.get_name(), "readers", self._reader)
            self.condition.__del__()
            self._reader.__del__()
            self._reader = None


class Timer:
    """rcl-style periodic timer: phase-locked deadlines, missed periods skipped (not queued)."""

    def __init__(self, callback: Callable, period_ns: int, clock: Clock, autostart: bool = True):
        self.callback, self.timer_period_ns, self.clock = callback, int(period_ns), clock
        self._canceled = not autostart
        self._sim = clock.ros_time_is_active
        self._last = self._now()
        self._next = self._last + self.timer_period_ns

    def _now(self) -> int:
        if self.clock.clock_type == ClockType.ROS_TIME and self.clock.ros_time_is_active:
            return self.clock.now().nanoseconds
        return _time.monotonic_ns()

    def _sync_time_base(self) -> None:
        sim = self.clock.ros_time_is_active
        if sim != self._sim:
            self._sim = sim
            self.reset()

    @property
    def uses_sim_time(self) -> bool:
        return self.clock.clock_type == ClockType.ROS_TIME and self.clock.ros_time_is_active

    def is_ready(self) -> bool:
        self._sync_time_base()
        return not self._canceled and self._now() >= self._next

    def time_until_next_call(self) -> int | None:
        """Nanoseconds to the next deadline (<= 0 when due), None when canceled."""
        if self._canceled:
            return None
        self._sync_time_base()
        return self._next - self._now()

    def time_since_last_call(self) -> int:
        return self._now() - self._last

    def _call(self) -> None:
        now = self._now()
        self._last = now
        self._next += self.timer_period_ns
        if self._next <= now and self.timer_period_ns > 0:   # fell behind: skip missed periods
            behind = now - self._next
            self._next += (behind // self.timer_period_ns + 1) * self.timer_period_ns
        self.callback()

    def cancel(self) -> None:
        self._canceled = True

    def is_canceled(self) -> bool:
        return self._canceled

    def reset(self) -> None:
        self._canceled = False
        self._last = self._now()
        self._next = self._last + self.timer_period_ns

    def destroy(self) -> None:
        self._canceled = True


class Node:
    """rclpy.node.Node: the subset drill_twin uses (see package docstring)."""

    def __init__(self, node_name: str, *, context: Context | None = None, cli_args=None,
                 namespace: str | None = None, use_global_arguments: bool = True,
                 enable_rosout: bool = True, start_parameter_services: bool = True,
                 parameter_overrides: list[Parameter] | None = None,
                 allow_undeclared_parameters: bool = False,
                 automatically_declare_parameters_from_overrides: bool = False):
        self.context = context or get_default_context()
        if not self.context.ok():
            raise NotInitializedException("cannot create a Node: rclpy.init() has not been called")
        from .context import parse_ros_args
        local = parse_ros_args(cli_args)
        glob = self.context.args if use_global_arguments else parse_ros_args(None)
        self._remaps = [*glob["remaps"], *local["remaps"]]
        for src, dst in self._remaps:
            if src == "__node":
                node_name = dst
            elif src == "__ns":
                namespace = dst
        if not _NAME_RE.match(node_name):
            raise ValueError(f"invalid node name {node_name!r}")
        ns = (namespace or "/").strip()
        ns = "/" + ns.strip("/") if ns.strip("/") else "/"
        self._name, self._namespace = node_name, ns
        self._logger = _logging.get_logger(self.get_fully_qualified_name().lstrip("/").replace("/", "."))

        overrides: dict[str, Any] = {}
        for path in [*glob["params_files"], *local["params_files"]]:
            overrides.update(load_parameter_file(path, self.get_fully_qualified_name()))
        overrides.update(glob["params"])
        overrides.update(local["params"])
        for p in parameter_overrides or []:
            overrides[p.name] = p.value
        self._overrides = overrides
        self._parameters: dict[str, Parameter] = {}
        self._descriptors: dict[str, Any] = {}
        self._allow_undeclared = allow_undeclared_parameters
        self._on_set_callbacks: list[Callable] = []

        self.publishers: list[Publisher] = []
        self.subscriptions: list[Subscription] = []
        self.timers: list[Timer] = []
        self._executors: list = []
        self.graph_version = 0   # bumped when subscriptions change (executors re-attach conditions)
        self._clock = Clock(clock_type=ClockType.ROS_TIME)
        self._clock_sub: Subscription | None = None

        self.context.dds.add_node(self._namespace, self._name)
        self._destroyed = False
        self.declare_parameter("use_sim_time", False)
        self._apply_use_sim_time(self.get_parameter("use_sim_time").value)
        if automatically_declare_parameters_from_overrides:
            for name, value in overrides.items():
                if name not in self._parameters:
                    self.declare_parameter(name, value)

    # -- names --------------------------------------------------------------------------------
    def get_publishers_info_by_topic(self, topic_name: str) -> list:
        """Writers discovered on a topic (rclpy's TopicEndpointInfo, with the fields the node reads:
        topic_type as pkg/msg/Name)."""
        from types import SimpleNamespace

        from drill_twin import interfaces

        fq = self.resolve_topic_name(topic_name)
        return [SimpleNamespace(topic_type=interfaces.normalize(t), participant=p)
                for t, p in self.context.dds.publications(fq)]

    def get_name(self) -> str:
        return self._name

    def get_namespace(self) -> str:
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        return f"{self._namespace.rstrip('/')}/{self._name}"

    def resolve_topic_name(self, topic: str, *, only_expand: bool = False) -> str:
        """ROS name expansion ('~', relative, {node}/{ns}) followed by remapping."""
        fq = self._expand(topic)
        if not only_expand:
            for src, dst in self._remaps:
                if src.startswith("__"):
                    continue
                if self._expand(src) == fq:
                    return self._expand(dst)
        return fq

    def _expand(self, topic: str) -> str:
        topic = topic.replace("{node}", self._name).replace("{ns}", self._namespace)
        if not topic or not _TOKEN_RE.match(topic.lstrip("/")) and topic != "~":
            raise ValueError(f"invalid topic name {topic!r}")
        if topic == "~" or topic.startswith("~/"):
            topic = self.get_fully_qualified_name() + topic[1:]
        elif not topic.startswith("/"):
            topic = f"{self._namespace.rstrip('/')}/{topic}"
        if "//" in topic or topic.endswith("/"):
            raise ValueError(f"invalid topic name {topic!r}")
        return topic

    # -- logging / clock ------------------------------------------------------------------------
    def get_logger(self) -> _logging.RcutilsLogger:
        return self._logger

    def get_clock(self) -> Clock:
        return self._clock

    def _apply_use_sim_time(self, enabled: bool) -> None:
        if enabled and self._clock_sub is None:
            clock_cls = message_class("rosgraph_msgs/msg/Clock")
            self._clock._set_ros_time_override(0)
            self._clock_sub = self.create_subscription(
                clock_cls, "/clock", self._on_clock,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        elif not enabled and self._clock_sub is not None:
            self.destroy_subscription(self._clock_sub)
            self._clock_sub = None
            self._clock._set_ros_time_override(None)

    def _on_clock(self, msg) -> None:
        self._clock._set_ros_time_override(msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    # -- parameters ------------------------------------------------------------------------------
    def declare_parameter(self, name: str, value: Any = None, descriptor=None,
                          ignore_override: bool = False) -> Parameter:
        """Declare with a default (or a Parameter.Type); an override from --params-file / -p /
        parameter_overrides wins, type- and range-checked against the descriptor like rclpy."""
        if name in self._parameters:
            raise ParameterAlreadyDeclaredException([name])
        descriptor = descriptor if descriptor is not None else _descriptor_cls()()
        if isinstance(value, Parameter.Type):
            ptype, value = value, None
        else:
            ptype = Parameter.Type.from_parameter_value(value)
        if descriptor.type == 0:
            descriptor.type = int(ptype)
        descriptor.name = name
        if not ignore_override and name in self._overrides:
            value = self._overrides[name]   # an int for a double parameter is rejected, as in rclpy
        param = Parameter(name, value=value)
        self._check(param, descriptor, initial=True)
        self._parameters[name] = param
        self._descriptors[name] = descriptor
        return param

    def declare_parameters(self, namespace: str, parameters: list) -> list[Parameter]:
        out = []
        for entry in parameters:
            name, *rest = entry
            full = f"{namespace}.{name}" if namespace else name
            out.append(self.declare_parameter(full, *rest))
        return out

    def _check(self, param: Parameter, descriptor, *, initial: bool = False) -> None:
        expected = Parameter.Type(descriptor.type)
        if not descriptor.dynamic_typing and expected != Parameter.Type.NOT_SET and \
                param.type_ != expected and param.value is not None:
            raise InvalidParameterTypeException(param, expected)
        if descriptor.read_only and not initial:
            raise ParameterImmutableException(param.name)
        v = param.value
        if descriptor.floating_point_range and isinstance(v, float):
            r = descriptor.floating_point_range[0]
            ok = (r.from_value <= v <= r.to_value) or abs(v - r.from_value) < 1e-9 or abs(v - r.to_value) < 1e-9
            if ok and r.step > 0:
                k = round((v - r.from_value) / r.step)
                ok = abs(r.from_value + k * r.step - v) <= 1e-9 * max(1.0, abs(v)) or abs(v - r.to_value) < 1e-9
            if not ok:
                raise InvalidParameterValueException(param.name, v, f"not in range [{r.from_value}, {r.to_value}]"
                                                     + (f" with step {r.step}" if r.step else ""))
        if descriptor.integer_range and isinstance(v, int) and not isinstance(v, bool):
            r = descriptor.integer_range[0]
            ok = r.from_value <= v <= r.to_value and (r.step == 0 or (v - r.from_value) % r.step == 0
                                                      or v == r.to_value)
            if not ok:
                raise InvalidParameterValueException(param.name, v, f"not in range [{r.from_value}, {r.to_value}]"
                                                     + (f" with step {r.step}" if r.step else ""))

    def has_parameter(self, name: str) -> bool:
        return name in self._parameters

    def get_parameter(self, name: str) -> Parameter:
        if name in self._parameters:
            return self._parameters[name]
        if self._allow_undeclared:
            return Parameter(name, Parameter.Type.NOT_SET, None)
        raise ParameterNotDeclaredException(name)

    def get_parameters(self, names: list[str]) -> list[Parameter]:
        return [self.get_parameter(n) for n in names]

    def get_parameter_or(self, name: str, alternative_value: Parameter | None = None) -> Parameter:
        if alternative_value is None:
            alternative_value = Parameter(name, Parameter.Type.NOT_SET)
        return self._parameters.get(name, alternative_value)

    def get_parameters_by_prefix(self, prefix: str) -> dict[str, Parameter]:
        pre = prefix + "." if prefix else ""
        return {k[len(pre):]: v for k, v in self._parameters.items() if k.startswith(pre)}

    def describe_parameter(self, name: str):
        if name not in self._descriptors:
            raise ParameterNotDeclaredException(name)
        return self._descriptors[name]

    def add_on_set_parameters_callback(self, callback: Callable) -> None:
        self._on_set_callbacks.insert(0, callback)

    def remove_on_set_parameters_callback(self, callback: Callable) -> None:
        self._on_set_callbacks.remove(callback)

    def set_parameters(self, parameter_list: list[Parameter]) -> list:
        return [self.set_parameters_atomically([p]) for p in parameter_list]

    def set_parameters_atomically(self, parameter_list: list[Parameter]):
        for p in parameter_list:
            if p.name not in self._parameters and not self._allow_undeclared:
                raise ParameterNotDeclaredException(p.name)
            desc = self._descriptors.get(p.name)
            if desc is not None:
                try:
                    self._check(p, desc)
                except (InvalidParameterTypeException, InvalidParameterValueException,
                        ParameterImmutableException) as exc:
                    return _result(False, str(exc))
        for cb in self._on_set_callbacks:
            res = cb(list(parameter_list))
            if not res.successful:
                return res
        for p in parameter_list:
            self._parameters[p.name] = p
            if p.name == "use_sim_time":
                self._apply_use_sim_time(bool(p.value))
        return _result(True)

    # -- entities --------------------------------------------------------------------------------
    def create_publisher(self, msg_type: type, topic: str, qos_profile, *, callback_group=None,
                         event_callbacks=None, qos_overriding_options=None, publisher_class=None) -> Publisher:
        ros_typename(msg_type)
        pub = Publisher(self, msg_type, self.resolve_topic_name(topic), as_profile(qos_profile))
        self.publishers.append(pub)
        return pub

    def create_subscription(self, msg_type: type, topic: str, callback: Callable, qos_profile, *,
                            callback_group=None, event_callbacks=None, qos_overriding_options=None,
                            raw: bool = False) -> Subscription:
        if raw:
            raise NotImplementedError("raw subscriptions are not supported by the DDS layer")
        ros_typename(msg_type)
        sub = Subscription(self, msg_type, self.resolve_topic_name(topic), callback, as_profile(qos_profile))
        self.subscriptions.append(sub)
        self.graph_version += 1
        self._wake_executors()
        return sub

    def create_timer(self, timer_period_sec: float, callback: Callable, callback_group=None,
                     clock: Clock | None = None, autostart: bool = True) -> Timer:
        if timer_period_sec < 0:
            raise ValueError("timer period must not be negative")
        timer = Timer(callback, int(round(timer_period_sec * 1e9)), clock or self._clock, autostart)
        self.timers.append(timer)
        self._wake_executors()
        return timer

    def create_rate(self, *args, **kwargs):
        raise NotImplementedError("Rate is not supported by the DDS layer; use a timer")

    def destroy_publisher(self, publisher: Publisher) -> bool:
        if publisher in self.publishers:
            self.publishers.remove(publisher)
            publisher.destroy()
            return True
        return False

    def destroy_subscription(self, subscription: Subscription) -> bool:
        if subscription in self.subscriptions:
            self.subscriptions.remove(subscription)
            self.graph_version += 1
            self._wake_executors()
            subscription.destroy()
            return True
        return False

    def destroy_timer(self, timer: Timer) -> bool:
        if timer in self.timers:
            self.timers.remove(timer)
            timer.destroy()
            return True
        return False

    def _wake_executors(self) -> None:
        for ex in list(self._executors):
            ex.wake()

    def destroy_node(self) -> None:
        """Release publishers, subscriptions and timers and leave the ROS graph."""
        if self._destroyed:
            return
        self._destroyed = True
        for ex in list(self._executors):
            ex.remove_node(self)
        for t in list(self.timers):
            self.destroy_timer(t)
        for s in list(self.subscriptions):
            self.destroy_subscription(s)
        for p in list(self.publishers):
            self.destroy_publisher(p)
        dds = self.context._dds
        if dds is not None:
            dds.remove_node(self._namespace, self._name)
