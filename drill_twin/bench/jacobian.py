"""Memory and fill time of the integrator's Jacobian at three string discretisations (10 km string).

Each case runs in a fresh subprocess (its peak RSS is its own): the twin of a 10 km vertical well
(stick_slip_vertical_5000m.yaml lengthened to 10 km) at a segment length, with a Jacobian storage:
- `dense`: the user Jacobian in the (N, N) array scikit-sundae allocates for its band solver (before);
- `sparse`: the compact band kernel scattered into the nonzeros of the sparse solver, O(N x bandwidth);
- `band_dq`: SUNDIALS' own band difference quotients, no user array, O(N x bandwidth);
- `auto`: what the twin uses (dense while the array is <= 64 MiB, else band_dq).
Measured: peak RSS of the process, the time of one user Jacobian fill (fastest of 20) (the callback scikit-sundae calls,
for band_dq the lband + uband + 1 right-hand sides SUNDIALS evaluates instead), and the wall time of
--sim-s simulated seconds. `dense` is skipped where its array alone would exceed --dense-max-gib (its
memory is then given as 8 N^2 bytes, marked estimated).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time

HELP = "Jacobian storage: peak memory and fill time at three sizes (dense before, band after)"
SCENE = "config/scenes/stick_slip_vertical_5000m.yaml"


def add_arguments(p) -> None:
    p.add_argument("--segments", default="10,3,1", help="segment lengths in m (default 10,3,1)")
    p.add_argument("--total-md", type=float, default=10000.0, help="string length in m (default 10000)")
    p.add_argument("--sim-s", type=float, default=0.5, help="simulated seconds per case (default 0.5)")
    p.add_argument("--storages", default="dense,sparse,band_dq,auto", help="storages to measure")
    p.add_argument("--dense-max-gib", type=float, default=2.0,
                   help="skip the dense storage where 8 N^2 exceeds this (default 2 GiB)")


def long_scene(total_md: float) -> dict:
    """The bench scene lengthened to total_md (open hole below 2000 m, drill pipe filling to surface)."""
    from drill_twin.scene.input_gate import load_yaml_file

    raw = load_yaml_file(SCENE)
    raw["well"]["total_md"] = f"{total_md} m"
    raw["hole"][-1]["bottom"] = f"{total_md} m"
    return raw


def case(seg: float, storage: str, total_md: float, sim_s: float) -> dict:
    """One measurement (run in a fresh process)."""
    import resource

    import numpy as np

    from drill_twin.scene import scene_from_dict
    from drill_twin.solve.bdf import BDFIntegrator
    from drill_twin.twin import Twin

    scene = scene_from_dict(long_scene(total_md), source="bench")
    twin = Twin.from_scene(scene, segment_m=seg, bha_segment_m=min(seg, 5.0),
                           jacobian="sundials_dq")  # a cheap throw-away solver; replaced below
    m = twin.model
    y0 = twin.y.copy()
    sol = scene.section("solver")
    kw = dict(lband=m.lband, uband=m.uband, rtol=sol.rtol, atol=m.atol_vector(sol.atol))
    if storage == "dense":
        kw["jac"] = m.jac
    else:
        kw.update(band_jac=m.jac_band, jac_storage=storage)
    twin.solver = None
    import gc

    gc.collect()
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    solver = BDFIntegrator(m.rhs, y0, 0.0, **kw)
    twin.solver = solver
    # one fill as scikit-sundae calls it
    f = np.empty(m.neq)
    m.rhs(0.0, y0, f)
    reps = 20

    def best(fn):
        """Fastest of `reps` calls (the machine's other load only ever adds time)."""
        times = []
        for _ in range(reps):
            t = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t)
        return min(times)
    if storage == "dense":
        J = np.zeros((m.neq, m.neq))
        m.jac(0.0, y0, f, J)
        fill = best(lambda: m.jac(0.0, y0, f, J))
        del J
    elif storage in ("sparse", "auto") and solver.jacobian_storage.startswith("compact"):
        ab = np.zeros((m.lband + m.uband + 1, m.neq), order="F")
        m.jac_band(0.0, y0, f, ab)
        fill = best(lambda: m.jac_band(0.0, y0, f, ab))
    else:  # SUNDIALS' band DQ (or auto -> dense user array): lband + uband + 1 rhs calls, or the dense fill
        if solver.jacobian_storage.startswith("dense"):
            ab = np.zeros((m.lband + m.uband + 1, m.neq), order="F")
            m.jac_band(0.0, y0, f, ab)
            fill = best(lambda: m.jac_band(0.0, y0, f, ab))
        else:
            m.rhs(0.0, y0, f)

            def dq():
                for _ in range(m.lband + m.uband + 1):
                    m.rhs(0.0, y0, f)
            fill = best(dq)
    t = time.perf_counter()
    n = max(1, int(round(sim_s / twin.frame_s)))
    for _ in range(n):
        twin.advance(twin.frame_s)
    wall = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"segment_m": seg, "storage": storage, "used": solver.jacobian_storage, "neq": int(m.neq),
            "elements": int(m.n_el), "peak_rss_bytes": int(peak), "rss_before_solver_bytes": int(rss0),
            "fill_s": fill, "sim_s": n * twin.frame_s, "wall_s": wall, "jac_evals": solver.stats["jac_evals"],
            "estimated": False}


def run(args) -> int:
    from drill_twin.bench.report import output_folder, write_report

    out = output_folder(args.out)
    segs = [float(s) for s in args.segments.split(",")]
    storages = [s.strip() for s in args.storages.split(",")]
    rows = []
    for seg in segs:
        for storage in storages:
            n_est = 4 * (args.total_md / seg) + 13
            if storage == "dense" and 8.0 * n_est ** 2 > args.dense_max_gib * 1024 ** 3:
                rows.append({"segment_m": seg, "storage": storage, "used": "dense (N, N) user array",
                             "neq": int(n_est), "peak_rss_bytes": int(8.0 * n_est ** 2), "fill_s": None,
                             "wall_s": None, "estimated": True})
                continue
            code = ("import json,sys; from drill_twin.bench.jacobian import case; "
                    f"print(json.dumps(case({seg!r}, {storage!r}, {args.total_md!r}, {args.sim_s!r})))")
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=1800)
            if res.returncode != 0:
                rows.append({"segment_m": seg, "storage": storage, "error": res.stderr.strip()[-300:]})
                continue
            rows.append(json.loads(res.stdout.strip().splitlines()[-1]))
            print(f"  {seg:g} m {storage}: N {rows[-1]['neq']}, peak {rows[-1]['peak_rss_bytes'] / 2 ** 20:.0f} MiB, "
                  f"fill {rows[-1]['fill_s'] * 1e3:.3f} ms, {rows[-1]['wall_s']:.2f} s wall", file=sys.stderr)
    result = {"total_md_m": args.total_md, "sim_s": args.sim_s, "cases": rows,
              "goal": "1 m segments on a 10 km string within 1 GiB; fill time O(N)"}
    write_report(out, "jacobian", result, markdown, plot)
    return 0


def markdown(r: dict) -> str:
    lines = [f"# Jacobian storage, {r['total_md_m']:g} m string ({r['sim_s']:g} s simulated per case)", "",
             "| segment | N | storage | used | peak RSS | one fill | wall |", "|---|---|---|---|---|---|---|"]
    for c in r["cases"]:
        if "error" in c:
            lines.append(f"| {c['segment_m']:g} m | | {c['storage']} | error: {c['error'][:80]} | | | |")
            continue
        mem = f"{c['peak_rss_bytes'] / 2 ** 20:.0f} MiB" + (" (8 N^2, estimated)" if c["estimated"] else "")
        fill = "-" if c["fill_s"] is None else f"{c['fill_s'] * 1e3:.3f} ms"
        wall = "-" if c["wall_s"] is None else f"{c['wall_s']:.2f} s"
        lines.append(f"| {c['segment_m']:g} m | {c['neq']} | {c['storage']} | {c['used']} | {mem} | {fill} | {wall} |")
    return "\n".join(lines) + "\n"


def plot(r: dict, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for storage in sorted({c["storage"] for c in r["cases"] if "error" not in c}):
        cs = sorted((c for c in r["cases"] if c.get("storage") == storage and "error" not in c), key=lambda c: c["neq"])
        a1.loglog([c["neq"] for c in cs], [c["peak_rss_bytes"] / 2 ** 20 for c in cs], "o-", label=storage)
        cf = [c for c in cs if c["fill_s"]]
        if cf:
            a2.loglog([c["neq"] for c in cf], [c["fill_s"] * 1e3 for c in cf], "o-", label=storage)
    a1.axhline(1024, color="k", lw=0.8, ls="--")
    a1.set(xlabel="unknowns N", ylabel="peak RSS (MiB)", title="memory (dashed: 1 GiB)")
    a2.set(xlabel="unknowns N", ylabel="one Jacobian fill (ms)", title="fill time")
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
        a.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
