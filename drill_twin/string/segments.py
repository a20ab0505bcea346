"""The drillstring as segments along MD: per-segment section properties as flat arrays for the kernels."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_twin.errors import ConfigError
from drill_twin.scene.resource_guard import check_segments
from drill_twin.scene.model import G_ACCEL, Scene


@dataclass(frozen=True)
class StringSegments:
    """Segments ordered from the surface down (MD increasing); index k spans md_top_m[k]..md_bottom_m[k].

    Per segment: section properties (SI), buoyed weight per length and the hole it sits in.
    """

    md_top_m: np.ndarray
    md_bottom_m: np.ndarray
    component: np.ndarray  # index into scene.string (0 = bit)
    od_m: np.ndarray
    id_m: np.ndarray
    contact_radius_m: np.ndarray  # tool-joint OD / 2 where given, else OD / 2
    area_m2: np.ndarray
    linear_mass_kg_m: np.ndarray  # in air
    buoyed_weight_n_m: np.ndarray  # w_b = g m (1 - rho_mud / rho_steel)
    ea_n: np.ndarray
    ei_nm2: np.ndarray
    gj_nm2: np.ndarray
    polar_inertia_kg_m: np.ndarray  # rotary inertia per length, rho * J
    hole_diameter_m: np.ndarray
    friction: np.ndarray  # sliding
    static_friction: np.ndarray
    is_bha: np.ndarray

    @property
    def length_m(self) -> np.ndarray:
        return self.md_bottom_m - self.md_top_m

    @property
    def md_mid_m(self) -> np.ndarray:
        return 0.5 * (self.md_top_m + self.md_bottom_m)

    @property
    def nodes_md_m(self) -> np.ndarray:
        """Node MDs from the surface to the bit (n_segments + 1)."""
        return np.append(self.md_top_m, self.md_bottom_m[-1])

    def __len__(self) -> int:
        return self.md_top_m.shape[0]


def component_ranges(scene: Scene) -> list[tuple[float, float]]:
    """(md_top, md_bottom) of each component, index 0 = bit at the bottom."""
    bottom = scene.operation.bit_depth_m
    out = []
    for comp in scene.string:
        out.append((bottom - comp.length_m, bottom))
        bottom -= comp.length_m
    return out


def discretise(scene: Scene, max_segment_m: float = 10.0, bha_segment_m: float | None = None) -> StringSegments:
    """Cut the string into segments no longer than the component's `segment_length` (scene) or the given
    defaults, breaking at every component boundary and every hole-section boundary."""
    if max_segment_m <= 0 or (bha_segment_m is not None and bha_segment_m <= 0):
        raise ConfigError("segment_length", "segment lengths must be positive")
    ranges = component_ranges(scene)
    estimate = 0.0
    for idx, comp in enumerate(scene.string):
        seg = comp.segment_length_m or (bha_segment_m if comp.is_bha and bha_segment_m else max_segment_m)
        estimate += comp.length_m / seg + 1 + len(scene.hole)
    key = "model.segment_length" if not any(c.segment_length_m for c in scene.string) else \
        "model.segment_length (or string[i].segment_length)"
    check_segments(estimate, key)
    edges = [np.zeros(1)]
    owners = []
    for idx in reversed(range(len(scene.string))):
        comp = scene.string[idx]
        top, bottom = ranges[idx]
        seg = comp.segment_length_m or (bha_segment_m if comp.is_bha and bha_segment_m else max_segment_m)
        cuts = [top, bottom] + [h.bottom_md_m for h in scene.hole if top < h.bottom_md_m < bottom]
        cuts = sorted(set(cuts))
        for a, b in zip(cuts[:-1], cuts[1:]):
            n = max(1, int(np.ceil((b - a) / seg - 1e-9)))
            edges.append(np.linspace(a, b, n + 1)[1:])
            owners.append(np.full(n, idx, dtype=np.int64))
    edges = np.concatenate(edges)
    owners = np.concatenate(owners)
    mids = 0.5 * (edges[:-1] + edges[1:])
    return _fill(scene, edges[:-1], edges[1:], owners, mids)


def _fill(scene: Scene, top, bottom, owners, mids) -> StringSegments:
    comps = scene.string
    rho_mud = scene.fluid.density_kg_m3

    def per_segment(values, index):
        # one value per component (or hole section), gathered per segment: vectorised, no Python loop
        return np.asarray(values, dtype=float)[index]

    od = per_segment([c.od_m for c in comps], owners)
    idd = per_segment([c.id_m for c in comps], owners)
    tj = per_segment([c.tool_joint_od_m or c.od_m for c in comps], owners)
    mass = per_segment([c.linear_mass_kg_m for c in comps], owners)
    rho_steel = per_segment([c.density_kg_m3 for c in comps], owners)
    e = per_segment([c.youngs_modulus_pa for c in comps], owners)
    g = per_segment([c.shear_modulus_pa for c in comps], owners)
    area = np.pi / 4 * (od**2 - idd**2)
    inertia = np.pi / 64 * (od**4 - idd**4)
    hole_idx = np.searchsorted([h.bottom_md_m for h in scene.hole], mids)
    hole_idx = np.minimum(hole_idx, len(scene.hole) - 1)
    return StringSegments(
        md_top_m=np.ascontiguousarray(top),
        md_bottom_m=np.ascontiguousarray(bottom),
        component=owners,
        od_m=od,
        id_m=idd,
        contact_radius_m=tj / 2,
        area_m2=area,
        linear_mass_kg_m=mass,
        buoyed_weight_n_m=G_ACCEL * mass * (1.0 - rho_mud / rho_steel),
        ea_n=e * area,
        ei_nm2=e * inertia,
        gj_nm2=g * 2 * inertia,
        polar_inertia_kg_m=mass * (od**2 + idd**2) / 8.0,
        hole_diameter_m=per_segment([h.diameter_m for h in scene.hole], hole_idx),
        friction=per_segment([h.friction for h in scene.hole], hole_idx),
        static_friction=per_segment([h.static_friction for h in scene.hole], hole_idx),
        is_bha=np.array([c.is_bha for c in comps], dtype=bool)[owners],
    )
