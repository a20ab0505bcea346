"""Read a YAML scene, convert units to SI and validate it; every mistake is one ConfigError line."""
from __future__ import annotations

import dataclasses
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from drill_twin.errors import ConfigError
from drill_twin.scene import model as m
from drill_twin.scene.input_gate import load_yaml_file
from drill_twin.scene.plausibility import enforce
from drill_twin.scene.resource_guard import check_stations
from drill_twin.scene.schema import read_section

TOP_LEVEL = ("name", "well", "hole", "string", "fluid", "operation")


def read_scene_yaml(path: str | Path):
    """The parsed YAML of a scene file (not yet validated); one-line errors for a missing or broken file."""
    return load_yaml_file(path, "scene file")


def load_scene(path: str | Path, strict: bool | None = None) -> m.Scene:
    """Load and validate a scene file."""
    return scene_from_dict(read_scene_yaml(path), source=str(path), strict=strict)


def scene_from_dict(raw, source: str = "", strict: bool | None = None) -> m.Scene:
    """Validate an already parsed scene mapping (what load_scene reads from YAML), then check its
    plausibility (scene.plausibility): errors raise, warnings are kept in `scene.warnings` (with `strict`,
    default the CLI's --strict, they raise too)."""
    if not isinstance(raw, dict):
        raise ConfigError("", "a scene must be a YAML mapping with keys " + ", ".join(TOP_LEVEL))
    allowed = set(TOP_LEVEL) | set(m.EXTRA_SECTIONS)
    for key in raw:
        if key not in allowed:
            raise ConfigError(str(key), f"unknown key (known keys: {', '.join(sorted(allowed))})")
    for key in ("well", "hole", "string"):
        if key not in raw:
            raise ConfigError(key, "missing required section")
    name = raw.get("name", Path(source).stem if source else "scene")
    if not isinstance(name, str):
        raise ConfigError("name", f"expected text, got {name!r}")

    well = _read_well(raw["well"])
    total_md = well.total_md_m
    operation = m.Operation(**read_section(raw.get("operation"), m.OPERATION_FIELDS, "operation"))
    if operation.bit_depth_m is None:
        operation = m.Operation(**{**operation.__dict__, "bit_depth_m": total_md})
    if operation.bit_depth_m > total_md + 1e-9:
        raise ConfigError(
            "operation.bit_depth", f"bit depth {operation.bit_depth_m:g} m is below the well's total MD {total_md:g} m"
        )
    hole = _read_hole(raw["hole"], total_md, operation.bit_depth_m)
    string = _read_string(raw["string"], operation.bit_depth_m)
    fluid = m.Fluid(**read_section(raw.get("fluid"), m.FLUID_FIELDS, "fluid"))
    sections = {
        sec: SimpleNamespace(**read_section(raw.get(sec), fields, sec)) for sec, fields in m.EXTRA_SECTIONS.items()
    }
    scene = m.Scene(name, well, hole, string, fluid, operation, sections, source)
    warnings = enforce(scene, strict)
    return dataclasses.replace(scene, warnings=tuple(warnings)) if warnings else scene


def _read_well(raw) -> m.WellSpec:
    if not isinstance(raw, dict):
        raise ConfigError("well", "expected a mapping with `survey:` stations or a `profile:` generator")
    if "survey" in raw:
        extra = set(raw) - {"survey"}
        if extra:
            raise ConfigError(f"well.{sorted(extra)[0]}", "unknown key next to `survey` (a survey takes no generator keys)")
        return m.WellSpec(_read_survey(raw["survey"]), None)
    if "profile" not in raw:
        raise ConfigError("well", "give either `survey:` stations or a `profile:` generator")
    p = SimpleNamespace(**read_section(raw, m.WELL_PROFILE_FIELDS, "well"))
    check_stations(p.total_md_m, p.station_interval_m)
    if p.profile != "vertical":
        if p.build_rate_rad_m <= 0:
            raise ConfigError("well.build_rate", f"profile {p.profile} needs a positive build rate")
        if p.profile == "horizontal" and "max_inclination" not in raw:
            p.max_inclination_rad = np.pi / 2
        if p.max_inclination_rad <= 0:
            raise ConfigError("well.max_inclination", f"profile {p.profile} needs a positive maximum inclination")
        if p.kickoff_md_m >= p.total_md_m:
            raise ConfigError("well.kickoff_md", "kick-off must lie above the total MD")
    if p.profile == "s_shaped":
        if p.drop_rate_rad_m <= 0:
            raise ConfigError("well.drop_rate", "profile s_shaped needs a positive drop rate")
        if p.final_inclination_rad >= p.max_inclination_rad:
            raise ConfigError("well.final_inclination", "must be below max_inclination for an s_shaped well")
    return m.WellSpec(None, p)


def _read_survey(raw) -> np.ndarray:
    if not isinstance(raw, list) or len(raw) < 2:
        raise ConfigError("well.survey", "expected a list of at least two stations {md, inc, azi}")
    rows = []
    for i, st in enumerate(raw):
        where = f"well.survey[{i}]"
        if isinstance(st, (list, tuple)):
            if len(st) != 3:
                raise ConfigError(where, f"a station is [md, inc, azi], got {len(st)} values")
            st = dict(zip(("md", "inc", "azi"), st))
        vals = read_section(st, m.SURVEY_STATION_FIELDS, where)
        rows.append((vals["md_m"], vals["inc_rad"], vals["azi_rad"]))
    survey = np.array(rows, dtype=float)
    if survey[0, 0] != 0.0:
        raise ConfigError("well.survey[0].md", f"the first station must be at the surface (MD 0), got {survey[0, 0]:g} m")
    bad = np.nonzero(np.diff(survey[:, 0]) <= 0)[0]
    if bad.size:
        i = int(bad[0]) + 1
        raise ConfigError(f"well.survey[{i}].md", f"MD must increase: {survey[i, 0]:g} m after {survey[i - 1, 0]:g} m")
    return survey


def _read_hole(raw, total_md: float, bit_depth: float) -> tuple[m.HoleSection, ...]:
    if not isinstance(raw, list) or not raw:
        raise ConfigError("hole", "expected a list of hole sections (cased and open hole) from the surface down")
    sections = []
    for i, item in enumerate(raw):
        vals = read_section(item, m.HOLE_FIELDS, f"hole[{i}]")
        if vals["static_friction"] is None:
            vals["static_friction"] = vals["friction"]
        sec = m.HoleSection(**vals)
        if sec.bottom_md_m <= sec.top_md_m:
            raise ConfigError(f"hole[{i}].bottom", f"bottom {sec.bottom_md_m:g} m must lie below top {sec.top_md_m:g} m")
        expected_top = sections[-1].bottom_md_m if sections else 0.0
        if abs(sec.top_md_m - expected_top) > 1e-6:
            raise ConfigError(f"hole[{i}].top", f"sections must be contiguous: expected top {expected_top:g} m, got {sec.top_md_m:g} m")
        sections.append(sec)
    if sections[-1].bottom_md_m < bit_depth - 1e-6:
        raise ConfigError(f"hole[{len(sections) - 1}].bottom", f"hole ends at {sections[-1].bottom_md_m:g} m, above the bit at {bit_depth:g} m")
    if sections[-1].bottom_md_m > total_md + 1e-6:
        raise ConfigError(f"hole[{len(sections) - 1}].bottom", f"hole section goes below the well's total MD {total_md:g} m")
    return tuple(sections)


def _read_string(raw, bit_depth: float) -> tuple[m.Component, ...]:
    if not isinstance(raw, list) or not raw:
        raise ConfigError("string", "expected a list of components from the bit up")
    fill_index = None
    parsed = []
    for i, item in enumerate(raw):
        where = f"string[{i}]"
        if not isinstance(item, dict):
            raise ConfigError(where, "expected a mapping {type, length, od, id, ...}")
        item = dict(item)
        if item.get("length") == "fill":
            if i != len(raw) - 1:
                raise ConfigError(f"{where}.length", "`fill` is allowed only on the top component")
            fill_index = i
            item["length"] = 1.0
        vals = read_section(item, m.COMPONENT_FIELDS, where)
        if vals["kind"] == "bit" and i != 0:
            raise ConfigError(f"{where}.type", "the bit must be the first component (the string is listed from the bit up)")
        if vals["id_m"] >= vals["od_m"]:
            raise ConfigError(f"{where}.id", f"ID {vals['id_m']:g} m must be smaller than OD {vals['od_m']:g} m")
        tj = vals["tool_joint_od_m"]
        if tj is not None and tj < vals["od_m"]:
            raise ConfigError(f"{where}.tool_joint_od", "tool-joint OD must not be smaller than the pipe OD")
        parsed.append((where, vals))
    if fill_index is not None:
        rest = bit_depth - sum(v["length_m"] for _, v in parsed[:-1])
        if rest <= 0:
            raise ConfigError(f"string[{fill_index}].length", f"nothing left to fill: the items below already reach {bit_depth - rest:g} m")
        parsed[-1][1]["length_m"] = rest
    total = sum(v["length_m"] for _, v in parsed)
    if total > bit_depth + 1e-6:
        raise ConfigError("string", f"string is {total:g} m long, longer than the hole to the bit ({bit_depth:g} m)")
    if total < bit_depth - 1e-6:
        raise ConfigError("string", f"string is {total:g} m long but the bit is at {bit_depth:g} m: lengthen the top item or give it `length: fill`")
    return tuple(_component(where, v) for where, v in parsed)


def _component(where: str, v: dict) -> m.Component:
    area = np.pi / 4.0 * (v["od_m"] ** 2 - v["id_m"] ** 2)
    given = [k for k in ("linear_weight_n_m", "linear_mass_kg_m", "mass_kg") if v[k] is not None]
    if len(given) > 1:
        raise ConfigError(where, f"give only one of linear_weight, linear_mass, mass (got {', '.join(given)})")
    if v["linear_weight_n_m"] is not None:
        linear_mass = v["linear_weight_n_m"] / m.G_ACCEL
    elif v["linear_mass_kg_m"] is not None:
        linear_mass = v["linear_mass_kg_m"]
    elif v["mass_kg"] is not None:
        linear_mass = v["mass_kg"] / v["length_m"]
    else:
        linear_mass = v["density_kg_m3"] * area
        if v["tool_joint_od_m"] is not None:
            tj_extra = np.pi / 4.0 * (v["tool_joint_od_m"] ** 2 - v["od_m"] ** 2) * v["density_kg_m3"]
            linear_mass += tj_extra * v["tool_joint_length_m"] / v["joint_length_m"]
    return m.Component(
        kind=v["kind"], name=v["name"] or v["kind"], length_m=v["length_m"], od_m=v["od_m"], id_m=v["id_m"],
        linear_mass_kg_m=float(linear_mass), density_kg_m3=v["density_kg_m3"], youngs_modulus_pa=v["youngs_modulus_pa"],
        shear_modulus_pa=v["shear_modulus_pa"], tool_joint_od_m=v["tool_joint_od_m"],
        tool_joint_length_m=v["tool_joint_length_m"], joint_length_m=v["joint_length_m"],
        lumped_mass_kg=v["mass_kg"], segment_length_m=v["segment_length_m"],
    )


__all__ = ["load_scene", "read_scene_yaml", "scene_from_dict"]
