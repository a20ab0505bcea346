"""Issue 12: `simulate --record` killed with SIGKILL at random times loses at most 1 s of simulated data,
and `drill-twin bag recover` turns the killed bag into a complete, indexed MCAP that rosbags and
mcap-ros2 (two independent readers) both read, message for message."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from drill_twin.bag.reader import BagReader
from drill_twin.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"
# The child prints the simulated time of every frame it has handed to the recorder.
CHILD = """
import sys
from drill_twin.bag import replay
orig = replay.TwinBagWriter.write_state
def write_state(self, t_s, out, twin=None):
    orig(self, t_s, out, twin)
    sys.stdout.write(f"{t_s!r}\\n"); sys.stdout.flush()
replay.TwinBagWriter.write_state = write_state
from drill_twin.cli.main import main
sys.exit(main(["simulate", sys.argv[1], "--duration", "3600", "--record", sys.argv[2], "--no-progress"]))
"""


def _kill_run(path: Path, run_s: float) -> float:
    """Start the child, SIGKILL it `run_s` after its first frame; the last simulated time it reported."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(SCENE), str(path)], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, env=env, text=True)
    last = [None]
    first = threading.Event()

    def pump():
        for line in proc.stdout:
            last[0] = float(line)
            first.set()
    th = threading.Thread(target=pump, daemon=True)
    th.start()
    try:
        assert first.wait(240), "the child never reached its first frame"
        time.sleep(run_s)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    th.join(10)
    assert proc.returncode == -signal.SIGKILL
    return last[0]


def _check_recovered(killed: Path, out: Path):
    assert main(["bag", "recover", str(killed), str(out)]) == 0
    src = BagReader(killed, allow_truncated=True)
    rec = BagReader(out, allow_truncated=False)  # complete now
    assert rec.truncated is None and rec.message_count == src.message_count
    with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        n_rosbags = sum(1 for _ in r.messages())
        for c, _ts, raw in r.messages():
            r.deserialize(raw, c.msgtype)
            break
    with out.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes  # indexed
        n_mcap = sum(1 for _ in reader.iter_decoded_messages())
    assert n_rosbags == n_mcap == src.message_count


def _loss_s(path: Path, last_reported: float) -> float:
    r = BagReader(path, allow_truncated=True)
    t_bag = max(m.log_time_ns for m in r.messages(["/drill_twin/state"], decode=False)) * 1e-9
    return last_reported - t_bag


def test_sigkill_once_loses_under_a_second_and_recovers(tmp_path, request):
    if request.config.getoption("--runslow"):
        pytest.skip("the ten-try test covers it")
    path = tmp_path / "k.mcap"
    last = _kill_run(path, 2.0)
    assert last > 1.0
    assert _loss_s(path, last) <= 1.0
    _check_recovered(path, tmp_path / "rec.mcap")


@pytest.mark.slow
def test_sigkill_at_random_times_ten_tries(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    rng = random.Random(12)
    runs = [(tmp_path / f"k{i}.mcap", rng.uniform(0.2, 3.0)) for i in range(10)]
    with ThreadPoolExecutor(max_workers=2) as pool:  # two children at a time (CI has two cores)
        lasts = list(pool.map(lambda r: _kill_run(*r), runs))
    losses = []
    for i, ((path, _), last) in enumerate(zip(runs, lasts)):
        losses.append(_loss_s(path, last))
        _check_recovered(path, tmp_path / f"rec{i}.mcap")
    print("simulated seconds lost per kill:", [round(x, 3) for x in losses])
    assert max(losses) <= 1.0, losses
