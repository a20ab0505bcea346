"""`drill-twin simulate SCENE.yaml --duration S`: run the real-time twin over a scene, optionally driven by
a setpoint CSV, and report real-time factor, output statistics and stick-slip indicators."""
from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np

from drill_twin.errors import InputError

CSV_COLUMNS = ("time_s", "hook_velocity_m_s", "motor_voltage_v", "rpm_setpoint", "surface_rpm")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate", help="run the real-time twin over a scene (axial-torsional model)",
        description="Step the twin in frames (solver.frame of the scene) for --duration seconds. Setpoints "
                    "come from the scene's `setpoints:` section, or from --setpoints, a CSV with a time_s "
                    "column and any of hook_velocity_m_s (+ down), motor_voltage_v, rpm_setpoint, surface_rpm "
                    "(rpm): each row holds from its time on (empty cell: unchanged).",
    )
    p.add_argument("scene", help="scene YAML file")
    p.add_argument("--duration", type=float, required=True, metavar="S", help="simulated seconds")
    p.add_argument("--setpoints", metavar="FILE.csv", help="setpoint time series (see above)")
    p.add_argument("--out", metavar="FILE", help="write the frame outputs as CSV (.csv) or NumPy (.npz)")
    p.add_argument("--plot", metavar="FILE.png", help="plot bit/top-drive RPM, torques, WOB, hookload")
    p.add_argument("--record", metavar="OUT.mcap",
                   help="record the run as a rosbag2 MCAP with the node's topics: the setpoints applied "
                        "(/drill_twin/cmd/*), /drill_twin/state and hookload, surface_torque, bit_rpm every "
                        "frame, /drill_twin/stick_slip once a second; `drill-twin replay` repeats it (an existing "
                        "file is overwritten)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def read_setpoints(path: str) -> list[tuple[float, dict]]:
    """[(time_s, {setpoint: value}), ...] sorted by time; raises InputError for a bad file."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"setpoint file {path} does not exist")
    with p.open(newline="") as fh:
        reader = csv.DictReader(fh)
        if not reader.fieldnames or "time_s" not in reader.fieldnames:
            raise InputError(f"{path}: needs a header with time_s and setpoint columns {', '.join(CSV_COLUMNS[1:])}")
        unknown = [c for c in reader.fieldnames if c not in CSV_COLUMNS]
        if unknown:
            raise InputError(f"{path}: unknown column(s) {', '.join(unknown)} (known: {', '.join(CSV_COLUMNS)})")
        rows = []
        for line, row in enumerate(reader, start=2):
            try:
                t = float(row["time_s"])
                vals = {k: float(v) for k, v in row.items() if k != "time_s" and v not in (None, "")}
            except ValueError as exc:
                raise InputError(f"{path} line {line}: {exc}") from None
            if not np.isfinite(t) or any(not np.isfinite(v) for v in vals.values()):
                raise InputError(f"{path} line {line}: values must be finite numbers")
            rows.append((t, vals))
    times = [r[0] for r in rows]
    if any(b < a for a, b in zip(times, times[1:])):
        raise InputError(f"{path}: time_s must not decrease")
    return rows


def _stats(rec: dict) -> dict:
    return {k: {"mean": float(np.mean(v)), "min": float(np.min(v)), "max": float(np.max(v)),
                "std": float(np.std(v))} for k, v in rec.items() if k != "t_s"}


def plot(rec: dict, path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = rec["t_s"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(t, rec["top_drive_rpm"], label="top drive")
    ax[0].plot(t, rec["bit_rpm"], label="bit")
    ax[0].set_ylabel("RPM")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, rec["surface_torque_nm"] / 1e3, label="surface")
    ax[1].plot(t, rec["bit_torque_nm"] / 1e3, label="bit")
    ax[1].set_ylabel("torque (kN m)")
    ax[1].legend(loc="upper right")
    ax[2].plot(t, rec["wob_n"] / 1e3)
    ax[2].set_ylabel("WOB (kN)")
    ax[3].plot(t, rec["hookload_n"] / 1e3)
    ax[3].set_ylabel("hookload (kN)")
    ax[3].set_xlabel("time (s)")
    for a in ax:
        a.ticklabel_format(axis="y", useOffset=False)  # a steady hookload must read as kN, not an offset
        a.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def simulate(scene_path: str, duration_s: float, setpoints_path: str | None = None, progress: bool = True,
             record: str | None = None):
    """Run the twin; returns (record dict of arrays, summary dict). `record`: MCAP bag to write the run to
    (bag.twin_bag.TwinBagWriter, the node's topics and messages)."""
    from drill_twin.models.axial_torsional import OUTPUT_NAMES
    from drill_twin.scene import load_scene
    from drill_twin.twin import Twin

    if not duration_s > 0:
        raise InputError(f"--duration must be positive, got {duration_s}")
    scene = load_scene(scene_path)
    schedule = read_setpoints(setpoints_path) if setpoints_path else []
    twin = Twin.from_scene(scene)
    frame = twin.frame_s
    n = max(1, int(round(duration_s / frame)))
    writer = None
    if record:
        from drill_twin.bag.twin_bag import TwinBagWriter, initial_commands

        writer = TwinBagWriter(record, scene_name=scene.name, custom={"drill_twin.simulate": str(scene_path)})
    from drill_twin.twin.frame_driver import run_frames, schedule_from_rows

    first = {}

    def on_frame(i, out):
        if i == 0:  # includes numba's one-off kernel compile or cache load
            first["wall"] = time.perf_counter() - wall0
        if writer is not None:
            writer.write_state(out["t_s"], out, twin)

    initial = initial_commands(twin, scene) if writer is not None else None
    wall0 = time.perf_counter()
    try:  # the initial setpoints go into the bag as commands at t = 0, so the bag drives a replay
        rec = run_frames(twin, n, schedule_from_rows(schedule, initial), on_frame=on_frame,
                         on_setpoints=writer.write_setpoints if writer is not None else None,
                         progress="simulate" if progress else None, names=("t_s",) + OUTPUT_NAMES)
    finally:
        if writer is not None:
            writer.close()
    wall = time.perf_counter() - wall0
    wall_first = first["wall"]
    ind = twin.indicators()
    summary = {
        "scene": scene.name,
        "duration_s": float(rec["t_s"][-1]),
        "wall_s": wall,
        "first_frame_wall_s": wall_first,
        # RTF of the run after its first frame, which carries the one-off kernel compile or cache load
        "rtf": float((rec["t_s"][-1] - rec["t_s"][0]) / (wall - wall_first)) if n > 1 and wall > wall_first
        else float(rec["t_s"][-1] / wall),
        "rtf_with_startup": float(rec["t_s"][-1] / wall) if wall > 0 else float("inf"),
        "frame_s": frame,
        "states": twin.model.neq,
        "elements": twin.model.n_el,
        "first_torsional_period_s": twin.period_estimate_s,
        "outputs": _stats(rec),
        "stick_slip": ind.as_dict(),
        "solver": twin.stats,
    }
    return rec, summary


def run(args) -> int:
    rec, summary = simulate(args.scene, args.duration, args.setpoints, progress=not args.no_progress,
                            record=args.record)
    if args.out:
        out = Path(args.out)
        if out.suffix == ".npz":
            np.savez(out, **rec)
        else:
            names = list(rec)
            with out.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(names)
                w.writerows(np.column_stack([rec[k] for k in names]).tolist())
    if args.plot:
        plot(rec, args.plot, f"{summary['scene']}: RTF {summary['rtf']:.1f}")
    if args.json:
        def clean(x):
            if isinstance(x, float) and not np.isfinite(x):
                return None
            if isinstance(x, dict):
                return {k: clean(v) for k, v in x.items()}
            return x
        print(json.dumps(clean(summary), indent=2))
    else:
        ss = summary["stick_slip"]
        o = summary["outputs"]
        print(f"{summary['scene']}: {summary['duration_s']:.2f} s simulated in {summary['wall_s']:.2f} s "
              f"(RTF {summary['rtf']:.1f} after the first frame, which took {summary['first_frame_wall_s']:.2f} s "
              f"to compile or load the numba kernels)")
        print(f"  bit RPM {o['bit_rpm']['mean']:.1f} (min {o['bit_rpm']['min']:.1f}, max {o['bit_rpm']['max']:.1f}), "
              f"WOB {o['wob_n']['mean'] / 1e3:.1f} kN, hookload {o['hookload_n']['mean'] / 1e3:.1f} kN, "
              f"surface torque {o['surface_torque_nm']['mean'] / 1e3:.2f} kN m")
        def num(x, unit=""):
            return f"{x:.2f}{unit}" if np.isfinite(x) else "n/a"

        print(f"  stick-slip: {ss['state']}, severity {num(ss['severity'])} (from surface torque "
              f"{num(ss['severity_from_torque'])}), period {num(ss['period_s'], ' s')}, "
              f"stick {num(ss['stick_fraction'])}, bounce {num(ss['bit_bounce_fraction'])}")
        if ss.get("cycles"):
            print(f"  cycles: {ss['cycles']} (slip onset to slip onset; stuck below 1 rpm until above 3 rpm), "
                  f"bit RPM peak per cycle median {num(ss['peak_rpm_median'])} / p95 {num(ss['peak_rpm_p95'])}, "
                  f"trough median {num(ss['trough_rpm_median'])}")
        if not (np.isfinite(ss["period_s"]) and np.isfinite(ss["severity_from_torque"])):
            print(f"  (n/a: the run is too short for the indicator window of {ss['window_s']:.1f} s; "
                  f"the first torsional period is {summary['first_torsional_period_s']:.1f} s)")
    return 0
