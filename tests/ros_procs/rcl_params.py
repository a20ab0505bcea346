"""Test helper: how a parameter layer reads ROS arguments. Usage: rcl_params.py {rclpy|fallback} CASES.json
where CASES.json is a list of argument lists (after --ros-args). Prints one JSON list: per case
{"error": true} when init / node creation rejects the arguments, else {"overrides": {name: [TYPE, value]}}
(rclpy: the node's parameter overrides as rcl parsed them)."""
import json
import sys


def read(which: str, ros_args: list[str]) -> dict:
    args = ["rcl_params", "--ros-args", *ros_args]
    if which == "rclpy":
        import rclpy
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        try:
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
            node = Node("drill_twin")
        except Exception:  # noqa: BLE001 - rcl's RCLError
            rclpy.try_shutdown()
            return {"error": True}
        got = {k: [v.type_.name, v.value] for k, v in node._parameter_overrides.items()}
    else:
        from drill_twin.errors import ConfigError
        from drill_twin.ros import rclpy_compat as rclpy
        from drill_twin.ros.rclpy_compat.node import Node
        from drill_twin.ros.rclpy_compat.parameter import Parameter

        try:
            rclpy.init(args=args, signal_handler_options=False)
            node = Node("drill_twin")
        except ConfigError:
            rclpy.try_shutdown()
            return {"error": True}
        got = {k: [Parameter.Type.from_parameter_value(v).name, v] for k, v in node._overrides.items()}
    for k, (t, v) in got.items():
        if not isinstance(v, (str, bytes)) and hasattr(v, "__len__"):
            got[k] = [t, list(v)]
    node.destroy_node()
    rclpy.try_shutdown()
    return {"overrides": got}


def main():
    which, cases = sys.argv[1], json.loads(open(sys.argv[2]).read())
    print(json.dumps([read(which, c) for c in cases]))


if __name__ == "__main__":
    main()
