"""Well-log import: LAS 2.0 written by lasio's own writer and DLIS (RP66 v1) written by the independent
`dliswriter` package are read back into the CSV import's bag layout with values and units converted to SI.

Conversion factors are checked against the exact definitions (1 lbf = 4.4482216152605 N, 1 ft = 0.3048 m,
1 in = 0.0254 m), not against numbers the code produced.
"""
from __future__ import annotations

import logging

import numpy as np
import pytest

from drill_twin.bag import topics as T
from drill_twin.bag.log_import import import_log
from drill_twin.bag.reader import open_bag

lasio = pytest.importorskip("lasio")

LBF_N = 4.4482216152605
FT_M = 0.3048
PSI_PA = LBF_N / 0.0254**2
HOOK, TORQUE, RPM, SPP = (T.QUANTITIES[q].topic for q in ("hookload", "surface_torque", "top_drive_rpm",
                                                           "standpipe_pressure"))
WOB, BIT_RPM, BLOCK = (T.QUANTITIES[q].topic for q in ("wob", "bit_rpm", "block_position"))

T_S = np.round(np.arange(0.0, 2.0, 0.25), 6)
HKLA = 250.0 + 3.0 * T_S
TQA = 10.0 + T_S
RPMA = 60.0 + 2.0 * T_S
SPPA = 3000.0 + 10.0 * T_S
BPOS = 30.0 - 0.5 * T_S


def write_las(path, index=("TIME", "S", T_S), curves=None, null_row=2):
    las = lasio.LASFile()
    las.well["NULL"].value = -999.25
    las.append_curve(index[0], index[2], unit=index[1], descr="index")
    hk = HKLA.copy()
    if null_row is not None:
        hk[null_row] = np.nan                       # written as the NULL value -999.25
    for mn, unit, values in curves or [("HKLA", "KLBF", hk), ("TQA", "KFT.LBF", TQA), ("RPMA", "RPM", RPMA),
                                       ("SPPA", "PSI", SPPA), ("BPOS", "FT", BPOS), ("GR", "GAPI", TQA)]:
        las.append_curve(mn, values, unit=unit, descr=mn)
    las.write(str(path), version=2.0)
    return path


def test_las_round_trips_values_and_units(tmp_path):
    src = write_las(tmp_path / "surface.las")
    assert "VERS.   2.0" in src.read_text() and "-999.25" in src.read_text()
    res = import_log(src, tmp_path / "surface.mcap")
    assert res.rows == len(T_S) and (res.t_first_s, res.t_last_s) == (0.0, T_S[-1])
    assert any("'GR' is not a known rig-sensor mnemonic" in n for n in res.notes)
    r = open_bag(tmp_path / "surface.mcap", strict_times=True)
    assert sorted(r.topics) == sorted([HOOK, TORQUE, RPM, SPP, BLOCK])
    t, v = r.series(HOOK)
    keep = np.arange(len(T_S)) != 2                  # the null sample publishes nothing
    np.testing.assert_allclose(t, T_S[keep], atol=1e-9)
    np.testing.assert_allclose(v, HKLA[keep] * 1000 * LBF_N, rtol=1e-9)
    np.testing.assert_allclose(r.series(TORQUE)[1], TQA * 1000 * FT_M * LBF_N, rtol=1e-9)
    np.testing.assert_allclose(r.series(RPM)[1], RPMA, rtol=1e-9)
    np.testing.assert_allclose(r.series(SPP)[1], SPPA * PSI_PA, rtol=1e-9)
    np.testing.assert_allclose(r.series(BLOCK)[1], BPOS * FT_M, rtol=1e-9)
    assert res.skipped[HOOK] == 1 and res.messages[HOOK] == len(T_S) - 1
    assert '"/drill_twin/measured/hookload": "N"' in r.custom_data["drill_twin.units"]
    assert "HKLA [KLBF]" in r.custom_data["drill_twin.columns"]
    assert r.custom_data["drill_twin.source"] == "surface.las"


def test_las_map_and_unit_override(tmp_path):
    src = write_las(tmp_path / "m.las", index=("ETIM", "MS", T_S * 1000.0), null_row=None)
    res = import_log(src, tmp_path / "m.mcap", {"GR": "/rig/gamma", "RPMA": "bit_rpm"}, units={"GR": "Hz"})
    assert [p.topic for p in res.columns] == ["/rig/gamma", BIT_RPM]
    r = open_bag(tmp_path / "m.mcap")
    np.testing.assert_allclose(r.series(BIT_RPM)[0], T_S, atol=1e-9)      # ms index -> s
    np.testing.assert_allclose(r.series("/rig/gamma")[1], TQA, rtol=1e-12)  # Hz is SI already


def _dlis(path, frames):
    """frames: [(name, index_type, [(mnemonic, unit, values), ...])], the first channel the index."""
    dliswriter = pytest.importorskip("dliswriter")
    logging.getLogger("dliswriter").setLevel(logging.ERROR)   # 'rpm' etc. are not RP66 v1 units: warns
    df = dliswriter.DLISFile()
    lf = df.add_logical_file()
    lf.add_origin("DRILL-TWIN-TEST")
    for name, index_type, channels in frames:
        chs = [lf.add_channel(mn, data=np.asarray(v, float), units=u) for mn, u, v in channels]
        lf.add_frame(name, channels=chs, index_type=index_type)
    df.write(str(path), output_chunk_size=2**16)   # the default allocates a 4 GiB buffer
    return path


def test_dlis_round_trips_values_and_units(tmp_path):
    time_ms = T_S * 1000.0
    wob = 20.0 + T_S
    wob[1] = -999.25                                 # the DLIS absent value
    src = _dlis(tmp_path / "rig.dlis", [
        ("DEPTHLOG", "BOREHOLE-DEPTH", [("DEPT", "m", 1000 + T_S), ("GR", "gAPI", TQA)]),
        ("TIMELOG", "NON-STANDARD", [("TIME", "ms", time_ms), ("HKLD", "kN", HKLA), ("SWOB", "klbf", wob),
                                     ("RPMB", "rpm", RPMA), ("STOR", "kN.m", TQA)]),
    ])
    res = import_log(src, tmp_path / "rig.mcap")    # the one time-indexed frame of two
    r = open_bag(tmp_path / "rig.mcap", strict_times=True)
    assert sorted(r.topics) == sorted([HOOK, WOB, BIT_RPM, TORQUE])
    t, v = r.series(HOOK)
    np.testing.assert_allclose(t, T_S, atol=1e-9)
    np.testing.assert_allclose(v, HKLA * 1000, rtol=1e-12)
    t, v = r.series(WOB)
    np.testing.assert_allclose(v, np.delete(wob, 1) * 1000 * LBF_N, rtol=1e-9)
    assert res.skipped[WOB] == 1
    np.testing.assert_allclose(r.series(BIT_RPM)[1], RPMA, rtol=1e-12)
    np.testing.assert_allclose(r.series(TORQUE)[1], TQA * 1000, rtol=1e-12)
    assert '"frame": "TIMELOG"' in r.custom_data["drill_twin.log"]


def _cli(args, capsys):
    from drill_twin.cli import main as cli

    rc = cli.main(["import", *map(str, args)])
    return rc, capsys.readouterr()


@pytest.mark.parametrize("case, message", [
    ("las_depth", r"depth-indexed log \(index DEPT \[M\]\): the twin needs a time-indexed log, or give "
                  r"--time-column TIME"),
    ("dlis_depth", r"depth-indexed log \(index DEPT \[m\], index type BOREHOLE-DEPTH\)"),
    ("missing", r"--map WOBX=...: no curve 'WOBX' in surface.las \(curves: TIME, HKLA"),
    ("bad_unit", r"curve 'HKLA' -> /drill_twin/measured/hookload: unknown unit 'BLORP'; give --unit HKLA=UNIT"),
    ("wrong_unit", r"curve 'HKLA' -> /drill_twin/measured/hookload: unit 'M' cannot be converted to N"),
    ("no_known", r"no curve has a known rig-sensor mnemonic \(curves: TIME, GR\)"),
    ("not_log", r"not a readable LAS file"),
])
def test_bad_logs_give_one_line_and_exit_2(tmp_path, capsys, case, message):
    if case == "las_depth":
        src = write_las(tmp_path / "d.las", index=("DEPT", "M", 1000 + T_S),
                        curves=[("TIME", "S", T_S), ("HKLA", "KLBF", HKLA)])
        args = [src]
    elif case == "dlis_depth":
        src = _dlis(tmp_path / "d.dlis", [("D", "BOREHOLE-DEPTH", [("DEPT", "m", 1000 + T_S), ("HKLD", "kN", HKLA)])])
        args = [src]
    elif case == "missing":
        args = [write_las(tmp_path / "surface.las"), "--map", "WOBX=wob", "--map", "HKLA=hookload"]
    elif case in ("bad_unit", "wrong_unit"):
        src = write_las(tmp_path / "u.las", curves=[("HKLA", "BLORP" if case == "bad_unit" else "M", HKLA)])
        args = [src]
    elif case == "no_known":
        args = [write_las(tmp_path / "g.las", curves=[("GR", "GAPI", TQA)])]
    else:
        src = tmp_path / "junk.las"
        src.write_bytes(b"\x00\x01 not a log\n")
        args = [src]
    out = tmp_path / "x.mcap"
    rc, cap = _cli([*args, "--out", out], capsys)
    assert rc == 2 and cap.err.count("\n") == 1 and "Traceback" not in cap.err, cap.err
    assert cap.err.startswith("drill-twin import: error: ")
    import re
    assert re.search(message, cap.err), cap.err
    assert not out.exists()


def test_depth_log_with_a_time_curve_imports_by_it(tmp_path, capsys):
    src = write_las(tmp_path / "d.las", index=("DEPT", "M", 1000 + T_S),
                    curves=[("TIME", "S", T_S + 5.0), ("HKLA", "KLBF", HKLA)])
    rc, cap = _cli([src, "--time-column", "TIME", "--out", tmp_path / "d.mcap"], capsys)
    assert rc == 0, cap.err
    assert "HKLA [KLBF] -> /drill_twin/measured/hookload [N]" in cap.out
    np.testing.assert_allclose(open_bag(tmp_path / "d.mcap").series(HOOK)[0], T_S + 5.0, atol=1e-9)
