"""BagRecorder writes MCAP as rosbag2 does: checked with two independent readers (rosbags, mcap + mcap_ros2)."""
from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, get_typestore

from drill_twin import interfaces
from drill_twin.bag.reader import BagReader
from drill_twin.bag.recorder import BagRecorder, QosProfile
from drill_twin.errors import InputError

REPO = Path(__file__).resolve().parents[1]
FLOAT64 = "std_msgs/msg/Float64"
STATE = "drill_twin_msgs/msg/DrillState"
FLOAT64_RIHS01 = "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a"


def _state(i: int) -> dict:
    return {"header": {"stamp": {"sec": 100 + i // 100, "nanosec": (i % 100) * 10_000_000}, "frame_id": "rig"},
            "hookload_n": 1.0e6 - i, "bit_rpm": 60.0 + i, "on_bottom": i % 2 == 0, "model": "rung1"}


@pytest.fixture
def bag(tmp_path) -> Path:
    path = tmp_path / "run.mcap"
    with BagRecorder(path, custom_data={"scene": "erd"}) as rec:
        rec.add_topic("/drill_twin/hookload", FLOAT64)
        rec.add_topic("/drill_twin/state", STATE, qos={"depth": 1, "reliability": "best_effort"})
        for i in range(50):
            log = 1_000_000_000 + i * 10_000_000 + 123  # received 123 ns after the stamp
            stamp = 1_000_000_000 + i * 10_000_000
            rec.write("/drill_twin/hookload", {"data": 1.0e6 - i}, log, stamp)
            rec.write("/drill_twin/state", _state(i), log, stamp)
    return path


def test_rosbags_anyreader_reads_types_qos_times_and_values(bag):
    # A typestore with only the standard Jazzy types: our DrillState must come from the bag's schema.
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert {t: c.msgtype for t, c in conns.items()} == {"/drill_twin/hookload": FLOAT64,
                                                            "/drill_twin/state": STATE}
        assert conns["/drill_twin/hookload"].msgcount == 50
        q = conns["/drill_twin/state"].ext.offered_qos_profiles[0]
        assert (q.history, q.depth, q.reliability, q.durability) == (
            QosHistory.KEEP_LAST, 1, QosReliability.BEST_EFFORT, QosDurability.VOLATILE)
        q = conns["/drill_twin/hookload"].ext.offered_qos_profiles[0]
        assert (q.depth, q.reliability) == (10, QosReliability.RELIABLE)
        states = [(ts, reader.deserialize(raw, c.msgtype)) for c, ts, raw in reader.messages()
                  if c.topic == "/drill_twin/state"]
    assert len(states) == 50
    ts, m = states[7]
    assert ts == 1_000_000_000 + 7 * 10_000_000 + 123  # rosbags' timestamp is the log (receive) time
    assert (m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id) == (100, 70_000_000, "rig")
    assert (m.hookload_n, m.bit_rpm, m.on_bottom, m.model) == (1.0e6 - 7, 67.0, False, "rung1")


def test_mcap_reader_with_ros2_decoder_sees_rosbag2_layout(bag):
    with bag.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        decoded = list(reader.iter_decoded_messages())
        f.seek(0)
        metas = list(make_reader(f).iter_metadata())
    assert header.profile == "ros2"
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {FLOAT64, STATE}
    assert all(s.encoding == "ros2msg" for s in schemas.values())
    text = schemas[STATE].data.decode()
    # Full dependency text: the Header and Time definitions follow ours, rosbag2's '=' separator and MSG: lines.
    assert "MSG: std_msgs/Header" in text and "MSG: builtin_interfaces/Time" in text
    assert "=" * 80 in text and "float64 hookload_n" in text
    for ch in summary.channels.values():
        assert ch.message_encoding == "cdr"
        assert ch.metadata["topic_type_hash"].startswith("RIHS01_")
        if ch.topic == "/drill_twin/hookload":  # the REP-2011 hash ROS 2 Jazzy publishes for Float64
            assert ch.metadata["topic_type_hash"] == FLOAT64_RIHS01
        profiles = yaml.safe_load(ch.metadata["offered_qos_profiles"])
        assert set(profiles[0]) == {"history", "depth", "reliability", "durability", "deadline", "lifespan",
                                    "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"}
        assert profiles[0]["deadline"] == {"sec": 9223372036, "nsec": 854775807}  # rmw's infinite duration
        assert parse_qos(ch.metadata["offered_qos_profiles"])  # rosbags' rosbag2 parser accepts it
    assert summary.statistics.message_count == 100
    assert summary.chunk_indexes and summary.statistics.chunk_count >= 1
    first = next(d for d in decoded if d.channel.topic == "/drill_twin/state")
    assert first.message.log_time == 1_000_000_123 and first.message.publish_time == 1_000_000_000
    assert first.decoded_message.model == "rung1" and first.decoded_message.header.frame_id == "rig"
    f64 = [d.decoded_message.data for d in decoded if d.channel.topic == "/drill_twin/hookload"]
    assert f64 == [1.0e6 - i for i in range(50)]
    # rosbag2 metadata record: written at open and at close; the last one is the final BagMetadata v9.
    rosbag2 = [m for m in metas if m.name == "rosbag2"]
    assert len(rosbag2) == 2
    first_meta = yaml.safe_load(rosbag2[0].metadata["serialized_metadata"])
    assert first_meta["message_count"] == 0 and first_meta["starting_time"]["nanoseconds_since_epoch"] == 2**63 - 1
    meta = yaml.safe_load(rosbag2[-1].metadata["serialized_metadata"])
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap" and meta["ros_distro"] == "jazzy"
    assert meta["message_count"] == 100
    assert meta["starting_time"]["nanoseconds_since_epoch"] == 1_000_000_123
    assert meta["duration"]["nanoseconds"] == 49 * 10_000_000
    assert meta["relative_file_paths"] == ["run.mcap"] and meta["files"][0]["message_count"] == 100
    assert meta["custom_data"] == {"scene": "erd"}
    tm = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    assert tm["/drill_twin/state"]["message_count"] == 50
    assert tm["/drill_twin/state"]["topic_metadata"]["type"] == STATE
    assert tm["/drill_twin/state"]["topic_metadata"]["offered_qos_profiles"][0]["reliability"] == "best_effort"
    assert tm["/drill_twin/state"]["topic_metadata"]["type_description_hash"] == interfaces.type_hash(STATE)


def test_float64_payload_is_cdr_le_bytes(tmp_path):
    """CDR of std_msgs/Float64: encapsulation 00 01 00 00 then the IEEE double, little endian (OMG CDR)."""
    path = tmp_path / "f.mcap"
    with BagRecorder(path) as rec:
        rec.add_topic("/x", FLOAT64)
        rec.write("/x", {"data": -2.5}, 5)
        rec.write("/x", b"\x00\x01\x00\x00" + struct.pack("<d", 7.25), 6)  # bytes are written as given
    with path.open("rb") as f:
        msgs = [m for _, _, m in make_reader(f).iter_messages()]
    assert msgs[0].data == b"\x00\x01\x00\x00" + struct.pack("<d", -2.5)
    assert (msgs[0].log_time, msgs[0].publish_time) == (5, 5)  # publish time defaults to log time
    assert [m.sequence for m in msgs] == [0, 1]


def test_recorder_rejects_bad_use(tmp_path):
    rec = BagRecorder(tmp_path / "a.mcap")
    with pytest.raises(InputError, match="not added"):
        rec.write("/nope", {"data": 1.0}, 1)
    with pytest.raises(InputError, match="unknown message type"):
        rec.add_topic("/y", "std_msgs/msg/NoSuchType")
    with pytest.raises(InputError, match="absolute"):
        rec.add_topic("relative", FLOAT64)
    with pytest.raises(InputError, match="QoS reliability"):
        rec.add_topic("/q", FLOAT64, qos={"reliability": "sometimes"})
    rec.add_topic("/x", FLOAT64)
    with pytest.raises(InputError, match="already recorded as std_msgs/msg/Float64"):
        rec.add_topic("/x", STATE)
    with pytest.raises(InputError, match="negative time"):
        rec.write("/x", {"data": 1.0}, -1)
    rec.close()
    rec.close()  # idempotent
    with pytest.raises(InputError, match="closed"):
        rec.write("/x", {"data": 1.0}, 1)
    assert BagReader(tmp_path / "a.mcap").truncated is None


def test_qos_profile_yaml_matches_rosbag2_text():
    """The channel metadata text of a default profile, as `ros2 bag record` (yaml-cpp) writes it."""
    from drill_twin.bag.recorder import qos_yaml

    expected = textwrap.dedent("""\
        - history: keep_last
          depth: 10
          reliability: reliable
          durability: volatile
          deadline:
            sec: 9223372036
            nsec: 854775807
          lifespan:
            sec: 9223372036
            nsec: 854775807
          liveliness: automatic
          liveliness_lease_duration:
            sec: 9223372036
            nsec: 854775807
          avoid_ros_namespace_conventions: false""")
    assert qos_yaml([QosProfile()]) == expected


CHILD = textwrap.dedent("""\
    import sys, time
    from drill_twin.bag.recorder import BagRecorder
    rec = BagRecorder(sys.argv[1])            # shipped default: time-based flush
    rec.add_topic("/drill_twin/hookload", "std_msgs/msg/Float64")
    i = 0
    while True:
        rec.write("/drill_twin/hookload", {"data": float(i)}, time.time_ns())
        i += 1
        if i == 20:
            print("writing", flush=True)
        time.sleep(0.002)
""")


def test_sigkill_leaves_bag_readable_up_to_last_flush(tmp_path):
    path = tmp_path / "killed.mcap"
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(path)], stdout=subprocess.PIPE, env=env)
    try:
        assert proc.stdout.readline().strip() == b"writing"
        time.sleep(1.6)
        killed_at_ns = time.time_ns()
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL

    reader = BagReader(path)
    assert reader.truncated is not None and "truncated" in reader.truncated
    with pytest.raises(InputError, match="truncated"):
        BagReader(path, allow_truncated=False)
    values = [m.msg.data for m in reader.messages(["/drill_twin/hookload"])]
    assert values == [float(i) for i in range(len(values))]  # every message up to the flush, none missing
    last_log_ns = max(m.log_time_ns for m in reader.messages(decode=False))
    # Flushed at least once a second: what was written more than 1 s before the kill is on disk.
    assert killed_at_ns - last_log_ns < 1_000_000_000
    assert len(values) > 100

    # mcap's own stream reader, used leniently (stop at the cut), decodes the same messages.
    schemas, channels, decoded = {}, {}, []
    factory = DecoderFactory()
    with path.open("rb") as f:
        try:
            for rec in StreamReader(f).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    schema = schemas[channels[rec.channel_id].schema_id]
                    decoded.append(factory.decoder_for("cdr", schema)(rec.data).data)
        except Exception:
            pass
    assert decoded == values


def test_recorder_not_closed_still_finishes_the_bag(tmp_path):
    import gc

    path = tmp_path / "dropped.mcap"
    rec = BagRecorder(path)
    rec.add_topic("/x", FLOAT64)
    rec.write("/x", {"data": 1.0}, 10)
    del rec
    gc.collect()
    r = BagReader(path)
    assert r.truncated is None and r.message_count == 1

    script = tmp_path / "exits.mcap"
    code = ("import sys\nfrom drill_twin.bag.recorder import BagRecorder\n"
            "rec = BagRecorder(sys.argv[1])\nrec.add_topic('/x', 'std_msgs/msg/Float64')\n"
            "rec.write('/x', {'data': 2.0}, 20)\nsys.exit(0)\n")
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    subprocess.run([sys.executable, "-c", code, str(script)], check=True, env=env, timeout=60)
    r = BagReader(script)
    assert r.truncated is None and [m.msg.data for m in r.messages()] == [2.0]
