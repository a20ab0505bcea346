"""`drill-twin simulate --record`: the bag holds every input and output topic the node publishes, read back
by rosbags (AnyReader, standard typestore only), and replaying it through the same scene reproduces the run."""
from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from drill_twin.bag import topics as T
from drill_twin.bag.replay import CMD_SURFACE_RPM_TOPIC, replay
from drill_twin.cli.main import main
from drill_twin.interfaces.twin_messages import SEVERITY_CAP, drill_state_fields, stick_slip_fields

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "config" / "scenes" / "ritto_testrig.yaml"   # kinematic top drive, 2 ms frames
DURATION_S = 1.2
# top speed steps 120 rpm at 0.4 s and 60 rpm at 0.8 s; the scene starts at 80 rpm
SETPOINTS = "time_s,surface_rpm\n0.4,120\n0.8,60\n"


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    (d / "sp.csv").write_text(SETPOINTS)
    rc = main(["simulate", str(RIG), "--duration", str(DURATION_S), "--setpoints", str(d / "sp.csv"),
               "--record", str(d / "run.mcap"), "--out", str(d / "run.npz"), "--no-progress"])
    assert rc == 0
    return d / "run.mcap", dict(np.load(d / "run.npz"))


def _read(bag):
    """{topic: [(log_time_ns, msg)]}, {topic: msgtype}, {topic: connection} with only Jazzy's own types:
    DrillState and StickSlip must be decoded from the schemas in the bag."""
    out, types, conns = {}, {}, {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for c in reader.connections:
            types[c.topic] = c.msgtype
            conns[c.topic] = c
            out.setdefault(c.topic, [])
        for c, t_ns, raw in reader.messages():
            out[c.topic].append((t_ns, reader.deserialize(raw, c.msgtype)))
    return out, types, conns


def test_simulate_record_writes_inputs_and_outputs_rosbags_reads(simulated):
    bag, rec = simulated
    msgs, types, conns = _read(bag)
    n = len(rec["t_s"])
    assert n == round(DURATION_S / 0.002)
    assert types[T.STATE_TOPIC] == T.DRILL_STATE and types[T.STICK_SLIP_TOPIC] == T.STICK_SLIP
    for topic in (T.HOOKLOAD_TOPIC, T.SURFACE_TORQUE_TOPIC, T.BIT_RPM_TOPIC, T.CMD_HOOK_VELOCITY_TOPIC,
                  T.CMD_RPM_TOPIC, T.CMD_MOTOR_VOLTAGE_TOPIC, CMD_SURFACE_RPM_TOPIC):
        assert types[topic] == T.FLOAT64, topic
    assert conns[T.STATE_TOPIC].ext.offered_qos_profiles, "offered_qos_profiles metadata missing"

    # inputs: the scene's initial 80 rpm at t = 0, then the CSV's steps at the frames they were applied
    sp = [(t * 1e-9, m.data) for t, m in msgs[CMD_SURFACE_RPM_TOPIC]]
    assert [v for _, v in sp] == [80.0, 120.0, 60.0]
    np.testing.assert_allclose([t for t, _ in sp], [0.0, 0.4, 0.8], atol=1e-9)
    assert [m.data for _, m in msgs[T.CMD_HOOK_VELOCITY_TOPIC]] == [0.0]

    # outputs every frame, log time = header stamp = simulation time at the end of the frame
    states = msgs[T.STATE_TOPIC]
    assert len(states) == n
    t_log = np.array([t for t, _ in states]) * 1e-9
    t_stamp = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in states])
    np.testing.assert_allclose(t_log, rec["t_s"], atol=1e-9)
    np.testing.assert_allclose(t_stamp, rec["t_s"], atol=1e-9)
    for field in ("bit_rpm", "bit_torque_nm", "wob_n", "hookload_n", "surface_torque_nm", "top_drive_rpm"):
        np.testing.assert_array_equal([getattr(m, field) for _, m in states], rec[field], err_msg=field)
    for topic, field in ((T.HOOKLOAD_TOPIC, "hookload_n"), (T.SURFACE_TORQUE_TOPIC, "surface_torque_nm"),
                         (T.BIT_RPM_TOPIC, "bit_rpm")):
        assert len(msgs[topic]) == n
        np.testing.assert_array_equal([m.data for _, m in msgs[topic]], rec[field], err_msg=topic)
    assert all(m.on_bottom and m.model == "axial_torsional" for _, m in states)
    # stick-slip indicators once a simulated second, with finite fields
    ss = msgs[T.STICK_SLIP_TOPIC]
    assert len(ss) == int(DURATION_S)
    assert all(math.isfinite(m.severity) and math.isfinite(m.period_s) for _, m in ss)


def test_replaying_the_simulated_bag_reproduces_its_outputs(simulated):
    bag, rec = simulated
    res = replay(bag, RIG)
    assert res.info["drive"]["surface_rpm"]["topic"] == CMD_SURFACE_RPM_TOPIC
    np.testing.assert_allclose(res.t_s, rec["t_s"], atol=1e-9)
    for name in ("bit_rpm", "bit_torque_nm", "wob_n", "hookload_n", "surface_torque_nm"):
        scale = max(np.abs(rec[name]).max(), 1e-9)
        np.testing.assert_allclose(res.outputs[name], rec[name], rtol=0, atol=1e-9 * scale, err_msg=name)
        assert res.metrics[name]["rmse"] <= 1e-9 * scale, name
    # the run is not trivial: the steps change the bit speed
    assert np.ptp(rec["bit_rpm"]) > 20.0


def test_message_mapping_never_puts_nan_on_the_wire():
    ind = SimpleNamespace(severity=float("inf"), state="full_stick", period_s=float("nan"), stick_fraction=1.0,
                          bit_bounce_fraction=None, severity_from_torque=float("nan"), window_s=4.0)
    f = stick_slip_fields(ind)
    assert f["severity"] == SEVERITY_CAP and f["state"] == 3 and f["period_s"] == 0.0
    assert f["bit_bounce_fraction"] == 0.0 and f["surface_severity"] == 0.0
    out = {k: 1.0 for k in ("hookload_n", "surface_torque_nm", "top_drive_rpm", "bit_rpm", "bit_torque_nm",
                            "bit_depth_m", "hole_depth_m", "motor_current_a", "hook_position_m",
                            "hook_velocity_m_s")}
    s = drill_state_fields({**out, "wob_n": 50.0, "rop_m_h": 3.6}, "axial_torsional")
    assert s["rop_m_s"] == pytest.approx(1e-3) and s["on_bottom"] is False


def test_node_and_simulate_record_the_same_messages(tmp_path, monkeypatch):
    """The node (recording.path, not real time) and `simulate --record` over the same scene write the same
    DrillState and Float64 values frame by frame: one mapping (interfaces.twin_messages) behind both."""
    import os
    import random
    import time

    from drill_twin.ros import node as node_mod
    from drill_twin.ros import rclpy_compat as rclpy

    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid() ^ time.time_ns()).choice(
        [*range(1, 100), *range(200, 233)])))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    scene = Path(__file__).parent / "ros_procs" / "short_scene.yaml"   # rpm-controlled, 10 ms frames
    frames = 60
    rclpy.init(args=["test", "--ros-args", "-p", f"scene_file:={scene}", "-p", "real_time:=false",
                     "-p", f"recording.path:={tmp_path / 'node.mcap'}"])
    try:
        node = node_mod.DrillTwinNode()
        try:
            for _ in range(frames):
                node._tick()
            period = node.period_s
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
    assert main(["simulate", str(scene), "--duration", str(frames * period), "--record",
                 str(tmp_path / "sim.mcap"), "--no-progress"]) == 0
    a, ta, _ = _read(tmp_path / "node.mcap")
    b, tb, _ = _read(tmp_path / "sim.mcap")
    for topic in (T.STATE_TOPIC, T.HOOKLOAD_TOPIC, T.SURFACE_TORQUE_TOPIC, T.BIT_RPM_TOPIC, T.STICK_SLIP_TOPIC):
        assert ta[topic] == tb[topic], topic
    assert len(a[T.STATE_TOPIC]) == len(b[T.STATE_TOPIC]) == frames
    fields = [f for f in interfaces_fields(T.DRILL_STATE) if f != "header"]
    for (_, ma), (_, mb) in zip(a[T.STATE_TOPIC], b[T.STATE_TOPIC]):
        assert (ma.header.stamp.sec, ma.header.stamp.nanosec, ma.header.frame_id) == \
               (mb.header.stamp.sec, mb.header.stamp.nanosec, mb.header.frame_id)
        assert {f: getattr(ma, f) for f in fields} == {f: getattr(mb, f) for f in fields}
    for topic in (T.HOOKLOAD_TOPIC, T.SURFACE_TORQUE_TOPIC, T.BIT_RPM_TOPIC):
        assert [m.data for _, m in a[topic]] == [m.data for _, m in b[topic]], topic


def interfaces_fields(typename: str) -> list[str]:
    from drill_twin import interfaces

    return [name for name, _ in interfaces.fields(typename)]
