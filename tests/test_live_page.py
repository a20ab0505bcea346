"""The driller's page in a real headless browser (Debian's chromium + chromium-driver, driven by Selenium),
fed by the node's live view over a real process:

- it loads with no console errors and requests nothing outside localhost;
- its charts update while the node runs: values read from the page (window.dtLive) equal the DDS state
  of the same frame, at >= 10 page updates a second;
- viewer latency, motor-voltage setpoint published on DDS -> the applied value drawn in the page, p99 <=
  250 ms (goal of issue 13);
- the stick-slip panel goes from severe (or full stick) to none when the motor-voltage setpoint moves the
  twin (tests/live/live_scene.yaml) out of stick-slip;
- the node's recording opens in the page, scrubs (the panel shows the bag's state at the cursor), replays
  through the twin against the recorded state; a file that is not MCAP shows the bag reader's one-line
  error in the page.
Screenshots go to $DRILL_TWIN_SCREENSHOTS when set (README's pictures).
"""
import json
import os
import shutil
import signal
import socket
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
import test_node_dds as nd  # noqa: E402  (the DDS harness: node process, listener)

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[1]
SCENE = Path(__file__).parent / "live" / "live_scene.yaml"
CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")
if not (CHROMIUM and CHROMEDRIVER) and not os.environ.get("CI"):
    pytest.skip("needs Debian's chromium and chromium-driver (apt-get install chromium chromium-driver)",
                allow_module_level=True)
GOAL_LATENCY_P99_S = 0.25
LOW_V, HIGH_V = 200.0, 1000.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def make_driver(profile_dir: str):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    o = webdriver.ChromeOptions()
    o.binary_location = CHROMIUM
    for a in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--window-size=1500,1000", f"--user-data-dir={profile_dir}"):
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=o)


def js(driver, expr):
    return driver.execute_script(f"return {expr};")


def wait_for(driver, expr, timeout, spin=None, what=""):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        v = js(driver, expr)
        if v:
            return v
        if spin is not None:
            spin(0.1)
        else:
            time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout} s waiting for {what or expr}")


def urls_requested(perf_log) -> list[str]:
    out = []
    for entry in perf_log:
        msg = json.loads(entry["message"])["message"]
        if msg["method"] == "Network.requestWillBeSent":
            out.append(msg["params"]["request"]["url"])
        elif msg["method"] == "Network.webSocketCreated":
            out.append(msg["params"]["url"])
    return out


def shoot(driver, name):
    folder = os.environ.get("DRILL_TWIN_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        driver.save_screenshot(str(Path(folder) / name))


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """One node run watched in the browser, then its recording opened in the page; results for the tests."""
    from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64

    tmp = tmp_path_factory.mktemp("live_page")
    ws_port, page_port = free_port(), free_port()
    r: dict = {"tmp": tmp}
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROS_DOMAIN_ID", str(nd.unique_domain()))
        mp.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        for var in ("CYCLONEDDS_URI", "ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY"):
            mp.delenv(var, raising=False)
        mp.setenv("PYTHONPATH", str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        env = dict(os.environ)
        params = {"scene_file": str(SCENE), "live.enabled": True, "live.port": ws_port,
                  "live.dashboard_port": page_port, "recording.path": str(tmp / "run.mcap"),
                  "stats_file": str(tmp / "stats.json"), "setpoint_timeout_s": 0.0, "diagnostics_period_s": 0.5}
        args = [sys.executable, "-m", "drill_twin.ros.node", "--ros-args"]
        for k, v in params.items():
            args += ["-p", f"{k}:={json.dumps(v) if not isinstance(v, str) else v}"]
        node = nd.start_node(env, tmp, cmd=args)
        lis = nd.Listener()
        pub = lis.node.create_publisher(Float64, "/drill_twin/cmd/motor_voltage", nd.QoSProfile(depth=10))
        driver = make_driver(profile)
        spin = lambda s: lis.spin(s, procs=[node])  # noqa: E731
        try:
            assert lis.spin(60.0, until=lambda: len(lis.got["state"]) > 0, procs=[node]), \
                (tmp / "node.out").read_text()
            driver.get(f"http://127.0.0.1:{page_port}/")
            wait_for(driver, "window.dtLive && dtLive.stateMessages > 50", 20, spin, "live data in the page")
            # charts update: values drawn, then again a second later
            spin(1.0)
            r["draws_a"] = js(driver, "dtLive.draws")
            r["log_a"] = js(driver, "dtLive.drawLog.slice(-1)[0]")
            spin(2.0)
            r["draws_b"] = js(driver, "dtLive.draws")
            r["log_b"] = js(driver, "dtLive.drawLog.slice(-1)[0]")
            r["draw_rate_hz"] = js(driver, "dtLive.drawRateHz")
            r["page_values"] = js(driver, "dtLive.drawLog.slice(-200)")
            # viewer latency: distinct small voltage steps (the twin stays in stick-slip)
            sent = []
            for k in range(40):
                v = LOW_V + 0.25 * (k + 1)
                pub.publish(Float64(data=v))
                sent.append((v, time.time()))
                spin(0.15)
            spin(1.0)
            log = js(driver, "dtLive.drawLog")
            r["latency_s"] = []
            for v, t_pub in sent:
                drawn = [e["wall"] / 1e3 for e in log if e["motor_voltage"] == v]
                r["latency_s"].append(min(drawn) - t_pub if drawn else float("inf"))
            # stick-slip: wait for it, then more voltage moves the twin out of it
            r["ss_before"] = wait_for(driver, "dtLive.ss && ['severe', 'full_stick'].includes(dtLive.ss.state) "
                                              "&& dtLive.ss.state", 40, spin, "stick-slip in the panel")
            r["panel_before"] = (js(driver, "document.getElementById('ss-state').textContent"),
                                 js(driver, "document.getElementById('ss-panel').className"))
            shoot(driver, "live_stick_slip.png")
            pub.publish(Float64(data=HIGH_V))
            r["t_high"] = time.time()
            r["ss_after"] = wait_for(driver, "dtLive.ss && dtLive.ss.state === 'none' && dtLive.ss.state", 50, spin,
                                     "the panel leaving stick-slip")
            r["panel_after"] = (js(driver, "document.getElementById('ss-state').textContent"),
                                js(driver, "document.getElementById('ss-panel').className"))
            r["diag"] = js(driver, "dtLive.diag")
            shoot(driver, "live_no_stick_slip.png")
            r["console_live"] = driver.get_log("browser")
            r["urls_live"] = urls_requested(driver.get_log("performance"))
            r["dds_states"] = {nd.stamp_ns(m): m for _, m in lis.got["state"]}
            r["rc"] = nd.stop(node, signal.SIGINT)
            r["log"] = (tmp / "node.out").read_text()
            bag_part(driver, tmp, r)
        finally:
            driver.quit()
            shutil.rmtree(profile, ignore_errors=True)
            if node.poll() is None:
                node.kill()
                node.wait()
            lis.close()
    return r


def bag_part(driver, tmp: Path, r: dict) -> None:
    """The node's recording in the page (`drill-twin dashboard --no-live`): open, scrub, replay; then a
    file that is not MCAP."""
    from drill_twin.live.page import PageServer

    page = PageServer(port=0, ws_url="", scene=str(SCENE))
    try:
        driver.get(page.url)
        wait_for(driver, "window.dtLive && document.readyState === 'complete'", 10)
        bag = sorted(tmp.glob("run*.mcap"))[-1]
        driver.find_element("id", "bag-file").send_keys(str(bag))
        wait_for(driver, "dtLive.mode === 'bag' && dtLive.bag", 60, what="the bag in the page")
        r["bag_path"] = bag
        r["bag_info"] = js(driver, "dtLive.bag")
        from selenium.webdriver.support.ui import Select

        Select(driver.find_element("id", "window")).select_by_value("10")
        scrub = []
        for value in range(0, 1001, 100):
            driver.execute_script(f"const s = document.getElementById('bag-scrub'); s.value = {value}; "
                                  "s.dispatchEvent(new Event('input'));")
            scrub.append(js(driver, "({cursor: dtLive.cursor, state: dtLive.ss && dtLive.ss.state, "
                                    "points: dtLive.bagPointsDrawn, last: dtLive.lastDrawn.bit_rpm})"))
            if value == 300:
                shoot(driver, "bag_scrub.png")
        r["scrub"] = scrub
        driver.find_element("id", "bag-replay").click()
        r["replay"] = wait_for(driver, "dtLive.replay", 120, what="the replay overlay")
        shoot(driver, "bag_replay.png")
        not_mcap = tmp / "notes.mcap"
        not_mcap.write_text("time_s,wob\n0,1\n")
        driver.find_element("id", "bag-file").send_keys(str(not_mcap))
        r["bag_error"] = wait_for(driver, "dtLive.bagError", 20, what="the bag error")
        r["bag_error_shown"] = js(driver, "document.getElementById('bag-error').textContent")
        r["not_mcap"] = not_mcap
        r["console_bag"] = driver.get_log("browser")
        r["urls_bag"] = urls_requested(driver.get_log("performance"))
    finally:
        page.close()


def test_no_console_errors_and_nothing_outside_localhost(session):
    for key in ("console_live", "console_bag"):
        severe = [e for e in session[key] if e["level"] == "SEVERE"]
        assert not severe, severe
    urls = session["urls_live"] + session["urls_bag"]
    assert any(u.startswith("ws://127.0.0.1") for u in urls)
    # chrome:// and data: are the browser's own resources (its new-tab page), never the network
    outside = [u for u in urls if urlparse(u).scheme not in ("data", "blob", "chrome", "chrome-untrusted", "about")
               and urlparse(u).hostname not in ("127.0.0.1", "localhost")]
    assert not outside, outside


def test_charts_update_with_the_values_the_node_publishes(session):
    assert session["draws_b"] > session["draws_a"]
    a, b = session["log_a"], session["log_b"]
    assert b["t"] > a["t"] and b["bit_rpm"] != a["bit_rpm"]
    assert session["draw_rate_hz"] >= 10.0
    dds = session["dds_states"]
    checked = 0
    for e in session["page_values"]:
        ns = int(round(e["t"] * 1e9 / 1e7)) * 10_000_000
        if ns in dds and e["bit_rpm"] is not None:
            assert e["bit_rpm"] == dds[ns].bit_rpm
            checked += 1
    assert checked > 20


def test_viewer_latency_p99_within_goal(session):
    lat = np.array(session["latency_s"])
    assert np.all(np.isfinite(lat)), lat                    # every setpoint was drawn
    assert np.all(lat > 0)
    assert np.percentile(lat, 99) <= GOAL_LATENCY_P99_S, lat


def test_stick_slip_panel_leaves_stick_slip_when_the_voltage_rises(session):
    assert session["ss_before"] in ("severe", "full_stick")
    text, cls = session["panel_before"]
    assert text in ("severe", "full stick") and cls.endswith(f"ss-{session['ss_before']}")
    assert session["ss_after"] == "none"
    assert session["panel_after"] == ("none", "panel ss-none")
    assert session["diag"]["pacing"] is not None and session["diag"]["solver"] == "ok"
    assert session["rc"] == 0, session["log"]


def test_a_recorded_bag_opens_scrubs_and_replays(session):
    from drill_twin.bag import BagReader

    bag = BagReader(session["bag_path"])
    info = session["bag_info"]
    assert "/drill_twin/state" in info["topics"] and info["points"] == bag.topics["/drill_twin/state"].count
    t0 = bag.time_range_ns()[0]
    states = [((m.log_time_ns - t0) * 1e-9, m.msg.state_name) for m in bag.messages(["/drill_twin/stick_slip"])]
    cursors = [s["cursor"] for s in session["scrub"]]
    assert np.all(np.diff(cursors) > 0)
    for s in session["scrub"]:
        expect = [name for t, name in states if t <= s["cursor"] + 1e-6]
        if expect:
            assert s["state"] == expect[-1]                  # the panel shows the bag's state at the cursor
        assert s["points"] > 100
    seen = {s["state"] for s in session["scrub"]}
    assert "none" in seen and seen & {"severe", "full_stick"}   # scrubbing passes the stick-slip and after
    rep = session["replay"]
    # the twin replayed over the node's own commands tracks the recorded run (not exactly: under machine load
    # the node's real-time frames and the replay's frames see the commands at slightly different times)
    assert "bit_rpm" in rep["outputs"] and rep["metrics"]["bit_rpm"]["nrmse"] < 0.25
    assert rep["metrics"]["hookload_n"]["nrmse"] < 0.05


def test_a_file_that_is_not_mcap_shows_the_readers_error(session):
    from drill_twin.bag import BagReader
    from drill_twin.errors import InputError

    with pytest.raises(InputError) as exc:
        BagReader(session["not_mcap"])
    expected = str(exc.value).replace(str(session["not_mcap"].parent) + "/", "")
    assert session["bag_error"] == expected == session["bag_error_shown"]
    assert "\n" not in expected and "notes.mcap" in expected
