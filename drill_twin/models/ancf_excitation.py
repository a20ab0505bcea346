"""Lateral excitation of an ANCF string in the hole from the scene's `excitation:` section: the law's
parameter rows (drill_twin.physics.lateral_excitation, one row per eccentric mass or kick, lumped at the node
nearest its MD, with the hole cross-section frame there: n1 toward the low side, or north where the hole is
vertical, as drill_twin.physics.hole_frame) and the calls that add the law's residual and band-Jacobian terms
to a rung's residual form (drill_twin.models.ancf_rung.AncfRung, drill_twin.models.ancf_hole.AncfInHole)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drill_twin.errors import ConfigError
from drill_twin.physics import lateral_excitation as LX

G_M_S2 = 9.80665
VERTICAL_SIN = 1.0e-3  # as drill_twin.physics.hole_frame
KICK_AXIS_EPS_M = 1.0e-3  # the tangential kick's smoothing radius at the hole axis (well inside any clearance)


def cross_section_frame(t, down=(0.0, 0.0, 1.0), reference=(1.0, 0.0, 0.0)):
    """(n1, n2) of the hole cross-section normal to the unit tangent t: n1 the low side (down with its
    component along t removed), north where the hole is vertical; n2 = t x n1."""
    t = np.asarray(t, float) / np.linalg.norm(t)
    a = np.asarray(down, float) - (np.asarray(down, float) @ t) * t
    if np.linalg.norm(a) < VERTICAL_SIN:
        a = np.asarray(reference, float) - (np.asarray(reference, float) @ t) * t
        if np.linalg.norm(a) < 1e-3:
            a = np.array([0.0, 1.0, 0.0]) - t[1] * t
    n1 = a / np.linalg.norm(a)
    return n1, np.cross(t, n1)


@dataclass
class LateralExcitation:
    """A law of drill_twin.physics.lateral_excitation.EXCITATION_LAWS with its parameter rows ex and the
    gravity vector g (m/s^2); md_m / node_md_m: the asked MD of each row and the node's MD it is lumped at."""

    law: str
    ex: np.ndarray
    g: np.ndarray
    md_m: np.ndarray
    node_md_m: np.ndarray
    mass_kg: np.ndarray | None = None  # mass_imbalance
    eccentricity_m: np.ndarray | None = None  # mass_imbalance

    def __post_init__(self):
        self.ex = np.ascontiguousarray(self.ex, dtype=float)
        self.g = np.ascontiguousarray(self.g, dtype=float)
        self._res, self._jac, _ = LX.EXCITATION_LAWS[self.law]

    def add_residual(self, off, t, y, yp, fixed, res) -> None:
        """Add the law's terms at time t (s) to res (beam coordinates interleaved from state offset off; fixed:
        held ones)."""
        self._res(off, float(t), y, yp, fixed, self.ex, self.g, res)

    def add_band_jacobian(self, off, t, y, yp, fixed, cj, uband, ab) -> None:
        """Add d/dy + cj d/dy' of the law's terms at time t to the compact band ab[uband + r - c, c]."""
        self._jac(off, float(t), y, yp, fixed, self.ex, self.g, float(cj), int(uband), ab)

    def impulse_ns(self) -> np.ndarray:
        """lateral_kick: F T / 2 per row, the impulse of each raised-cosine pulse (N s)."""
        if self.law != "lateral_kick":
            raise ValueError(f"law {self.law} has no pulse")
        return 0.5 * self.ex[:, LX.KX_F] * self.ex[:, LX.KX_DUR]

    def centrifugal_force_n(self, spin_rad_s: float) -> np.ndarray:
        """m e Omega^2 per row at spin Omega (N)."""
        return self.mass_kg * self.eccentricity_m * float(spin_rad_s) ** 2

    @classmethod
    def mass_imbalance(cls, nodes, mass_kg, eccentricity_m, phase_rad, n1, n2, g, *, md_m=None, node_md_m=None):
        """Rows of the mass_imbalance law at the given nodes (all per point, broadcast)."""
        nodes = np.atleast_1d(np.asarray(nodes, dtype=np.int64))
        n = nodes.size
        m = np.broadcast_to(np.asarray(mass_kg, float), (n,)).copy()
        e = np.broadcast_to(np.asarray(eccentricity_m, float), (n,)).copy()
        ph = np.broadcast_to(np.asarray(phase_rad, float), (n,)).copy()
        ex = np.zeros((n, LX.EX_COLS))
        ex[:, LX.EX_NODE] = nodes
        ex[:, LX.EX_U] = m * e
        ex[:, LX.EX_IE] = m * e * e
        ex[:, LX.EX_PHASE] = ph
        ex[:, LX.EX_N1:LX.EX_N1 + 3] = np.broadcast_to(np.asarray(n1, float), (n, 3))
        ex[:, LX.EX_N2:LX.EX_N2 + 3] = np.broadcast_to(np.asarray(n2, float), (n, 3))
        md = np.full(n, np.nan) if md_m is None else np.asarray(md_m, float)
        nmd = np.full(n, np.nan) if node_md_m is None else np.asarray(node_md_m, float)
        return cls("mass_imbalance", ex, np.asarray(g, float), md, nmd, m, e)


    @classmethod
    def lateral_kick(cls, nodes, force_n, start_s, duration_s, direction, angle_rad, n1, n2, *, u0_m=0.0,
                     v0_m=0.0, eps_m=1.0e-3, md_m=None, node_md_m=None):
        """Rows of the lateral_kick law at the given nodes: peak force F (N), pulse start and duration (s),
        direction "angle" (at angle_rad from the high side, positive in the spin's sense), "forward" or
        "backward" (tangential to the node's lateral offset (u0 + ..., v0 + ...) from the hole axis, with or
        against the spin); eps_m smooths the tangent through the axis (all per point, broadcast)."""
        if direction not in ("angle", "forward", "backward"):
            raise ValueError(f"direction must be angle, forward or backward, got {direction!r}")
        nodes = np.atleast_1d(np.asarray(nodes, dtype=np.int64))
        n = nodes.size
        ex = np.zeros((n, LX.KX_COLS))
        ex[:, LX.KX_NODE] = nodes
        ex[:, LX.KX_F] = np.broadcast_to(np.asarray(force_n, float), (n,))
        ex[:, LX.KX_T0] = np.broadcast_to(np.asarray(start_s, float), (n,))
        ex[:, LX.KX_DUR] = np.broadcast_to(np.asarray(duration_s, float), (n,))
        if direction == "angle":
            ex[:, LX.KX_MODE] = LX.KICK_MODES["angle"]
            ex[:, LX.KX_DIR] = np.broadcast_to(np.asarray(angle_rad, float), (n,))
        else:
            ex[:, LX.KX_MODE] = LX.KICK_MODES["tangential"]
            ex[:, LX.KX_DIR] = 1.0 if direction == "forward" else -1.0
        ex[:, LX.KX_N1:LX.KX_N1 + 3] = np.broadcast_to(np.asarray(n1, float), (n, 3))
        ex[:, LX.KX_N2:LX.KX_N2 + 3] = np.broadcast_to(np.asarray(n2, float), (n, 3))
        ex[:, LX.KX_U0] = np.broadcast_to(np.asarray(u0_m, float), (n,))
        ex[:, LX.KX_V0] = np.broadcast_to(np.asarray(v0_m, float), (n,))
        ex[:, LX.KX_EPS] = np.broadcast_to(np.asarray(eps_m, float), (n,))
        md = np.full(n, np.nan) if md_m is None else np.asarray(md_m, float)
        nmd = np.full(n, np.nan) if node_md_m is None else np.asarray(node_md_m, float)
        return cls("lateral_kick", ex, np.zeros(3), md, nmd)


def _per_point(values, n, key):
    v = np.asarray(values, float)
    if v.size == 1:
        return np.full(n, float(v.reshape(-1)[0]))
    if v.size != n:
        raise ConfigError(f"excitation.{key}", f"give one value or one per excitation.md entry ({n}), got {v.size}")
    return v


def excitation_from_scene(scene, node_md_m, axis_pts, axis_dirs, axis_md_m, fixed=None, *, node_xyz=None):
    """The scene's excitation (None for law none). node_md_m: MD of each beam node; axis_*: the hole-axis
    polyline (points, unit directions) and the MD of its points; fixed: held coordinates (a held node's
    lateral rows take no force); node_xyz (n_nodes, 3): the nodes' reference positions, whose offset from the
    hole axis the tangential kick starts from (None: on the axis)."""
    sec = scene.section("excitation")
    if sec.law == "none":
        return None
    md = np.asarray(sec.md_m, float)
    if md.size == 0:
        what = "kick" if sec.law == "lateral_kick" else "eccentric mass"
        raise ConfigError("excitation.md", f"law {sec.law} needs the MD of at least one {what}")
    node_md = np.asarray(node_md_m, float)
    if md.min() < node_md[0] or md.max() > node_md[-1]:
        raise ConfigError("excitation.md", f"{md.min():g}-{md.max():g} m lies outside the string "
                          f"({node_md[0]:g}-{node_md[-1]:g} m)")
    nodes = np.abs(node_md[None, :] - md[:, None]).argmin(axis=1)
    if nodes.size and nodes.min() == 0:
        raise ConfigError("excitation.md", "an excitation at the top node (held by the hook and the "
                          "wellhead spring): give an MD below the first element")
    axis_md = np.asarray(axis_md_m, float)
    k = np.clip(np.searchsorted(axis_md, node_md[nodes], side="right") - 1, 0, len(axis_md) - 2)
    frames = [cross_section_frame(axis_dirs[j]) for j in k]
    n1 = np.array([f[0] for f in frames])
    n2 = np.array([f[1] for f in frames])
    if sec.law == "lateral_kick":
        return _kick_from_section(sec, md, nodes, node_md, n1, n2, k, axis_pts, node_xyz)
    mass = _per_point(sec.mass_kg, md.size, "mass")
    ecc = _per_point(sec.eccentricity_m, md.size, "eccentricity")
    phase = _per_point(sec.phase_rad, md.size, "phase")
    g = G_M_S2 * np.array([0.0, 0.0, 1.0])  # z down
    return LateralExcitation.mass_imbalance(nodes, mass, ecc, phase, n1, n2, g, md_m=md,
                                            node_md_m=node_md[nodes])


def _kick_from_section(sec, md, nodes, node_md, n1, n2, seg, axis_pts, node_xyz):
    """lateral_kick rows from the excitation section (one-line ConfigError on bad values)."""
    n = md.size
    force = _per_point(sec.force_n, n, "force")
    start = _per_point(sec.start_s, n, "start")
    dur = _per_point(sec.duration_s, n, "duration")
    if not np.all(force > 0):
        raise ConfigError("excitation.force", f"law lateral_kick needs a positive peak force, got {force.min():g} N")
    if not np.all(dur > 0):
        raise ConfigError("excitation.duration", f"must be positive, got {dur.min():g} s")
    if not np.all(start >= 0):
        raise ConfigError("excitation.start", f"must not be negative, got {start.min():g} s")
    angle = _per_point(sec.angle_rad, n, "angle")
    u0 = v0 = np.zeros(n)
    if node_xyz is not None and sec.direction != "angle":
        d = np.asarray(node_xyz, float)[nodes] - np.asarray(axis_pts, float)[seg]
        u0, v0 = np.einsum("ij,ij->i", d, n1), np.einsum("ij,ij->i", d, n2)
    return LateralExcitation.lateral_kick(nodes, force, start, dur, sec.direction, angle, n1, n2, u0_m=u0, v0_m=v0,
                                          eps_m=KICK_AXIS_EPS_M, md_m=md, node_md_m=node_md[nodes])


__all__ = ["LateralExcitation", "excitation_from_scene", "cross_section_frame"]
