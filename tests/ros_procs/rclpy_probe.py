"""Test helper process on REAL rclpy (never the fallback layer): probes the drill_twin node as any ROS 2
tool would and prints one JSON object. Usage: rclpy_probe.py SECONDS [PARAM ...] [--clock].

- graph: node names, topic names and types, publisher endpoint info (type hash, reliability) of the
  node's topics, and the type hash rclpy itself computes for each type (its own subscription's);
- data: DrillState on /drill_twin/state for SECONDS (receive times, stamps, hook velocity), with an
  incompatible-QoS counter on every subscription;
- setpoint: after 1 s it sends cmd/hook_velocity 0.0123 and notes when the first state carrying it arrives;
- parameters: the node's parameter services (rclpy node only; the fallback has none) for each PARAM;
- --clock: publishes /clock (10 ms every 20 ms, from 100 s) for a node under use_sim_time and records it.
"""
import json
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from drill_twin_msgs.msg import DrillState, StickSlip
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

TOPICS = {"/drill_twin/state": DrillState, "/drill_twin/stick_slip": StickSlip, "/drill_twin/hookload": Float64,
          "/diagnostics": DiagnosticArray}
SETPOINT = 0.0123


def main():
    seconds = float(sys.argv[1])
    params = [a for a in sys.argv[2:] if not a.startswith("--")]
    with_clock = "--clock" in sys.argv
    rclpy.init(args=["rclpy_probe"])
    node = Node("rclpy_probe")
    out = {"incompatible_qos": 0, "states": [], "setpoint": None, "params": {}, "clock_sent": [],
           "frame_id": None, "pacing": {}}

    def bad_qos(_event):
        out["incompatible_qos"] += 1

    events = SubscriptionEventCallbacks(incompatible_qos=bad_qos)
    qos = QoSProfile(depth=1000)
    t0 = time.monotonic()
    sent = {}

    def on_state(m):
        now = time.monotonic()
        out["states"].append([now - t0, m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.hook_velocity_m_s])
        out["frame_id"] = m.header.frame_id
        if "t" in sent and out["setpoint"] is None and m.hook_velocity_m_s == SETPOINT:
            out["setpoint"] = now - sent["t"]

    def on_diag(m):
        for st in m.status:
            if st.name == "drill_twin: pacing":
                out["pacing"] = {kv.key: kv.value for kv in st.values}

    callbacks = {"/drill_twin/state": on_state, "/diagnostics": on_diag}
    subs = {t: node.create_subscription(c, t, callbacks.get(t, lambda m: None), qos, event_callbacks=events)
            for t, c in TOPICS.items()}
    pub = node.create_publisher(Float64, "/drill_twin/cmd/hook_velocity", 10)
    clock_pub = node.create_publisher(Clock, "/clock", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)) \
        if with_clock else None
    # wait for the node and its state publisher
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline and subs["/drill_twin/state"].get_publisher_count() == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    out["found_publisher_s"] = time.monotonic() - t0
    t0 = time.monotonic()
    sim_ns = 100 * 10**9
    next_clock = t0
    while time.monotonic() - t0 < seconds:
        now = time.monotonic()
        if clock_pub is not None and now >= next_clock:
            sim_ns += 10_000_000
            clock_pub.publish(Clock(clock=_time(sim_ns)))
            out["clock_sent"].append(sim_ns)
            next_clock += 0.02
        if "t" not in sent and now - t0 >= 1.0 and pub.get_subscription_count() > 0:
            pub.publish(Float64(data=SETPOINT))
            sent["t"] = time.monotonic()
        rclpy.spin_once(node, timeout_sec=0.005)
    out["nodes"] = sorted(f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces())
    out["topics"] = {t: ts for t, ts in node.get_topic_names_and_types()}
    out["endpoints"] = {}
    for t in TOPICS:
        pubs = node.get_publishers_info_by_topic(t)
        own = node.get_subscriptions_info_by_topic(t)
        out["endpoints"][t] = {
            "publishers": [{"node": f"{p.node_namespace.rstrip('/')}/{p.node_name}", "type": p.topic_type,
                            "hash": str(p.topic_type_hash), "reliability": p.qos_profile.reliability.name}
                           for p in pubs],
            "rclpy_hash": [str(s.topic_type_hash) for s in own if s.node_name == "rclpy_probe"]}
    if params:
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python

        cli = node.create_client(GetParameters, "/drill_twin/get_parameters")
        out["param_service"] = cli.wait_for_service(timeout_sec=3.0)
        if out["param_service"]:
            fut = cli.call_async(GetParameters.Request(names=params))
            rclpy.spin_until_future_complete(node, fut, timeout_sec=5.0)
            if fut.result() is not None:
                out["params"] = {n: parameter_value_to_python(v) for n, v in zip(params, fut.result().values)}
    node.destroy_node()
    rclpy.try_shutdown()
    print(json.dumps(out))


def _time(ns):
    from builtin_interfaces.msg import Time

    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


if __name__ == "__main__":
    main()
