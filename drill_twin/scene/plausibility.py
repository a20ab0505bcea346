"""Plausibility of a validated scene, from one table: each `Rule` row is a check with its level and its reason.

`error` rows are physically impossible scenes (a pipe larger than the hole it is in, mud denser than steel,
a dynamic twin with no damping at all, an inclination no well is drilled at); `warning` rows are possible
but implausible (a 20 kN*m bit torque is fine, 100 000 rpm is not) and become errors with `--strict`.
Setpoint limits (`SETPOINT_LIMITS`) are the same table the node's input guard uses by default, so that
simulate, replay and the node accept the same commands.
"""
from __future__ import annotations

import contextvars
import math
from dataclasses import dataclass
from typing import Callable

from drill_twin.errors import ConfigError, InputError

STEEL_DENSITY = 7850.0
SHORT_PART_M = 0.5  # a string part this short may carry a modelling G (a rigid disc made compliant, a coupling)
INCH = 0.0254

# Accepted [min, max] of each commanded setpoint (SI but rpm): shared by the node's input guard defaults,
# `simulate --setpoints` and `replay`.
SETPOINT_LIMITS = {
    "hook_velocity_m_s": (-2.0, 2.0),
    "motor_voltage_v": (-1000.0, 1000.0),
    "rpm_setpoint": (-300.0, 300.0),
    "surface_rpm": (-300.0, 300.0),
    "wob_n": (-1.0e5, 2.0e6),  # a measured WOB imposed at the bit in replay (sensor offsets may read < 0)
}


@dataclass(frozen=True)
class Finding:
    rule: str
    level: str  # "error" or "warning"
    key: str
    message: str

    def text(self) -> str:
        return f"{self.key}: {self.message}" if self.key else self.message

    def as_dict(self) -> dict:
        return {"rule": self.rule, "level": self.level, "key": self.key, "message": self.message}


@dataclass(frozen=True)
class Rule:
    name: str
    level: str
    check: Callable  # scene -> iterable of (key, message)
    reason: str


# -- helpers ---------------------------------------------------------------------------------------------
def _spans(scene):
    """(index, component, top MD, bottom MD) of each string component (listed from the bit up)."""
    bottom = scene.operation.bit_depth_m
    for i, c in enumerate(scene.string):
        top = bottom - c.length_m
        yield i, c, top, bottom
        bottom = top


def _hole_at(scene, top, bottom):
    """Smallest hole diameter (and its section index) over MD [top, bottom]."""
    best = None
    for j, h in enumerate(scene.hole):
        if h.bottom_md_m > top and h.top_md_m < bottom:
            if best is None or h.diameter_m < best[1]:
                best = (j, h.diameter_m)
    return best


def _fmt_in(x):
    return f"{x / INCH:.4g} in"


def _larger_than_hole(scene):
    for i, c, top, bottom in _spans(scene):
        hole = _hole_at(scene, top, bottom)
        if hole is None:
            continue
        j, d = hole
        for what, key, size in (("OD", "od", c.od_m), ("tool-joint OD", "tool_joint_od", c.tool_joint_od_m)):
            if size is not None and size > d * (1 + 1e-9):
                yield (f"string[{i}].{key}", f"{c.name} {what} {_fmt_in(size)} is larger than the hole "
                                             f"hole[{j}] ({_fmt_in(d)}) it runs in")


def _bit_radius(scene):
    br = getattr(scene.sections.get("bit_rock"), "bit_radius_m", None)
    if br is None:
        return
    hole = _hole_at(scene, scene.operation.bit_depth_m - 1e-6, scene.operation.bit_depth_m)
    if hole is not None and 2 * br > hole[1] * (1 + 1e-9):
        yield ("bit_rock.bit_radius", f"bit radius {br:g} m is larger than the hole radius {hole[1] / 2:g} m")


def _mud_denser_than_steel(scene):
    rho = scene.fluid.density_kg_m3
    densest = max(c.density_kg_m3 for c in scene.string)
    if rho > max(STEEL_DENSITY, densest) * (1 + 1e-9):  # as dense as steel (weightless) is a test case
        yield ("fluid.density", f"{rho / 1000:g} sg is denser than the steel string ({densest / 1000:g} sg): "
                                "the string would float")


def _mud_heavy(scene):
    rho = scene.fluid.density_kg_m3
    if 2600.0 < rho <= max(STEEL_DENSITY, max(c.density_kg_m3 for c in scene.string)) * (1 + 1e-9):
        yield ("fluid.density", f"{rho / 1000:g} sg is heavier than any drilling mud (at most about 2.5 sg)")


def _mud_zero(scene):
    if scene.fluid.density_kg_m3 < 0.5:
        yield ("fluid.density", f"{scene.fluid.density_kg_m3:g} kg/m^3 is less than air (1.2 kg/m^3): "
                                "no buoyancy and no mud damping")


def _no_damping(scene):
    mod = scene.sections.get("model")
    if mod is None or getattr(mod, "fidelity", "axial_torsional") != "axial_torsional":
        return
    if mod.structural_damping_s <= 0 and mod.torsional_damping_nm_s_rad_m <= 0:
        yield ("model.torsional_damping", "the dynamic twin has no torsional damping at all (torsional_damping "
                                          "and structural_damping are 0): its oscillations grow without bound")
    if mod.structural_damping_s <= 0 and mod.axial_damping_n_s_m_m <= 0:
        yield ("model.axial_damping", "the dynamic twin has no axial damping at all (axial_damping and "
                                      "structural_damping are 0): its oscillations grow without bound")


def _max_inclination(scene):
    w = scene.well
    if w.survey is not None:
        incs = [(f"well.survey[{i}].inc", float(row[1])) for i, row in enumerate(w.survey)]
    else:
        incs = [("well.max_inclination", w.profile.max_inclination_rad)]
    for key, inc in incs:
        if inc > math.radians(135.0):
            yield (key, f"inclination {math.degrees(inc):g} deg is beyond the drilled range (at most about "
                        "120 deg: a hole drilled upward)")
            return


def _inclination_high(scene):
    w = scene.well
    incs = w.survey[:, 1] if w.survey is not None else [w.profile.max_inclination_rad]
    top = max(float(x) for x in incs)
    if math.radians(100.0) < top <= math.radians(135.0):
        yield ("well", f"maximum inclination {math.degrees(top):g} deg is above 100 deg (rarely drilled)")


def _small_hole(scene):
    for j, h in enumerate(scene.hole):
        if h.diameter_m < 2.0 * INCH:
            yield (f"hole[{j}].diameter", f"{_fmt_in(h.diameter_m)} is smaller than any drilled hole (2 in)")


def _too_soft(scene):
    for i, c in enumerate(scene.string):
        if c.youngs_modulus_pa < 1.0e9:
            yield (f"string[{i}].youngs_modulus", f"{c.youngs_modulus_pa:g} Pa is softer than any solid a string is "
                   "made of (1 GPa)")
        elif c.shear_modulus_pa < 1.0e9 and c.length_m >= SHORT_PART_M:
            yield (f"string[{i}].shear_modulus", f"{c.shear_modulus_pa:g} Pa is softer than any solid a string is "
                   f"made of (1 GPa; only parts shorter than {SHORT_PART_M:g} m may stand for a compliant joint)")


def _moduli(scene):
    for i, c in enumerate(scene.string):
        if c.youngs_modulus_pa < 1.0e9 or c.shear_modulus_pa < 1.0e9:
            continue  # an error already
        if not 4.0e10 <= c.youngs_modulus_pa <= 4.0e11:
            yield (f"string[{i}].youngs_modulus", f"{c.youngs_modulus_pa:g} Pa is outside the range of drill-string "
                                                  "metals (aluminium 70 GPa to tungsten carbide 400 GPa)")
        if not 1.5e10 <= c.shear_modulus_pa <= 1.6e11:
            yield (f"string[{i}].shear_modulus", f"{c.shear_modulus_pa:g} Pa is outside the range of drill-string "
                                                 "metals (about 26 to 80 GPa)")


def _wob(scene):
    if scene.operation.wob_n > 1.0e6:
        yield ("operation.wob", f"{scene.operation.wob_n / 1e3:g} kN is more than any bit takes (about 1000 kN)")


def _rpm(scene):
    rpm = scene.operation.rotary_speed_rad_s * 60 / (2 * math.pi)
    sp = scene.sections.get("setpoints")
    if sp is not None and sp.rpm_rad_s is not None:
        rpm = max(rpm, sp.rpm_rad_s * 60 / (2 * math.pi))
    if rpm > 1000.0:
        yield ("operation.rpm", f"{rpm:g} rpm is more than any top drive or mud motor turns (about 1000 rpm)")


RULES = (
    Rule("larger_than_hole", "error", _larger_than_hole,
         "a pipe, tool joint or bit cannot run in a hole narrower than itself"),
    Rule("bit_radius_vs_hole", "error", _bit_radius, "the bit cuts the hole: its radius cannot exceed it"),
    Rule("mud_denser_than_steel", "error", _mud_denser_than_steel,
         "mud denser than steel gives negative hookload and a string that is buckled everywhere"),
    Rule("no_damping", "error", _no_damping,
         "with no damping the dynamic twin's oscillations grow without bound (bit speeds of 5e5 rpm)"),
    Rule("inclination_drilled_range", "error", _max_inclination, "no well is drilled beyond about 120 deg"),
    Rule("hole_too_small", "error", _small_hole, "no drilled hole is smaller than 2 in"),
    Rule("material_too_soft", "error", _too_soft,
         "a string softer than 1 GPa cannot carry its weight (a short part's G may model a compliant joint)"),
    Rule("heavy_mud", "warning", _mud_heavy, "the heaviest drilling muds are about 2.3-2.5 sg"),
    Rule("light_fluid", "warning", _mud_zero, "a fluid lighter than air is a typo (e.g. a unit dropped)"),
    Rule("high_inclination", "warning", _inclination_high, "inclinations above 100 deg are rarely drilled"),
    Rule("material_moduli", "warning", _moduli, "drill-string metals span 70-400 GPa (E) and 26-80 GPa (G)"),
    Rule("high_wob", "warning", _wob, "bits take at most about 1000 kN"),
    Rule("high_rpm", "warning", _rpm, "top drives and motors turn at most about 1000 rpm"),
)

# `--strict` (set by the CLI) makes warnings errors.
STRICT: contextvars.ContextVar[bool] = contextvars.ContextVar("drill_twin_strict", default=False)


def check_scene(scene) -> list[Finding]:
    """All findings of the table for a scene (errors first, in table order)."""
    out = []
    for rule in RULES:
        for key, message in rule.check(scene):
            out.append(Finding(rule.name, rule.level, key, message))
    return sorted(out, key=lambda f: f.level != "error")


def enforce(scene, strict: bool | None = None) -> list[Finding]:
    """Raise ConfigError for the first error (or, strict, the first warning); return the warnings."""
    strict = STRICT.get() if strict is None else strict
    findings = check_scene(scene)
    for f in findings:
        if f.level == "error" or strict:
            extra = " (--strict makes this warning an error)" if f.level == "warning" else ""
            raise ConfigError(f.key, f.message + extra)
    return findings


def check_setpoint(name: str, value: float, where: str) -> float:
    """A setpoint from a file or bag within SETPOINT_LIMITS (the node's defaults), else InputError."""
    lo, hi = SETPOINT_LIMITS.get(name, (-math.inf, math.inf))
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{where}: setpoint {name} = {value!r} is not a finite number")
    if not lo <= v <= hi:
        raise InputError(f"{where}: setpoint {name} = {v:g} is outside the accepted [{lo:g}, {hi:g}] "
                         "(the node's input-guard limits)")
    return v


def print_warnings(scene, command: str) -> None:
    """The scene's plausibility warnings, one line each on stderr."""
    import sys

    for w in getattr(scene, "warnings", ()):
        print(f"drill-twin {command}: warning: {w.text()}", file=sys.stderr)


__all__ = ["print_warnings", "RULES", "Rule", "Finding", "check_scene", "enforce", "check_setpoint", "SETPOINT_LIMITS", "STRICT"]
