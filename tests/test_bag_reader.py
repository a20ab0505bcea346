"""BagReader: bags from us and from another rosbag2 writer (rosbags), and one-line errors for bad bags."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from drill_twin.bag.reader import BagReader, open_bag
from drill_twin.bag.recorder import BagRecorder
from drill_twin.errors import InputError

FLOAT64 = "std_msgs/msg/Float64"
STATE = "drill_twin_msgs/msg/DrillState"


def _write(path: Path, times_ns=None, topics=(("/a", FLOAT64),), **kw) -> Path:
    times_ns = list(range(0, 20 * 10_000_000, 10_000_000)) if times_ns is None else times_ns
    with BagRecorder(path, **kw) as rec:
        for name, typ in topics:
            rec.add_topic(name, typ)
        for i, t in enumerate(times_ns):
            for name, typ in topics:
                msg = {"data": float(i)} if typ == FLOAT64 else {"bit_rpm": float(i),
                                                                 "header": {"stamp": {"sec": 3, "nanosec": i}}}
                rec.write(name, msg, t, t)
    return path


def test_reads_topics_series_and_window(tmp_path):
    path = _write(tmp_path / "b.mcap", topics=(("/a", FLOAT64), ("/s", STATE)))
    r = open_bag(path, {"/a": "std_msgs/Float64", "/s": STATE}, strict_times=True)
    assert r.truncated is None and r.profile == "ros2"
    assert {t: (i.typename, i.count) for t, i in r.topics.items()} == {"/a": (FLOAT64, 20), "/s": (STATE, 20)}
    assert r.topics["/a"].first_ns == 0 and r.topics["/a"].last_ns == 190_000_000
    t, v = r.series("/a")
    np.testing.assert_array_equal(v, np.arange(20.0))
    np.testing.assert_allclose(t, np.arange(20) * 0.01)
    t, v = r.series("/s", "bit_rpm", time="header")
    np.testing.assert_allclose(t, 3 + np.arange(20) * 1e-9)
    window = [m.msg["data"] for m in r.messages(["/a"], decode="dict", start_ns=50_000_000, stop_ns=80_000_000)]
    assert window == [5.0, 6.0, 7.0]
    both = [m.topic for m in r.messages(decode=False)][:4]
    assert both == ["/a", "/s", "/a", "/s"]  # log-time order, ties kept in file order
    with pytest.raises(InputError, match="no field 'nope'"):
        r.series("/a", "nope")


def test_reads_bag_written_by_rosbags_with_a_type_we_do_not_know(tmp_path):
    """A bag from another rosbag2-style writer, with a custom type: decoded from the schema the bag carries."""
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("float64 weight_kg\nstring label\nint32[] codes", "rig_msgs/msg/Pipe"))
    path = tmp_path / "other.mcap"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/pipe", "rig_msgs/msg/Pipe", typestore=store)
        f64 = w.add_connection("/f", FLOAT64, typestore=store)
        Pipe = store.types["rig_msgs/msg/Pipe"]
        F = store.types[FLOAT64]
        for i in range(5):
            w.write(conn, 100 + i, store.serialize_cdr(Pipe(weight_kg=9.5 * i, label=f"p{i}",
                                                            codes=np.array([i, 2 * i], dtype=np.int32)),
                                                       "rig_msgs/msg/Pipe"))
            w.write(f64, 100 + i, store.serialize_cdr(F(data=i / 2), FLOAT64))
    mcap_file = next(path.glob("*.mcap"))
    for p in (path, mcap_file):  # the rosbag2 directory and the .mcap inside it
        r = open_bag(p, {"/pipe": "rig_msgs/msg/Pipe", "/f": FLOAT64})
        pipes = [m.msg for m in r.messages(["/pipe"], decode="dict")]
        assert [(d["weight_kg"], d["label"], d["codes"]) for d in pipes] == \
            [(9.5 * i, f"p{i}", [i, 2 * i]) for i in range(5)]
        assert r.series("/f")[1].tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]


def test_bag_with_another_definition_of_our_type_decodes_with_its_own(tmp_path):
    """An older StickSlip (two fields) recorded by another writer: read with the bag's schema, with a warning."""
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg("float64 severity\nuint8 state", "drill_twin_msgs/msg/StickSlip"))
    path = tmp_path / "old"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/drill_twin/stick_slip", "drill_twin_msgs/msg/StickSlip", typestore=store)
        Old = store.types["drill_twin_msgs/msg/StickSlip"]
        w.write(conn, 5, store.serialize_cdr(Old(severity=1.25, state=2), "drill_twin_msgs/msg/StickSlip"))
    r = open_bag(path, {"/drill_twin/stick_slip": "drill_twin_msgs/msg/StickSlip"})
    assert [m.msg for m in r.messages(decode="dict")] == [{"severity": 1.25, "state": 2}]
    assert any("differs from drill_twin's" in w for w in r.warnings)
    with pytest.raises(InputError, match="has no field 'period_s'"):
        r.series("/drill_twin/stick_slip", "period_s")


def test_our_stick_slip_decodes_to_dict_without_constants(tmp_path):
    path = tmp_path / "ss.mcap"
    with BagRecorder(path) as rec:
        rec.add_topic("/drill_twin/stick_slip", "drill_twin_msgs/msg/StickSlip")
        rec.write("/drill_twin/stick_slip", {"severity": 0.8, "state": 2, "state_name": "severe", "period_s": 0.38}, 7)
    r = open_bag(path)
    (m,) = list(r.messages(decode="dict"))
    assert m.msg["state_name"] == "severe" and m.msg["period_s"] == 0.38 and "STATE_SEVERE" not in m.msg
    assert not r.warnings


def test_not_an_mcap_file(tmp_path):
    p = tmp_path / "x.mcap"
    p.write_text("time_s,wob_n\n0,1\n")
    with pytest.raises(InputError, match=r"is not an MCAP file \(starts with b'time_s,w'\)"):
        BagReader(p)
    p.write_bytes(b"")
    with pytest.raises(InputError, match="is empty"):
        BagReader(p)
    with pytest.raises(InputError, match="no such bag file"):
        BagReader(tmp_path / "missing.mcap")


@pytest.mark.parametrize("keep", [0.3, 0.6, 0.97])
def test_truncated_bag_reads_what_is_readable_and_says_where(tmp_path, keep):
    # Several chunks (one per flush), so a cut keeps the chunks before it.
    path = tmp_path / "full.mcap"
    with BagRecorder(path, flush_period_s=None) as rec:
        rec.add_topic("/a", FLOAT64)
        for i in range(100):
            rec.write("/a", {"data": float(i)}, i * 1000)
            if i % 10 == 9:
                rec.flush()
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * keep)])
    r = BagReader(cut)
    assert r.truncated is not None
    assert "stops at byte" in r.truncated and f"of {int(len(data) * keep)}" in r.truncated
    assert "\n" not in r.truncated
    values = [m.msg.data for m in r.messages()]
    assert values == [float(i) for i in range(len(values))]
    assert len(values) % 10 == 0  # whole chunks only
    assert f"{len(values)} messages before that are readable" in r.truncated
    if keep > 0.9:
        assert len(values) == 100  # only the summary was lost
    with pytest.raises(InputError, match="truncated"):
        BagReader(cut, allow_truncated=False)


def test_corrupt_chunk_is_reported(tmp_path):
    path = _write(tmp_path / "c.mcap", compression="none")
    data = bytearray(path.read_bytes())
    i = data.find(b"\x00\x01\x00\x00" + np.float64(3.0).tobytes())  # the 4th message's payload
    data[i + 5] ^= 0xFF
    path.write_bytes(bytes(data))
    r = BagReader(path)
    # issue 12: named with its byte offset and skipped (the scan goes on to the next chunk)
    assert r.truncated and f"corrupt chunk at byte {r.corrupt_chunks[0][0]}" in r.truncated
    assert r.message_count == 0  # the bag's only chunk
    with pytest.raises(InputError, match="corrupt chunk at byte"):
        BagReader(path, allow_truncated=False)


def test_missing_topic_and_wrong_type(tmp_path):
    path = _write(tmp_path / "m.mcap", topics=(("/a", FLOAT64), ("/s", STATE)))
    with pytest.raises(InputError, match=r"has no topic /drill_twin/measured/wob \(its topics: /a, /s\)"):
        open_bag(path, {"/drill_twin/measured/wob": FLOAT64})
    with pytest.raises(InputError, match=r"topic /s is drill_twin_msgs/msg/DrillState, expected std_msgs/msg/Float64"):
        open_bag(path, {"/s": FLOAT64})
    empty = tmp_path / "e.mcap"
    with BagRecorder(empty) as rec:
        rec.add_topic("/a", FLOAT64)
    with pytest.raises(InputError, match="topic /a has 0 messages"):
        open_bag(empty, ["/a"])


def test_non_monotonic_times(tmp_path):
    times = [0, 10, 20, 15, 30]
    path = _write(tmp_path / "n.mcap", times_ns=times)
    with pytest.raises(InputError, match=r"topic /a: log time goes back at message 4 of 5 "
                                         r"\(0.000000015 s after 0.00000002 s\)"):
        open_bag(path, ["/a"])
    r = open_bag(path, ["/a"], check_times=False)  # readable when the caller asks not to check
    assert r.message_count == 5
    dup = _write(tmp_path / "d.mcap", times_ns=[0, 10, 10, 20])
    open_bag(dup, ["/a"])  # equal receive times are allowed by default ...
    with pytest.raises(InputError, match="log time does not increase at message 3 of 4"):
        open_bag(dup, ["/a"], strict_times=True)  # ... but not for a strict time series
