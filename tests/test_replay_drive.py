"""Replay's drive and time base: the bag's measured WOB drives the bit; bag time (log time in seconds, what
`drill-twin import` prints) everywhere; a warm-up reaching before the bag start is clamped with a note; a
kinematic top drive reports no motor current."""
from pathlib import Path

import numpy as np
import pytest

from drill_twin.bag import topics as T
from drill_twin.bag.recorder import BagRecorder
from drill_twin.bag.replay import ReplayOptions, replay
from drill_twin.errors import InputError

RIG = Path(__file__).resolve().parents[1] / "config" / "scenes" / "ritto_testrig.yaml"
T0 = 30.0  # the log starts 30 s into the bag's clock


def wob_of(t):
    return 500.0 + 150.0 * (t - T0)  # a ramp the contact law could not produce


@pytest.fixture(scope="module")
def rig_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("drive") / "late.mcap"
    t = T0 + np.arange(0.0, 1.5, 0.001)
    series = {"top_drive_rpm": 80.0 + 0.0 * t, "wob": wob_of(t), "bit_rpm": 80.0 + 0.0 * t,
              "motor_current": 1.0 + 0.0 * t}
    with BagRecorder(path, flush_period_s=None) as bag:
        for q, v in series.items():
            topic = T.QUANTITIES[q].topic
            bag.add_topic(topic, T.FLOAT64)
            for ti, vi in zip(t, v):
                bag.write(topic, {"data": float(vi)}, int(round(ti * 1e9)))
    return path


def test_bag_time_warmup_clamp_wob_drive_and_no_motor_current(rig_bag):
    res = replay(rig_bag, RIG, ReplayOptions(window=(T0 + 0.5, T0 + 1.0), warmup_s=2.0))
    info = res.info
    assert info["bag_start_s"] == pytest.approx(T0)
    assert info["window_s"] == [pytest.approx(T0 + 0.5), pytest.approx(T0 + 1.0)]
    assert res.t_s[0] == pytest.approx(T0 + 0.002) and res.t_s[-1] == pytest.approx(T0 + 1.0)  # bag time
    assert info["warmup_s"] == pytest.approx(0.5)  # clamped to the bag start, with a note
    assert any("clamped" in n for n in info["notes"])
    # the bit feels the measured WOB, not the contact law's (2 ms input ramps: within one frame's change)
    assert info["wob_imposed"]
    np.testing.assert_allclose(res.outputs["wob_n"], wob_of(res.t_s), atol=150.0 * 0.004)
    assert "wob_n" not in res.metrics  # imposed, not predicted
    # a kinematic top drive has no motor model: no current reported or compared
    assert info["top_drive_mode"] == "kinematic"
    assert "motor_current_a" not in res.outputs and "motor_current_a" not in res.metrics
    assert any("motor_current_a" in n for n in info["notes"])
    assert "stick_slip" in res.metrics["bit_rpm"]


def test_window_outside_the_bag_names_its_bag_time_span(rig_bag):
    with pytest.raises(InputError, match="bag time 30 to 31.499 s"):
        replay(rig_bag, RIG, ReplayOptions(window=(0.0, 1.0)))


def test_without_wob_drive_the_contact_law_sets_it(rig_bag):
    res = replay(rig_bag, RIG, ReplayOptions(window=(T0, T0 + 0.3), drive_wob=False))
    assert not res.info["wob_imposed"] and "wob_n" in res.metrics
    assert res.outputs["wob_n"] == pytest.approx(573.0, rel=0.01)  # the scene's preload
