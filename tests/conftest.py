"""Test options: slow physics tests run only with --runslow (CI runs them).

Middleware: tests that build the node inside the test process drive it through the fallback layer they
import (drill_twin.ros.rclpy_compat), so DRILL_TWIN_MIDDLEWARE defaults to `fallback` here even where
rclpy is installed; the node on real rclpy is tested as a subprocess (test_node_dds, test_node_rclpy set
the variable per run). `rclpy_or_skip()` skips a test without rclpy + drill_twin_msgs, and fails it
instead when DRILL_TWIN_REQUIRE_RCLPY=1 (.ci/run sets it where it installed the ROS extra)."""
import os
import subprocess
import sys
from functools import lru_cache

import pytest

os.environ.setdefault("DRILL_TWIN_MIDDLEWARE", "fallback")


@lru_cache(maxsize=1)
def rclpy_status() -> str:
    """'' when this interpreter runs the node on rclpy (a fresh process, DRILL_TWIN_MIDDLEWARE=auto), else why not."""
    code = "from drill_twin.ros import middleware as m; print(m.NAME if m.NAME == 'rclpy' else m.REASON)"
    env = dict(os.environ, DRILL_TWIN_MIDDLEWARE="auto")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    out = r.stdout.strip().splitlines()
    if r.returncode == 0 and out and out[-1] == "rclpy":
        return ""
    return out[-1] if out else (r.stderr.strip().splitlines() or ["?"])[-1]


def rclpy_or_skip() -> None:
    why = rclpy_status()
    if why:
        if os.environ.get("DRILL_TWIN_REQUIRE_RCLPY") == "1":
            pytest.fail(f"DRILL_TWIN_REQUIRE_RCLPY=1 but the node cannot run on rclpy here: {why}")
        pytest.skip(f"no ROS 2 here ({why}): pip install -e '.[ros]' && drill-twin ros-msgs")


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="also run tests marked slow")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long physics test, run with --runslow (CI does)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: run with --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
