"""`drill-twin bench soak`: a long simulated run of the default scene (the node's, stick-slip 5000 m) in
10 ms frames, as the node steps it, with setpoint changes every simulated minute; per simulated hour the
process RSS and the CPU and wall time. Goal (issue 12): over 24 h, RSS within 10 % of its first-hour value
and no slowdown (CPU time per simulated hour not growing; wall time also counts other load).

Outputs are not kept (statistics only), as in `simulate --out x.csv`: what grows would be the twin itself.
Writes soak.json, soak.md and soak.png to --out.
"""
from __future__ import annotations

import gc
import resource
import sys
import time
from pathlib import Path

NAME = "soak"
HELP = "24 h simulated soak of the default scene: RSS and wall time per simulated hour (goal: RSS within 10 %)"
SCENE = Path(__file__).resolve().parents[2] / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"


def add_arguments(p) -> None:
    p.add_argument("--hours", type=float, default=24.0, help="simulated hours (default 24)")
    p.add_argument("--report-s", type=float, default=3600.0, help="simulated seconds per sample (default 3600)")


def _rss_bytes() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize()


def run(args) -> int:
    from tqdm import tqdm

    from drill_twin.bench.report import output_folder, write_report
    from drill_twin.errors import InputError
    from drill_twin.scene import load_scene
    from drill_twin.twin import Twin

    if not (args.hours > 0 and args.report_s > 0):
        raise InputError("--hours and --report-s must be positive")
    out = output_folder(args.out)
    scene = load_scene(SCENE)
    twin = Twin.from_scene(scene)
    frame = twin.frame_s
    per = int(round(args.report_s / frame))
    blocks = max(1, int(round(args.hours * 3600.0 / args.report_s)))
    samples = []
    rpm = (60.0, 70.0)
    bar = tqdm(total=blocks * per, unit="frame", file=sys.stderr, desc="soak", mininterval=2.0)
    k = 0
    for b in range(blocks):
        t0 = time.perf_counter()
        cpu0 = time.process_time()
        for i in range(per):
            sp = {"rpm_setpoint": rpm[(k // 6000) % 2]} if k % 6000 == 0 else None  # a change every minute
            twin.advance(frame, sp)
            k += 1
        bar.update(per)
        gc.collect()
        samples.append({"sim_h": (b + 1) * args.report_s / 3600.0, "rss_bytes": _rss_bytes(),
                        "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - cpu0,
                        "bit_rpm": float(twin.last_outputs["bit_rpm"])})
    bar.close()
    first = samples[0]
    rss_dev = max(abs(s["rss_bytes"] - first["rss_bytes"]) / first["rss_bytes"] for s in samples)
    result = {"scene": scene.name, "frame_s": frame, "hours": blocks * args.report_s / 3600.0,
              "samples": samples, "rss_max_deviation": rss_dev,
              "cpu_last_over_first": samples[-1]["cpu_s"] / first["cpu_s"],
              "goal": "RSS within 10 % of the first sample; CPU time per sample not growing",
              "rss_ok": rss_dev <= 0.10, "stats": twin.stats}
    write_report(out, NAME, result, markdown, plot)
    return 0


def markdown(r: dict) -> str:
    lines = [f"# Soak: {r['hours']:g} h simulated of {r['scene']} in {r['frame_s'] * 1e3:g} ms frames", "",
             f"RSS max deviation from the first sample: {100 * r['rss_max_deviation']:.1f} % "
             f"({'ok' if r['rss_ok'] else 'FAIL'}, goal <= 10 %); CPU time of the last sample / first: "
             f"{r['cpu_last_over_first']:.2f}", "",
             "| simulated h | RSS (MiB) | wall (s) | CPU (s) | RTF (CPU) |", "|---|---|---|---|---|"]
    prev = 0.0
    for s in r["samples"]:
        span = (s["sim_h"] - prev) * 3600.0
        prev = s["sim_h"]
        lines.append(f"| {s['sim_h']:g} | {s['rss_bytes'] / 2 ** 20:.1f} | {s['wall_s']:.1f} | {s['cpu_s']:.1f} | "
                     f"{span / s['cpu_s']:.1f} |")
    return "\n".join(lines) + "\n"


def plot(r: dict, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = [s["sim_h"] for s in r["samples"]]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    a1.plot(h, [s["rss_bytes"] / 2 ** 20 for s in r["samples"]], "o-")
    a1.set(xlabel="simulated hours", ylabel="RSS (MiB)", title="memory")
    a2.plot(h, [s["cpu_s"] for s in r["samples"]], "o-", label="CPU")
    a2.plot(h, [s["wall_s"] for s in r["samples"]], "s--", label="wall")
    a2.set(xlabel="simulated hours", ylabel="seconds per sample", title="time per simulated sample")
    a2.legend()
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
