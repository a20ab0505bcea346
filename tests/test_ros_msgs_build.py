"""drill-twin ros-msgs: the repair of the wheels' exported include paths (on a copy of the line the Jazzy
wheels ship) is right and idempotent; where the ROS extra is installed a second build is a no-op and the
built messages carry the fields of msg_defs/ (CI builds them from scratch in .ci/run)."""
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy
import pytest

from drill_twin.ros import msgs_build

# the line as the Jazzy wheels ship it (share/std_msgs/cmake/export_std_msgs__rosidl_generator_pyExport.cmake)
SHIPPED = ('  INTERFACE_INCLUDE_DIRECTORIES "/opt/python/cp311-cp311/include/python3.11;'
           '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"\n')


def test_exported_include_paths_are_rewritten_once(tmp_path):
    f = tmp_path / "share" / "std_msgs" / "cmake" / "export_std_msgs__rosidl_generator_pyExport.cmake"
    f.parent.mkdir(parents=True)
    f.write_text("set_target_properties(x PROPERTIES\n" + SHIPPED + ")\n")
    assert msgs_build.fix_exported_include_paths(tmp_path) == [f]
    text = f.read_text()
    assert "/opt/python" not in text
    assert f'"{sysconfig.get_paths()["include"]};{numpy.get_include()}"' in text
    assert msgs_build.fix_exported_include_paths(tmp_path) == []          # idempotent
    assert f.read_text() == text


def test_unsupported_platform_or_missing_wheels_are_one_line_errors(tmp_path, monkeypatch):
    from drill_twin.errors import InputError

    with pytest.raises(InputError, match="pip install -e '.\\[ros\\]'"):
        msgs_build.check_platform(tmp_path)
    monkeypatch.setattr(msgs_build.platform, "machine", lambda: "aarch64")
    with pytest.raises(InputError, match="Linux x86_64 only"):
        msgs_build.check_platform(tmp_path)


def test_second_build_is_a_no_op_and_the_messages_have_our_fields():
    from conftest import rclpy_or_skip

    rclpy_or_skip()
    r = subprocess.run([sys.executable, "-m", "drill_twin.cli.main", "ros-msgs"], capture_output=True, text=True,
                       timeout=300, cwd=str(Path(__file__).resolve().parents[1]))
    assert r.returncode == 0, r.stderr
    assert "is up to date" in r.stdout
    fields = {line.split()[1] for line in (msgs_build.source_dir() / "msg" / "DrillState.msg").read_text().splitlines()
              if line.strip() and not line.startswith("#") and "=" not in line.split("#")[0]}
    code = "from drill_twin_msgs.msg import DrillState; print(' '.join(DrillState.get_fields_and_field_types()))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert set(out.stdout.split()) == fields
