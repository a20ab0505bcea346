"""The node on each middleware, probed by a REAL rclpy process (tests/ros_procs/rclpy_probe.py, Fast DDS):
with the node on the fallback layer (Cyclone) this is the cross-middleware check rclpy -> drill_twin DDS
layer; with the node on rclpy it checks the node as ROS 2 tools see it (parameter services included).
The other direction (our Cyclone client probing the node on rclpy) is tests/test_node_dds.py.

Checked: discovery (node list), topic types, type hashes equal to the ones rclpy computes itself,
reliable QoS and no incompatible-QoS event, 100 Hz, the response to a setpoint sent from rclpy,
parameters from config/drill_twin.yaml with -p overrides, use_sim_time following rclpy's /clock, exit 0
on SIGTERM. Needs rclpy + drill_twin_msgs in this interpreter (pip install -e '.[ros]' && drill-twin ros-msgs);
skipped otherwise (failed under DRILL_TWIN_REQUIRE_RCLPY=1, as CI sets it)."""
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import rclpy_or_skip
from test_node_dds import PROCS, REPO, SCENE, stop, unique_domain, wait_ready

PARAMS = REPO / "config" / "drill_twin.yaml"
TYPES = {"/drill_twin/state": "drill_twin_msgs/msg/DrillState", "/drill_twin/stick_slip": "drill_twin_msgs/msg/StickSlip",
         "/drill_twin/hookload": "std_msgs/msg/Float64", "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray"}


@pytest.fixture(scope="module", params=["fallback", "rclpy"])
def middleware_env(request):
    rclpy_or_skip()
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DRILL_TWIN_MIDDLEWARE", request.param)
        mp.setenv("ROS_DOMAIN_ID", str(unique_domain()))
        mp.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        for var in ("CYCLONEDDS_URI", "ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY"):
            mp.delenv(var, raising=False)
        yield request.param, dict(__import__("os").environ)


def probe_node(env, tmp: Path, node_args: list[str], seconds: float, probe_args=()):
    node_log = open(tmp / "node.out", "w")
    node = subprocess.Popen([sys.executable, "-m", "drill_twin.cli.main", "node", *node_args], env=env,
                            cwd=str(REPO), stdout=node_log, stderr=subprocess.STDOUT)
    try:
        wait_ready(tmp / "node.out", lambda: (time.sleep(0.05), node.poll() is None or pytest.fail(
            f"the node exited: {(tmp / 'node.out').read_text()}")))
        probe = subprocess.run([sys.executable, str(PROCS / "rclpy_probe.py"), str(seconds), *probe_args],
                               env=env, cwd=str(REPO), capture_output=True, text=True, timeout=seconds + 90)
        assert probe.returncode == 0, probe.stderr[-3000:]
        assert node.poll() is None, (tmp / "node.out").read_text()
        rc = stop(node, signal.SIGTERM)
    finally:
        if node.poll() is None:
            node.kill()
            node.wait()
    return json.loads(probe.stdout.strip().splitlines()[-1]), rc, (tmp / "node.out").read_text()


@pytest.fixture(scope="module")
def realtime_probe(middleware_env, tmp_path_factory):
    mw, env = middleware_env
    tmp = tmp_path_factory.mktemp(f"probe_{mw}")
    args = ["--params", str(PARAMS), "--scene", str(SCENE), "--ros-args", "-p", "diagnostics_period_s:=0.5",
            "-p", "limits.rpm:=[-250.0, 250.0]", "-p", "frame_id:=probe_rig", "-p", "setpoint_timeout_s:=0.0"]
    out, rc, log = probe_node(env, tmp, args, 4.0, ["step_period_s", "diagnostics_period_s", "limits.rpm",
                                                    "frame_id", "overrun_policy", "real_time"])
    return mw, out, rc, log


def test_rclpy_sees_the_node_its_topics_and_the_same_type_hashes(realtime_probe):
    mw, out, _, _ = realtime_probe
    assert "/drill_twin" in out["nodes"]
    for topic, typ in TYPES.items():
        assert out["topics"].get(topic) == [typ], (topic, out["topics"].get(topic))
        ep = out["endpoints"][topic]
        ours = [p for p in ep["publishers"] if p["node"] == "/drill_twin"]
        assert len(ours) == 1, ep
        assert ours[0]["type"] == typ and ours[0]["reliability"] == "RELIABLE"
        assert ep["rclpy_hash"] and ours[0]["hash"] == ep["rclpy_hash"][0], (topic, ours[0]["hash"], ep["rclpy_hash"])
        assert ours[0]["hash"].startswith("RIHS01_") or "RIHS01" in ours[0]["hash"]
    assert out["incompatible_qos"] == 0


def test_rclpy_receives_100_hz_and_the_node_answers_its_setpoint(realtime_probe):
    mw, out, _, _ = realtime_probe
    st = np.array(out["states"])
    assert len(st) > 250, len(st)
    t, stamps = st[:, 0], st[:, 1].astype(np.int64)
    assert np.all(np.diff(stamps) > 0) and np.mean(np.diff(stamps) == 10_000_000) > 0.99
    mid = t[len(t) // 10: -len(t) // 10]
    rate = (len(mid) - 1) / (mid[-1] - mid[0])
    assert 85.0 < rate < 110.0, rate
    # setpoint sent by rclpy: applied within a few periods (the latency goal itself is drill-twin bench node)
    assert out["setpoint"] is not None and out["setpoint"] < 0.1, out["setpoint"]
    assert out["frame_id"] == "probe_rig"                         # -p override on top of the params file


def test_parameters_come_from_the_params_file_and_p_overrides(realtime_probe):
    mw, out, _, _ = realtime_probe
    pace = out["pacing"]
    assert pace["step_period_s"] == "0.01" and pace["overrun_policy"] == "fall_behind"   # from the file
    if mw == "rclpy":                        # rcl parameter services: what `ros2 param get` shows
        assert out["param_service"] is True
        assert out["params"] == {"step_period_s": 0.01, "diagnostics_period_s": 0.5, "limits.rpm": [-250.0, 250.0],
                                 "frame_id": "probe_rig", "overrun_policy": "fall_behind", "real_time": True}
    else:                                    # the fallback has no parameter services (README says so)
        assert out["param_service"] is False


def test_node_exits_0_on_sigterm_without_publishing_into_a_dead_context(realtime_probe):
    mw, _, rc, log = realtime_probe
    assert rc == 0, log
    assert "Traceback" not in log and "Failed to publish" not in log
    assert ("on rclpy (" if mw == "rclpy" else "on the drill_twin DDS layer") in log


def test_use_sim_time_follows_the_clock_rclpy_publishes(middleware_env, tmp_path):
    mw, env = middleware_env
    args = ["--scene", str(SCENE), "--ros-args", "-p", "use_sim_time:=true"]
    out, rc, log = probe_node(env, tmp_path, args, 3.0, ["--clock"])
    assert rc == 0, log
    stamps = np.array([s[1] for s in out["states"]], dtype=np.int64)
    assert len(stamps) > 40, (len(stamps), log)
    assert stamps[0] > 100 * 10**9 and stamps[-1] <= out["clock_sent"][-1]     # ROS time, never ahead of /clock
    assert np.all(np.diff(stamps) > 0) and np.mean(np.diff(stamps) == 10_000_000) > 0.9
    # the probe's clock runs at half real time (3 s of wall time, ~1.5 s of clock): the node advanced as far
    # as the clock did, not as far as the wall clock (0.3 s of slack: on a loaded 2-core machine the node and
    # the probe each lag a few tenths of a second; following the wall clock would be 1.5 s off)
    sim_span = (stamps[-1] - stamps[0]) * 1e-9
    assert sim_span == pytest.approx((out["clock_sent"][-1] - stamps[0]) * 1e-9, abs=0.3) and sim_span < 2.0
