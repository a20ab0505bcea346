"""SIGINT and SIGTERM stop the node with exit status 0 on both middlewares, wherever in the paced loop the
signal lands (random delays after start-up), with no traceback and no publish into a dead context
("Failed to publish", "context is invalid"; rclpy used to exit 1 in about 2 of 9 SIGTERM stops). The full
20 + 20 count per middleware is `drill-twin bench node --stops 20`; CI runs 2 + 2 here (time shared by all)."""
import os
import signal

import pytest

from drill_twin.bench.node_stops import count_clean_stops
from test_node_dds import SCENE, unique_domain

N = 2


@pytest.mark.slow
@pytest.mark.parametrize("middleware", ["fallback", "rclpy"])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_every_stop_exits_0(middleware, sig):
    if middleware == "rclpy":
        from conftest import rclpy_or_skip

        rclpy_or_skip()
    env = dict(os.environ, ROS_DOMAIN_ID=str(unique_domain()), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("CYCLONEDDS_URI", None)
    r = count_clean_stops(middleware, sig, N, SCENE.resolve(), env, max_delay_s=0.5, seed=int(sig),
                          extra_params=("-p", "stick_slip_period_s:=0.05"))
    assert r["clean"] == N, r["failures"]
