"""Overlay plots of a replay: measured against twin per compared output, with the drive signals."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from drill_twin.bag.signals import hold
from drill_twin.errors import InputError

UNITS = {"hookload_n": ("hookload", "kN", 1e-3), "surface_torque_nm": ("surface torque", "N m", 1.0),
         "bit_rpm": ("bit speed", "rpm", 1.0), "bit_torque_nm": ("bit torque", "N m", 1.0),
         "wob_n": ("WOB", "N", 1.0), "top_drive_rpm": ("top-drive speed", "rpm", 1.0),
         "motor_current_a": ("motor current", "A", 1.0)}


def plot_replay(result, path: str | Path, title: str = "", t_range: tuple | None = None) -> Path:
    """One panel per compared output (measured vs twin) plus the drive signals; PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in result.references if n in result.outputs]
    fig, axes = plt.subplots(len(names) + 1, 1, figsize=(11, 2.2 * (len(names) + 1)), sharex=True, squeeze=False)
    axes = axes[:, 0]
    ts = result.t_s
    sel = np.ones(ts.size, bool) if t_range is None else (ts >= t_range[0]) & (ts <= t_range[1])
    ax = axes[0]
    for name, sig in result.drive.items():
        v = np.interp(ts[sel], sig.t, sig.v) if sig.kind != "cmd" else \
            np.array([hold(sig, t) if hold(sig, t) is not None else np.nan for t in ts[sel]])
        ax.plot(ts[sel], v, lw=0.8, label=f"{name} ({sig.topic})")
    ax.set_ylabel("drive")
    ax.legend(loc="upper right", fontsize=7)
    for ax, name in zip(axes[1:], names):
        label, unit, f = UNITS.get(name, (name, "", 1.0))
        ax.plot(ts[sel], result.measured[name][sel] * f, lw=0.8, color="k", label="measured")
        ax.plot(ts[sel], result.outputs[name][sel] * f, lw=0.8, color="tab:red", label="twin")
        m = result.metrics.get(name)
        if m:
            ax.set_title(f"{label}: RMSE {m['rmse'] * f:.3g} {unit}, bias {m['bias'] * f:.3g} {unit}, "
                         f"NRMSE {m['nrmse'] if m['nrmse'] is not None else float('nan'):.2f}", fontsize=8)
        ax.set_ylabel(f"{label} ({unit})")
        ax.legend(loc="upper right", fontsize=7)
    w0, w1 = result.info["window_s"]
    for ax in axes:
        ax.axvline(w0, color="0.6", lw=0.6, ls="--")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("bag time (s)")
    fig.suptitle(title or f"replay of {Path(result.info['bag']).name} through {result.info['scene']}", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    try:
        fig.savefig(path, dpi=100)
    except OSError as exc:
        raise InputError(f"cannot write plot {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return path


__all__ = ["plot_replay", "UNITS"]
