"""Issue 12 regressions: every hostile input found there is one line naming the key, exit 2, never a
traceback, a hang or a memory blow-up; impossible scenes are errors, implausible ones warnings."""
from __future__ import annotations

import copy
import json
import struct
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from drill_twin.cli.main import main
from drill_twin.errors import ConfigError, InputError
from drill_twin.scene import load_scene, scene_from_dict
from drill_twin.scene import input_gate as gate
from drill_twin.scene.plausibility import RULES, SETPOINT_LIMITS, check_setpoint

sys.path.insert(0, str(Path(__file__).parent))
from test_scene import BASE, scene  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TWIN_SCENE = ROOT / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"


def cli(argv, capsys):
    """(exit code, stderr) of the CLI run in-process."""
    rc = main([str(a) for a in argv])
    return rc, capsys.readouterr().err


def one_line_error(rc, err, *needles):
    assert rc == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in lines[0], lines[0]


def write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    return p


# -- scene files: bytes, YAML structure --------------------------------------------------------------------
def test_scene_with_a_non_utf8_byte_names_its_offset(tmp_path, capsys):
    p = write(tmp_path, "s.yaml", b"name: caf\xe9\n")
    one_line_error(*cli(["scene", p], capsys), "not UTF-8", "offset 9", "line 1")


def test_yaml_alias_bomb_is_counted_not_expanded(tmp_path, capsys):
    rows = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for prev, name in zip("abcdefg", "bcdefgh"):
        rows.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    p = write(tmp_path, "bomb.yaml", "\n".join(rows) + "\n")
    assert p.stat().st_size < 2000
    t = time.perf_counter()
    one_line_error(*cli(["scene", p], capsys), "alias bomb")
    assert time.perf_counter() - t < 5


def test_yaml_nested_5000_deep_is_refused_without_recursion_error(tmp_path, capsys):
    p = write(tmp_path, "deep.yaml", "a: " + "[" * 5000 + "]" * 5000 + "\n")
    one_line_error(*cli(["scene", p], capsys), f"nested more than {gate.MAX_DEPTH} levels")


def test_duplicate_yaml_key_is_an_error_naming_the_key(tmp_path, capsys):
    p = write(tmp_path, "dup.yaml", "name: a\nfluid: {density: 1.2 sg}\nfluid: {density: 2 sg}\n")
    one_line_error(*cli(["scene", p], capsys), "duplicate key 'fluid'", "line 3", "first at line 2")
    with pytest.raises(ConfigError, match="duplicate key 'density'"):
        gate.load_yaml("a: {density: 1, density: 2}", "x")


def test_merge_key_override_is_not_a_duplicate():
    assert gate.load_yaml("base: &b {x: 1, y: 2}\nc: {<<: *b, x: 3}\n", "x")["c"] == {"x": 3, "y": 2}


def test_oversized_scene_file_is_refused_before_reading(tmp_path, capsys):
    p = tmp_path / "big.yaml"
    with p.open("wb") as fh:
        fh.truncate(gate.MAX_FILE_BYTES + 1)
    one_line_error(*cli(["scene", p], capsys), "MB, more than")


def test_scene_path_that_is_a_directory(tmp_path, capsys):
    one_line_error(*cli(["scene", tmp_path], capsys), "not a regular file")


# -- values: overflow, powers, commas ----------------------------------------------------------------------
@pytest.mark.parametrize("edit, needle", [
    ({"string.1.od": "1e308 in"}, "string[1].od"),                 # OverflowError before
    ({"operation.wob": "10**400 kN"}, "operation.wob"),            # OverflowError before
    ({"operation.wob": 10 ** 400}, "operation.wob"),
    ({"operation.wob": "1e400 kN"}, "operation.wob"),
    ({"well.survey.2.md": "9**9**9 m"}, "well.survey[2].md"),      # hang before (pint evaluated it)
    ({"fluid.density": "1,15 sg"}, "decimal point"),               # read as 115 sg before
    ({"operation.rpm": "nan"}, "operation.rpm"),
])
def test_overflow_power_and_comma_values_are_one_line(edit, needle):
    t = time.perf_counter()
    with pytest.raises(ConfigError) as exc:
        scene_from_dict(scene(**edit))
    assert needle in str(exc.value) and "\n" not in str(exc.value)
    assert time.perf_counter() - t < 2


def test_total_md_power_tower_does_not_hang(tmp_path, capsys):
    raw = yaml.safe_load(TWIN_SCENE.read_text())
    raw["well"]["total_md"] = "9**9**9 m"
    p = write(tmp_path, "s.yaml", yaml.safe_dump(raw))
    t = time.perf_counter()
    one_line_error(*cli(["scene", p], capsys), "well.total_md", "exponent")
    assert time.perf_counter() - t < 5


def test_small_unit_powers_still_work():
    from drill_twin.scene.units import to_si

    assert to_si("2 kg*m**2", "kg*m^2", "k") == pytest.approx(2.0)
    assert to_si("3 N*s/m^2", "Pa*s", "k") == pytest.approx(3.0)
    with pytest.raises(ConfigError, match="chained powers"):
        to_si("2 m**2**2", "m^4", "k")


# -- plausibility table ------------------------------------------------------------------------------------
@pytest.mark.parametrize("edit, key", [
    ({"fluid.density": "20 sg"}, "fluid.density"),                         # negative hookload before
    ({"string.2.od": "20 in"}, "string[2].od"),                            # 20 in pipe in 8.5 in hole
    ({"string.0.od": "40 in"}, "string[0].od"),                            # 40 in bit
    ({"hole.1.diameter": "1 mm"}, "string[0].od"),                         # 1 mm hole
    ({"well.survey.2.inc": 180}, "well.survey[2].inc"),                    # inclination 180 deg
    ({"string.1.youngs_modulus": 1, "string.1.shear_modulus": 1}, "string[1].youngs_modulus"),  # E = G = 1 Pa
    ({"bit_rock": {"bit_radius": "1e30 m"}}, "out of range"),              # 1e30 m: beyond the gate
    ({"bit_rock": {"bit_radius": "1 m"}}, "bit_rock.bit_radius"),
    ({"model": {"torsional_damping": 0, "axial_damping": 0, "structural_damping": 0}}, "model.torsional_damping"),
])
def test_impossible_scenes_are_errors(edit, key):
    with pytest.raises(ConfigError) as exc:
        scene_from_dict(scene(**edit))
    assert key in str(exc.value)


@pytest.mark.parametrize("edit, rule", [
    ({"fluid.density": 0}, "light_fluid"),
    ({"fluid.density": "3 sg"}, "heavy_mud"),
    ({"operation.wob": "1 GN"}, "high_wob"),
    ({"operation.rpm": 100000}, "high_rpm"),
    ({"string.1.youngs_modulus": "20 GPa"}, "material_moduli"),
])
def test_implausible_scenes_warn_and_strict_makes_them_errors(edit, rule):
    s = scene_from_dict(scene(**edit))
    assert [w.rule for w in s.warnings] == [rule]
    assert "\n" not in s.warnings[0].text()
    with pytest.raises(ConfigError, match="--strict"):
        scene_from_dict(scene(**edit), strict=True)


def test_every_rule_has_a_reason_and_a_level():
    assert len({r.name for r in RULES}) == len(RULES)
    for r in RULES:
        assert r.level in ("error", "warning") and len(r.reason) > 10


# Calibrated scenes carry fitted, effective parameters (a lumped test rig: the calibrated shaft's G and the
# disc's density stand for compliances and inertias the model does not have); they may warn, nothing else.
CALIBRATED_MAY_WARN = {"material_moduli"}


def test_shipped_scenes_are_plausible():
    for p in sorted((ROOT / "config" / "scenes").glob("*.yaml")):
        if "calibrated" in p.stem:
            rules = {w.rule for w in load_scene(p).warnings}
            assert rules <= CALIBRATED_MAY_WARN, (p.name, rules)
        else:
            assert load_scene(p, strict=True).warnings == (), p.name


def test_scene_json_lists_warnings_and_strict_cli_refuses(tmp_path, capsys):
    raw = copy.deepcopy(BASE)
    raw["operation"]["wob"] = "2 MN"
    p = write(tmp_path, "w.yaml", yaml.safe_dump(raw))
    assert main(["scene", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [w["rule"] for w in out["warnings"]] == ["high_wob"]
    one_line_error(*cli(["scene", p, "--strict"], capsys), "operation.wob", "--strict")


# -- resource guards ---------------------------------------------------------------------------------------
def test_station_interval_of_a_micrometre_is_refused_with_the_estimate(tmp_path, capsys):
    raw = yaml.safe_load(TWIN_SCENE.read_text())
    raw["well"]["station_interval"] = "1e-6 m"
    p = write(tmp_path, "s.yaml", yaml.safe_dump(raw))
    t = time.perf_counter()
    one_line_error(*cli(["scene", p], capsys), "well.station_interval", "survey stations", "GiB")
    assert time.perf_counter() - t < 5


def test_millimetre_segments_are_refused_before_allocating():
    from drill_twin.string import discretise

    sc = load_scene(TWIN_SCENE)
    with pytest.raises(ConfigError, match=r"model.segment_length: .* segments need about .*GiB"):
        discretise(sc, 1e-3, 1e-3)


def test_scene_frame_and_lobes_out_of_range(tmp_path):
    for section, key, value in (("solver", "frame", "1e6 s"), ("solver", "frame", "1e-9 s"),
                                ("bit_rock", "lobes", 10 ** 9)):
        raw = yaml.safe_load(TWIN_SCENE.read_text())
        raw[section][key] = value
        with pytest.raises(ConfigError, match=f"{section}.{key}: must be between"):
            scene_from_dict(raw)


def test_simulate_frames_guard_names_the_keys():
    from drill_twin.scene.resource_guard import check_frames

    with pytest.raises(InputError, match=r"frames.*change --duration or solver.frame"):
        check_frames(1e9, 1e-5, what="--duration", keys="--duration or solver.frame")
    assert check_frames(10.0, 0.01, what="--duration", keys="x") == 1000


# -- setpoint limits shared with the node ------------------------------------------------------------------
def test_setpoint_limits_are_the_nodes_defaults():
    from drill_twin.ros.node import DEFAULT_LIMITS

    assert DEFAULT_LIMITS == {"hook_velocity": SETPOINT_LIMITS["hook_velocity_m_s"],
                              "motor_voltage": SETPOINT_LIMITS["motor_voltage_v"],
                              "rpm": SETPOINT_LIMITS["rpm_setpoint"]}
    with pytest.raises(InputError, match="outside the accepted"):
        check_setpoint("rpm_setpoint", 1e300, "bag")
    with pytest.raises(InputError, match="outside the accepted"):
        check_setpoint("hook_velocity_m_s", 50.0, "bag")
    assert check_setpoint("rpm_setpoint", 120.0, "bag") == 120.0


def test_simulate_setpoint_csv_out_of_limits(tmp_path, capsys):
    p = write(tmp_path, "sp.csv", "time_s,rpm_setpoint\n0,60\n5,1e300\n")
    one_line_error(*cli(["simulate", TWIN_SCENE, "--duration", "1", "--setpoints", p], capsys),
                   "line 3", "rpm_setpoint", "outside the accepted")


# -- command-line options ----------------------------------------------------------------------------------
@pytest.mark.parametrize("args, needle", [
    (["--frame", "0"], "--frame"), (["--frame", "nan"], "--frame"), (["--frame", "1e6"], "--frame"),
    (["--frame", "1e-9"], "--frame"), (["--warmup", "nan"], "--warmup"), (["--warmup", "-5"], "--warmup"),
    (["--lowpass", "0"], "--lowpass"), (["--despike", "inf"], "--despike"), (["--window", "nan:3"], "--window"),
    (["--param", "bit_rock.mu_d=nan"], "--param"),
])
def test_replay_options_are_validated(args, needle, tmp_path, capsys):
    one_line_error(*cli(["replay", tmp_path / "none.mcap", "--scene", TWIN_SCENE, *args], capsys), needle)


@pytest.mark.parametrize("args, needle", [
    (["--time-offset", "nan"], "--time-offset"), (["--time-offset", "inf"], "--time-offset"),
    (["--max-time", "nan"], "--max-time"),
])
def test_import_options_are_validated(args, needle, tmp_path, capsys):
    p = write(tmp_path, "a.csv", "time_s,wob_kn\n0,1\n1,2\n")
    one_line_error(*cli(["import", p, "--out", tmp_path / "o.mcap", *args], capsys), needle)


def test_simulate_duration_nan(capsys):
    one_line_error(*cli(["simulate", TWIN_SCENE, "--duration", "nan"], capsys), "--duration")


# -- import: times, output path, nothing deleted -----------------------------------------------------------
@pytest.mark.parametrize("t", ["1e300", "1e12"])
def test_import_huge_time_is_one_line_and_keeps_existing_out(t, tmp_path, capsys):
    p = write(tmp_path, "a.csv", f"time_s,wob_kn\n0,1\n{t},2\n")
    out = write(tmp_path, "keep.mcap", b"precious")
    one_line_error(*cli(["import", p, "--out", out], capsys), "line 3", "beyond what a bag can hold")
    assert out.read_bytes() == b"precious"
    assert not list(tmp_path.glob(".keep.mcap.*"))  # the temporary file is gone too


def test_import_unit_power_tower_in_header_and_option(tmp_path, capsys):
    p = write(tmp_path, "a.csv", "time_s,wob [9**9**9 kN]\n0,1\n1,2\n")
    one_line_error(*cli(["import", p, "--out", tmp_path / "o.mcap"], capsys), "exponent")
    p = write(tmp_path, "b.csv", "time_s,wob_kn\n0,1\n1,2\n")
    one_line_error(*cli(["import", p, "--unit", "wob_kn=9**9**9*kN", "--out", tmp_path / "o.mcap"], capsys),
                   "exponent")


def test_import_out_directory_and_device(tmp_path, capsys):
    p = write(tmp_path, "a.csv", "time_s,wob_kn\n0,1\n1,2\n")
    one_line_error(*cli(["import", p, "--out", tmp_path], capsys), "is a directory")
    one_line_error(*cli(["import", p, "--out", "/dev/null"], capsys), "not a regular file")
    assert Path("/dev/null").exists()


def test_import_full_disk_keeps_the_old_file(tmp_path, capsys, monkeypatch):
    """A write failing with ENOSPC (a full disk) is one line; the existing --out stays as it was."""
    import errno

    from drill_twin.bag import recorder

    p = write(tmp_path, "a.csv", "time_s,wob_kn\n0,1\n1,2\n")
    out = write(tmp_path, "keep.mcap", b"precious")
    real = recorder.BagRecorder.write

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(recorder.BagRecorder, "write", full)
    one_line_error(*cli(["import", p, "--out", out], capsys), "No space left on device")
    assert out.read_bytes() == b"precious"
    monkeypatch.setattr(recorder.BagRecorder, "write", real)
    assert main(["import", str(p), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(b"\x89MCAP")


# -- bags: corrupt chunk -----------------------------------------------------------------------------------
def _bag(path, n=3000):
    from drill_twin.bag.recorder import BagRecorder

    with BagRecorder(path, flush_period_s=None, chunk_size=16 * 1024) as rec:
        rec.add_topic("/a", "std_msgs/msg/Float64")
        for i in range(n):
            rec.write("/a", {"data": float(np.sin(i))}, i * 10_000_000, i * 10_000_000)
    return path


def _chunks(data):
    pos, out = 8, []
    while pos < len(data):
        op = data[pos]
        (ln,) = struct.unpack_from("<Q", data, pos + 1)
        if op == 0x06:
            out.append((pos, ln))
        if op == 0x02:
            break
        pos += 9 + ln
    return out


@pytest.mark.parametrize("where", ["compressed", "crc"])
def test_flipped_byte_in_a_zstd_chunk_is_reported_with_offset_and_skipped(where, tmp_path):
    from drill_twin.bag.reader import BagReader

    path = _bag(tmp_path / "b.mcap")
    data = bytearray(path.read_bytes())
    chunks = _chunks(data)
    assert len(chunks) >= 3
    pos, ln = chunks[1]
    data[pos + 9 + (ln - 40 if where == "compressed" else 8 * 3)] ^= 0xFF
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match=f"corrupt chunk at byte {pos}"):
        BagReader(bad, allow_truncated=False)
    r = BagReader(bad, allow_truncated=True)
    assert r.corrupt_chunks[0][0] == pos
    assert 0 < r.message_count < 3000
    assert any(f"byte {pos}" in w for w in r.warnings)
    t, v = r.series("/a")
    assert np.all(np.diff(t) > 0)


def test_broken_pipe_is_silent(tmp_path):
    import subprocess

    scene = ROOT / "config" / "scenes" / "vertical.yaml"
    code = f"import sys; from drill_twin.cli.main import main; sys.exit(main(['td', '{scene}', '--json']))"
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            cwd=ROOT, env={**__import__("os").environ, "PYTHONPATH": str(ROOT)})
    proc.stdout.read(10)
    proc.stdout.close()  # `td --json | head -c 10`
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err, err


@pytest.mark.parametrize("topic, value, name", [("/drill_twin/cmd/rpm", 1e300, "rpm_setpoint"),
                                                ("/drill_twin/cmd/hook_velocity", 50.0, "hook_velocity_m_s")])
def test_replayed_bag_setpoints_are_held_to_the_node_limits(topic, value, name, tmp_path, capsys):
    from drill_twin.bag.recorder import BagRecorder

    path = tmp_path / "sp.mcap"
    with BagRecorder(path, flush_period_s=None) as rec:
        for t in (topic, "/drill_twin/measured/bit_rpm"):
            rec.add_topic(t, "std_msgs/msg/Float64")
        for i in range(200):
            ns = i * 10_000_000
            rec.write("/drill_twin/measured/bit_rpm", {"data": 60.0}, ns, ns)
            if i in (0, 100):
                rec.write(topic, {"data": value if i == 100 else 1.0}, ns, ns)
    one_line_error(*cli(["replay", path, "--scene", TWIN_SCENE], capsys), topic, name, "outside the accepted")
