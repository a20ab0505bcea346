"""Issue 12: `simulate --out x.csv` streams its frames to disk (memory independent of the duration) and
computes the summary statistics online; they equal numpy's over the kept arrays; unknown formats and
existing files are handled without loss."""
import csv
import json
from pathlib import Path

import numpy as np
import pytest

from drill_twin.cli.main import main
from drill_twin.cli.simulate import FrameSink, simulate

SCENE = Path(__file__).resolve().parents[1] / "config" / "scenes" / "vertical.yaml"


def test_online_statistics_equal_numpy():
    rng = np.random.default_rng(12)
    data = rng.normal(3.0, 2.0, size=(500, 3)) * [1, 1e3, 1e-3]
    sink = FrameSink(("t_s", "a", "b"), 500, keep=True)
    for i, row in enumerate(data):
        sink.add(i, dict(zip(("t_s", "a", "b"), row)))
    st = sink.stats()
    for j, name in enumerate(("a", "b"), start=1):
        assert st[name]["mean"] == pytest.approx(np.mean(data[:, j]), rel=1e-12)
        assert st[name]["std"] == pytest.approx(np.std(data[:, j]), rel=1e-9)
        assert (st[name]["min"], st[name]["max"]) == (data[:, j].min(), data[:, j].max())


def test_csv_streams_and_matches_the_in_memory_run(tmp_path, capsys):
    out = tmp_path / "run.csv"
    out.write_text("old\n")
    assert main(["simulate", str(SCENE), "--duration", "1", "--out", str(out), "--json", "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out)
    with out.open() as fh:
        rows = list(csv.reader(fh))
    assert len(rows) == 1 + 100 and rows[0][0] == "t_s"
    bit = np.array([float(r[rows[0].index("bit_rpm")]) for r in rows[1:]])
    assert summary["outputs"]["bit_rpm"]["mean"] == pytest.approx(bit.mean(), rel=1e-12)
    rec, s2 = simulate(str(SCENE), 1.0, progress=False)
    np.testing.assert_allclose(rec["bit_rpm"], bit, rtol=1e-15)
    assert not list(tmp_path.glob(".run.csv.*"))


def test_unknown_out_format_is_refused_before_running(tmp_path, capsys):
    rc = main(["simulate", str(SCENE), "--duration", "1", "--out", str(tmp_path / "x.parquet")])
    assert rc == 2 and "unknown format '.parquet'" in capsys.readouterr().err
    assert not (tmp_path / "x.parquet").exists()
