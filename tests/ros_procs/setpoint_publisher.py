"""Test helper process: sends a setpoint profile to the drill_twin node as plain rclpy code.

Usage: setpoint_publisher.py PROFILE.json [--ros-args ...]. PROFILE: {"steps": [[t_s, channel, value],
...], "end_s": S, "repeat_hz": R}; channel is hook_velocity, motor_voltage or rpm, value a number or
"nan" / "inf" / "-inf". Times count from when the node's subscriptions have matched (at most 20 s of
waiting). With repeat_hz > 0 the latest value of every channel is re-sent at that rate (keeps them fresh).
Prints one JSON line per sent step: {"t_s", "channel", "value", "wall_ns"}.
"""

import json
import sys
import time

try:
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
except ImportError:
    from drill_twin.ros import rclpy_compat as rclpy
    from drill_twin.ros.rclpy_compat.executors import ExternalShutdownException
    from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64
    from drill_twin.ros.rclpy_compat.node import Node
    from drill_twin.ros.rclpy_compat.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.VOLATILE)
CHANNELS = ("hook_velocity", "motor_voltage", "rpm")


class SetpointPublisher(Node):
    def __init__(self, profile):
        super().__init__("setpoint_publisher")
        self.pubs = {ch: self.create_publisher(Float64, f"/drill_twin/cmd/{ch}", QOS) for ch in CHANNELS}
        self.steps = sorted(([float(t), ch, float(v)] for t, ch, v in profile["steps"]), key=lambda s: s[0])
        self.end_s = float(profile.get("end_s", self.steps[-1][0] if self.steps else 0.0))
        self.repeat_s = 1.0 / profile["repeat_hz"] if profile.get("repeat_hz") else None
        self.used = {ch for _, ch, _ in self.steps}

    def matched(self) -> bool:
        return all(self.pubs[ch].get_subscription_count() > 0 for ch in self.used)

    def send(self, ch, value):
        self.pubs[ch].publish(Float64(data=value))


def main():
    profile = json.loads(open(sys.argv[1]).read())
    rclpy.init(args=sys.argv)
    node = SetpointPublisher(profile)
    try:
        t_wait = time.monotonic()
        while rclpy.ok() and not node.matched() and time.monotonic() - t_wait < 20.0:
            rclpy.spin_once(node, timeout_sec=0.05)
        time.sleep(0.2)          # let reliable matching settle on both sides
        t0 = time.monotonic()
        latest, k, next_repeat = {}, 0, t0
        while rclpy.ok():
            now = time.monotonic() - t0
            while k < len(node.steps) and node.steps[k][0] <= now:
                _, ch, v = node.steps[k]
                node.send(ch, v)
                latest[ch] = v
                print(json.dumps({"t_s": now, "channel": ch, "value": repr(v), "wall_ns": time.time_ns()}),
                      flush=True)
                k += 1
            if node.repeat_s and time.monotonic() >= next_repeat:
                for ch, v in latest.items():
                    node.send(ch, v)
                next_repeat += node.repeat_s
            if now >= node.end_s and k >= len(node.steps):
                break
            nxt = node.steps[k][0] if k < len(node.steps) else node.end_s
            if node.repeat_s:
                nxt = min(nxt, next_repeat - t0)
            rclpy.spin_once(node, timeout_sec=max(0.0, min(nxt - now, 0.05)))
        time.sleep(0.3)          # reliable delivery of the last samples before the writers go
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
