"""`drill-twin bench live`: the goals of the live view (issue 13), measured end to end.

Two runs of the node (python -m drill_twin.ros.node, real time, 100 Hz, loopback DDS, a bench-only
domain): one without the live view, one with it and the driller's page open in Debian's headless
chromium (Selenium). In both this process steps the hook-velocity setpoint every --setpoint-every
seconds (distinct tiny values); in the second, the viewer latency of each step is the wall time from
publishing it on DDS to the page's first drawn frame that shows the applied value (window.dtLive.drawLog,
Date.now() in the page: the same clock as time.time() here). Goals: latency p99 <= 250 ms, >= 10 page
updates a second, node load (busy time / elapsed, after warm-up, from the node's stats file) with the
viewer <= 1.5 x without. Writes live.json, live.md and live.png (latency histogram) to --out.
"""
from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from drill_twin.bench.node_process import read_node_stats, restore_domain, stop_node, use_domain
from drill_twin.bench.report import output_folder, write_report
from drill_twin.errors import InputError

NAME = "live"
HELP = "live view: viewer latency setpoint -> drawn in the page (goal p99 <= 250 ms), page rate, node load ratio"
GOAL_LATENCY_P99_S = 0.25
GOAL_PAGE_HZ = 10.0
GOAL_LOAD_RATIO = 1.5
REPO_ROOT = Path(__file__).resolve().parents[2]
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--window-size=1500,1000")


def add_arguments(parser) -> None:
    from drill_twin.ros.node import DEFAULT_SCENE

    parser.add_argument("--duration", type=float, default=30.0, metavar="S", help="seconds per run (default 30)")
    parser.add_argument("--scene", default=DEFAULT_SCENE, metavar="FILE", help=f"scene (default {DEFAULT_SCENE})")
    parser.add_argument("--setpoint-every", type=float, default=0.25, metavar="S",
                        help="period of the hook-velocity steps (default 0.25)")
    parser.add_argument("--warmup", type=float, default=3.0, metavar="S", help="seconds before the first step (default 3)")
    parser.add_argument("--viewer", choices=("page", "client"), default="page",
                        help="page: the driller's page in headless chromium on this machine (default); client: a "
                             "plain Foxglove-protocol client subscribed to every topic (no browser competing for "
                             "the CPU; no latency then)")


class _ProtocolViewer:
    """A viewer that subscribes to every channel of the Foxglove WebSocket and reads all it gets."""

    def __init__(self, url: str):
        import threading

        from websockets.sync.client import connect

        self._cm = connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None)
        self.ws = self._cm.__enter__()
        self.messages = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        subscribed = 0
        while not self._stop.is_set():
            try:
                frame = self.ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the server went away
                return
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg.get("op") == "advertise":
                    subs = [{"id": subscribed + i + 1, "channelId": ch["id"]} for i, ch in enumerate(msg["channels"])]
                    subscribed += len(subs)
                    self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            else:
                self.messages += 1

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self._cm.__exit__(None, None, None)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _driver(profile: str):
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        raise InputError("bench live needs selenium (pip install selenium)") from None
    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if not (chromium and driver):
        raise InputError("bench live needs Debian's chromium and chromium-driver (apt-get install chromium "
                         "chromium-driver)")
    o = webdriver.ChromeOptions()
    o.binary_location = chromium
    for a in (*CHROMIUM_FLAGS, f"--user-data-dir={profile}"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service(driver), options=o)


def run_node(scene: Path, duration_s: float, warmup_s: float, every_s: float, out: Path, live: bool,
             viewer: str = "page") -> dict:
    from drill_twin.ros import rclpy_compat as rclpy
    from drill_twin.ros.rclpy_compat.msgs.drill_twin_msgs import DrillState
    from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64
    from drill_twin.ros.rclpy_compat.node import Node

    tag = "live" if live else "plain"
    stats_path = out / f"node_stats_{tag}.json"
    stats_path.unlink(missing_ok=True)
    ws_port, page_port = _free_port(), _free_port()
    domain = 150 + (os.getpid() + live) % 50
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONPATH=str(REPO_ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("CYCLONEDDS_URI", None)
    cmd = [sys.executable, "-m", "drill_twin.ros.node", "--ros-args", "-p", f"scene_file:={scene.resolve()}",
           "-p", f"duration_s:={float(duration_s + warmup_s + 5.0)!r}", "-p", "setpoint_timeout_s:=0.0",
           "-p", f"warmup_s:={float(warmup_s)!r}", "-p", f"stats_file:={stats_path.resolve()}"]
    if live:
        cmd += ["-p", "live.enabled:=true", "-p", f"live.port:={ws_port}", "-p", f"live.dashboard_port:={page_port}"]
    old_domain = use_domain(domain)
    log_path = out / f"node_{tag}.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, env=env, cwd=str(REPO_ROOT), stdout=log, stderr=subprocess.STDOUT)
    rclpy.init(args=["bench_live"])
    driver = client = None
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    sent, draw_log = [], []
    try:
        node = Node("bench_live_client")
        pub = node.create_publisher(Float64, "/drill_twin/cmd/hook_velocity", 10)
        got = []
        node.create_subscription(DrillState, "/drill_twin/state", lambda m: got.append(m.hook_velocity_m_s), 1000)
        ex = rclpy.executors.SingleThreadedExecutor()
        ex.add_node(node)
        t0 = time.monotonic()
        while not got and time.monotonic() - t0 < 90.0:
            ex.spin_once(timeout_sec=0.05)
            if proc.poll() is not None:
                raise InputError(f"the node exited at start (rc {proc.returncode}); see {log_path}")
        v0 = got[-1] if got else 0.0
        if live and viewer == "client":
            client = _ProtocolViewer(f"ws://127.0.0.1:{ws_port}")
        elif live:
            driver = _driver(profile)
            driver.get(f"http://127.0.0.1:{page_port}/")
            t_end = time.monotonic() + 30
            while not driver.execute_script("return window.dtLive && dtLive.stateMessages > 20") \
                    and time.monotonic() < t_end:
                ex.spin_once(timeout_sec=0.1)
        t_start = time.monotonic() + warmup_s
        next_sp, k = t_start, 0
        while time.monotonic() < t_start + duration_s and proc.poll() is None:
            if time.monotonic() >= next_sp:
                k += 1
                v = v0 + k * 1e-7
                pub.publish(Float64(data=v))
                sent.append((time.time(), v))
                next_sp += every_s
            ex.spin_once(timeout_sec=max(0.0, min(next_sp - time.monotonic(), 0.05)))
        if driver is not None:
            for _ in range(10):
                ex.spin_once(timeout_sec=0.1)
            draw_log = driver.execute_script("return dtLive.drawLog")
        ex.shutdown()
        node.destroy_node()
    finally:
        if driver is not None:
            driver.quit()
        if client is not None:
            client.close()
        shutil.rmtree(profile, ignore_errors=True)
        stop_node(proc, 20)
        rclpy.try_shutdown()
        restore_domain(old_domain)
    stats = read_node_stats(proc, stats_path, log_path)
    r = {"pacing": stats["pacing"], "steps": len(sent)}
    if client is not None:
        r["viewer_messages"] = client.messages
    if driver is not None:
        walls = np.array([e["wall"] for e in draw_log]) / 1e3
        hv = [e["hook_velocity"] for e in draw_log]
        latency = []
        for t_pub, v in sent:
            drawn = [w for w, h in zip(walls, hv) if h == v and w >= t_pub - 1.0]
            latency.append(min(drawn) - t_pub if drawn else float("inf"))
        lat = np.array(latency)
        span = walls[(walls >= sent[0][0]) & (walls <= sent[-1][0])] if len(sent) else walls
        r["latency_s"] = lat.tolist()
        r["missed_steps"] = int(np.sum(~np.isfinite(lat)))
        r["page_hz"] = float(len(span) / (span[-1] - span[0])) if len(span) > 1 else 0.0
    return r


def measure(scene: str, duration_s: float, warmup_s: float, every_s: float, out: Path, viewer: str = "page") -> dict:
    from drill_twin.ros.node import resolve_scene_path
    from drill_twin.scene import load_scene

    path = resolve_scene_path(scene)
    load_scene(path)                       # a bad scene fails here with a one-line error
    plain = run_node(path, duration_s, warmup_s, every_s, out, live=False)
    live = run_node(path, duration_s, warmup_s, every_s, out, live=True, viewer=viewer)
    lat = np.array(live.get("latency_s", []))
    fin = lat[np.isfinite(lat)]
    pct = {f"p{q}": float(np.percentile(fin, q)) if fin.size else float("nan") for q in (50, 90, 99)}
    load_plain, load_live = plain["pacing"]["load_after_warmup"], live["pacing"]["load_after_warmup"]
    r = {
        "scene": str(scene), "duration_s": duration_s, "setpoint_every_s": every_s,
        "viewer": viewer, "viewer_messages": live.get("viewer_messages"),
        "latency_s": {**pct, "max": float(fin.max()) if fin.size else float("nan"), "n": int(lat.size),
                      "missed": live.get("missed_steps", 0)},
        "page_hz": live.get("page_hz", float("nan")),
        "load": {"without_viewer": load_plain, "with_viewer": load_live, "ratio": load_live / load_plain},
        "rtf": {"without_viewer": plain["pacing"]["rtf_after_warmup"], "with_viewer": live["pacing"]["rtf_after_warmup"]},
        "lateness_p99_ms": {"without_viewer": 1e3 * plain["pacing"]["lateness_p99_s"],
                            "with_viewer": 1e3 * live["pacing"]["lateness_p99_s"]},
        "samples": {"latency_s": live.get("latency_s", [])},
        "machine": {"cpus": os.cpu_count(), "loadavg": os.getloadavg()},
    }
    r["goals"] = {"load_ratio_le_1_5": bool(r["load"]["ratio"] <= GOAL_LOAD_RATIO)}
    if viewer == "page":
        r["goals"]["latency_p99_le_250ms"] = bool(r["latency_s"]["missed"] == 0 and pct["p99"] <= GOAL_LATENCY_P99_S)
        r["goals"]["page_ge_10hz"] = bool(r["page_hz"] >= GOAL_PAGE_HZ)
    return r


def markdown(r: dict) -> str:
    ld, g = r["load"], r["goals"]
    ok = lambda b: "met" if b else "NOT met"  # noqa: E731
    rows = [f"# Live view on {r['scene']} ({r['duration_s']:g} s per run, viewer: {r['viewer']})", "",
            "| quantity | value | goal |", "|---|---|---|"]
    if r["viewer"] == "client":
        rows.append(f"| messages the protocol client read | {r['viewer_messages']} | |")
    else:
        rows += page_rows(r, ok)
    return "\n".join(rows + [
        f"| node load without / with viewer | {100 * ld['without_viewer']:.1f} % / {100 * ld['with_viewer']:.1f} % "
        f"(x {ld['ratio']:.2f}) | <= 1.5 x: {ok(g['load_ratio_le_1_5'])} |",
        f"| node RTF without / with viewer | {r['rtf']['without_viewer']:.4f} / {r['rtf']['with_viewer']:.4f} | 1.00 |",
        f"| node p99 lateness without / with viewer | {r['lateness_p99_ms']['without_viewer']:.2f} / "
        f"{r['lateness_p99_ms']['with_viewer']:.2f} ms | <= 5 ms |", ""])


def page_rows(r: dict, ok) -> list[str]:
    la, g = r["latency_s"], r["goals"]
    return [
        f"| viewer latency setpoint -> drawn, p50 / p90 / p99 / max | {1e3 * la['p50']:.0f} / {1e3 * la['p90']:.0f} / "
        f"{1e3 * la['p99']:.0f} / {1e3 * la['max']:.0f} ms ({la['n']} steps, {la['missed']} never drawn) | "
        f"p99 <= 250 ms: {ok(g['latency_p99_le_250ms'])} |",
        f"| page updates | {r['page_hz']:.1f} Hz | >= 10 Hz: {ok(g['page_ge_10hz'])} |"]


def plot(r: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lat = np.array(r["samples"]["latency_s"], dtype=float)
    lat = lat[np.isfinite(lat)] * 1e3
    fig, ax = plt.subplots(figsize=(7, 3.5))
    if not lat.size:   # the plain client: the node's load, without and with the viewer
        ax.bar(["without viewer", "with viewer"], [100 * r["load"]["without_viewer"], 100 * r["load"]["with_viewer"]])
        ax.set_ylabel("node load after warm-up (%)")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return
    ax.hist(lat, bins=30, color="#1f6fd1")
    ax.axvline(GOAL_LATENCY_P99_S * 1e3, color="#d62b2b", ls="--", label="goal p99 250 ms")
    ax.axvline(r["latency_s"]["p99"] * 1e3, color="k", label=f"p99 {r['latency_s']['p99'] * 1e3:.0f} ms")
    ax.set_xlabel("setpoint published on DDS -> value drawn in the page (ms)")
    ax.set_ylabel("steps")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    out = output_folder(args.out)
    r = measure(args.scene, args.duration, args.warmup, args.setpoint_every, out, viewer=args.viewer)
    write_report(out, NAME, r, markdown, plot)
    return 0
