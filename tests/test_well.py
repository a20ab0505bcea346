"""Well path: minimum curvature against a hand computation, generators against closed forms, a twist frame
that stays regular in vertical, horizontal and crossing hole."""
from __future__ import annotations

from math import acos, cos, radians, sin, tan

import numpy as np
import pytest

from drill_twin.scene import scene_from_dict
from drill_twin.well import WellPath


def textbook_minimum_curvature(stations_deg):
    """Minimum curvature by the classic angle formulas (e.g. Bourgoyne et al., Applied Drilling Engineering,
    eq. 8.27): cos(b) = cos(I2 - I1) - sin I1 sin I2 (1 - cos(A2 - A1)), RF = 2/b tan(b/2),
    dN = dMD/2 (sin I1 cos A1 + sin I2 cos A2) RF, dE = dMD/2 (sin I1 sin A1 + sin I2 sin A2) RF,
    dTVD = dMD/2 (cos I1 + cos I2) RF. Independent of the vector form the code uses."""
    out = [(0.0, 0.0, 0.0)]
    doglegs = [0.0]
    for (md1, i1, a1), (md2, i2, a2) in zip(stations_deg[:-1], stations_deg[1:]):
        i1, a1, i2, a2 = map(radians, (i1, a1, i2, a2))
        b = acos(min(1.0, cos(i2 - i1) - sin(i1) * sin(i2) * (1 - cos(a2 - a1))))
        rf = 1.0 if b < 1e-12 else 2 / b * tan(b / 2)
        h = (md2 - md1) / 2 * rf
        n, e, z = out[-1]
        out.append((n + h * (sin(i1) * cos(a1) + sin(i2) * cos(a2)),
                    e + h * (sin(i1) * sin(a1) + sin(i2) * sin(a2)),
                    z + h * (cos(i1) + cos(i2))))
        doglegs.append(b)
    return np.array(out), np.array(doglegs)


# turns through north (350 -> 10 deg) at constant inclination, then builds and turns back west of north
SURVEY_DEG = [(0, 0, 0), (500, 0, 0), (800, 12, 350), (1100, 12, 10), (1400, 30, 355), (1700, 45, 340)]


def path_of(stations_deg) -> WellPath:
    st = np.array(stations_deg, float)
    return WellPath(np.column_stack([st[:, 0], np.radians(st[:, 1]), np.radians(st[:, 2])]))


def test_minimum_curvature_matches_the_textbook_formulas():
    expected, doglegs = textbook_minimum_curvature(SURVEY_DEG)
    path = path_of(SURVEY_DEG)
    np.testing.assert_allclose(path.positions, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(path.dogleg_rad, doglegs, rtol=0, atol=1e-12)


def test_azimuth_wrap_through_north_by_hand():
    path = path_of(SURVEY_DEG)
    # 350 -> 10 deg at 12 deg inclination: a 20 deg turn, not 340. By hand:
    # cos b = 1 - sin^2(12) (1 - cos 20) = 1 - 0.0432273 * 0.0603074 = 0.99739307 -> b = 0.0722227 rad
    # = 4.1381 deg; RF = tan(b/2) / (b/2) = 1 + (b/2)^2/3 + 2 (b/2)^4/15 = 1.0004349
    assert np.degrees(path.dogleg_rad[3]) == pytest.approx(4.1381, abs=1e-4)
    # symmetric about north: no net east move; north = 300 sin(12) cos(10) RF
    d = path.positions[3] - path.positions[2]
    assert d[1] == pytest.approx(0.0, abs=1e-9)
    assert d[0] == pytest.approx(300 * 0.2079117 * 0.9848078 * 1.0004349, rel=1e-6)
    assert d[2] == pytest.approx(300 * 0.9781476 * 1.0004349, rel=1e-6)
    # halfway through the turn the hole points due north
    mid_azi = np.degrees(path.azimuth(950.0)[0])
    assert min(mid_azi, 360 - mid_azi) == pytest.approx(0.0, abs=1e-9)
    assert np.degrees(path.inclination(950.0)[0]) < 12.0  # a minimum-curvature arc dips inside the chord


def test_vertical_part_is_exact():
    path = path_of(SURVEY_DEG)
    md = np.linspace(0, 500, 11)
    np.testing.assert_allclose(path.tvd(md), md, atol=1e-12)
    np.testing.assert_allclose(path.departure(md), 0.0, atol=1e-12)


def test_lookup_is_exact_on_the_arcs_between_stations():
    path = path_of(SURVEY_DEG)
    st = np.array(SURVEY_DEG, float)
    # every point of an arc is at the radius from the arc's centre, and its tangent is perpendicular
    for i in range(1, len(st) - 1):
        b = path.dogleg_rad[i + 1]
        radius = (st[i + 1, 0] - st[i, 0]) / b
        md = np.linspace(st[i, 0], st[i + 1, 0], 7)
        pos, tan_, _, kappa = path.lookup(md)
        t1 = path.tangents[i]
        axis = np.cross(t1, path.tangents[i + 1])
        axis /= np.linalg.norm(axis)
        centre = path.positions[i] + radius * np.cross(axis, t1)
        np.testing.assert_allclose(np.linalg.norm(pos - centre, axis=1), radius, rtol=1e-10)
        np.testing.assert_allclose(np.einsum("ij,ij->i", pos - centre, tan_), 0.0, atol=1e-6)
        np.testing.assert_allclose(kappa[:-1], 1 / radius, rtol=1e-12)  # at a station: the next arc's
        np.testing.assert_allclose(pos[-1], path.positions[i + 1], atol=1e-9)


def test_lookup_order_does_not_matter():
    path = path_of(SURVEY_DEG)
    md = np.linspace(-10, 1750, 2001)  # includes clamping at both ends
    shuffled = np.random.default_rng(3).permutation(md)
    a = path.lookup(md)
    b = path.lookup(shuffled)
    order = np.argsort(shuffled)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y[order])


# ------------------------------------------------------------------------------------------ generators

def well_of(**profile) -> WellPath:
    raw = {"well": profile,
           "hole": [{"type": "open", "bottom": profile["total_md"], "diameter": "8.5 in", "friction": 0.3}],
           "string": [{"type": "drill_pipe", "length": "fill", "od": "5 in", "id": "4.276 in"}]}
    return WellPath.from_spec(scene_from_dict(raw).well)


def test_build_and_hold_closed_form():
    kop, br, inc = 500.0, radians(3) / 30, radians(78.3)
    path = well_of(profile="build_and_hold", kickoff_md=kop, build_rate="3 deg/30m", max_inclination="78.3 deg",
                   total_md=4000, station_interval=30)
    radius = 1 / br
    eob = kop + inc / br
    assert eob == pytest.approx(1283.0)
    assert path.tvd(eob)[0] == pytest.approx(kop + radius * sin(inc), abs=1e-9)
    assert path.departure(eob)[0] == pytest.approx(radius * (1 - cos(inc)), abs=1e-9)
    # inside the build (off the 30 m stations) and along the hold
    md = kop + 417.3
    assert path.tvd(md)[0] == pytest.approx(kop + radius * sin(br * 417.3), abs=1e-9)
    assert np.degrees(path.inclination(md)[0]) == pytest.approx(417.3 * 0.1, abs=1e-9)
    assert path.tvd(4000.0)[0] == pytest.approx(kop + radius * sin(inc) + (4000 - eob) * cos(inc), abs=1e-8)
    assert path.dls_deg_per_30m(900.0)[0] == pytest.approx(3.0, rel=1e-12)
    assert path.dls_deg_per_30m(2000.0)[0] == pytest.approx(0.0, abs=1e-12)


def test_s_shaped_closed_form():
    kop, b1, i1, hold, b2, i2, td = 600.0, radians(2.5) / 30, radians(35), 800.0, radians(2) / 30, radians(5), 3200.0
    path = well_of(profile="s_shaped", kickoff_md=kop, build_rate="2.5 deg/30m", max_inclination="35 deg",
                   hold_length=hold, drop_rate="2 deg/30m", final_inclination="5 deg", total_md=td,
                   station_interval=30)
    r1, r2 = 1 / b1, 1 / b2
    eod = kop + i1 / b1 + hold + (i1 - i2) / b2
    tvd = kop + r1 * sin(i1) + hold * cos(i1) + r2 * (sin(i1) - sin(i2)) + (td - eod) * cos(i2)
    dep = r1 * (1 - cos(i1)) + hold * sin(i1) + r2 * (cos(i2) - cos(i1)) + (td - eod) * sin(i2)
    assert path.tvd(td)[0] == pytest.approx(tvd, abs=1e-8)
    assert path.departure(td)[0] == pytest.approx(dep, abs=1e-8)
    assert np.degrees(path.inclination(td)[0]) == pytest.approx(5.0, abs=1e-9)


def test_horizontal_closed_form():
    kop, br = 1500.0, radians(6) / 30
    path = well_of(profile="horizontal", kickoff_md=kop, build_rate="6 deg/30m", azimuth="120 deg",
                   total_md=3500, station_interval=10)
    eob = kop + (np.pi / 2) / br
    tvd_eob = kop + 1 / br
    assert path.tvd(eob)[0] == pytest.approx(tvd_eob, abs=1e-9)
    assert path.tvd(3500.0)[0] == pytest.approx(tvd_eob, abs=1e-8)
    assert path.departure(3500.0)[0] == pytest.approx(1 / br + 3500 - eob, abs=1e-8)
    assert np.degrees(path.azimuth(3000.0)[0]) == pytest.approx(120.0, abs=1e-9)


# ----------------------------------------------------------------------------------------------- frame

FRAME_CASES = {
    "vertical": [(0, 0, 0), (2000, 0, 0)],
    "horizontal_from_surface": [(0, 90, 0), (1000, 90, 0), (1500, 90, 30)],
    "crossing": [(0, 0, 0), (300, 0, 0), (900, 60, 20), (1300, 90, 40), (1700, 110, 80), (2000, 120, 350),
                 (2300, 90, 10)],
}


@pytest.mark.parametrize("case", FRAME_CASES)
def test_frame_is_regular_and_twist_free(case):
    path = path_of(FRAME_CASES[case])
    ds = 0.05
    md = np.arange(0.0, path.total_md_m, ds)
    t, u, v = path.frame(md)
    for a in (t, u, v):
        assert np.all(np.isfinite(a))
        np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t, u), 0.0, atol=1e-12)
    np.testing.assert_allclose(v, np.cross(t, u), atol=1e-15)
    du = np.diff(u, axis=0) / ds
    kappa = path.curvature(md)
    # continuous: u turns no faster than the hole axis (|du/ds| <= curvature)
    assert np.all(np.linalg.norm(du, axis=1) <= np.maximum(kappa[:-1], kappa[1:]) * (1 + 1e-3) + 1e-9)
    # parallel transport: no rotation about the axis, du/ds . v = 0 (an Euler-angle frame spins here)
    vm = 0.5 * (v[:-1] + v[1:])
    assert np.max(np.abs(np.einsum("ij,ij->i", du, vm))) < 1e-6


def test_frame_in_vertical_hole_is_constant_north():
    path = path_of(FRAME_CASES["vertical"])
    _, u, v = path.frame(np.linspace(0, 2000, 9))
    np.testing.assert_allclose(u, np.tile([1.0, 0.0, 0.0], (9, 1)), atol=1e-15)
    np.testing.assert_allclose(v, np.tile([0.0, 1.0, 0.0], (9, 1)), atol=1e-15)
