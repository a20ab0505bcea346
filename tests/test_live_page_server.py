"""The page's HTTP server without a browser: static files from the package (uPlot inside, nothing from
another host), /config.json, and the bag endpoint: a recorded bag as series, a file that is not MCAP as
the bag reader's one-line error."""
import json
import re
import urllib.request
from pathlib import Path

import pytest

from drill_twin.bag import BagReader
from drill_twin.errors import InputError
from drill_twin.live.page import WEB_DIR, PageServer

REPO = Path(__file__).resolve().parents[1]
BAG = REPO / "bags" / "drilling_stick_slip.mcap"


@pytest.fixture
def page():
    p = PageServer(port=0, ws_port=8765, scene="config/scenes/stick_slip_vertical_5000m.yaml")
    yield p
    p.close()


def get(url, data=None, headers=None):
    req = urllib.request.Request(url, data=data, headers=headers or {})
    with urllib.request.urlopen(req, timeout=30) as r:
        return r.status, r.read()


def test_static_files_and_config(page):
    status, html = get(page.url)
    assert status == 200 and b"dashboard.js" in html
    for src in re.findall(rb'(?:src|href)="([^"]+)"', html):
        assert b"://" not in src or src.startswith(b"data:"), src      # only the package's own files
        if not src.startswith(b"data:"):
            assert get(page.url + src.decode())[0] == 200
    assert (WEB_DIR / "vendor" / "uPlot.LICENSE").read_text().startswith("The MIT License")
    cfg = json.loads(get(page.url + "config.json")[1])
    assert cfg["ws_port"] == 8765 and cfg["scene"].endswith("stick_slip_vertical_5000m.yaml")
    for name in ("index.html", "dashboard.js", "cdr.js", "foxglove_ws.js", "style.css"):
        text = (WEB_DIR / name).read_text()
        assert not re.search(r"https?://", text.replace("https://github.com/", "")), name


def test_a_bag_comes_back_as_series(page):
    status, body = get(page.url + "api/bag", data=BAG.read_bytes(), headers={"X-Filename": BAG.name})
    data = json.loads(body)
    reader = BagReader(BAG)
    assert status == 200 and set(data["topics"]) == set(reader.topics)
    t, v = reader.series("/drill_twin/state", "bit_rpm")
    s = data["series"]["/drill_twin/state:bit_rpm"]
    assert len(s["t"]) == len(t) and s["v"] == pytest.approx(v.tolist())
    t_bag = reader.time_range_ns()[0] * 1e-9                   # seconds from the bag's first message
    assert s["t"] == pytest.approx((t - t_bag).tolist(), abs=1e-6)


def test_a_file_that_is_not_mcap_gives_the_readers_error(page, tmp_path):
    bad = tmp_path / "log.mcap"
    bad.write_text("time_s,wob\n0,1\n")
    with pytest.raises(InputError) as exc:
        BagReader(bad)
    status, body = get(page.url + "api/bag", data=bad.read_bytes(), headers={"X-Filename": bad.name})
    assert json.loads(body) == {"error": str(exc.value).replace(f"{tmp_path}/", "")}


def test_an_imported_csv_bag_comes_back_with_its_measured_topics(page, tmp_path):
    from drill_twin.cli.main import main

    csv = tmp_path / "rig.csv"
    csv.write_text("time_s,bit_rpm,WOB (kN)\n" + "".join(f"{0.1 * i:.1f},{60 + i},{100 + 0.5 * i}\n" for i in range(50)))
    bag = tmp_path / "rig.mcap"
    assert main(["import", str(csv), "--out", str(bag)]) == 0
    data = json.loads(get(page.url + "api/bag", data=bag.read_bytes(), headers={"X-Filename": bag.name})[1])
    s = data["series"]
    assert s["/drill_twin/measured/bit_rpm"]["v"] == [60.0 + i for i in range(50)]
    assert s["/drill_twin/measured/wob"]["v"] == pytest.approx([1e3 * (100 + 0.5 * i) for i in range(50)])
    assert s["/drill_twin/measured/wob"]["t"] == pytest.approx([0.1 * i for i in range(50)])


def test_the_page_of_the_real_time_node_sends_bags_to_the_dashboard():
    p = PageServer(port=0, bags=False)
    try:
        data = json.loads(get(p.url + "api/bag", data=BAG.read_bytes(), headers={"X-Filename": BAG.name})[1])
    finally:
        p.close()
    assert "drill-twin dashboard" in data["error"]
