"""The node's advisory (drill_twin_msgs/Advisory from a sweep map): with the default scene's twin in
stick-slip at 60 rpm, the recommended RPM published on /drill_twin/advisory, sent back over DDS on
/drill_twin/cmd/rpm, takes the twin out of stick-slip within a few periods; the advisories are in the
node's bag."""
import sys
import time
from pathlib import Path

import pytest

from drill_twin.ensemble.design import full_grid
from drill_twin.ensemble.keys import parse_vary
from drill_twin.ensemble.point import PointOptions
from drill_twin.ensemble.runner import SweepResult, scene_values
from drill_twin.ensemble.table import table_rows, write_table
from drill_twin.ros import node as node_mod
from drill_twin.ros import rclpy_compat as rclpy
from drill_twin.scene.loader import read_scene_yaml

sys.path.insert(0, str(Path(__file__).parent))
from test_node_inprocess import ros_env  # noqa: E402,F401  (the in-process node's ROS domain fixture)

REPO = Path(__file__).resolve().parents[1]
SCENE = REPO / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"


def make_map(path):
    """A map over RPM at the scene's WOB, each point from the scene's start (at rest, on bottom), run in
    this process (the Dask path is tested in test_sweep_dask)."""
    from drill_twin.ensemble.point import run_point_safe

    raw = read_scene_yaml(SCENE)
    spec = parse_vary("operation.rpm=60:120:20")
    opts = PointOptions(duration_s=45.0)
    pts = full_grid([spec])
    rows = [{"index": i, "values": p, "result": run_point_safe(raw, scene_values([spec], p), opts)}
            for i, p in enumerate(pts)]
    write_table(path, [spec], table_rows([spec], SweepResult(rows)), {"scene": str(SCENE)})
    return {p["operation.rpm"]: r["result"]["severity"] for p, r in zip(pts, rows)}


@pytest.mark.slow
def test_advisory_setpoint_applied_on_cmd_rpm_ends_stick_slip(ros_env, tmp_path):  # noqa: F811
    from drill_twin.bag import open_bag
    from drill_twin.ros.rclpy_compat.msgs.std_msgs import Float64
    from drill_twin.ros.rclpy_compat.node import Node

    severity = make_map(tmp_path / "map")
    assert severity[60.0] > 0.6 and min(severity.values()) < 0.2
    bag = tmp_path / "run.mcap"
    rclpy.init(args=["test", "--ros-args", "-p", f"scene_file:={SCENE}", "-p", "real_time:=false",
                     "-p", f"advisory.map_file:={tmp_path / 'map.json'}", "-p", f"recording.path:={bag}"])
    node = node_mod.DrillTwinNode()
    driller = Node("driller")
    cmd = driller.create_publisher(Float64, "/drill_twin/cmd/rpm", node_mod.DATA_QOS)
    try:
        period = node.twin.period_estimate_s
        while node.twin.t < 30.0:
            node._tick()
        ind = node.twin.indicators()
        assert ind.severity > 0.6                        # in stick-slip at 60 rpm
        advice = node.advisory.last
        assert advice is not None and not advice.in_window and severity[advice.rpm] < 0.2
        deadline = time.monotonic() + 20.0                # the driller applies it over DDS
        while node.guard.values_in_effect().get("rpm") != advice.rpm and time.monotonic() < deadline:
            cmd.publish(Float64(data=advice.rpm))
            node._spin_executor.spin_once(timeout_sec=0.05)  # the node keeps its executor (issue 11)
        assert node.guard.values_in_effect().get("rpm") == advice.rpm
        t_apply = node.twin.t
        while node.twin.t < t_apply + 5 * period:        # a few periods (the indicator window: the last 2.5)
            node._tick()
        after = node.twin.indicators()
        assert node.twin.setpoints()["rpm_setpoint"] == pytest.approx(advice.rpm)
        assert after.severity < 0.2 and after.state == "none", after
        assert node.advisory._next_ns is None           # the episode is over: no further advice
    finally:
        driller.destroy_node()
        node.destroy_node()
    msgs = list(open_bag(bag).messages(["/drill_twin/advisory"]))
    assert msgs and all(m.typename == "drill_twin_msgs/msg/Advisory" for m in msgs)
    before = [m.msg for m in msgs if m.publish_time_ns <= int(t_apply * 1e9)]
    last = before[-1]
    assert last.recommended_rpm == advice.rpm and last.current_rpm == pytest.approx(60.0)
    assert last.expected_severity < 0.2 < last.current_severity and "stick-slip" in last.reason
    assert not last.in_window
    # while the oscillation dies out at the new setpoint the node says it is already in the window
    assert all(m.msg.in_window and m.msg.current_rpm == advice.rpm for m in msgs
               if m.publish_time_ns > int(t_apply * 1e9))
    assert msgs[0].publish_time_ns >= int(ind.window_s * 1e9) - 10_000_000   # not during the start-up
