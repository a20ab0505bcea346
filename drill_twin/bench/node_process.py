"""The drill_twin node process a benchmark starts: point this process at its ROS domain and back, stop the
node (SIGINT, a grace period, then SIGKILL), and read the stats file it writes on a clean stop.

Shared by bench/node.py, bench/live.py and bench/opcua.py (and the OPC UA node test).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path

from drill_twin.errors import InputError


def use_domain(domain: int) -> str | None:
    """Set ROS_DOMAIN_ID for this process; returns the previous value for restore_domain."""
    old = os.environ.get("ROS_DOMAIN_ID")
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    return old


def restore_domain(old: str | None):
    """Put ROS_DOMAIN_ID back as use_domain found it (unset if it was unset)."""
    if old is None:
        os.environ.pop("ROS_DOMAIN_ID", None)
    else:
        os.environ["ROS_DOMAIN_ID"] = old


def stop_node(proc: subprocess.Popen, timeout_s: float) -> int | None:
    """Stop a node that is still running: SIGINT (its clean shutdown, which writes the stats file), wait up
    to timeout_s, then SIGKILL and reap it. Returns its exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def read_node_stats(proc: subprocess.Popen, stats_path: Path, log_path: Path, *, need_exit_0: bool = True) -> dict:
    """The stats file of a stopped node; InputError (pointing at its log) when it is missing or, with
    need_exit_0, when the node did not exit with 0."""
    if (need_exit_0 and proc.returncode != 0) or not stats_path.is_file():
        raise InputError(f"the node failed (rc {proc.returncode}); see {log_path}")
    return json.loads(stats_path.read_text())
