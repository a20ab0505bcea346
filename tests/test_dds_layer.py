"""The rclpy-compatible DDS layer: wire bytes equal rosbags' CDR, rclpy semantics (parameters, names,
timers, sim time), ROS 2 DDS conventions checked on discovered endpoints, and a real two-process
publish/subscribe over Cyclone DDS on loopback with a test-unique domain id."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
from cyclonedds.qos import Policy
from cyclonedds.sub import DataReader

from drill_twin import interfaces as I
from drill_twin.errors import ConfigError
from drill_twin.ros import rclpy_compat as rclpy
from drill_twin.ros.rclpy_compat import _dds
from drill_twin.ros.rclpy_compat.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterNotDeclaredException,
)
from drill_twin.ros.rclpy_compat.msg import from_dict, message_class
from drill_twin.ros.rclpy_compat.msgs.diagnostic_msgs import DiagnosticArray
from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import DrillState, StickSlip
from drill_twin.ros.rclpy_compat.msgs.rcl_interfaces import FloatingPointRange, ParameterDescriptor
from drill_twin.ros.rclpy_compat.msgs.rosgraph_msgs import Clock
from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64
from drill_twin.ros.rclpy_compat.node import Node
from drill_twin.ros.rclpy_compat.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from test_interfaces import CASES

REPO = Path(__file__).resolve().parents[1]
TALKER = Path(__file__).parent / "ros_procs" / "talker.py"


@pytest.fixture
def ros_env(monkeypatch):
    """Test-unique ROS domain on loopback only; rclpy_compat initialised and shut down around a test."""
    domain = 100 + (os.getpid() + int(time.time())) % 100
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    yield domain
    rclpy.try_shutdown()


def _init(*args):
    rclpy.init(args=["test", "--ros-args", *args] if args else ["test"])


# -- wire format ---------------------------------------------------------------------------------
@pytest.mark.parametrize("typename", sorted(CASES))
def test_dds_types_serialise_to_rosbags_cdr(typename):
    msg = from_dict(typename, CASES[typename])
    cls = message_class(typename)
    assert cls.__idl_typename__ == I.dds_typename(typename)
    ours = msg.serialize(use_version_2=False)
    assert ours[:4] == b"\x00\x01\x00\x00"           # XCDR1 / CDR_LE encapsulation
    assert ours == I.serialize(CASES[typename], typename)
    assert I.serialize(msg, typename) == ours           # interfaces also takes DDS-layer messages
    assert cls.deserialize(ours) == msg


def test_message_classes_behave_like_rclpy_messages():
    st = DrillState()
    assert st.hookload_n == 0.0 and st.header.stamp.sec == 0 and st.model == ""
    assert StickSlip.STATE_SEVERE == 2
    assert DiagnosticArray().status == []
    with pytest.raises(AssertionError):
        Float64(data=1)                                # rclpy rejects an int for float64
    with pytest.raises(AssertionError):
        st.header.stamp.nanosec = -1                   # uint32 range
    with pytest.raises(AttributeError):
        st.no_such_field = 1.0
    gid = message_class("rmw_dds_common/msg/Gid")
    with pytest.raises(AssertionError):
        gid(data=[0] * 15)                             # char[16]
    assert Float64.get_fields_and_field_types() == {"data": "float64"}


def test_qos_is_ros_default_set_explicitly():
    h = I.type_hash("std_msgs/msg/Float64")
    qos = _dds.to_dds_qos(QoSProfile(depth=10), h)
    assert qos[Policy.Reliability] == Policy.Reliability.Reliable(max_blocking_time=_dds.INFINITE)
    assert qos[Policy.Durability] == Policy.Durability.Volatile
    assert qos[Policy.History] == Policy.History.KeepLast(depth=10)
    assert qos[Policy.DataRepresentation] == Policy.DataRepresentation(use_cdrv0_representation=True)
    assert qos[Policy.Userdata].data == f"typehash={h};".encode()
    assert qos[Policy.WriterDataLifecycle] == Policy.WriterDataLifecycle(autodispose=False)
    be = _dds.to_dds_qos(QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                                    durability=DurabilityPolicy.TRANSIENT_LOCAL), h, reader=True)
    assert be[Policy.Reliability] == Policy.Reliability.BestEffort
    assert be[Policy.Durability] == Policy.Durability.TransientLocal
    with pytest.raises(ValueError):
        QoSProfile()                                   # rclpy needs history or depth


def test_discovery_range_config(monkeypatch):
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    assert _dds.discovery_range() == "LOCALHOST"      # our default: nothing leaves the machine
    local = _dds.cyclone_config("LOCALHOST", [])
    assert "<AllowMulticast>false</AllowMulticast>" in local
    assert '<NetworkInterface address="127.0.0.1"/>' in local and '<Peer address="127.0.0.1"/>' in local
    off = _dds.cyclone_config("OFF", [])
    assert "<ParticipantIndex>none</ParticipantIndex>" in off and "<Peer " not in off
    subnet = _dds.cyclone_config("SUBNET", ["10.0.0.7"])
    assert "AllowMulticast" not in subnet and '<Peer address="10.0.0.7"/>' in subnet
    monkeypatch.setenv("CYCLONEDDS_URI", "file:///etc/my.xml")
    assert _dds.cyclone_config("SYSTEM_DEFAULT", []) == "file:///etc/my.xml"
    assert _dds.cyclone_config("LOCALHOST", []).endswith(",file:///etc/my.xml")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "everywhere")
    with pytest.raises(ConfigError):
        _dds.discovery_range()
    monkeypatch.setenv("ROS_DOMAIN_ID", "300")
    with pytest.raises(ConfigError):
        _dds.domain_id_from_env()


# -- node semantics ------------------------------------------------------------------------------
def test_parameters_from_yaml_and_cli(ros_env, tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters:\n    shared: 7\n"
                      "/drill_twin:\n  ros__parameters:\n    step_period_s: 0.02\n    realtime: false\n"
                      "    scene:\n      file: a.yaml\n    bad_type: 1\n    limit: 9.0\n")
    _init("--params-file", str(params), "-p", "realtime:=true")
    node = Node("drill_twin")
    assert node.declare_parameter("step_period_s", 0.01).value == 0.02
    assert node.get_parameter("step_period_s").value == 0.02
    assert node.declare_parameter("scene.file", "default.yaml").value == "a.yaml"
    assert node.declare_parameter("realtime", False).value is True       # -p beats the file
    assert node.declare_parameter("shared", 0).value == 7                # wildcard section
    assert node.declare_parameter("untouched", "x").value == "x"
    assert node.get_parameter("use_sim_time").value is False
    with pytest.raises(InvalidParameterTypeException):
        node.declare_parameter("bad_type", 0.5)                            # int for a double
    rng = ParameterDescriptor(floating_point_range=[FloatingPointRange(from_value=0.0, to_value=5.0, step=0.0)])
    with pytest.raises(InvalidParameterValueException):
        node.declare_parameter("limit", 1.0, rng)
    with pytest.raises(ParameterNotDeclaredException):
        node.get_parameter("nope")
    res = node.set_parameters([rclpy.parameter.Parameter("step_period_s", value=0.05)])
    assert res[0].successful and node.get_parameter("step_period_s").value == 0.05
    res = node.set_parameters([rclpy.parameter.Parameter("step_period_s", value="fast")])
    assert not res[0].successful and node.get_parameter("step_period_s").value == 0.05
    node.destroy_node()


def test_topic_name_resolution_and_remap(ros_env):
    _init("-r", "state:=/other/state")
    node = Node("drill_twin", namespace="rig")
    assert node.get_fully_qualified_name() == "/rig/drill_twin"
    assert node.resolve_topic_name("~/cmd/hook_velocity") == "/rig/drill_twin/cmd/hook_velocity"
    assert node.resolve_topic_name("hookload") == "/rig/hookload"
    assert node.resolve_topic_name("/diagnostics") == "/diagnostics"
    assert node.resolve_topic_name("state") == "/other/state"
    with pytest.raises(ValueError):
        node.resolve_topic_name("bad//name")
    node.destroy_node()


def test_timer_rate_and_no_backlog(ros_env):
    _init()
    node = Node("timers")
    fast, slow = [], []
    node.create_timer(0.02, lambda: fast.append(time.monotonic()))
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.5:
        rclpy.spin_once(node, timeout_sec=0.1)
    n_fast = len(fast)
    assert 15 <= n_fast <= 26, n_fast                 # 25 periods in 0.5 s, loaded CI tolerated
    node.destroy_node()
    node = Node("slow")
    node.create_timer(0.02, lambda: (slow.append(1), time.sleep(0.05)))
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.5:
        rclpy.spin_once(node, timeout_sec=0.1)
    assert len(slow) <= 11                             # missed periods are skipped, not queued
    node.destroy_node()


def test_use_sim_time_follows_clock_topic(ros_env):
    _init("-p", "use_sim_time:=true")
    node = Node("simtime")
    assert node.get_clock().now().nanoseconds == 0
    clock_node = Node("clock_pub", parameter_overrides=[rclpy.parameter.Parameter("use_sim_time", value=False)])
    pub = clock_node.create_publisher(Clock, "/clock", 10)
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    t0 = time.monotonic()
    while node.get_clock().now().nanoseconds != 42_500_000_000 and time.monotonic() - t0 < 3.0:
        pub.publish(Clock(clock=message_class("builtin_interfaces/msg/Time")(sec=42, nanosec=500_000_000)))
        executor.spin_once(timeout_sec=0.05)
    assert node.get_clock().now().nanoseconds == 42_500_000_000
    assert clock_node.get_clock().now().nanoseconds > 1_600_000_000 * 10**9   # wall clock
    executor.shutdown()
    node.destroy_node()
    clock_node.destroy_node()


# -- two processes over DDS -----------------------------------------------------------------------
def test_two_process_pubsub_and_ros_conventions(ros_env):
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, str(TALKER), "8"], env=env, cwd=str(REPO),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _init()
        node = Node("listener")
        values, states = [], []
        node.create_subscription(Float64, "/dt_test/value", lambda m: values.append(m.data), 10)
        node.create_subscription(DrillState, "/dt_test/state", states.append, QoSProfile(depth=10))
        t0 = time.monotonic()
        while (len(values) < 5 or len(states) < 5) and time.monotonic() - t0 < 6.0:
            rclpy.spin_once(node, timeout_sec=0.1)
            assert proc.poll() is None, proc.stderr.read().decode()
        assert len(values) >= 5 and len(states) >= 5
        ks = [round(v / 0.5) for v in values]
        assert all(v == 0.5 * k for v, k in zip(values, ks)) and ks == sorted(ks)
        st = states[-1]
        assert isinstance(st, DrillState) and st.header.frame_id == "rig" and st.model == "lumped"
        assert st.header.stamp.nanosec == 250_000_000 and st.hookload_n == 1.0e6 + st.header.stamp.sec
        assert st.bit_rpm == 120.0 and st.on_bottom is True

        # the talker's writers as DDS discovery reports them
        participant = node.context.dds.participant
        pubs = {}
        reader = BuiltinDataReader(participant, BuiltinTopicDcpsPublication)
        t0 = time.monotonic()
        while len(pubs) < 3 and time.monotonic() - t0 < 3.0:
            for ep in reader.take(N=64):
                if ep.topic_name in ("rt/dt_test/value", "rt/dt_test/state", "ros_discovery_info") \
                        and ep.participant_key != participant.guid:
                    pubs[ep.topic_name] = ep
            time.sleep(0.05)
        value_ep, state_ep = pubs["rt/dt_test/value"], pubs["rt/dt_test/state"]
        assert value_ep.type_name == "std_msgs::msg::dds_::Float64_"
        assert state_ep.type_name == "drill_twin_msgs::msg::dds_::DrillState_"
        assert value_ep.qos[Policy.Userdata].data == f"typehash={I.type_hash('std_msgs/msg/Float64')};".encode()
        assert state_ep.qos[Policy.Userdata].data == \
            f"typehash={I.type_hash('drill_twin_msgs/msg/DrillState')};".encode()
        assert value_ep.qos[Policy.Reliability] == Policy.Reliability.Reliable(max_blocking_time=_dds.INFINITE)
        assert value_ep.qos[Policy.Durability] == Policy.Durability.Volatile
        assert value_ep.qos[Policy.DataRepresentation] == Policy.DataRepresentation(use_cdrv0_representation=True)
        info_ep = pubs["ros_discovery_info"]
        assert info_ep.type_name == "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
        assert info_ep.qos[Policy.Durability] == Policy.Durability.TransientLocal

        # ros_discovery_info names the node and lists its writers' gids (= their GUIDs)
        info_cls = message_class("rmw_dds_common/msg/ParticipantEntitiesInfo")
        info_reader = DataReader(participant, node.context.dds.topic("ros_discovery_info", info_cls),
                                 qos=_dds.to_dds_qos(QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL),
                                                     I.type_hash(info_cls._ros_typename), reader=True))
        talker_info = None
        t0 = time.monotonic()
        while talker_info is None and time.monotonic() - t0 < 3.0:
            for s in info_reader.take(N=64):
                if isinstance(s, info_cls) and bytes(s.gid.data) == value_ep.participant_key.bytes:
                    talker_info = s
            time.sleep(0.05)
        assert talker_info is not None
        (entry,) = [e for e in talker_info.node_entities_info_seq if e.node_name == "talker"]
        assert entry.node_namespace == "/dt_test"
        writer_gids = {bytes(g.data) for g in entry.writer_gid_seq}
        assert {value_ep.key.bytes, state_ep.key.bytes} <= writer_gids

        # SIGTERM: the rclpy-style talker leaves spin and exits cleanly
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=5) == 0, proc.stderr.read().decode()
        node.destroy_node()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
