"""Scene keys a sweep varies: `KEY=START:STOP:STEP` with units (`operation.wob=40kN:200kN:20kN`), values
kept in the user's unit for the table and written into the scene as quantities (`"60 kN"`), so the scene
loader converts and validates them exactly as it does a scene file."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drill_twin.bag.replay import _split_path, param_field
from drill_twin.errors import ConfigError, InputError
from drill_twin.scene.units import _normalise, registry

MAX_VALUES = 10000


@dataclass(frozen=True)
class VarySpec:
    key: str  # scene path, e.g. operation.rpm or string[1].od
    start: float  # in `unit`
    stop: float
    step: float
    unit: str  # the unit the values are written and tabled in ('' for dimensionless)
    integer: bool = False

    def values(self) -> np.ndarray:
        """START, START+STEP, ... up to STOP inclusive (within 1e-9 of a step)."""
        n = int(math.floor((self.stop - self.start) / self.step + 1e-9)) + 1
        v = self.start + self.step * np.arange(n)
        return np.round(v) if self.integer else v

    def quantity(self, value: float):
        """The scene value for `value`: a number with its unit as text, or a bare number."""
        if self.integer:
            return int(round(value))
        return f"{float(value)!r} {self.unit}" if self.unit else float(value)

    @property
    def column(self) -> str:
        return f"{self.key} [{self.unit}]" if self.unit else self.key


def _field_unit(field) -> str:
    if field.unit in (None, "", "dimensionless"):
        return ""
    return field.plain_unit or field.unit


def _parse_number(text: str, key: str):
    """(magnitude, unit text or '') of `40kN`, `40 kN`, `0.05`, `1e-8 m/N`."""
    ureg = registry()
    t = text.strip()
    if not t:
        raise InputError(f"--vary {key}: empty value in the range")
    try:
        q = ureg.Quantity(_normalise(t))
    except Exception:
        raise InputError(f"--vary {key}: cannot read {t!r} as a number with an optional unit") from None
    if not hasattr(q, "units") or q.units == ureg.dimensionless:
        return float(q.magnitude if hasattr(q, "magnitude") else q), ""
    return float(q.magnitude), format(q.units, "~")


def parse_vary(text: str) -> VarySpec:
    """`KEY=START:STOP:STEP` -> VarySpec; one-line InputError/ConfigError for anything wrong."""
    if "=" not in text:
        raise InputError(f"--vary {text!r}: expected KEY=START:STOP:STEP (e.g. operation.rpm=40:200:10)")
    key, rng = (s.strip() for s in text.split("=", 1))
    field = param_field(key)  # ConfigError for an unknown or non-numeric key
    parts = rng.split(":")
    if len(parts) != 3:
        raise InputError(f"--vary {key}: expected START:STOP:STEP, got {rng!r}")
    nums = [_parse_number(p, key) for p in parts]
    units = [u for _, u in nums if u]
    unit = units[0] if units else _field_unit(field)  # START's unit, else the first one given
    ureg = registry()
    vals = []
    for (mag, u), name in zip(nums, ("START", "STOP", "STEP")):
        if u and u != unit:
            try:
                mag = float(ureg.Quantity(mag, u).to(unit).magnitude)
            except Exception:
                raise InputError(f"--vary {key}: {name} in {u} does not convert to {unit}") from None
        vals.append(mag)
    start, stop, step = vals
    if not all(np.isfinite(vals)):
        raise InputError(f"--vary {key}: START, STOP and STEP must be finite")
    if not step > 0:
        raise InputError(f"--vary {key}: STEP must be positive, got {step:g}")
    if stop < start:
        raise InputError(f"--vary {key}: STOP ({stop:g}) is below START ({start:g})")
    # the unit must suit the key (kN for a force) and both ends must pass the key's own check
    # (positive, range ...): the scene loader's conversion and check on START and STOP
    from drill_twin.scene.schema import read_value

    for v in (start, stop):
        read_value(f"{v!r} {unit}" if unit else (int(round(v)) if field.kind is int else float(v)), field, key)
    integer = field.kind is int and field.unit is None
    if integer and any(abs(v - round(v)) > 1e-9 for v in vals):
        raise InputError(f"--vary {key}: an integer key needs integer START, STOP and STEP")
    spec = VarySpec(key, start, stop, step, unit, integer)
    if spec.values().size > MAX_VALUES:
        raise InputError(f"--vary {key}: {spec.values().size} values, more than {MAX_VALUES}")
    return spec


def parse_set(text: str) -> tuple[str, object]:
    """`KEY=VALUE` (a fixed override for every point): (key, value as YAML would give it)."""
    import yaml

    if "=" not in text:
        raise InputError(f"--set {text!r}: expected KEY=VALUE (e.g. model.initial_rotation=true)")
    key, val = (s.strip() for s in text.split("=", 1))
    _split_path(key)
    try:
        value = yaml.safe_load(val)
    except yaml.YAMLError:
        value = val
    return key, value


def set_value(raw: dict, key: str, value) -> None:
    """Write a raw (YAML-level) value at a scene path, creating sections on the way."""
    parts = _split_path(key)
    node = raw
    for p in parts[:-1]:
        if isinstance(p, int):
            try:
                node = node[p]
            except (IndexError, TypeError, KeyError):
                raise ConfigError(key, "list index out of range") from None
        else:
            if not isinstance(node.get(p), (dict, list)):
                if node.get(p) is not None:
                    raise ConfigError(key, f"{p} is not a mapping in the scene")
                node[p] = {}
            node = node[p]
    node[parts[-1]] = value
