"""`drill-twin bench sweep`: throughput of `drill-twin sweep` on Dask against the number of workers.

A grid over operation.rpm of the default scene (config/scenes/stick_slip_vertical_5000m.yaml, 5000 m,
stick-slip at low RPM), each point --duration simulated seconds (default 30 s, the goal's "30 s point"),
runs on a fresh LocalCluster of 1 and of 2 worker processes (--workers), without the cache. Reported per
worker count: points per minute (after the workers' one-off kernel load, which is reported apart), the
mean cost of a point on a worker (task_s: scene, twin build and run), the scheduler overhead per point
(Dask's own cost per task: 200 empty tasks through the same cluster, x workers / 200), the idle time
per point (workers x wall - sum of task times, over the points: scheduling plus workers waiting, for
the CPU on a loaded machine or at the tail of the sweep), the mean CPU time of a point, the concurrency
(sum of task times / wall: how many points were in progress at once on average) and the speed-up over
one worker. A point's wall time well above its CPU time means the workers waited for a core. Goals: overhead <= 5 % of a point's cost,
1 -> 2 worker speed-up >= 1.8x. The machine's load average is recorded with the result: on a shared
machine the speed-up says as much about the neighbours as about Dask. Writes sweep.json, sweep.md and
sweep.png to --out.
"""
from __future__ import annotations

import os
import platform
import time
from pathlib import Path

from drill_twin.bench.report import output_folder, write_report

NAME = "sweep"
HELP = "sweep throughput on Dask vs workers, scheduler overhead per point (goals: <= 5 %%, 1 -> 2 speed-up >= 1.8x)"
GOAL_OVERHEAD = 0.05
GOAL_SPEEDUP = 1.8
SCENE = Path(__file__).resolve().parents[2] / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"


def add_arguments(p) -> None:
    p.add_argument("--points", type=int, default=8, help="grid points over operation.rpm (default 8)")
    p.add_argument("--duration", type=float, default=30.0, help="simulated seconds per point (default 30)")
    p.add_argument("--workers", default="1,2", help="worker counts, comma separated (default 1,2)")
    p.add_argument("--scene", default=str(SCENE), help="scene file (default: the stick-slip bench scene)")


def _one(raw, specs, points, opts, workers: int) -> dict:
    import logging

    from distributed import Client, LocalCluster

    from drill_twin.ensemble.runner import run_sweep

    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    client = Client(cluster)
    start_s = time.perf_counter() - t0
    try:
        res = run_sweep(raw, specs, points, opts, client=client, progress=False)
        # Dask's own cost per task: 200 empty tasks through the same cluster
        t1 = time.perf_counter()
        client.gather(client.map(_noop, range(200), pure=False))
        task_overhead = (time.perf_counter() - t1) * workers / 200
    finally:
        client.close()
        cluster.close()
    tasks = [r["result"]["task_s"] for r in res.rows if "task_s" in (r["result"] or {})]
    cpu = [r["result"]["task_cpu_s"] for r in res.rows if "task_cpu_s" in (r["result"] or {})]
    warm = max(res.warm_up_s) if res.warm_up_s else 0.0
    wall = res.points_wall_s  # from the points' submission to the last result, after the warm-up
    n = len(points)
    mean_task = sum(tasks) / len(tasks)
    gaps = max(workers * wall - sum(tasks), 0.0) / n
    return {"workers": workers, "points": n, "failed": res.failed, "cluster_start_s": start_s,
            "kernel_load_s": warm, "wall_s": wall, "points_per_min": 60.0 * n / wall,
            "mean_point_s": mean_task, "overhead_per_point_s": task_overhead,
            "overhead_fraction": task_overhead / mean_task, "idle_per_point_s": gaps,
            "idle_fraction": gaps / mean_task, "mean_point_cpu_s": sum(cpu) / len(cpu),
            "concurrency": sum(tasks) / wall, "load_avg_before": load0, "load_avg_after": os.getloadavg()[0]}


def _noop(i):
    return i


def run(args) -> int:
    from drill_twin.ensemble.design import full_grid
    from drill_twin.ensemble.keys import parse_vary
    from drill_twin.ensemble.point import PointOptions
    from drill_twin.errors import InputError
    from drill_twin.scene.loader import read_scene_yaml

    out = output_folder(args.out)
    try:
        counts = [int(x) for x in args.workers.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--workers {args.workers!r}: expected comma-separated integers") from None
    if not counts or min(counts) < 1 or args.points < 1 or not args.duration > 0:
        raise InputError("--workers, --points and --duration must be positive")
    raw = read_scene_yaml(args.scene)
    step = 120.0 / max(args.points - 1, 1)
    specs = [parse_vary(f"operation.rpm=60:{60 + step * (args.points - 1) + 1e-6:.6f}:{step:.6f}")]
    points = full_grid(specs)[: args.points]
    opts = PointOptions(duration_s=args.duration)
    runs = [_one(raw, specs, points, opts, w) for w in counts]
    base = runs[0]
    for r in runs:
        r["speedup"] = r["points_per_min"] / base["points_per_min"] * (counts[0] / 1.0 if counts[0] == 1 else 1.0)
    result = {"bench": NAME, "scene": str(args.scene), "duration_s": args.duration, "points": len(points),
              "cpu_count": os.cpu_count(), "machine": platform.machine(), "python": platform.python_version(),
              "runs": runs, "goal_overhead_fraction": GOAL_OVERHEAD, "goal_speedup_1_to_2": GOAL_SPEEDUP}
    two = next((r for r in runs if r["workers"] == 2), None)
    result["speedup_1_to_2"] = two["speedup"] if two is not None and counts[0] == 1 else None
    result["goal_overhead_met"] = all(r["overhead_fraction"] <= GOAL_OVERHEAD for r in runs)
    result["goal_speedup_met"] = (result["speedup_1_to_2"] or 0.0) >= GOAL_SPEEDUP
    write_report(out, NAME, result, _markdown, _plot)
    return 0


def _markdown(r: dict) -> str:
    lines = [f"# bench sweep: {r['points']} points of {r['duration_s']:g} s ({Path(r['scene']).name}), "
             f"{r['cpu_count']} CPUs", "",
             "| workers | points/min | mean point wall / CPU (s) | Dask overhead/point (s) | overhead % | "
             "idle/point (s) | concurrency | speed-up | kernel load (s) | load avg before/after |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for x in r["runs"]:
        lines.append(f"| {x['workers']} | {x['points_per_min']:.1f} | {x['mean_point_s']:.2f} / "
                     f"{x['mean_point_cpu_s']:.2f} | "
                     f"{x['overhead_per_point_s']:.4f} | {100 * x['overhead_fraction']:.2f} | "
                     f"{x['idle_per_point_s']:.3f} | {x['concurrency']:.2f} | {x['speedup']:.2f} | "
                     f"{x['kernel_load_s']:.1f} | {x['load_avg_before']:.1f} / {x['load_avg_after']:.1f} |")
    s = r["speedup_1_to_2"]
    lines += ["", f"Goals: overhead <= {100 * r['goal_overhead_fraction']:.0f} % of a point: "
              f"{'met' if r['goal_overhead_met'] else 'NOT met'}; 1 -> 2 workers >= {r['goal_speedup_1_to_2']}x: "
              f"{'n/a' if s is None else f'{s:.2f}x, ' + ('met' if r['goal_speedup_met'] else 'NOT met')}.", ""]
    return "\n".join(lines)


def _plot(r: dict, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w = [x["workers"] for x in r["runs"]]
    ppm = [x["points_per_min"] for x in r["runs"]]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(w, ppm, "o-", label="measured")
    ax[0].plot(w, [ppm[0] * k / w[0] for k in w], "k--", label="ideal")
    ax[0].set_xlabel("workers")
    ax[0].set_ylabel("points per minute")
    ax[0].legend()
    ax[1].bar([str(k) for k in w], [100 * x["overhead_fraction"] for x in r["runs"]])
    ax[1].axhline(100 * r["goal_overhead_fraction"], color="r", ls="--", label="goal")
    ax[1].set_xlabel("workers")
    ax[1].set_ylabel("scheduler overhead per point (%)")
    ax[1].legend()
    fig.suptitle(f"drill-twin sweep on Dask: {r['duration_s']:g} s points, {r['cpu_count']} CPUs")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
