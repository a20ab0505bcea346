"""drill_twin.ros.middleware: rclpy and the message packages are imported separately, and what is missing is
said exactly; DRILL_TWIN_MIDDLEWARE forces either side, `rclpy` never falls back silently. A package is
made missing by a shadow package earlier on PYTHONPATH whose import fails, as a missing one does."""
import json
import os
import subprocess
import sys

CODE = ("import json; from drill_twin.ros import middleware as m; "
        "print(json.dumps({'name': m.NAME, 'reason': m.REASON, 'error': m.ERROR, 'warning': m.WARNING, "
        "'description': m.DESCRIPTION, 'node_base': m.Node.__module__}))")


def choose(tmp_path, choice=None, hide=()):
    shadow = tmp_path / "shadow"
    for pkg in hide:
        (shadow / pkg).mkdir(parents=True, exist_ok=True)
        (shadow / pkg / "__init__.py").write_text(f"raise ModuleNotFoundError(\"No module named '{pkg}'\", name='{pkg}')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(shadow), os.environ.get("PYTHONPATH", "")]))
    env.pop("DRILL_TWIN_MIDDLEWARE", None)
    if choice is not None:
        env["DRILL_TWIN_MIDDLEWARE"] = choice
    r = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_without_rclpy_the_node_says_so_and_uses_the_fallback(tmp_path):
    m = choose(tmp_path, hide=("rclpy",))
    assert m["name"] == "fallback" and m["reason"] == "rclpy did not import (No module named 'rclpy')"
    assert m["description"] == "the drill_twin DDS layer over Cyclone DDS (rclpy did not import (No module named 'rclpy'))"
    assert m["error"] == "" and m["warning"] == "" and m["node_base"].startswith("drill_twin.ros.rclpy_compat")


def test_forced_fallback_even_with_rclpy_installed(tmp_path):
    m = choose(tmp_path, "fallback")
    assert m["name"] == "fallback" and m["reason"] == "DRILL_TWIN_MIDDLEWARE=fallback" and m["error"] == ""


def test_bad_choice_is_an_error(tmp_path):
    assert choose(tmp_path, "zenoh")["error"] == "DRILL_TWIN_MIDDLEWARE='zenoh' is not one of auto, rclpy, fallback"


def test_forced_rclpy_without_it_is_an_error_not_a_fallback(tmp_path):
    m = choose(tmp_path, "rclpy", hide=("rclpy",))
    assert m["error"] == "DRILL_TWIN_MIDDLEWARE=rclpy but rclpy did not import (No module named 'rclpy')"


def test_node_exits_2_with_that_error(tmp_path):
    shadow = tmp_path / "shadow" / "rclpy"
    shadow.mkdir(parents=True)
    (shadow / "__init__.py").write_text("raise ModuleNotFoundError(\"No module named 'rclpy'\", name='rclpy')\n")
    env = dict(os.environ, DRILL_TWIN_MIDDLEWARE="rclpy",
               PYTHONPATH=os.pathsep.join([str(tmp_path / "shadow"), os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run([sys.executable, "-m", "drill_twin.ros.node"], capture_output=True, text=True, env=env,
                       timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == ("drill_twin_node: error: DRILL_TWIN_MIDDLEWARE=rclpy but rclpy did not import "
                                "(No module named 'rclpy')")


def test_rclpy_without_drill_twin_msgs_runs_on_the_fallback_and_warns(tmp_path):
    from conftest import rclpy_or_skip

    rclpy_or_skip()
    m = choose(tmp_path, hide=("drill_twin_msgs",))
    assert m["name"] == "fallback"
    assert m["reason"] == ("rclpy imported but the message package drill_twin_msgs did not (No module named "
                           "'drill_twin_msgs'); build it with `drill-twin ros-msgs`")
    assert m["warning"] == m["reason"] + ": the node runs on the drill_twin DDS layer instead (no parameter " \
                                         "services, no /rosout)"
    forced = choose(tmp_path, "rclpy", hide=("drill_twin_msgs",))
    assert forced["error"] == "DRILL_TWIN_MIDDLEWARE=rclpy but " + m["reason"]


def test_with_rclpy_and_the_messages_auto_is_rclpy(tmp_path):
    from conftest import rclpy_or_skip

    rclpy_or_skip()
    m = choose(tmp_path)
    assert m["name"] == "rclpy" and m["reason"] == "" and m["node_base"].startswith("rclpy.")
