"""`simulate --live` and `replay --live` through the CLI, read by the independent protocol client
(tests/live/fox_client.py): the run's topics with their schemas, paced at 1x and faster (the rate of
state messages in wall time follows --live-speed 3 of simulate, --speed 1 of replay), the replay serving the bag's measured
topics beside the twin's."""
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "live"))
from fox_client import FoxClient  # noqa: E402

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[1]
SCENE = "tests/live/live_scene.yaml"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def watch(cmd, port, seconds, topics):
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t_end = time.monotonic() + 120
        while True:
            try:
                client = FoxClient(f"ws://127.0.0.1:{port}", timeout=2.0)
                break
            except OSError:
                assert proc.poll() is None and time.monotonic() < t_end, proc.stderr.read() if proc.stderr else ""
                time.sleep(0.2)
        chans = client.by_topic()
        client.subscribe(topics)
        first = []
        while not first and time.monotonic() < t_end:   # the run starts once its twin is built
            first = client.receive(0.2)
        client.receive(1.0)                              # past the first frames (kernel load, catch-up)
        got = client.receive(seconds)
        client.close()
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    return chans, got, err


def state_rate(got):
    wall = np.array([w for topic, _, _, w in got if topic == "/drill_twin/state"])
    stamps = np.array([t for topic, t, _, _ in got if topic == "/drill_twin/state"]) * 1e-9
    assert np.all(np.diff(stamps) > 0)
    return len(wall) / (wall[-1] - wall[0]), (stamps[-1] - stamps[0]) / (wall[-1] - wall[0])


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    bag = tmp_path_factory.mktemp("live_cli") / "sim.mcap"
    port = free_port()
    chans, got, err = watch([sys.executable, "-m", "drill_twin.cli.main", "simulate", SCENE, "--duration", "12",
                             "--record", str(bag), "--live", "--live-port", str(port), "--live-speed", "3",
                             "--no-progress"], port, 2.0, {"/drill_twin/state", "/drill_twin/stick_slip", "/diagnostics"})
    return bag, chans, got, err


def test_simulate_live_serves_the_node_topics_paced_faster_than_real_time(recorded):
    bag, chans, got, err = recorded
    assert "live view: ws://127.0.0.1:" in err
    from drill_twin.live.topics import NODE_TOPICS

    assert {t: c["schemaName"] for t, c in chans.items() if t in NODE_TOPICS} == NODE_TOPICS
    rate, rtf = state_rate(got)
    assert rate == pytest.approx(300.0, rel=0.05) and rtf == pytest.approx(3.0, rel=0.05)
    topics = {topic for topic, *_ in got}
    assert {"/drill_twin/stick_slip", "/diagnostics"} <= topics
    diag = [m for topic, _, m, _ in got if topic == "/diagnostics"][-1]
    pacing = {kv.key: kv.value for kv in diag.status[0].values}
    assert float(pacing["rtf"]) == pytest.approx(3.0, rel=0.1) and float(pacing["speed"]) == 3.0


def test_replay_live_is_paced_at_real_time_and_serves_the_measured_topics(recorded):
    speed = 1.0
    bag = recorded[0]
    port = free_port()
    topics = {"/drill_twin/state", "/drill_twin/measured/bit_rpm", "/drill_twin/cmd/motor_voltage"}
    chans, got, err = watch([sys.executable, "-m", "drill_twin.cli.main", "replay", str(bag), "--scene", SCENE,
                             "--live", "--live-port", str(port), "--speed", str(speed), "--window", "0:5"], port, 2.0,
                            topics)
    assert topics <= set(chans)
    rate, rtf = state_rate(got)
    assert rtf == pytest.approx(speed, rel=0.05) and rate == pytest.approx(100.0 * speed, rel=0.05)
    twin = {t: m.bit_rpm for topic, t, m, _ in got if topic == "/drill_twin/state"}
    meas = {t: m.data for topic, t, m, _ in got if topic == "/drill_twin/measured/bit_rpm"}
    common = sorted(set(twin) & set(meas))
    assert len(common) > 50
    # the bag's own twin run is what is "measured" here: the replay repeats it closely
    assert np.max(np.abs(np.array([twin[t] - meas[t] for t in common]))) < 5.0
