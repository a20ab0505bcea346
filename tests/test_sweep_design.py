"""Sweep keys, designs, tables and advice without Dask: ranges with units, Latin hypercube strata,
one-line errors with exit 2, the operating window and advice on a map with a known answer."""
import json
import math

import numpy as np
import pytest

from drill_twin.cli.main import main
from drill_twin.ensemble.design import full_grid, latin_hypercube, point_id
from drill_twin.ensemble.keys import parse_vary
from drill_twin.ensemble.table import SweepTable, load_table
from drill_twin.ensemble.window import advise, operating_window
from drill_twin.errors import ConfigError, InputError

SCENE = "tests/ros_procs/short_scene.yaml"


def test_ranges_with_units_convert_to_the_start_unit():
    s = parse_vary("operation.wob=40kN:0.2MN:20000N")
    assert s.unit == "kN" and np.allclose(s.values(), np.arange(40, 201, 20))
    r = parse_vary("operation.rpm=40:200:10")
    assert r.unit == "rpm" and r.values().size == 17 and r.values()[-1] == 200
    mu = parse_vary("bit_rock.mu_d=0.03:0.09:0.02")
    assert mu.unit == "" and np.allclose(mu.values(), [0.03, 0.05, 0.07, 0.09])
    assert s.quantity(60.0) == "60.0 kN" and s.column == "operation.wob [kN]"


@pytest.mark.parametrize("text, exc", [
    ("operation.nonsense=1:2:1", ConfigError), ("nosection.rpm=1:2:1", ConfigError),
    ("operation.rpm=40:200", InputError), ("operation.rpm=200:40:10", InputError),
    ("operation.rpm=40:200:0", InputError), ("operation.wob=40m:200m:20m", ConfigError),
    ("operation.rpm=a:b:c", InputError), ("operation.rpm", InputError),
    ("operation.rpm=-20:100:10", ConfigError), ("bit_rock.rop_law=1:2:1", ConfigError),
])
def test_bad_keys_and_ranges_are_one_line_errors(text, exc):
    with pytest.raises(exc):
        parse_vary(text)


@pytest.mark.parametrize("vary", ["operation.nonsense=1:2:1", "operation.rpm=100:40:10", "operation.wob=1m:2m:1m"])
def test_cli_bad_vary_exits_2_with_one_line(vary, capsys, tmp_path):
    rc = main(["sweep", SCENE, "--vary", vary, "--duration", "1", "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and err.startswith("drill-twin sweep: error:")


def test_full_grid_is_every_combination_first_key_slowest():
    pts = full_grid([parse_vary("operation.rpm=40:60:10"), parse_vary("operation.wob=40kN:80kN:40kN")])
    assert [(p["operation.rpm"], p["operation.wob"]) for p in pts] == \
        [(40, 40), (40, 80), (50, 40), (50, 80), (60, 40), (60, 80)]


def test_latin_hypercube_has_one_sample_per_stratum_and_is_seeded():
    specs = [parse_vary("operation.rpm=40:200:10"), parse_vary("operation.wob=40kN:200kN:20kN")]
    n = 25
    a = latin_hypercube(specs, n, seed=3)
    assert a == latin_hypercube(specs, n, seed=3) and a != latin_hypercube(specs, n, seed=4)
    for s in specs:  # the defining property: each of the n equal bins of every range holds one sample
        x = np.array([p[s.key] for p in a])
        bins = np.floor((x - s.start) / (s.stop - s.start) * n).astype(int)
        assert sorted(bins) == list(range(n))


def test_point_id_changes_with_scene_values_and_options():
    base = point_id({"a": 1}, {"operation.rpm": "60.0 rpm"}, {"duration_s": 10})
    assert base == point_id({"a": 1}, {"operation.rpm": "60.0 rpm"}, {"duration_s": 10})
    assert base != point_id({"a": 1}, {"operation.rpm": "70.0 rpm"}, {"duration_s": 10})
    assert base != point_id({"a": 1}, {"operation.rpm": "60.0 rpm"}, {"duration_s": 20})
    assert base != point_id({"a": 2}, {"operation.rpm": "60.0 rpm"}, {"duration_s": 10})


def _map(sev_fn, rop_fn):
    rows = []
    for rpm in range(40, 201, 20):
        for wob in range(40, 201, 40):
            rows.append({"index": len(rows), "operation.rpm": rpm, "operation.wob": wob,
                         "severity": sev_fn(rpm, wob), "mean_rop_m_h": rop_fn(rpm, wob), "error": ""})
    return SweepTable(["operation.rpm", "operation.wob"], ["rpm", "kN"], rows)


def test_window_and_advice_on_a_map_with_a_known_answer():
    # stick-slip below a boundary rpm that rises with WOB: rpm_b = 60 + 0.5 wob[kN]; ROP ~ rpm * wob
    table = _map(lambda r, w: 1.0 if r < 60 + 0.5 * w else 0.05, lambda r, w: 1e-3 * r * w)
    win = operating_window(table, 0.2)
    r, w = table.column("operation.rpm"), table.column("operation.wob")
    assert np.array_equal(win, r >= 60 + 0.5 * w)
    # at 80 rpm / 120 kN (boundary 120 rpm): the nearest window points are 120 rpm at 120 kN (2 steps) and
    # 100 rpm / 80 kN (hypot(1, 1) = 1.41 steps); within nearest + 1 step: 100/80 (ROP 8), 120/120 (14.4),
    # 80/40 (2 steps, ROP 3.2), 140/160 (hypot(3, 1) = 3.2: out). Highest ROP: 120 rpm / 120 kN.
    a = advise(table, 80.0, 120e3, threshold=0.2)
    assert (a.rpm, a.wob_n) == (120.0, 120e3) and not a.in_window
    assert a.expected_severity == 0.05 and a.expected_rop_m_h == pytest.approx(14.4)
    assert "stick-slip" in a.reason and "120 rpm" in a.reason
    inside = advise(table, 180.0, 80e3, threshold=0.2)
    assert inside.in_window


def test_table_round_trip_through_csv_and_json(tmp_path):
    from drill_twin.ensemble.runner import SweepResult
    from drill_twin.ensemble.table import table_rows, write_table

    specs = [parse_vary("operation.rpm=40:60:20")]
    res = SweepResult(rows=[
        {"index": 0, "values": {"operation.rpm": 40.0}, "result": {"severity": 1.2, "mean_rop_m_h": 3.0}},
        {"index": 1, "values": {"operation.rpm": 60.0}, "result": {"error": "ConfigError: x"}}])
    paths = write_table(tmp_path / "m", specs, table_rows(specs, res), {"scene": "s"})
    assert [p.suffix for p in paths][:2] == [".csv", ".json"]
    for p in paths[:2]:
        t = load_table(p)
        assert t.keys == ["operation.rpm"] and t.units == ["rpm"]
        assert list(t.ok()) == [True, False] and t.column("severity")[0] == 1.2
        assert np.allclose(t.to_si("operation.rpm"), np.array([40, 60]) * math.pi / 30)
    assert json.loads(paths[1].read_text())["rows"][1]["error"] == "ConfigError: x"
    if not any(p.suffix == ".parquet" for p in paths):
        assert not (tmp_path / "m.parquet").exists()  # never a CSV under a .parquet name


def test_heat_maps_of_a_grid_a_scatter_and_a_line_are_written(tmp_path):
    from drill_twin.ensemble.heatmap import plot_map

    grid = _map(lambda r, w: 1.0 if r < 60 + 0.5 * w else 0.05, lambda r, w: 1e-3 * r * w)
    scatter = SweepTable(grid.keys, grid.units, grid.rows[:-1])          # not a full grid any more
    line = SweepTable(["operation.rpm"], ["rpm"], [dict(r, error="") for r in grid.rows if r["operation.wob"] == 120])
    line.rows[0]["error"] = "ConfigError: x"
    for name, table in (("grid", grid), ("scatter", scatter), ("line", line)):
        for q in ("severity", "mean_rop_m_h"):
            path = tmp_path / f"{name}_{q}.png"
            plot_map(table, q, str(path), 0.2)
            assert path.stat().st_size > 10_000


def test_linear_boundary_of_a_map_is_where_the_growth_rate_changes_sign():
    from drill_twin.cli.sweep import linear_boundary
    from drill_twin.ensemble.point import PointOptions, point_scene
    from drill_twin.scene.loader import read_scene_yaml
    from drill_twin.verify.torsional_stability import growth_rate

    raw = read_scene_yaml(SCENE)
    raw["bit_rock"] = {"mu_d": 0.1}
    table = _map(lambda r, w: 0.0, lambda r, w: 0.0)
    opts = PointOptions(duration_s=1.0)
    rpm, wob = linear_boundary(raw, table, opts)
    assert list(wob) == [40, 80, 120, 160, 200]     # in the map's unit, kN
    scene = point_scene(raw, {}, opts)
    for b, w in zip(rpm, wob):
        assert growth_rate(scene, b - 1.0, w * 1e3) > 0 > growth_rate(scene, b + 1.0, w * 1e3)
    assert np.all(np.diff(rpm) > 0)                  # more WOB, more bit negative damping: higher RPM
