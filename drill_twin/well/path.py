"""WellPath: the hole axis of a scene, with position, tangent, curvature, TVD and a regular twist frame at
any MD."""
from __future__ import annotations

import numpy as np

from drill_twin.scene.model import WellSpec
from drill_twin.well.profiles import profile_stations
from drill_twin.well.survey import minimum_curvature, path_lookup, tangent_from_angles, transport_frames

RAD_PER_M_TO_DEG_PER_30M = np.degrees(1.0) * 30.0


class WellPath:
    """Minimum-curvature path through survey stations (x north, y east, z down, metres)."""

    def __init__(self, stations: np.ndarray):
        stations = np.asarray(stations, dtype=float)
        self.md_m = np.ascontiguousarray(stations[:, 0])
        self.inc_rad = np.ascontiguousarray(stations[:, 1])
        self.azi_rad = np.ascontiguousarray(stations[:, 2])
        self.tangents = tangent_from_angles(self.inc_rad, self.azi_rad)
        self.positions, self.dogleg_rad = minimum_curvature(self.md_m, self.tangents)
        self.normals = transport_frames(self.tangents, self.dogleg_rad)

    @classmethod
    def from_spec(cls, spec: WellSpec) -> "WellPath":
        return cls(spec.survey if spec.survey is not None else profile_stations(spec.profile))

    @property
    def total_md_m(self) -> float:
        return float(self.md_m[-1])

    def lookup(self, md):
        """(position (n,3), tangent (n,3), normal u (n,3), curvature rad/m (n,)) at the given MDs."""
        q = np.ascontiguousarray(np.atleast_1d(np.asarray(md, dtype=float)))
        return path_lookup(q, self.md_m, self.positions, self.tangents, self.normals, self.dogleg_rad)

    def position(self, md):
        return self.lookup(md)[0]

    def tangent(self, md):
        return self.lookup(md)[1]

    def curvature(self, md):
        return self.lookup(md)[3]

    def frame(self, md):
        """Regular twist reference frame (t, u, v) with v = t x u, parallel-transported along the hole."""
        _, t, u, _ = self.lookup(md)
        return t, u, np.cross(t, u)

    def inclination(self, md):
        t = self.tangent(md)
        return np.arccos(np.clip(t[:, 2], -1.0, 1.0))

    def azimuth(self, md):
        t = self.tangent(md)
        return np.mod(np.arctan2(t[:, 1], t[:, 0]), 2 * np.pi)

    def tvd(self, md):
        return self.position(md)[:, 2]

    def departure(self, md):
        p = self.position(md)
        return np.hypot(p[:, 0], p[:, 1])

    def dls_deg_per_30m(self, md):
        return self.curvature(md) * RAD_PER_M_TO_DEG_PER_30M
