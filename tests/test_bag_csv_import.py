"""CSV import: units from names / a units row / --unit converted to SI, written as Float64 topics.

Conversion factors are checked against the exact definitions (1 lbf = 4.4482216152605 N, 1 ft = 0.3048 m),
not against numbers the code produced.
"""
from __future__ import annotations

import os
import csv
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from drill_twin.bag import topics as T
from drill_twin.bag.csv_import import import_csv, split_column_name
from drill_twin.bag.reader import open_bag
from drill_twin.errors import InputError

LBF_N = 4.4482216152605
FT_M = 0.3048
RIG_CSV = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "ritto-testrig" / "run175_first30s.csv"


def _csv(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize("name, base, unit", [
    ("Hookload [klbf]", "Hookload", "klbf"),
    ("WOB (kN)", "WOB", "kN"),
    ("bit_torque_nm", "bit_torque", "N*m"),      # not nanometres
    ("hook_velocity_m_s", "hook_velocity", "m/s"),
    ("top_speed_rpm", "top_speed", "rpm"),
    ("time_s", "time", "s"),
    ("Surface Torque [kft-lbf]", "Surface Torque", "kft_lbf"),
    ("Torque [Nm]", "Torque", "N*m"),
    ("ROP [ft/hr]", "ROP", "ft/hour"),
    ("Depth", "Depth", None),
])
def test_units_from_column_names(name, base, unit):
    assert split_column_name(name) == (base, unit)


def test_synthetic_csv_converted_to_si(tmp_path):
    src = _csv(tmp_path / "log.csv",
               "time_s,Hookload [klbf],surface_torque_kft_lbf,ROP [ft/hr],bit_speed_rpm,wob,Pump\n"
               "0.0,250,10,60,80,20,1\n"
               "0.1,251,,61,nan,21,1\n"
               "0.2,252,12,62,82,22,1\n")
    out = tmp_path / "log.mcap"
    res = import_csv(src, out, {"Hookload [klbf]": "hookload", "surface_torque_kft_lbf": "surface_torque",
                                "ROP [ft/hr]": "rop", "bit_speed_rpm": "/rig/bit_speed", "wob": "wob"},
                     units={"wob": "klbf"})
    assert res.rows == 3 and (res.t_first_s, res.t_last_s) == (0.0, 0.2)
    r = open_bag(out, {T.QUANTITIES["hookload"].topic: T.FLOAT64, "/rig/bit_speed": T.FLOAT64}, strict_times=True)
    t, v = r.series("/drill_twin/measured/hookload")
    np.testing.assert_allclose(t, [0.0, 0.1, 0.2])
    np.testing.assert_allclose(v, np.array([250, 251, 252]) * 1000 * LBF_N, rtol=1e-12)
    t, v = r.series("/drill_twin/measured/surface_torque")
    np.testing.assert_allclose(t, [0.0, 0.2])  # the empty cell publishes nothing
    np.testing.assert_allclose(v, np.array([10, 12]) * 1000 * FT_M * LBF_N, rtol=1e-12)
    np.testing.assert_allclose(r.series("/drill_twin/measured/rop")[1], np.array([60, 61, 62]) * FT_M / 3600,
                               rtol=1e-12)
    np.testing.assert_allclose(r.series("/drill_twin/measured/wob")[1], np.array([20, 21, 22]) * 1000 * LBF_N,
                               rtol=1e-12)
    # A topic outside the quantity table goes to SI: rev/min -> rad/s.
    np.testing.assert_allclose(r.series("/rig/bit_speed")[1], np.array([80, 82]) * 2 * np.pi / 60, rtol=1e-12)
    assert res.skipped == {"/drill_twin/measured/hookload": 0, "/drill_twin/measured/surface_torque": 1,
                           "/drill_twin/measured/rop": 0, "/rig/bit_speed": 1, "/drill_twin/measured/wob": 0}
    assert "/rig/bit_speed" in r.custom_data["drill_twin.units"] and r.custom_data["drill_twin.source"] == "log.csv"


def test_auto_map_units_row_semicolons_and_decimal_comma(tmp_path):
    src = _csv(tmp_path / "eu.csv", "Time;Hookload;WOB;Comment\ns;kN;t_force;-\n0,0;100,5;10;a\n0,5;101;;b\n")
    res = import_csv(src, tmp_path / "eu.mcap")
    assert "second header row read as units" in res.notes
    assert any("'Comment' is not a known quantity" in n for n in res.notes)
    r = open_bag(tmp_path / "eu.mcap")
    assert sorted(r.topics) == ["/drill_twin/measured/hookload", "/drill_twin/measured/wob"]
    np.testing.assert_allclose(r.series("/drill_twin/measured/hookload")[1], [100_500.0, 101_000.0])
    np.testing.assert_allclose(r.series("/drill_twin/measured/wob")[1], [10 * 1000 * 9.80665])


def test_iso_time_column(tmp_path):
    src = _csv(tmp_path / "iso.csv", "timestamp,Hookload [kN]\n2024-01-01T00:00:00Z,100\n2024-01-01T00:00:00.25Z,200\n")
    res = import_csv(src, tmp_path / "iso.mcap")
    assert not res.notes
    msgs = list(open_bag(tmp_path / "iso.mcap").messages())
    assert [m.log_time_ns for m in msgs] == [1_704_067_200_000_000_000, 1_704_067_200_250_000_000]  # date -u +%s
    assert [m.publish_time_ns for m in msgs] == [m.log_time_ns for m in msgs]


@pytest.mark.parametrize("text, kw, message", [
    ("time_s,wob_n\n0,1\n0.2,2\n0.1,3\n", {}, r"line 4: time 0.1 s does not increase \(previous row 0.2 s\)"),
    ("time_s,wob\n0,1\n", {"mapping": {"wob": "wob"}}, r"column 'wob' has no unit in its name: give --unit wob=UNIT"),
    ("time_s,wob_n\n0,1\n", {"mapping": {"wob_n": "bit_rpm"}}, r"unit 'N' cannot be converted to rpm"),
    ("time_s,wob [blorps]\n0,1\n", {"mapping": {"wob [blorps]": "wob"}}, r"unknown unit 'blorps'"),
    ("time_s,wob_n\n0,1\n1,x\n", {}, r"line 3, column 'wob_n': 'x' is not a number"),
    ("time_s,wob_n\n0,1\n1\n", {}, r"line 3 has 1 cells, the header has 2"),
    ("time_s,wob_n\n0,1\n", {"mapping": {"hookload": "hookload"}}, r"no column 'hookload' in the CSV"),
    ("time_s,wob_n\n0,1\n", {"mapping": {"wob_n": "weight"}}, r"not a topic \(/...\) nor a known quantity"),
    ("depth,wob_n\n0,1\n", {}, r"no time column found among depth, wob_n: give --time-column NAME"),
    ("time_s,wob_n\n", {}, r"header but no data rows"),
    ("", {}, r"empty file"),
])
def test_bad_csv_gives_one_line_error(tmp_path, text, kw, message):
    src = _csv(tmp_path / "bad.csv", text)
    with pytest.raises(InputError, match=message) as err:
        import_csv(src, tmp_path / "bad.mcap", **kw)
    assert "\n" not in str(err.value)
    assert not (tmp_path / "bad.mcap").exists()  # no half-converted bag left behind


def test_cli_import_and_its_errors(tmp_path, monkeypatch, capsys):
    from drill_twin.cli import main as cli

    monkeypatch.setattr(cli, "SUBCOMMAND_MODULES", ["drill_twin.cli.bag_import"])
    src = _csv(tmp_path / "c.csv", "t [ms],Hookload [klbf],x\n0,1,5\n10,2,6\n")
    out = tmp_path / "c.mcap"
    rc = cli.main(["import", str(src), "--map", "Hookload [klbf]=hookload", "--map", "x=/rig/x",
                   "--unit", "x=bar", "--out", str(out)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "2 rows, 0 s to 0.01 s" in printed and "-> /drill_twin/measured/hookload [N]" in printed
    r = open_bag(out)
    np.testing.assert_allclose(r.series("/rig/x")[1], [5e5, 6e5])
    np.testing.assert_allclose(r.series("/drill_twin/measured/hookload")[0], [0.0, 0.01])
    rc = cli.main(["import", str(src), "--map", "Hookload [klbf]", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "expected COLUMN=VALUE" in err


@pytest.mark.skipif(not RIG_CSV.is_file() and not os.environ.get("CI"),
                    reason=f"test-rig data not found at {RIG_CSV} (../shared/data); under CI it must be there")
def test_first_second_of_the_test_rig_csv(tmp_path):
    out = tmp_path / "rig.mcap"
    mapping = {"top_speed_rpm": "top_drive_rpm", "bit_speed_rpm": "bit_rpm", "bit_torque_nm": "bit_torque",
               "wob_n": "wob"}
    res = import_csv(RIG_CSV, out, mapping, max_time_s=1.0)
    with RIG_CSV.open() as f:
        rows = [r for r in csv.DictReader(f) if float(r["time_s"]) <= 1.0]
    assert res.rows == len(rows) == 1001 and res.t_last_s == 1.0
    # Read back with rosbags (default Jazzy store: Float64 is a standard type) independently of our reader.
    got: dict[str, list] = {}
    with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, ts, raw in reader.messages():
            got.setdefault(conn.topic, []).append((ts, reader.deserialize(raw, conn.msgtype).data))
    for column, quantity in mapping.items():
        series = got[T.QUANTITIES[quantity].topic]
        assert [ts for ts, _ in series] == [round(float(r["time_s"]) * 1e9) for r in rows]
        assert [v for _, v in series] == [float(r[column]) for r in rows]  # already SI / rpm: unchanged
    open_bag(out, {q.topic: T.FLOAT64 for q in (T.QUANTITIES[m] for m in mapping.values())}, strict_times=True)


@pytest.mark.skipif(not RIG_CSV.is_file() and not os.environ.get("CI"),
                    reason=f"test-rig data not found at {RIG_CSV} (../shared/data); under CI it must be there")
def test_rig_csv_auto_maps_its_columns(tmp_path):
    res = import_csv(RIG_CSV, tmp_path / "auto.mcap", max_time_s=0.1)
    assert {p.column: p.topic for p in res.columns} == {
        "top_speed_rpm": "/drill_twin/measured/top_drive_rpm", "bit_speed_rpm": "/drill_twin/measured/bit_rpm",
        "bit_torque_nm": "/drill_twin/measured/bit_torque", "wob_n": "/drill_twin/measured/wob"}
    assert res.rows == 101 and not res.notes
