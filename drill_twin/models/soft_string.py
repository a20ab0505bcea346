"""Soft-string torque-and-drag model: hookload, surface torque and loads along MD for each rig operation."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from drill_twin.errors import ConfigError
from drill_twin.physics.soft_string import buckling_limits, soft_string
from drill_twin.scene.model import Scene
from drill_twin.string import StringSegments, discretise
from drill_twin.well import WellPath

# name -> (axial direction of pipe motion: +1 up, -1 down, 0 none; rotating; bit on bottom)
OPERATIONS = {
    "trip_out": (+1, False, False),
    "trip_in": (-1, False, False),
    "rotating": (0, True, False),  # rotating off bottom
    "drilling": (0, True, True),  # rotating on bottom with WOB and bit torque
    "sliding": (-1, False, True),  # on bottom without rotation (motor drilling)
    "back_reaming": (+1, True, False),  # pulling out while rotating: friction split by slip direction
    "reaming": (-1, True, False),
}


@dataclass(frozen=True)
class TDProfile:
    """Loads of one operation; nodes run from the surface (index 0) to the bit."""

    operation: str
    md_m: np.ndarray  # nodes
    force_n: np.ndarray  # effective axial force, tension positive
    torque_nm: np.ndarray
    normal_n_m: np.ndarray  # per segment, per length
    hookload_n: float  # surface force + block weight
    surface_torque_nm: float


@dataclass(frozen=True)
class BucklingCheck:
    md_m: np.ndarray  # segment mid MD
    sinusoidal_limit_n: np.ndarray
    helical_limit_n: np.ndarray
    sinusoidal_ranges_m: list  # [(md_top, md_bottom), ...] where compression exceeds the limit
    helical_ranges_m: list


def with_bit_depth(scene: Scene, bit_depth_m: float) -> Scene:
    """The same scene with the bit at another MD: the top component is shortened or lengthened."""
    delta = bit_depth_m - scene.operation.bit_depth_m
    top = scene.string[-1]
    if top.length_m + delta <= 0:
        raise ConfigError("operation.bit_depth", f"bit depth {bit_depth_m:g} m is shallower than the BHA and the items below the top")
    if bit_depth_m > scene.well.total_md_m + 1e-9:
        raise ConfigError("operation.bit_depth", f"bit depth {bit_depth_m:g} m is below the well's total MD")
    string = scene.string[:-1] + (replace(top, length_m=top.length_m + delta),)
    return replace(scene, string=string, operation=replace(scene.operation, bit_depth_m=bit_depth_m))


def _ranges(md_top, md_bot, mask) -> list:
    out = []
    start = None
    for k, flag in enumerate(mask):
        if flag and start is None:
            start = md_top[k]
        if not flag and start is not None:
            out.append((float(start), float(md_bot[k - 1])))
            start = None
    if start is not None:
        out.append((float(start), float(md_bot[-1])))
    return out


class SoftStringModel:
    """Johancsik soft-string model of a scene's string in its well (segments of `segment_m`)."""

    def __init__(self, scene: Scene, segment_m: float = 1.0, path: WellPath | None = None,
                 segments: StringSegments | None = None):
        self.scene = scene
        self.path = path or WellPath.from_spec(scene.well)
        self.segments = segments or discretise(scene, segment_m, min(segment_m, 1.0))
        self.nodes_md_m = self.segments.nodes_md_m
        _, self.node_tangents, _, _ = self.path.lookup(self.nodes_md_m)
        t_mid = self.node_tangents[:-1] + self.node_tangents[1:]
        # inclination of the mid-arc tangent; atan2 needs no normalisation and is exact near 0 and 180 deg
        self.inc_mid_rad = np.arctan2(np.hypot(t_mid[:, 0], t_mid[:, 1]), t_mid[:, 2])

    def run(self, operation: str, friction: float | np.ndarray | None = None) -> TDProfile:
        """Loads along the string for one operation (see OPERATIONS) at the scene's speeds and bit loads.

        friction: a factor (or one per segment) replacing the hole sections' sliding friction.
        """
        if operation not in OPERATIONS:
            raise ConfigError("operation", f"unknown operation {operation!r} (one of {', '.join(OPERATIONS)})")
        direction, rotating, on_bottom = OPERATIONS[operation]
        op = self.scene.operation
        seg = self.segments
        n = len(seg)
        if direction != 0 and rotating:
            v_axial = max(op.hook_speed_m_s, 1e-12)
            v_rot = op.rotary_speed_rad_s * seg.contact_radius_m
            slip = np.hypot(v_axial, v_rot)
            axial_share, rot_share = v_axial / slip, v_rot / slip
        else:
            axial_share = np.full(n, 1.0 if direction != 0 else 0.0)
            rot_share = np.full(n, 1.0 if rotating else 0.0)
        f_bit = -op.wob_n if on_bottom else 0.0
        m_bit = op.bit_torque_nm if (on_bottom and rotating) else 0.0
        mu = seg.friction if friction is None else np.broadcast_to(np.asarray(friction, float), (n,)).copy()
        force, torque, normal = soft_string(
            self.node_tangents, seg.length_m, seg.buoyed_weight_n_m, mu,
            seg.contact_radius_m, f_bit, m_bit, float(max(direction, -1)), axial_share, rot_share,
        )
        return TDProfile(operation, self.nodes_md_m, force, torque, normal,
                         float(force[0] + op.block_weight_n), float(torque[0]))

    def run_all(self) -> dict[str, TDProfile]:
        return {name: self.run(name) for name in OPERATIONS}

    def buckling(self, profile: TDProfile) -> BucklingCheck:
        """Flag the MD ranges where compression exceeds the sinusoidal and helical limits."""
        seg = self.segments
        clearance = np.maximum((seg.hole_diameter_m - seg.od_m) / 2, 1e-6)
        sin_lim, hel_lim = buckling_limits(self.inc_mid_rad, seg.ei_nm2, seg.buoyed_weight_n_m, clearance)
        compression = -0.5 * (profile.force_n[:-1] + profile.force_n[1:])
        return BucklingCheck(seg.md_mid_m, sin_lim, hel_lim,
                             _ranges(seg.md_top_m, seg.md_bottom_m, compression > sin_lim),
                             _ranges(seg.md_top_m, seg.md_bottom_m, compression > hel_lim))


def broomstick(scene: Scene, frictions, bit_depths_m, segment_m: float = 10.0) -> dict:
    """Hookload against bit depth (trip out, trip in, rotating) for each friction factor scale.

    Returns {"bit_depth_m": [...], "friction": [...], "<operation>": array (n_friction, n_depth)}.
    Friction factors replace the scene's hole friction (uniform over all sections).
    """
    path = WellPath.from_spec(scene.well)
    ops = ("trip_out", "trip_in", "rotating")
    out = {op: np.empty((len(frictions), len(bit_depths_m))) for op in ops}
    for j, depth in enumerate(bit_depths_m):
        model = SoftStringModel(with_bit_depth(scene, float(depth)), segment_m, path)
        for i, mu in enumerate(frictions):
            for op in ops:
                out[op][i, j] = model.run(op, friction=mu).hookload_n
    return {"bit_depth_m": np.asarray(bit_depths_m, float), "friction": np.asarray(frictions, float), **out}

