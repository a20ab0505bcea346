"""Count clean stops of the node: start `python -m drill_twin.ros.node` on a middleware, wait until it
runs (its start-up log line), let it run a random 0..max_delay_s so the signal lands anywhere in the paced
loop (waiting, stepping, publishing, the indicator worker), send SIGINT or SIGTERM and record the exit
status and whether the log shows a traceback or a publish into a dead context."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
READY = "] [drill_twin]: scene "          # the node's start-up line (logged right before its loop)
BAD = ("Traceback", "Failed to publish", "context is invalid")


def stop_once(middleware: str, sig: int, scene: Path, env: dict, delay_s: float, start_timeout_s: float = 60.0,
              extra_params: tuple[str, ...] = ()) -> dict:
    """One start and one signal; {'rc', 'ready', 'bad', 'log_tail'}."""
    cmd = [sys.executable, "-m", "drill_twin.ros.node", "--ros-args", "-p", f"scene_file:={scene}", *extra_params]
    env = dict(env, DRILL_TWIN_MIDDLEWARE=middleware, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(cmd, env=env, cwd=str(REPO_ROOT), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    lines: list[str] = []
    ready = threading.Event()

    def read():
        for line in proc.stdout:
            lines.append(line)
            if READY in line:
                ready.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        ok = ready.wait(start_timeout_s)
        if ok:
            time.sleep(delay_s)
        proc.send_signal(sig)
        try:
            rc = proc.wait(timeout=20.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    reader.join(timeout=5.0)
    log = "".join(lines)
    return {"rc": rc, "ready": ok, "bad": [b for b in BAD if b in log], "log_tail": log[-1500:]}


def count_clean_stops(middleware: str, sig: int, n: int, scene: Path, env: dict, max_delay_s: float = 1.0,
                      seed: int = 0, progress=None, extra_params: tuple[str, ...] = ()) -> dict:
    """n stops with `sig`; {'signal', 'runs', 'clean' (exit 0, no bad log line), 'rcs', 'failures': [...]}."""
    rng = random.Random(seed)
    rcs, failures, clean = [], [], 0
    for k in range(n):
        r = stop_once(middleware, sig, scene, env, rng.uniform(0.0, max_delay_s), extra_params=extra_params)
        rcs.append(r["rc"])
        if r["rc"] == 0 and r["ready"] and not r["bad"]:
            clean += 1
        else:
            failures.append(r)
        if progress is not None:
            progress(k + 1)
    return {"signal": signal.Signals(sig).name, "runs": n, "clean": clean, "rcs": rcs, "failures": failures}


def bench_env(domain: int) -> dict:
    """The node's environment for a bench: its own domain id, loopback only, this checkout first on the path."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONPATH=str(REPO_ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("CYCLONEDDS_URI", None)
    return env
