"""Scene loading: units, validation messages (one line naming the key and the problem), CLI exit code 2."""
from __future__ import annotations

import copy
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from drill_twin.errors import ConfigError
from drill_twin.scene import load_scene, scene_from_dict
from drill_twin.scene.units import to_si

ROOT = Path(__file__).resolve().parents[1]
SCENES = sorted((ROOT / "config" / "scenes").glob("*.yaml"))

BASE = {
    "name": "t",
    "well": {"survey": [{"md": 0, "inc": 0, "azi": 0}, {"md": 500, "inc": 0, "azi": 0},
                        {"md": 1000, "inc": 30, "azi": 90}]},
    "hole": [{"type": "cased", "top": 0, "bottom": 400, "diameter": "8.681 in", "friction": 0.2},
             {"type": "open", "top": 400, "bottom": 1000, "diameter": "8.5 in", "friction": 0.3}],
    "string": [{"type": "bit", "length": 0.3, "od": "8.5 in", "mass": 60},
               {"type": "collar", "length": 100, "od": "6.5 in", "id": "2.8125 in"},
               {"type": "drill_pipe", "length": "fill", "od": "5 in", "id": "4.276 in",
                "linear_weight": "19.5 lbf/ft"}],
    "fluid": {"density": "1.2 sg"},
    "operation": {"rpm": 60, "wob": "50 kN"},
}


def scene(**edits):
    """BASE with edits given as dotted paths: scene(**{"string.1.od": "7 in"}); value None deletes."""
    raw = copy.deepcopy(BASE)
    for path, value in edits.items():
        *parents, last = path.split(".")
        node = raw
        for p in parents:
            node = node[int(p)] if isinstance(node, list) else node[p]
        key = int(last) if isinstance(node, list) else last
        if value is None:
            del node[key]
        else:
            node[key] = value
    return raw


def error_of(raw) -> str:
    with pytest.raises(ConfigError) as info:
        scene_from_dict(raw)
    msg = str(info.value)
    assert "\n" not in msg, f"message must be one line: {msg!r}"
    return msg


# ---------------------------------------------------------------------------------------------- units

@pytest.mark.parametrize("text, unit, expected", [
    ("5 in", "m", 0.127),
    ("19.5 lbf/ft", "N/m", 19.5 * 4.4482216152605 / 0.3048),
    ("1.2 sg", "kg/m^3", 1200.0),
    ("10.5 ppg", "kg/m^3", 10.5 * 0.45359237 / 3.785411784e-3),
    ("3 deg/30m", "rad/m", np.radians(3.0) / 30.0),
    ("3 deg/100ft", "rad/m", np.radians(3.0) / 30.48),
    ("3000 ft-lbf", "N*m", 3000 * 0.3048 * 4.4482216152605),
    ("20 klbf", "N", 20000 * 4.4482216152605),
    ("18 m/min", "m/s", 0.3),
    ("120 rpm", "rad/s", 4 * np.pi),
    ("40 t", "N", 40000 * 9.80665),  # a mass where a force is asked: its weight under standard gravity
    ("19.5 ppf", "N/m", 19.5 * 0.45359237 / 0.3048 * 9.80665),
    ("5 %", "dimensionless", 0.05),
    ("1.2", "kg/m^3", 1.2),  # a bare number in a string is taken in the SI unit
])
def test_units_convert_oilfield_quantities_to_si(text, unit, expected):
    assert to_si(text, unit, "k") == pytest.approx(expected, rel=1e-12)


def test_bare_numbers_take_the_plain_unit():
    assert to_si(30, "rad", "k", plain_unit="deg") == pytest.approx(np.radians(30))
    assert to_si(60, "rad/s", "k", plain_unit="rpm") == pytest.approx(2 * np.pi)
    assert to_si(2.5, "m", "k") == 2.5


def test_base_scene_is_valid_and_in_si():
    s = scene_from_dict(BASE)
    assert s.string_length_m == pytest.approx(1000.0)
    assert s.string[2].length_m == pytest.approx(1000.0 - 100.3)
    assert s.string[2].linear_mass_kg_m == pytest.approx(19.5 * 4.4482216152605 / 0.3048 / 9.80665)
    assert s.fluid.density_kg_m3 == pytest.approx(1200.0)
    assert s.operation.rotary_speed_rad_s == pytest.approx(2 * np.pi)
    assert s.well.survey[2, 1] == pytest.approx(np.radians(30))


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_every_shipped_scene_loads(path):
    s = load_scene(path)
    assert s.string_length_m == pytest.approx(s.operation.bit_depth_m)
    assert s.hole[-1].bottom_md_m >= s.operation.bit_depth_m


def test_shipped_scenes_cover_the_profiles():
    kinds = {load_scene(p).well.profile.profile for p in SCENES if load_scene(p).well.profile is not None}
    assert {"vertical", "build_and_hold", "s_shaped", "horizontal"} <= kinds
    assert any(load_scene(p).well.survey is not None for p in SCENES)


# ---------------------------------------------------------------------------------------- bad inputs

def test_unknown_key_top_level():
    msg = error_of(scene(wel={"profile": "vertical"}))
    assert msg.startswith("wel:") and "unknown key" in msg


def test_unknown_key_in_a_section():
    msg = error_of(scene(**{"hole.0.frction": 0.2}))
    assert msg.startswith("hole[0].frction:") and "unknown key" in msg and "friction" in msg


def test_missing_field():
    msg = error_of(scene(**{"string.1.od": None}))
    assert msg == "string[1].od: missing required field"


def test_missing_section():
    msg = error_of(scene(hole=None))
    assert msg == "hole: missing required section"


@pytest.mark.parametrize("edit, key", [
    ({"string.1.od": True}, "string[1].od"),
    ({"string.1.od": [6.5]}, "string[1].od"),
    ({"hole.0.type": 3}, "hole[0].type"),
    ({"operation": "fast"}, "operation"),
    ({"hole": {"type": "open"}}, "hole"),
])
def test_wrong_type(edit, key):
    msg = error_of(scene(**edit))
    assert msg.startswith(f"{key}:") and "expected" in msg


def test_negative_length():
    msg = error_of(scene(**{"string.1.length": "-10 m"}))
    assert msg.startswith("string[1].length:") and "must be positive" in msg and "-10" in msg


def test_md_not_increasing():
    msg = error_of(scene(**{"well.survey.2.md": 400}))
    assert msg.startswith("well.survey[2].md:") and "MD must increase" in msg


@pytest.mark.parametrize("edit, key", [
    ({"well.survey.2.inc": 190}, "well.survey[2].inc"),
    ({"well.survey.2.inc": "-5 deg"}, "well.survey[2].inc"),
])
def test_inclination_outside_0_180(edit, key):
    msg = error_of(scene(**edit))
    assert msg.startswith(f"{key}:") and "between 0 deg and 180 deg" in msg


def test_generator_inclination_outside_0_180():
    raw = scene(well={"profile": "build_and_hold", "kickoff_md": 300, "build_rate": "3 deg/30m",
                      "max_inclination": "200 deg", "total_md": 1000})
    msg = error_of(raw)
    assert msg.startswith("well.max_inclination:") and "180 deg" in msg and "200 deg" in msg


def test_string_longer_than_the_hole():
    msg = error_of(scene(**{"string.2.length": 950}))
    assert msg.startswith("string:") and "longer than the hole" in msg


def test_id_not_smaller_than_od():
    msg = error_of(scene(**{"string.1.id": "6.5 in"}))
    assert msg.startswith("string[1].id:") and "must be smaller than OD" in msg


def test_unknown_unit():
    msg = error_of(scene(**{"string.1.od": "6.5 inchez"}))
    assert msg.startswith("string[1].od:") and "unknown unit" in msg and "inchez" in msg


def test_wrong_dimension():
    msg = error_of(scene(**{"string.1.od": "6.5 kg"}))
    assert msg.startswith("string[1].od:") and "wrong dimension" in msg


def test_bit_depth_below_the_well():
    msg = error_of(scene(**{"operation.bit_depth": 1200}))
    assert msg.startswith("operation.bit_depth:") and "below the well" in msg


def test_hole_sections_must_be_contiguous():
    msg = error_of(scene(**{"hole.1.top": 450}))
    assert msg.startswith("hole[1].top:") and "contiguous" in msg


def test_invalid_yaml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("well: {profile: vertical\nhole: [")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scene(bad)
    with pytest.raises(ConfigError, match="does not exist"):
        load_scene(tmp_path / "nope.yaml")


# ------------------------------------------------------------------------------------------------ CLI

def _cli() -> list[str]:
    exe = shutil.which("drill-twin")
    return [exe] if exe else [sys.executable, "-m", "drill_twin.cli.main"]


@pytest.mark.parametrize("edit, key", [
    ({"string.1.id": "7 in"}, "string[1].id"),
    ({"well.survey.2.inc": 190}, "well.survey[2].inc"),
])
def test_cli_exits_2_with_one_line_and_no_traceback(tmp_path, edit, key):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(scene(**edit)))
    proc = subprocess.run(_cli() + ["td", str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert lines[0].startswith(f"drill-twin td: error: {key}:")


# ------------------------------------------------------------------------------------- format reference

def test_scene_reference_is_generated_from_the_field_tables_and_committed():
    """docs/SCENE_FORMAT.md is what `drill-twin scene --format` prints: regenerate it when a table changes."""
    from drill_twin.scene import model as m
    from drill_twin.scene.reference import scene_reference_markdown

    text = scene_reference_markdown()
    tables = [m.WELL_PROFILE_FIELDS, m.HOLE_FIELDS, m.COMPONENT_FIELDS, m.FLUID_FIELDS, m.OPERATION_FIELDS,
              *m.EXTRA_SECTIONS.values()]
    for fields in tables:
        for f in fields:
            assert f"| `{f.key}` |" in text
    committed = (ROOT / "docs" / "SCENE_FORMAT.md").read_text()
    assert committed.strip().endswith(text.strip()), "run: drill-twin scene --format > docs/SCENE_FORMAT.md"


def test_bare_build_rate_is_in_degrees_per_30_m():
    raw = {"profile": "build_and_hold", "total_md": 1000, "kickoff_md": 500, "build_rate": 3,
           "max_inclination": 60}
    s = scene_from_dict({**copy.deepcopy(BASE), "well": raw})
    assert s.well.profile.build_rate_rad_m == pytest.approx(np.radians(3) / 30)
