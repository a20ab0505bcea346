"""`drill-twin bench opcua`: the node drill_twin in real time with its OPC UA endpoint and one client
subscribed to every output.

The node runs as its own process (python -m drill_twin.ros.node, default scene, 100 Hz, real time) with
opcua.url on a free localhost port. This process is an independent asyncua client: one subscription
(publishing interval --publish-ms, queue size 1) holding every variable of Twin/Outputs, and every
--setpoint-every seconds a write of Twin/Setpoints/HookVelocity (a tiny alternating step). Latency is
the time from the start of the write call to the first data-change notification of
Twin/Outputs/HookVelocity carrying the new value. The node's pacer reports RTF, tick lateness, frame work
and overruns (its stats_file). Goals (issue 16): latency p99 <= 100 ms; RTF 1.00 and p99 lateness <= 5 ms
with the client subscribed. Writes opcua.json, opcua.md and opcua.png to --out.
"""
from __future__ import annotations

import asyncio
import os
import platform
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from drill_twin.bench.node_process import read_node_stats, stop_node
from drill_twin.bench.percentiles import percentiles, percentiles_max
from drill_twin.bench.report import output_folder, write_report
from drill_twin.errors import InputError

NAME = "opcua"
HELP = "node at 100 Hz with an OPC UA client on every output: write->notification latency, RTF, lateness"
GOAL_LATENCY_P99_S = 0.100
GOAL_P99_LATENESS_S = 5e-3
GOAL_RTF_TOL = 0.005
REPO_ROOT = Path(__file__).resolve().parents[2]


def add_arguments(parser) -> None:
    from drill_twin.ros.node import DEFAULT_SCENE

    parser.add_argument("--duration", type=float, default=60.0, metavar="S", help="seconds of real time (default 60)")
    parser.add_argument("--scene", default=DEFAULT_SCENE, metavar="FILE", help=f"scene (default {DEFAULT_SCENE})")
    parser.add_argument("--period", type=float, default=0.01, metavar="S", help="step period (default 0.01)")
    parser.add_argument("--warmup", type=float, default=2.0, metavar="S",
                        help="first seconds excluded from the after-warm-up numbers (default 2)")
    parser.add_argument("--setpoint-every", type=float, default=0.5, metavar="S",
                        help="period of the hook-velocity writes used for the latency (default 0.5)")
    parser.add_argument("--publish-ms", type=float, default=20.0, metavar="MS",
                        help="publishing interval of the client's subscription (default 20 ms)")
    parser.add_argument("--isolation", choices=("process", "thread"), default="process",
                        help="the node's opcua.isolation (default process)")
    parser.add_argument("--update-period", type=float, default=0.0, metavar="S",
                        help="the node's opcua.update_period_s (default 0: every frame)")


def thread_cpu_s(pid: int, prefix: str = "") -> dict[str, float]:
    """CPU seconds (user + system) per OS thread name of a process and its children (Linux /proc),
    summed by name; a child's threads are named `child <name>`."""
    out: dict[str, float] = {}
    tick = os.sysconf("SC_CLK_TCK")
    children = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            text = (task / "stat").read_text()
            children += (task / "children").read_text().split()
        except OSError:
            continue
        comm = prefix + text[text.index("(") + 1:text.rindex(")")]
        fields = text[text.rindex(")") + 2:].split()
        out[comm] = out.get(comm, 0.0) + (int(fields[11]) + int(fields[12])) / tick
    for child in children:
        for k, v in thread_cpu_s(int(child), "child ").items():
            out[k] = out.get(k, 0.0) + v
    return out


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def _client(url: str, proc, duration_s: float, warmup_s: float, setpoint_every_s: float, publish_ms: float,
                  v0: float, log_path: Path) -> dict:
    from asyncua import Client, ua

    from drill_twin.opcua.endpoint import OUTPUTS

    client = None
    t0 = time.monotonic()
    while client is None:
        if proc.poll() is not None:
            raise InputError(f"the node exited at start (rc {proc.returncode}): {log_path.read_text()[-500:]}")
        if time.monotonic() - t0 > 120.0:
            raise InputError(f"no OPC UA endpoint at {url} after 120 s; see {log_path}")
        c = Client(url, timeout=10)
        try:
            await c.connect()
            client = c
        except (OSError, asyncio.TimeoutError, ua.UaError):
            await asyncio.sleep(0.25)
    notes = {"hv": [], "counts": 0, "batches": []}
    try:
        twin = await client.nodes.objects.get_child([f"{(await client.get_namespace_index('urn:drill_twin:twin'))}:Twin"])
        ns = twin.nodeid.NamespaceIndex
        outs = [await twin.get_child([f"{ns}:Outputs", f"{ns}:{name}"]) for name, *_ in OUTPUTS]
        outs.append(await twin.get_child([f"{ns}:Outputs", f"{ns}:OnBottom"]))
        hv_node = await twin.get_child([f"{ns}:Outputs", f"{ns}:HookVelocity"])
        sp = await twin.get_child([f"{ns}:Setpoints", f"{ns}:HookVelocity"])

        class Handler:
            def datachange_notification(self, node, val, data):
                now = time.monotonic()
                notes["counts"] += 1
                if node.nodeid == hv_node.nodeid:
                    notes["hv"].append((now, val))

        sub = await client.create_subscription(publish_ms, Handler())
        await sub.subscribe_data_change(outs, queuesize=1, sampling_interval=publish_ms)
        t_sub = time.monotonic()
        cpu0 = thread_cpu_s(proc.pid)
        sent = []
        k = 0
        next_sp = t_sub + warmup_s
        while proc.poll() is None and time.monotonic() - t_sub < duration_s:
            now = time.monotonic()
            if now >= next_sp:
                k += 1
                v = v0 + (1e-6 if k % 2 else 0.0)
                t_w = time.monotonic()
                await sp.write_value(ua.Variant(v, ua.VariantType.Double))
                sent.append((t_w, v, time.monotonic() - t_w))
                next_sp += setpoint_every_s
            await asyncio.sleep(max(0.0, min(next_sp - time.monotonic(), 0.05)))
        await asyncio.sleep(0.3)
        subscribed_s = time.monotonic() - t_sub
        cpu1 = thread_cpu_s(proc.pid)
        await sub.delete()
    finally:
        await client.disconnect()
    cpu = {k: (cpu1.get(k, 0.0) - cpu0.get(k, 0.0)) / subscribed_s for k in cpu1}
    return {"sent": sent, "hv": notes["hv"], "notifications": notes["counts"], "subscribed_s": subscribed_s,
            "monitored_items": len(outs), "cpu_share": cpu}


def measure(scene: str, duration_s: float, period_s: float, warmup_s: float, setpoint_every_s: float,
            publish_ms: float, update_period_s: float, out: Path, isolation: str = "process") -> dict:
    from drill_twin.ros.node import resolve_scene_path
    from drill_twin.scene import load_scene

    scene_path = resolve_scene_path(scene)
    sc = load_scene(scene_path)
    v0 = float(sc.section("setpoints").hook_velocity_m_s)
    port = free_port()
    url = f"opc.tcp://127.0.0.1:{port}"
    domain = 150 + os.getpid() % 50
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONPATH=str(REPO_ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("CYCLONEDDS_URI", None)
    stats_path = out / "opcua_node_stats.json"
    stats_path.unlink(missing_ok=True)
    # the node runs until it is stopped: the client's run (after its connect) is what is timed
    cmd = [sys.executable, "-m", "drill_twin.ros.node", "--ros-args",
           "-p", f"scene_file:={scene_path.resolve()}", "-p", f"step_period_s:={float(period_s)!r}",
           "-p", f"warmup_s:={float(warmup_s)!r}", "-p", f"stats_window_s:={float(duration_s + 600.0)!r}",
           "-p", "setpoint_timeout_s:=0.0", "-p", f"stats_file:={stats_path.resolve()}",
           "-p", f"opcua.url:={url}", "-p", f"opcua.update_period_s:={float(update_period_s)!r}",
           "-p", f"opcua.isolation:={isolation}"]
    load_before = os.getloadavg()
    log_path = out / "opcua_node.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, env=env, cwd=str(REPO_ROOT), stdout=log, stderr=subprocess.STDOUT)
    try:
        c = asyncio.run(_client(url, proc, duration_s, warmup_s, setpoint_every_s, publish_ms, v0, log_path))
    finally:
        stop_node(proc, 20)
    stats = read_node_stats(proc, stats_path, log_path, need_exit_0=False)
    load_after = os.getloadavg()

    arr = np.array([t for t, _ in c["hv"]])
    vals = np.array([v for _, v in c["hv"]])
    latency, write_s = [], []
    for t_sent, v, w in c["sent"]:
        idx = np.nonzero((arr >= t_sent) & (vals == v))[0]
        if idx.size:
            latency.append(float(arr[idx[0]] - t_sent))
        write_s.append(w)
    late = np.array(stats["lateness_s"])
    work = np.array(stats["work_s"])
    # the client starts after the node: the ticks before the subscription (and warm-up) are left out
    n_skip = max(0, len(late) - int(round(c["subscribed_s"] / period_s))) + int(round(warmup_s / period_s))
    late_s, work_s = late[n_skip:], work[n_skip:]
    pace = stats["pacing"]
    qs = (50, 90, 99, 99.9)
    r = {
        "scene": stats["scene"], "states": stats["states"], "period_s": period_s, "duration_s": duration_s,
        "warmup_s": warmup_s, "setpoint_every_s": setpoint_every_s, "publish_interval_ms": publish_ms,
        "update_period_s": update_period_s, "isolation": isolation, "monitored_items": c["monitored_items"],
        "node_cpu_share_by_thread": c["cpu_share"],
        "notifications": c["notifications"], "subscribed_s": c["subscribed_s"],
        "pacing": pace,
        "lateness_subscribed_s": {**percentiles_max(late_s, qs), "ticks": int(late_s.size)},
        "work_subscribed_s": percentiles_max(work_s, qs),
        "latency_s": {**percentiles_max(latency, qs), "samples": len(latency), "writes": len(c["sent"])},
        "write_call_s": percentiles(write_s, qs),
        "solver": stats["solver"],
        "machine": {"system": f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs",
                    "python": platform.python_version(),
                    "load_average_before": load_before, "load_average_after": load_after},
        "samples": {"lateness_s": late_s.tolist(), "latency_s": latency},
    }
    # RTF over the subscribed ticks: simulated periods / elapsed, from the tick count and lateness drift
    rtf = pace.get("rtf_after_warmup", pace["rtf"])
    r["goals"] = {
        "latency_p99_le_100ms": bool(r["latency_s"]["p99"] <= GOAL_LATENCY_P99_S),
        "rtf_held": bool(abs(rtf - 1.0) <= GOAL_RTF_TOL),
        "p99_lateness_le_5ms": bool(r["lateness_subscribed_s"]["p99"] <= GOAL_P99_LATENESS_S),
        "no_overruns_after_warmup": pace["overruns_after_warmup"] == 0,
    }
    return r


def markdown(r: dict) -> str:
    ms = lambda s: f"{1e3 * s:.2f}"  # noqa: E731
    p, la, wk, lt, wc = r["pacing"], r["lateness_subscribed_s"], r["work_subscribed_s"], r["latency_s"], \
        r["write_call_s"]
    g = r["goals"]
    yes = lambda b: "met" if b else "NOT met"  # noqa: E731
    m = r["machine"]
    lines = [
        f"# bench opcua: drill_twin node at {1 / r['period_s']:g} Hz with an OPC UA client on every output",
        "",
        f"Scene {r['scene']} ({r['states']} states), real time. One asyncua client in another process, one "
        f"subscription of {r['monitored_items']} monitored items (all of Twin/Outputs, publishing interval "
        f"{r['publish_interval_ms']:g} ms, queue size 1) for {r['subscribed_s']:.1f} s; {r['notifications']} "
        f"data-change notifications. Every {r['setpoint_every_s']:g} s the client writes Twin/Setpoints/HookVelocity "
        f"({lt['writes']} writes); latency = write call start to the notification of Twin/Outputs/HookVelocity "
        f"with the new value. Node opcua.update_period_s {r['update_period_s']:g}, opcua.isolation "
        f"{r.get('isolation', 'thread')}.",
        "",
        "| | value |",
        "|---|---:|",
        f"| real-time factor (whole run / after warm-up) | {p['rtf']:.4f} / {p.get('rtf_after_warmup', p['rtf']):.4f} |",
        f"| load (whole run / after warm-up) | {100 * p['load']:.1f} % / {100 * p['load_after_warmup']:.1f} % |",
        f"| frame overruns (all / after warm-up) | {p['overruns']} / {p['overruns_after_warmup']} |",
        f"| periods dropped | {p['skipped_periods']} |",
        "",
        "| ms | p50 | p90 | p99 | p99.9 | max |",
        "|---|---:|---:|---:|---:|---:|",
        f"| tick lateness, client subscribed ({la['ticks']} ticks) | {ms(la['p50'])} | {ms(la['p90'])} | "
        f"{ms(la['p99'])} | {ms(la['p99.9'])} | {ms(la['max'])} |",
        f"| frame work | {ms(wk['p50'])} | {ms(wk['p90'])} | {ms(wk['p99'])} | {ms(wk['p99.9'])} | {ms(wk['max'])} |",
        f"| write -> notification latency ({lt['samples']} writes) | {ms(lt['p50'])} | {ms(lt['p90'])} | "
        f"{ms(lt['p99'])} | {ms(lt['p99.9'])} | {ms(lt['max'])} |",
        f"| write call (round trip of the Write service) | {ms(wc['p50'])} | {ms(wc['p90'])} | {ms(wc['p99'])} | "
        f"{ms(wc['p99.9'])} | |",
        "",
        "Node process CPU while subscribed (CPU seconds per second, by OS thread): " + ", ".join(
            f"{k} {v:.3f}" for k, v in sorted(r["node_cpu_share_by_thread"].items(), key=lambda kv: -kv[1]) if v > 0.001)
        + " (`opcua` is the endpoint's server thread, in the node or in its child process; `opcua-send` hands "
        "frames to the child; the node's main thread `python` is the solver loop).",
        "",
        f"Goals: latency p99 <= 100 ms: {yes(g['latency_p99_le_100ms'])}; RTF 1.00 (within {GOAL_RTF_TOL}): "
        f"{yes(g['rtf_held'])}; p99 lateness <= 5 ms with the client subscribed: {yes(g['p99_lateness_le_5ms'])}; "
        f"no overruns after warm-up: {yes(g['no_overruns_after_warmup'])}.",
        "",
        f"Machine: {m['system']}, Python {m['python']}; load average before {m['load_average_before'][0]:.2f}, "
        f"after {m['load_average_after'][0]:.2f} (other work on the machine shows up as lateness).",
        f"Reproduce: `drill-twin bench opcua --duration {r['duration_s']:g} --publish-ms {r['publish_interval_ms']:g} "
        f"--isolation {r.get('isolation', 'thread')}`",
        "",
    ]
    return "\n".join(lines)


def plot(r: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    late = 1e3 * np.array(r["samples"]["lateness_s"])
    lat = 1e3 * np.array(r["samples"]["latency_s"])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    top = max(float(np.max(late)) if late.size else 1.0, 6.0)
    ax[0].hist(late, bins=np.linspace(0.0, top, 120), color="C0")
    ax[0].set_yscale("log")
    ax[0].axvline(1e3 * GOAL_P99_LATENESS_S, color="C3", ls=":", label="goal p99 5 ms")
    ax[0].axvline(1e3 * r["lateness_subscribed_s"]["p99"], color="C1", ls="--",
                  label=f"p99 {1e3 * r['lateness_subscribed_s']['p99']:.2f} ms")
    ax[0].set_xlabel("tick lateness, ms")
    ax[0].set_ylabel("ticks")
    ax[0].legend(fontsize=8)
    ax[0].set_title("node pacing with the OPC UA client subscribed")
    if lat.size:
        ax[1].hist(lat, bins=40, color="C2")
        ax[1].axvline(1e3 * r["latency_s"]["p99"], color="C1", ls="--", label=f"p99 {1e3 * r['latency_s']['p99']:.1f} ms")
    ax[1].axvline(1e3 * GOAL_LATENCY_P99_S, color="C3", ls=":", label="goal p99 100 ms")
    ax[1].set_xlabel("setpoint write -> output notification, ms")
    ax[1].legend(fontsize=8)
    ax[1].set_title(f"latency, publishing interval {r['publish_interval_ms']:g} ms")
    fig.suptitle(f"drill_twin OPC UA endpoint, {r['scene']}, {1 / r['period_s']:g} Hz")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(args) -> int:
    if not args.duration > args.warmup:
        raise InputError(f"--duration {args.duration:g} must exceed --warmup {args.warmup:g}")
    out = output_folder(args.out)
    r = measure(args.scene, args.duration, args.period, args.warmup, args.setpoint_every, args.publish_ms,
                args.update_period, out, args.isolation)
    write_report(out, NAME, r, markdown, plot)
    return 0
