"""Real logged data: the laboratory test rig of Real et al. 2018 (run 175, ../shared/data/ritto-testrig).

The CSV is imported into a bag; the twin (config/scenes/ritto_testrig_calibrated.yaml, calibrated on the
first 20 s by the command in bags/README.md) predicts 20-30 s driven only by the measured top speed, and
is held to the issue's goals against the measurements: stick-slip period within 5 %, bit-speed maximum and
mean within 10 %."""
from __future__ import annotations

from pathlib import Path

import os
import numpy as np
import pytest

from drill_twin.bag import import_csv
from drill_twin.bag.replay import ReplayOptions, replay

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT.parent / "shared" / "data" / "ritto-testrig" / "run175_first30s.csv"
SCENE = ROOT / "config" / "scenes" / "ritto_testrig.yaml"
CALIBRATED = ROOT / "config" / "scenes" / "ritto_testrig_calibrated.yaml"
DRIVE = dict(lowpass_hz=10.0)

pytestmark = pytest.mark.skipif(not CSV.is_file() and not os.environ.get("CI"),
                                reason=f"test-rig data not found at {CSV}; under CI it must be there")


@pytest.fixture(scope="module")
def rig_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("rig") / "run175.mcap"
    res = import_csv(CSV, path)
    assert res.rows == 30000
    return path


def test_import_maps_the_rig_columns(rig_bag):
    from drill_twin.bag.reader import BagReader

    r = BagReader(rig_bag)
    assert {t: i.count for t, i in r.topics.items()} == {
        "/drill_twin/measured/top_drive_rpm": 30000, "/drill_twin/measured/bit_rpm": 30000,
        "/drill_twin/measured/bit_torque": 30000, "/drill_twin/measured/wob": 30000}


def test_prediction_20_30_s_meets_the_goals(rig_bag):
    res = replay(rig_bag, CALIBRATED, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    m = res.metrics["bit_rpm"]
    assert m["t0_s"] >= 20.0 - 1e-9 and m["t1_s"] == pytest.approx(30.0, abs=0.003)
    # the measured side really is the data (independent of the model)
    assert m["measured"]["max"] == pytest.approx(190.3068, abs=0.5)
    assert m["measured"]["period_s"] == pytest.approx(1 / 2.7, rel=0.05)
    assert abs(m["period_error_rel"]) < 0.05
    assert abs(m["mean_error_rel"]) < 0.10
    assert abs(m["max_error_rel"]) < 0.10
    tq = res.metrics["bit_torque_nm"]
    assert abs(tq["bias"]) < 0.25 * tq["measured"]["mean"]


def test_calibration_improves_on_the_start_scene(rig_bag):
    start = replay(rig_bag, SCENE, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    cal = replay(rig_bag, CALIBRATED, ReplayOptions(window=(20.0, 30.0), warmup_s=1.0, **DRIVE))
    assert cal.metrics["bit_rpm"]["rmse"] < start.metrics["bit_rpm"]["rmse"]


@pytest.mark.slow
def test_calibration_on_the_first_20_s_reproduces_the_committed_scene(rig_bag, tmp_path):
    """The full fit (about 10 minutes): the parameters of the committed calibrated scene, within 10 %."""
    import yaml

    from drill_twin.bag.calibrate import calibrate
    from drill_twin.bag.replay import get_param

    names = ["bit_rock.mu_d", "bit_rock.a1", "bit_rock.a2", "model.structural_damping",
             "string[1].shear_modulus", "string[0].density"]
    res = calibrate(rig_bag, SCENE, (0.0, 20.0), names, opts=ReplayOptions(outputs=["bit_rpm", "bit_torque_nm"],
                    **DRIVE), objective="features", diff_step=0.1, max_nfev=80, restarts=4)
    committed = yaml.safe_load(CALIBRATED.read_text())
    for i, n in enumerate(names):
        assert res.fitted[i] == pytest.approx(get_param(committed, n), rel=0.1), n
    assert np.isfinite(res.std_corrected).all()
