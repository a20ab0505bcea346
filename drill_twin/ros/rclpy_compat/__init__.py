"""A small rclpy-compatible layer over the cyclonedds Python binding (for machines without ROS 2).

Node code is written as plain rclpy and picks this layer only when rclpy is missing::

    try:
        import rclpy
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
        from rclpy.executors import ExternalShutdownException
        from rcl_interfaces.msg import ParameterDescriptor, FloatingPointRange
        from std_msgs.msg import Float64
        from drill_twin_msgs.msg import DrillState, StickSlip
    except ImportError:
        from drill_twin.ros import rclpy_compat as rclpy
        from drill_twin.ros.rclpy_compat.node import Node
        from drill_twin.ros.rclpy_compat.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy, HistoryPolicy
        from drill_twin.ros.rclpy_compat.executors import ExternalShutdownException
        from drill_twin.ros.rclpy_compat.msgs.rcl_interfaces import ParameterDescriptor, FloatingPointRange
        from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64
        from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import DrillState, StickSlip

Supported: init/shutdown/try_shutdown/ok, spin/spin_once (single-threaded), Node with parameters
(declare_parameter with descriptors and ranges, --params-file / -p / parameter_overrides,
use_sim_time following /clock), publishers, subscriptions, timers, clock, logger, QoS profiles.
DDS conventions follow rmw_cyclonedds_cpp (see ``_dds``). Not supported: services, actions,
parameter services (``ros2 param``), /rosout, callback groups, multi-threaded executors, futures.
"""

from __future__ import annotations

import sys

from . import clock, duration, exceptions, executors, logging, msg, parameter, qos, time  # noqa: F401
from . import context as _context_mod
from . import node  # noqa: F401
from .context import Context, get_default_context
from .msg import message_class, msgs  # noqa: F401

_global_executor: executors.SingleThreadedExecutor | None = None


def init(*, args: list[str] | None = None, context: Context | None = None, domain_id: int | None = None,
         signal_handler_options=None) -> None:
    """Initialise the (default) context; `args` defaults to sys.argv like rclpy."""
    ctx = context or get_default_context()
    ctx.init(sys.argv if args is None else args, domain_id=domain_id)
    if ctx is get_default_context() and signal_handler_options is not False:
        _context_mod.install_signal_handlers()


def ok(*, context: Context | None = None) -> bool:
    return (context or get_default_context()).ok()


def shutdown(*, context: Context | None = None, uninstall_handlers: bool | None = None) -> None:
    global _global_executor
    ctx = context or get_default_context()
    if _global_executor is not None and _global_executor.context is ctx:
        _global_executor.shutdown()
        _global_executor = None
    ctx.shutdown()
    if ctx is get_default_context() and uninstall_handlers is not False:
        _context_mod.uninstall_signal_handlers()


def try_shutdown(*, context: Context | None = None, uninstall_handlers: bool | None = None) -> None:
    ctx = context or get_default_context()
    if ctx._needs_cleanup:
        shutdown(context=ctx, uninstall_handlers=uninstall_handlers)
    elif ctx is get_default_context() and uninstall_handlers is not False:
        _context_mod.uninstall_signal_handlers()


def get_global_executor() -> executors.SingleThreadedExecutor:
    global _global_executor
    if _global_executor is None or _global_executor._is_shutdown:
        _global_executor = executors.SingleThreadedExecutor()
    return _global_executor


def create_node(node_name: str, **kwargs) -> node.Node:
    return node.Node(node_name, **kwargs)


def spin(node_: node.Node, executor=None) -> None:
    """Spin until the context shuts down (raises ExternalShutdownException then, as rclpy does)."""
    executor = executor or get_global_executor()
    added = executor.add_node(node_)
    try:
        executor.spin()
    finally:
        if added:
            executor.remove_node(node_)


def spin_once(node_: node.Node, *, executor=None, timeout_sec: float | None = None) -> None:
    executor = executor or get_global_executor()
    added = executor.add_node(node_)
    try:
        executor.spin_once(timeout_sec=timeout_sec)
    finally:
        if added:
            executor.remove_node(node_)
