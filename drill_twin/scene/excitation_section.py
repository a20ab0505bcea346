"""Scene section `excitation:` (lateral excitation of a rung with lateral motion, the ANCF rung), registered in
drill_twin.scene.model.EXTRA_SECTIONS. law picks a row of drill_twin.physics.lateral_excitation.EXCITATION_LAWS
(EXCITATION_LAW_NAMES must list the same names: tests/test_lateral_excitation.py checks it); off by default."""
from __future__ import annotations

from drill_twin.scene.schema import Field

EXCITATION_LAW_NAMES = ("none", "mass_imbalance", "lateral_kick")

EXCITATION_FIELDS = [
    Field("law", kind=str, default="none", check=("choice", EXCITATION_LAW_NAMES),
          doc="lateral excitation law by name (drill_twin/physics/lateral_excitation.py): none; mass_imbalance = "
              "eccentric masses at excitation.md (centrifugal force m e Omega^2 turning with the pipe's spin "
              "angle, with its inertial coupling and gravity torque), each lumped at the nearest node; lateral_kick "
              "= a raised-cosine force pulse at each excitation.md (force, start, duration, direction, angle)"),
    Field("md", "m", default=(), kind=tuple, check="nonneg", attr="md_m",
          doc="measured depths of the eccentric masses or kicks, e.g. [915, 925]"),
    Field("mass", "kg", default=(0.0,), kind=tuple, check="nonneg", attr="mass_kg",
          doc="mass whose centre of mass is off the pipe axis (one value for all, or one per md), e.g. the "
              "mass of a 9 m collar"),
    Field("eccentricity", "m", default=(0.0,), kind=tuple, check="nonneg", attr="eccentricity_m",
          doc="offset of that mass's centre from the pipe axis (one value or one per md), e.g. 2 mm"),
    Field("phase", "rad", default=(0.0,), kind=tuple, plain_unit="deg", attr="phase_rad",
          doc="angle of the heavy side from the low side at zero twist (one value or one per md)"),
    Field("force", "N", default=(0.0,), kind=tuple, check="nonneg", attr="force_n",
          doc="lateral_kick: peak force of the pulse at each md (one value or one per md); impulse = force x "
              "duration / 2"),
    Field("start", "s", default=(0.0,), kind=tuple, check="nonneg", attr="start_s",
          doc="lateral_kick: time the pulse starts (one value or one per md)"),
    Field("duration", "s", default=(0.05,), kind=tuple, check="nonneg", attr="duration_s",
          doc="lateral_kick: length of the raised-cosine pulse (one value or one per md; >= ~5 ms)"),
    Field("direction", kind=str, default="angle", check=("choice", ("angle", "forward", "backward")),
          doc="lateral_kick: angle = fixed at excitation.angle from the high side; forward / backward = tangential "
              "to the node's lateral offset from the hole axis, with / against the pipe's spin"),
    Field("angle", "rad", default=(0.0,), kind=tuple, plain_unit="deg", attr="angle_rad",
          doc="lateral_kick with direction angle: from the high side, positive in the spin's sense (clockwise "
              "looking downhole); 0 = straight up (one value or one per md)"),
]
EXCITATION_SECTIONS = {"excitation": EXCITATION_FIELDS}
