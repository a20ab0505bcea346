"""rclpy.qos subset: QoSProfile and the policy enums, defaults as rmw_qos_profile_default."""

from __future__ import annotations

from enum import IntEnum

from .duration import Duration


class HistoryPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2
    UNKNOWN = 3


class ReliabilityPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class DurabilityPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class LivelinessPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    AUTOMATIC = 1
    MANUAL_BY_TOPIC = 3
    UNKNOWN = 4
    BEST_AVAILABLE = 5


def _dur(value) -> Duration:
    return value if isinstance(value, Duration) else Duration(nanoseconds=int(value or 0))


class QoSProfile:
    """ROS QoS profile; like rclpy, needs history or depth. Default: reliable, volatile, keep-last."""

    def __init__(self, *, history=None, depth=None, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE, lifespan=None, deadline=None,
                 liveliness=LivelinessPolicy.SYSTEM_DEFAULT, liveliness_lease_duration=None,
                 avoid_ros_namespace_conventions=False):
        if history is None and depth is None:
            raise ValueError("QoSProfile requires 'history' or 'depth'")
        self.history = HistoryPolicy(history if history is not None else HistoryPolicy.KEEP_LAST)
        self.depth = int(depth) if depth is not None else 10
        if self.history == HistoryPolicy.KEEP_LAST and self.depth < 1:
            raise ValueError("keep-last depth must be >= 1")
        self.reliability = ReliabilityPolicy(reliability)
        self.durability = DurabilityPolicy(durability)
        self.liveliness = LivelinessPolicy(liveliness)
        self.lifespan = _dur(lifespan)
        self.deadline = _dur(deadline)
        self.liveliness_lease_duration = _dur(liveliness_lease_duration)
        self.avoid_ros_namespace_conventions = avoid_ros_namespace_conventions

    def __eq__(self, other):
        return isinstance(other, QoSProfile) and vars(self) == vars(other)

    def __repr__(self):
        return (f"QoSProfile(history={self.history.name}, depth={self.depth}, "
                f"reliability={self.reliability.name}, durability={self.durability.name})")


def as_profile(qos) -> QoSProfile:
    """rclpy accepts a QoSProfile or a keep-last depth (int)."""
    if isinstance(qos, QoSProfile):
        return qos
    if isinstance(qos, int) and not isinstance(qos, bool):
        return QoSProfile(depth=qos)
    raise TypeError(f"qos_profile must be a QoSProfile or an int depth, not {type(qos).__name__}")


qos_profile_system_default = QoSProfile(depth=10)
qos_profile_sensor_data = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
qos_profile_parameters = QoSProfile(depth=1000)
qos_profile_services_default = QoSProfile(depth=10)
