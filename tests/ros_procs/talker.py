"""Test helper process: publishes std_msgs/Float64 on 'value' and DrillState on 'state' through
the DDS layer (or real rclpy where it and drill_twin_msgs import, unless DRILL_TWIN_MIDDLEWARE=fallback,
which the tests set), written as plain rclpy code. Usage: talker.py SECONDS [--ros-args ...]."""

import os
import sys

try:
    if os.environ.get("DRILL_TWIN_MIDDLEWARE") == "fallback":   # as the node: forced onto the DDS layer
        raise ImportError("DRILL_TWIN_MIDDLEWARE=fallback")
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from drill_twin_msgs.msg import DrillState
    from std_msgs.msg import Float64
except ImportError:
    from drill_twin.ros import rclpy_compat as rclpy
    from drill_twin.ros.rclpy_compat.executors import ExternalShutdownException
    from drill_twin.ros.rclpy_compat.node import Node
    from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import DrillState
    from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64


class Talker(Node):
    def __init__(self):
        super().__init__("talker", namespace="/dt_test")
        self.declare_parameter("period_s", 0.02)
        self.pub_value = self.create_publisher(Float64, "value", 10)
        self.pub_state = self.create_publisher(DrillState, "state", 10)
        self.k = 0
        self.create_timer(self.get_parameter("period_s").value, self.tick)

    def tick(self):
        self.k += 1
        self.pub_value.publish(Float64(data=0.5 * self.k))
        st = DrillState()
        st.header.stamp.sec = self.k
        st.header.stamp.nanosec = 250_000_000
        st.header.frame_id = "rig"
        st.hookload_n = 1.0e6 + self.k
        st.bit_rpm = 120.0
        st.on_bottom = True
        st.model = "lumped"
        self.pub_state.publish(st)


def main():
    seconds = float(sys.argv[1])
    rclpy.init(args=sys.argv)
    node = Talker()
    end = node.get_clock().now().nanoseconds + int(seconds * 1e9)
    try:
        while rclpy.ok() and node.get_clock().now().nanoseconds < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
