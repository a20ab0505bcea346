"""The live view's Foxglove WebSocket server, in process and through the CLI, read by an independent
client of the protocol (tests/live/fox_client.py): channels with ROS 2 schemas, values through CDR, a
busy port is a one-line error, and a viewer that reads nothing never slows the publisher."""
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drill_twin.errors import ConfigError
from drill_twin.live import LiveOptions, LiveServer
from drill_twin.live.topics import NODE_TOPICS

sys.path.insert(0, str(Path(__file__).parent / "live"))
from fox_client import FoxClient  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def state_dict(i: int) -> dict:
    return {"header": {"stamp": {"sec": i // 100, "nanosec": (i % 100) * 10_000_000}, "frame_id": "rig"},
            "hookload_n": 8e5 + i, "bit_rpm": 0.5 * i, "on_bottom": True, "model": "axial_torsional"}


def test_channels_schemas_and_values_reach_an_independent_client():
    with LiveServer(NODE_TOPICS, LiveOptions(port=0)) as srv:
        client = FoxClient(srv.ws_url)
        try:
            chans = client.by_topic()
            assert set(chans) == set(NODE_TOPICS)
            for topic, typename in NODE_TOPICS.items():
                assert chans[topic]["schemaName"] == typename and chans[topic]["encoding"] == "cdr"
            assert "MSG: std_msgs/Header" in chans["/drill_twin/state"]["schema"]
            client.subscribe({"/drill_twin/state", "/drill_twin/hookload"})
            time.sleep(0.3)
            for i in range(50):
                srv.publish("/drill_twin/state", state_dict(i), i * 10_000_000)
                srv.publish("/drill_twin/hookload", {"data": 1.5 * i}, i * 10_000_000)
            got = client.receive(3.0)
        finally:
            client.close()
    states = [(t, m) for topic, t, m, _ in got if topic == "/drill_twin/state"]
    hook = [(t, m.data) for topic, t, m, _ in got if topic == "/drill_twin/hookload"]
    assert [t for t, _ in states] == [i * 10_000_000 for i in range(50)]
    assert [m.hookload_n for _, m in states] == [8e5 + i for i in range(50)]
    assert [m.bit_rpm for _, m in states] == [0.5 * i for i in range(50)]
    assert states[7][1].header.stamp.nanosec == 70_000_000 and states[7][1].model == "axial_torsional"
    assert hook == [(i * 10_000_000, 1.5 * i) for i in range(50)]


def test_a_viewer_that_reads_nothing_never_blocks_the_publisher():
    with LiveServer({"/drill_twin/state": NODE_TOPICS["/drill_twin/state"]}, LiveOptions(port=0)) as srv:
        stalled = FoxClient(srv.ws_url)
        stalled.subscribe({"/drill_twin/state"})          # subscribed, then never reads
        healthy = FoxClient(srv.ws_url)
        healthy.subscribe({"/drill_twin/state"})
        time.sleep(0.3)
        switch = sys.getswitchinterval()
        sys.setswitchinterval(1e-4)                       # as the node's real-time loop runs
        t0 = time.perf_counter()
        calls = []
        try:
            for i in range(20000):                        # far more than the queues hold
                t = time.perf_counter()
                srv.publish("/drill_twin/state", state_dict(i), i * 10_000_000)
                calls.append(time.perf_counter() - t)
        finally:
            sys.setswitchinterval(switch)
        total = time.perf_counter() - t0
        time.sleep(1.0)
        srv.publish("/drill_twin/state", state_dict(99999), 99999 * 10_000_000)   # after the burst
        got = healthy.receive(4.0)
        stalled.close()
        healthy.close()
    p99 = sorted(calls)[int(0.99 * len(calls))]
    assert p99 < 2e-3 and total < 2.0, (p99, total)      # a put into a bounded queue, never a wait
    assert srv.dropped > 0                                # the burst overflowed: messages lost, not time
    assert got[-1][1] == 99999 * 10_000_000               # the healthy viewer still gets what comes next


def test_port_in_use_is_a_config_error():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(ConfigError) as exc:
            LiveServer(NODE_TOPICS, LiveOptions(port=port))
    assert f"127.0.0.1:{port}" in str(exc.value) and "in use" in str(exc.value) and "\n" not in str(exc.value)


def test_simulate_live_on_a_busy_port_prints_one_line_and_exits_2():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "drill_twin.cli.main", "simulate", "tests/live/live_scene.yaml",
                            "--duration", "0.1", "--live", "--live-port", str(port), "--no-progress"],
                           cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Address already in use" in lines[0] and str(port) in lines[0], r.stderr


def test_a_topic_added_later_is_advertised_and_served():
    from drill_twin.live.topics import typename_of
    from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import StickSlip

    msg = StickSlip()
    msg.severity, msg.state_name = 0.7, "severe"
    with LiveServer({"/drill_twin/state": NODE_TOPICS["/drill_twin/state"]}, LiveOptions(port=0)) as srv:
        client = FoxClient(srv.ws_url)
        srv.add_topic("/drill_twin/later", typename_of(msg))
        deadline = time.monotonic() + 5
        while "/drill_twin/later" not in client.by_topic() and time.monotonic() < deadline:
            client.receive(0.2)
        assert client.by_topic()["/drill_twin/later"]["schemaName"] == "drill_twin_msgs/msg/StickSlip"
        client.subscribe({"/drill_twin/later"})
        time.sleep(0.3)
        srv.publish("/drill_twin/later", msg, 5)
        got = client.receive(2.0)
        client.close()
    assert [(t, m.severity, m.state_name) for _, t, m, _ in got] == [(5, 0.7, "severe")]


def test_the_node_on_a_busy_live_port_prints_one_line_and_returns_2(monkeypatch, capsys):
    import os
    import random

    from drill_twin.ros import node as node_mod
    from drill_twin.ros import rclpy_compat as rclpy

    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid() ^ time.time_ns()).choice(range(1, 100))))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    scene = Path(__file__).parent / "ros_procs" / "short_scene.yaml"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        try:
            rc = node_mod.main(["test", "--ros-args", "-p", f"scene_file:={scene}", "-p", "live.enabled:=true",
                                "-p", f"live.port:={port}"])
        finally:
            rclpy.try_shutdown()
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("drill_twin_node: error:") and str(port) in err and "\n" not in err, err
