"""The fallback layer agrees with rcl where it used to differ: parameter files and -p values with a list of
mixed types (rcl rejects them), `[]` (rcl: not set), `~` and `null` (rcl: the strings), `1e3` (a double),
an empty value (an error); the node turns a not-set parameter into a one-line error; type hashes treat
`char` as uint8 as rosidl does. References: rcl itself (real rclpy in a subprocess, where the ROS extra is
installed) and the hashes rosidl_generator_type_description wrote into the Jazzy wheels (the three pinned
below are copied from share/rmw_dds_common/msg/*.json and share/std_msgs/msg/Char.json of those wheels;
where the wheels are installed every hash they ship is compared)."""
import glob
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from drill_twin import interfaces
from drill_twin.errors import ConfigError
from drill_twin.ros import rclpy_compat as rclpy

PROCS = Path(__file__).parent / "ros_procs"
SCENE = PROCS / "short_scene.yaml"
CASES = {   # name: (params file body under ros__parameters, or a -p value; what rcl does)
    "mixed_list": ("a: [-300, 300.0]", None),
    "empty_list": ("a: []", {"a": ["NOT_SET", None]}),
    "tilde": ("b: ~", {"b": ["STRING", "~"]}),
    "null": ("b: null", {"b": ["STRING", "null"]}),
    "exponent": ("c: 1e3", {"c": ["DOUBLE", 1000.0]}),
    "int_list": ("c: [1, 2]", {"c": ["INTEGER_ARRAY", [1, 2]]}),
    "yes": ("d: yes", {"d": ["BOOL", True]}),
    "no_value": ("b:", None),
}


def run_layer(which: str, arg_lists: list[list[str]], tmp_path: Path) -> list[dict]:
    """What `which` makes of each argument list (one helper process for all of them)."""
    cases = tmp_path / "cases.json"
    cases.write_text(json.dumps(arg_lists))
    env = dict(os.environ, ROS_DOMAIN_ID="231", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    r = subprocess.run([sys.executable, str(PROCS / "rcl_params.py"), which, str(cases)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def expected(case):
    return {"error": True} if CASES[case][1] is None else {"overrides": CASES[case][1]}


def arg_lists(tmp_path: Path):
    """[(case, what, ros args)] for every case as a params file and (but the empty value) as -p."""
    out = []
    for case, (body, _) in CASES.items():
        path = tmp_path / f"{case}.yaml"
        path.write_text(f"/drill_twin:\n  ros__parameters:\n    {body}\n")
        out.append((case, "params file", ["--params-file", str(path)]))
        if case != "no_value":
            name, _, value = body.partition(": ")
            out.append((case, "-p", ["-p", f"{name}:={value.replace(' ', '')}"]))
    return out


@pytest.mark.parametrize("which", ["fallback", "rclpy"])
def test_params_files_and_p_values_read_as_rcl_reads_them(which, tmp_path):
    """fallback: against rcl's behaviour in CASES; rclpy: rcl itself, so CASES is checked at the source."""
    if which == "rclpy":
        from conftest import rclpy_or_skip

        rclpy_or_skip()
    cases = arg_lists(tmp_path)
    got = run_layer(which, [a for _, _, a in cases], tmp_path)
    wrong = [(case, what, g, expected(case)) for (case, what, _), g in zip(cases, got) if g != expected(case)]
    assert not wrong, wrong


def _file(tmp_path, body):
    path = tmp_path / "p.yaml"
    path.write_text(f"/drill_twin:\n  ros__parameters:\n    {body}\n")
    return path


def test_mixed_list_in_a_params_file_is_a_one_line_error_at_init(tmp_path):
    path = _file(tmp_path, "limits:\n      rpm: [-300, 300.0]")
    with pytest.raises(ConfigError, match="sequence should be of same type"):
        rclpy.init(args=["t", "--ros-args", "--params-file", str(path)], signal_handler_options=False)
    rclpy.try_shutdown()


def run_node(middleware, path):
    env = dict(os.environ, DRILL_TWIN_MIDDLEWARE=middleware, ROS_DOMAIN_ID="230",
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([sys.executable, "-m", "drill_twin.ros.node", "--ros-args", "--params-file", str(path),
                           "-p", f"scene_file:={SCENE}"], capture_output=True, text=True, env=env, timeout=120)


@pytest.mark.parametrize("middleware", ["fallback", "rclpy"])
def test_node_stops_with_one_line_on_a_mixed_list(middleware, tmp_path):
    if middleware == "rclpy":
        from conftest import rclpy_or_skip

        rclpy_or_skip()
    r = run_node(middleware, _file(tmp_path, "limits:\n      rpm: [-300, 300.0]"))
    assert r.returncode == 2 and "Traceback" not in r.stdout + r.stderr
    err = [line for line in r.stderr.splitlines() if line.startswith("drill_twin_node: error: ")]
    assert len(err) == 1 and "ame type" in err[0], r.stderr     # rcl: "Sequence should be of same type"


@pytest.mark.parametrize("middleware", ["fallback", "rclpy"])
def test_node_says_in_one_line_that_an_empty_list_leaves_a_parameter_unset(middleware, tmp_path):
    if middleware == "rclpy":
        from conftest import rclpy_or_skip

        rclpy_or_skip()
    path = _file(tmp_path, "limits:\n      rpm: []")
    env = dict(os.environ, DRILL_TWIN_MIDDLEWARE=middleware, ROS_DOMAIN_ID="230",
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    r = subprocess.run([sys.executable, "-m", "drill_twin.ros.node", "--ros-args", "--params-file", str(path),
                        "-p", f"scene_file:={SCENE}"], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "error: limits.rpm: not set: an empty list [] gives no value" in r.stderr
    assert "Traceback" not in r.stdout + r.stderr


# hashes rosidl_generator_type_description wrote into the Jazzy wheels (types holding `char`)
ROS_HASHES = {
    "rmw_dds_common/msg/Gid": "RIHS01_ab6f21cfbb0a6dbb837161e1110c2051a2850ed9f9c53944d7115d9bcebedf71",
    "rmw_dds_common/msg/ParticipantEntitiesInfo":
        "RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e",
    "std_msgs/msg/Char": "RIHS01_3ad2d04dd29ba19d04b16659afa3ccaedd691914b02a64e82e252f2fa6a586a9",
}


@pytest.mark.parametrize("typename", list(ROS_HASHES))
def test_type_hash_of_char_types_is_the_one_ros_gives(typename):
    assert interfaces.type_hash(typename) == ROS_HASHES[typename]


def test_type_hashes_equal_every_hash_the_installed_ros_wheels_ship():
    files = glob.glob(f"{sys.prefix}/share/*/msg/*.json")
    if not files:
        from conftest import rclpy_or_skip

        rclpy_or_skip()
        pytest.skip("no rosidl type description files under sys.prefix/share")
    compared, wrong = 0, []
    for f in files:
        for h in json.loads(Path(f).read_text()).get("type_hashes", []):
            try:
                ours = interfaces.type_hash(h["type_name"])
            except Exception:  # noqa: BLE001 - a type the typestore does not hold
                continue
            compared += 1
            if ours != h["hash_string"]:
                wrong.append(h["type_name"])
    assert compared > 100 and not wrong, wrong
