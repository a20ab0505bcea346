"""Replay: a bag the twin recorded replays to the same outputs; bad bags give one-line errors; CLI."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drill_twin.bag import topics as T
from drill_twin.bag.recorder import BagRecorder
from drill_twin.bag.replay import (CMD_SURFACE_RPM_TOPIC, ReplayOptions, get_param, load_raw_scene, record_twin,
                                   replay, set_param)
from drill_twin.cli.main import main
from drill_twin.errors import ConfigError, InputError

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "config" / "scenes" / "ritto_testrig.yaml"
STICK_SLIP = ROOT / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"
F64 = T.FLOAT64


def _rig_schedule(duration=1.5, dt=0.01):
    """Top speed steps of a kinematic top drive: 80 -> 120 -> 60 rpm."""
    return [(0.0, {"surface_rpm": 80.0}), (0.5, {"surface_rpm": 120.0}), (1.0, {"surface_rpm": 60.0})]


@pytest.fixture(scope="module")
def rig_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "rig.mcap"
    rec = record_twin(RIG, path, 1.5, _rig_schedule())
    return path, rec


def test_replaying_a_recorded_kinematic_run_reproduces_it(rig_bag):
    path, rec = rig_bag
    res = replay(path, RIG)
    assert res.info["top_drive_mode"] == "kinematic"
    assert res.info["drive"]["surface_rpm"]["topic"] == CMD_SURFACE_RPM_TOPIC
    np.testing.assert_allclose(res.t_s, rec["t_s"], atol=1e-9)
    for name in ("bit_rpm", "bit_torque_nm", "wob_n", "hookload_n", "surface_torque_nm"):
        scale = max(np.ptp(rec[name]), np.abs(rec[name]).max(), 1e-9)
        np.testing.assert_allclose(res.outputs[name], rec[name], atol=1e-9 * scale, err_msg=name)
        assert res.metrics[name]["nrmse"] in (None, 0.0) or res.metrics[name]["nrmse"] < 1e-9
    assert "top_drive_rpm" not in res.metrics  # imposed, so not a prediction


def test_replaying_a_recorded_rpm_controlled_stick_slip_run_reproduces_it(tmp_path):
    path = tmp_path / "ss.mcap"
    rec = record_twin(STICK_SLIP, path, 4.0, [(2.0, {"rpm_setpoint": 80.0, "hook_velocity_m_s": 0.004})])
    res = replay(path, STICK_SLIP, ReplayOptions(window=(0.0, 4.0)))
    assert set(res.info["drive"]) == {"hook_velocity_m_s", "rpm_setpoint"}
    for name in ("bit_rpm", "surface_torque_nm", "hookload_n", "top_drive_rpm", "wob_n"):
        assert res.metrics[name]["rmse"] <= 1e-9 * max(1.0, np.abs(rec[name]).max()), name


def test_window_warmup_and_record_round_trip(rig_bag, tmp_path):
    path, rec = rig_bag
    out = tmp_path / "again.mcap"
    res = replay(path, RIG, ReplayOptions(window=(0.6, 1.4), warmup_s=0.1), record=out)
    assert res.metrics["bit_rpm"]["t0_s"] >= 0.6 - 1e-9 and res.metrics["bit_rpm"]["t1_s"] <= 1.4 + 1e-9
    again = replay(out, RIG)  # the recording of a replay is itself replayable, against its own state
    assert again.metrics["bit_rpm"]["rmse"] < 1e-9 * 200


def test_scene_parameters_by_path(tmp_path):
    raw, _ = load_raw_scene(RIG)
    assert get_param(raw, "bit_rock.mu_d") == pytest.approx(0.029)
    assert get_param(raw, "string[1].od") == pytest.approx(4.76e-3)
    assert get_param(raw, "string[1].shear_modulus") == pytest.approx(79.3e9)  # the field default
    set_param(raw, "model.structural_damping", 0.05)
    assert raw["model"]["structural_damping"] == "0.05 s"
    assert get_param(raw, "model.structural_damping") == pytest.approx(0.05)
    for bad in ("bit_rock.nope", "nosection.x", "string.od", "model.fidelity"):
        with pytest.raises(ConfigError):
            get_param(raw, bad)


# --- bad bags -------------------------------------------------------------------------------------------

def _bag(path, series: dict, types: dict | None = None):
    """series: {topic: (times_s, values)}; types: {topic: typename} (default Float64)."""
    types = types or {}
    with BagRecorder(path, flush_period_s=None) as rec:
        for topic in series:
            rec.add_topic(topic, types.get(topic, F64))
        for topic, (ts, vs) in series.items():
            for t, v in zip(ts, vs):
                msg = {"data": float(v)} if types.get(topic, F64) == F64 else {"bit_rpm": float(v)}
                rec.write(topic, msg, int(round(t * 1e9)))
    return path


def _t(n=200, dt=0.01):
    return np.arange(n) * dt


TOP = T.QUANTITIES["top_drive_rpm"].topic
BIT = T.QUANTITIES["bit_rpm"].topic


def test_bag_without_setpoint_topics(tmp_path):
    p = _bag(tmp_path / "b.mcap", {BIT: (_t(), np.full(200, 80.0)), "/other": (_t(), _t())})
    with pytest.raises(InputError, match="none of the setpoint topics"):
        replay(p, RIG)


def test_bag_without_measured_topics(tmp_path):
    p = _bag(tmp_path / "b.mcap", {TOP: (_t(), np.full(200, 80.0))})
    with pytest.raises(InputError, match="no measured topic"):
        replay(p, RIG)
    with pytest.raises(InputError, match="no measured topic for wob_n"):
        replay(_bag(tmp_path / "c.mcap", {TOP: (_t(), np.full(200, 80.0)), BIT: (_t(), np.full(200, 80.0))}),
               RIG, ReplayOptions(outputs=["wob_n"]))


def test_wrong_type_on_a_measured_topic(tmp_path):
    p = _bag(tmp_path / "b.mcap", {TOP: (_t(), np.full(200, 80.0)), BIT: (_t(), np.full(200, 80.0))},
             types={BIT: T.DRILL_STATE})
    with pytest.raises(InputError, match=r"bit_rpm is drill_twin_msgs/msg/DrillState, expected std_msgs/msg/Float64"):
        replay(p, RIG)


def test_non_monotonic_times(tmp_path):
    t = _t()
    t[120] = t[100]  # goes back
    p = _bag(tmp_path / "b.mcap", {TOP: (_t(), np.full(200, 80.0)), BIT: (t, np.full(200, 80.0))})
    with pytest.raises(InputError, match="time goes back"):
        replay(p, RIG)


def test_non_finite_drive_values(tmp_path):
    v = np.full(200, 80.0)
    v[50] = np.nan
    p = _bag(tmp_path / "b.mcap", {TOP: (_t(), v), BIT: (_t(), np.full(200, 80.0))})
    with pytest.raises(InputError, match="non-finite value"):
        replay(p, RIG)


def test_truncated_bag(rig_bag, tmp_path):
    data = rig_bag[0].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.6)])
    with pytest.raises(InputError, match="truncated.*--allow-truncated"):
        replay(cut, RIG)
    for junk in (b"", b"not an mcap file at all"):
        (tmp_path / "j.mcap").write_bytes(junk)
        with pytest.raises(InputError):
            replay(tmp_path / "j.mcap", RIG)


def test_window_outside_the_bag(rig_bag):
    for w in ((5.0, 6.0), (1.0, 0.5), (0.0, 9.0)):
        with pytest.raises(InputError, match="window"):
            replay(rig_bag[0], RIG, ReplayOptions(window=w))


# --- CLI ------------------------------------------------------------------------------------------------

def test_cli_replay_json_plot_and_errors(rig_bag, tmp_path, capsys):
    png = tmp_path / "o.png"
    assert main(["replay", str(rig_bag[0]), "--scene", str(RIG), "--json", "--plot", str(png),
                 "--window", "0:1.5"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["metrics"]) >= {"bit_rpm", "bit_torque_nm", "wob_n"}
    assert doc["metrics"]["bit_rpm"]["rmse"] < 1e-6 and doc["window_s"] == [0.0, 1.5]
    assert png.stat().st_size > 10_000
    assert main(["replay", str(tmp_path / "missing.mcap"), "--scene", str(RIG)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such bag file" in err[0]
    assert main(["replay", str(rig_bag[0]), "--scene", str(RIG), "--window", "x"]) == 2
    assert main(["replay", str(rig_bag[0]), "--scene", str(RIG), "--speed", "-1"]) == 2


@pytest.mark.parametrize("bag,scene", [("tripping_vertical.mcap", "vertical.yaml"),
                                       ("drilling_stick_slip.mcap", "stick_slip_vertical_5000m.yaml")])
def test_sample_bags_replay_to_their_recorded_state(bag, scene):
    """bags/ holds recordings the twin made (bags/make_samples.py); replaying them must reproduce them.
    A failure after a change of the model or of these scenes means the bags are stale: regenerate them."""
    res = replay(ROOT / "bags" / bag, ROOT / "config" / "scenes" / scene)
    assert {"hookload_n", "bit_rpm", "surface_torque_nm", "wob_n"} <= set(res.metrics)
    for name, m in res.metrics.items():
        scale = max(1.0, float(np.nanmax(np.abs(res.measured[name]))))
        assert m["rmse"] <= 1e-9 * scale, f"{name}: bags/{bag} is stale, run python bags/make_samples.py"


def test_speed_paces_the_replay_to_real_time(rig_bag):
    res = replay(rig_bag[0], RIG, ReplayOptions(window=(0.0, 0.4), speed=1.0))
    assert res.info["wall_s"] >= 0.4 * 0.98
    assert res.info["rtf"] == pytest.approx(1.0, abs=0.1)
