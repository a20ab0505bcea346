"""Survey-station generators for the standard well shapes (vertical, build-and-hold, S-shaped, horizontal)."""
from __future__ import annotations

import numpy as np


def _inclination_breakpoints(p) -> list[tuple[float, float]]:
    """(md, inc) corners of the piecewise-linear inclination of a profile; azimuth is constant."""
    pts = [(0.0, 0.0)]
    if p.profile == "vertical":
        pts.append((p.total_md_m, 0.0))
        return pts
    pts.append((p.kickoff_md_m, 0.0))
    eob = p.kickoff_md_m + p.max_inclination_rad / p.build_rate_rad_m
    pts.append((eob, p.max_inclination_rad))
    if p.profile == "s_shaped":
        sod = eob + p.hold_length_m
        pts.append((sod, p.max_inclination_rad))
        eod = sod + (p.max_inclination_rad - p.final_inclination_rad) / p.drop_rate_rad_m
        pts.append((eod, p.final_inclination_rad))
    pts.append((max(p.total_md_m, pts[-1][0]), pts[-1][1]))
    return pts


def profile_stations(p) -> np.ndarray:
    """Stations (md_m, inc_rad, azi_rad) every `station_interval_m`, plus each corner of the profile,
    cut at the total MD. Between stations minimum curvature then reproduces the arcs exactly."""
    corners = _inclination_breakpoints(p)
    c_md = np.array([c[0] for c in corners])
    c_inc = np.array([c[1] for c in corners])
    md = np.arange(0.0, p.total_md_m, p.station_interval_m)
    md = np.union1d(md, c_md[c_md <= p.total_md_m])
    md = np.union1d(md, [p.total_md_m])
    inc = np.interp(md, c_md, c_inc)
    return np.column_stack([md, inc, np.full_like(md, p.azimuth_rad)])
