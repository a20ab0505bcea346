"""The scene format reference, written from the field tables themselves so it cannot drift from the loader."""
from __future__ import annotations

import numpy as np

from drill_twin.scene import model as m
from drill_twin.scene.schema import REQUIRED, Field

_SECTIONS = [
    ("well (profile generator)", m.WELL_PROFILE_FIELDS, "or `well: {survey: [[md, inc, azi], ...]}`"),
    ("well.survey[] station", m.SURVEY_STATION_FIELDS, "a mapping or a [md, inc, azi] list"),
    ("hole[] section", m.HOLE_FIELDS, "from the surface down, contiguous"),
    ("string[] component", m.COMPONENT_FIELDS, "from the bit up; the top one may have `length: fill`"),
    ("fluid", m.FLUID_FIELDS, ""),
    ("operation", m.OPERATION_FIELDS, ""),
]


def _default_text(f: Field) -> str:
    if f.default is REQUIRED:
        return "required"
    if f.default is None:
        return "-"
    if isinstance(f.default, float) and f.unit is not None:
        shown = f.default
        unit = f.unit
        if f.plain_unit == "deg":
            shown, unit = np.degrees(f.default), "deg"
        elif f.plain_unit == "deg_per_30m":
            shown, unit = np.degrees(f.default) * 30, "deg/30m"
        elif f.plain_unit == "rpm":
            shown, unit = f.default * 30 / np.pi, "rpm"
        return f"{shown:g} {unit}" if unit != "dimensionless" else f"{shown:g}"
    return str(f.default)


def _check_text(f: Field) -> str:
    if isinstance(f.check, tuple) and f.check[0] == "choice":
        return ", ".join(f.check[1])
    if isinstance(f.check, tuple) and f.check[0] == "range":
        lo, hi = f.check[1], f.check[2]
        if f.plain_unit == "deg":
            return f"{np.degrees(lo):g} to {np.degrees(hi):g} deg"
        return f"{lo:g} to {hi:g}"
    return f.check or ""


def scene_reference_markdown() -> str:
    """Markdown tables of every scene section: key, unit (bare numbers), default, allowed values, meaning."""
    sections = list(_SECTIONS) + [(name, fields, "") for name, fields in m.EXTRA_SECTIONS.items()]
    out = ["Bare numbers are taken in the unit shown; any value may carry its own unit as text "
           "(`5 in`, `19.5 lbf/ft`, `1.2 sg`, `3 deg/30m`, `40 t` as a weight).", ""]
    for title, fields, note in sections:
        out.append(f"#### `{title}`" + (f" ({note})" if note else ""))
        out.append("")
        out.append("| key | unit | default | allowed | meaning |")
        out.append("|---|---|---|---|---|")
        for f in fields:
            unit = (f.plain_unit or f.unit or f.kind.__name__).replace("deg_per_30m", "deg/30m")
            out.append(f"| `{f.key}` | {unit} | {_default_text(f)} | {_check_text(f)} | {f.doc} |")
        out.append("")
    from drill_twin.scene.plausibility import RULES

    out += ["#### Plausibility checks (scene/plausibility.py)", "",
            "After validation every scene passes this table: an `error` refuses it, a `warning` is printed "
            "(and listed under `warnings` in `--json`); `--strict` makes warnings errors.", "",
            "| rule | level | reason |", "|---|---|---|"]
    out += [f"| `{r.name}` | {r.level} | {r.reason} |" for r in RULES]
    out.append("")
    return "\n".join(out)
