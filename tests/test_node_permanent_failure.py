"""Issue 12, node: a solver that fails every frame makes the overall diagnostics ERROR with the reason
(pacing no longer says OK), outputs are flagged invalid, SUNDIALS' stderr lines are throttled and
counted; a signal during start-up exits with one line."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drill_twin.errors import SolverError

sys.path.insert(0, str(Path(__file__).parent))
from test_node_inprocess import SCENE, make_node, ros_env  # noqa: E402,F401

REPO = Path(__file__).resolve().parents[1]
LINE = b"[WARNING][rank 0][cvode.c:1516][CVode] Internal t = 0.1 and h = 4.9e-18 are such that t + h = t\n"


def test_permanent_failure_is_error_with_reason_and_outputs_flagged(ros_env):  # noqa: F811
    node = make_node("-p", "real_time:=false", "-p", "throttle_solver_stderr:=false")
    published = []
    node._publish_outputs = lambda out, ns: published.append(ns)
    twin = node.twin

    def advance(dt, sp=None):
        raise SolverError(f"t={twin.t:.6g} s: CVODE/IDA flag -4: convergence test failed repeatedly")
    twin.advance = advance
    try:
        n = int(round(1.5 / node.period_s))
        for _ in range(n):
            node._tick()
        assert published == []
        diag = node.diagnostics(node.stepper.sim_ns)
        status = {s.name.split(": ")[1]: s for s in diag.status}
        assert max(s.level for s in diag.status) == 2
        assert status["pacing"].level == 2 and "no measurements published" in status["pacing"].message
        assert "convergence test failed" in status["pacing"].message
        assert status["solver"].level == 2 and status["solver"].message.startswith("permanent failure")
        vals = {kv.key: kv.value for kv in status["pacing"].values}
        assert vals["outputs_valid"] == "False" and float(vals["seconds_without_output"]) >= 1.0
    finally:
        node.destroy_node()


def test_sundials_lines_are_throttled_and_counted(tmp_path):
    """A child process prints 300 SUNDIALS lines on fd 2 (as C code does) and 2 other lines: the other
    lines pass, at most 2 SUNDIALS lines are forwarded, all 300 are counted."""
    code = f"""
import os, sys, time
from drill_twin.ros.stderr_capture import StderrThrottle
th = StderrThrottle(period_s=10.0).start()
os.write(2, b"plain line one\\n")
for _ in range(300):
    os.write(2, {LINE!r})
os.write(2, b"plain line two\\n")
time.sleep(0.5)
st = th.status()
th.stop()
print(st["sundials_messages"], st["sundials_last"][:9])
print("python stderr still works", file=sys.stderr)
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         env={**os.environ, "PYTHONPATH": str(REPO)})
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["300", "[WARNING]"]
    err = res.stderr.splitlines()
    assert "plain line one" in err and "plain line two" in err and "python stderr still works" in err
    assert sum("[CVode]" in line for line in err) <= 2


@pytest.mark.parametrize("after_s", [0.8, 3.0])  # while importing / while building the twin
def test_sigint_during_start_up_is_one_line(after_s, tmp_path):
    code = ("import sys; from drill_twin.ros.node_main import main; "
            f"sys.exit(main(['n', '--ros-args', '-p', 'scene_file:={SCENE}', '-p', 'real_time:=false']))")
    env = {**os.environ, "PYTHONPATH": str(REPO), "ROS_DOMAIN_ID": "187",
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    env.pop("CYCLONEDDS_URI", None)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, text=True)
    time.sleep(after_s)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if line.strip()]
    if not any("states, step" in line for line in lines):  # still starting up when the signal came
        assert len(lines) <= 1 and proc.returncode == 0, err


ROGUE = """
import time
from drill_twin.ros import rclpy_compat as rclpy
from drill_twin.ros.rclpy_compat.msg import message_class
from drill_twin.ros.rclpy_compat.node import Node
rclpy.init()
node = Node("rogue")
String = message_class("std_msgs/msg/String")
pub = node.create_publisher(String, "/drill_twin/cmd/rpm", 10)
for _ in range(300):
    pub.publish(String(data="120"))
    time.sleep(0.05)
"""


def test_wrong_type_publisher_on_a_command_topic_is_counted(ros_env):  # noqa: F811
    node = make_node("-p", "real_time:=false", "-p", "throttle_solver_stderr:=false")
    proc = subprocess.Popen([sys.executable, "-c", ROGUE], env={**os.environ, "PYTHONPATH": str(REPO)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        vals, inputs = {}, None
        for _ in range(150):
            diag = node.diagnostics(node.stepper.sim_ns)
            (inputs,) = [s for s in diag.status if s.name == "drill_twin: inputs"]
            vals = {kv.key: kv.value for kv in inputs.values}
            if vals["rpm.wrong_type_publishers"] == "1":
                break
            time.sleep(0.1)
        assert vals["rpm.wrong_type_publishers"] == "1" and vals["hook_velocity.wrong_type_publishers"] == "0"
        assert inputs.level == 1 and "std_msgs/msg/String" in inputs.message
    finally:
        proc.kill()
        proc.wait()
        node.destroy_node()
