"""Soft-string torque and drag against closed forms, the PyPI peer `torque-drag` side by side, buckling
flags, and the `drill-twin td` outputs."""
from __future__ import annotations

import json
from math import cos, exp, pi, radians, sin, sqrt
from pathlib import Path

import numpy as np
import pytest

from drill_twin.cli.main import main
from drill_twin.models.soft_string import SoftStringModel, broomstick
from drill_twin.physics.soft_string import soft_string
from drill_twin.scene import load_scene, scene_from_dict

ROOT = Path(__file__).resolve().parents[1]
G = 9.80665
INCH = 0.0254
LBF_FT = 4.4482216152605 / 0.3048  # N/m per lbf/ft
STEEL = 7850.0


def pipe_scene(well, hole_in=8.5, friction=0.3, mud_sg=1.2, operation=None, pipe=None):
    pipe = pipe or {"type": "drill_pipe", "length": "fill", "od": "5 in", "id": "4.276 in",
                    "linear_weight": "19.5 lbf/ft"}
    total = well["survey"][-1][0] if "survey" in well else well["total_md"]
    return scene_from_dict({
        "well": well,
        "hole": [{"type": "open", "bottom": total, "diameter": f"{hole_in} in", "friction": friction}],
        "string": [pipe], "fluid": {"density": f"{mud_sg} sg"}, "operation": operation or {},
    })


# ------------------------------------------------------------------------------------------ closed forms

@pytest.mark.parametrize("inc_deg", [30.0, 60.0, 89.0])
def test_straight_inclined_section(inc_deg):
    """F = w L (cos(inc) +/- mu sin(inc)); rotating: F = w L cos(inc), torque = mu w L sin(inc) r."""
    length, mu, block = 1500.0, 0.3, 100e3
    scene = pipe_scene({"survey": [[0, inc_deg, 45], [length, inc_deg, 45]]}, friction=mu,
                       operation={"block_weight": "100 kN", "rpm": 60})
    w = 19.5 * LBF_FT * (1 - 1200 / STEEL)
    inc = radians(inc_deg)
    model = SoftStringModel(scene, 7.0)
    out = model.run("trip_out")
    assert out.hookload_n == pytest.approx(w * length * (cos(inc) + mu * sin(inc)) + block, rel=1e-10)
    assert model.run("trip_in").hookload_n == pytest.approx(w * length * (cos(inc) - mu * sin(inc)) + block, rel=1e-10)
    rot = model.run("rotating")
    assert rot.hookload_n == pytest.approx(w * length * cos(inc) + block, rel=1e-10)
    assert rot.surface_torque_nm == pytest.approx(mu * w * length * sin(inc) * 2.5 * INCH, rel=1e-10)
    # linear along MD, and the side force is the weight's normal part
    np.testing.assert_allclose(out.force_n, w * (length - out.md_m) * (cos(inc) + mu * sin(inc)), atol=1e-6)
    np.testing.assert_allclose(out.normal_n_m, w * sin(inc), rtol=1e-10)


def capstan_error(n_segments: int, mu=0.3, theta=pi / 2, f1=100e3) -> float:
    """Kernel on a weightless arc of angle theta in n segments, pulled with f1 at the bottom."""
    ang = np.linspace(0.0, theta, n_segments + 1)
    tangents = np.column_stack([np.sin(ang), np.zeros_like(ang), np.cos(ang)])
    ones = np.ones(n_segments)
    force, torque, _ = soft_string(tangents, ones * (100.0 / n_segments), 0.0 * ones, mu * ones, 0.1 * ones,
                                   f1, 0.0, 1.0, ones, 0.0 * ones)
    return force[0] / (f1 * exp(mu * theta)) - 1.0


def test_weightless_bend_capstan_converges_at_first_order():
    """F2 = F1 exp(mu |dtheta|); each segment applies 1 + 2 mu sin(dtheta/2), an O(dtheta) error overall."""
    ns = np.array([8, 16, 32, 64, 128, 256])
    errors = np.array([abs(capstan_error(int(n))) for n in ns])
    assert np.all(np.diff(errors) < 0), errors
    order = np.polyfit(np.log(1.0 / ns), np.log(errors), 1)[0]
    assert order == pytest.approx(1.0, abs=0.05)
    # leading term: per segment ln(1 + mu dtheta) = mu dtheta - (mu dtheta)^2 / 2, summed: mu^2 theta^2 / (2 n)
    assert errors[-1] == pytest.approx(0.3**2 * (pi / 2) ** 2 / (2 * 256), rel=0.02)


def test_weightless_string_pushed_through_a_90_degree_bend():
    """Mud as dense as steel makes the string weightless; pushing it down (sliding) through the build,
    the surface must push WOB exp(mu pi/2) (capstan on compression)."""
    mu, wob = 0.25, 50e3
    scene = pipe_scene({"profile": "horizontal", "kickoff_md": 500, "build_rate": "3 deg/30m", "total_md": 2000,
                        "station_interval": 30},
                       friction=mu, mud_sg=STEEL / 1000,
                       pipe={"type": "drill_pipe", "length": "fill", "od": "5 in", "id": "4.276 in"},
                       operation={"wob": "50 kN"})
    prof = SoftStringModel(scene, 1.0).run("sliding")
    assert prof.hookload_n == pytest.approx(-wob * exp(mu * pi / 2), rel=2e-4)


def test_vertical_string_hangs_its_buoyed_weight():
    """Vertical hole: hookload = sum(w_air L) (1 - rho_mud/rho_steel) + block weight, same for every
    off-bottom operation, no torque; axial force = buoyed weight below."""
    raw = {
        "well": {"profile": "vertical", "total_md": 2500},
        "hole": [{"type": "cased", "bottom": 1000, "diameter": "12.347 in", "friction": 0.2},
                 {"type": "open", "top": 1000, "bottom": 2500, "diameter": "12.25 in", "friction": 0.35}],
        "string": [{"type": "collar", "length": 200, "od": "8 in", "id": "2.8125 in"},
                   {"type": "drill_pipe", "length": "fill", "od": "5 in", "id": "4.276 in",
                    "linear_weight": "19.5 lbf/ft"}],
        "fluid": {"density": "1.5 sg"}, "operation": {"block_weight": "300 kN", "rpm": 90},
    }
    model = SoftStringModel(scene_from_dict(raw), 5.0)
    buoy = 1 - 1500 / STEEL
    w_collar = STEEL * G * pi / 4 * ((8 * INCH) ** 2 - (2.8125 * INCH) ** 2) * buoy
    w_pipe = 19.5 * LBF_FT * buoy
    expected = w_collar * 200 + w_pipe * 2300 + 300e3
    for op in ("trip_out", "trip_in", "rotating", "back_reaming", "reaming"):
        prof = model.run(op)
        assert prof.hookload_n == pytest.approx(expected, rel=1e-12), op
        assert prof.surface_torque_nm == pytest.approx(0.0, abs=1e-6), op
    md = model.run("trip_out").md_m
    below = np.where(md >= 2300, w_collar * (2500 - md), w_collar * 200 + w_pipe * (2300 - md))
    np.testing.assert_allclose(model.run("trip_out").force_n, below, rtol=1e-12, atol=1e-6)


# -------------------------------------------------------------------------------------- peer: torque-drag

def test_side_by_side_with_torque_drag():
    """The PyPI peer torque-drag 0.1.1 (+ well-profile 0.8.1 for the path) on the ERD build-and-hold well:
    kick-off 500 m, 3 deg/30 m to 78.3 deg, hold to 4000 m MD; 5 in x 4.276 in pipe, 1.2 sg mud, 8.5 in
    hole, friction 0.25. Surface hookloads and torque must agree within 0.5 %.

    Peer quirks (read in torque_drag/main.py) and how this test matches them:
    - friction must be a LIST: given a scalar, calc() silently uses 0.24 everywhere;
    - pipe weight is rho_steel * 9.81 * area (g = 9.81, plain pipe): our scene gives that linear weight
      and no tool joints; the buoyancy factor 1 - rho_mud/rho_steel is the same in both;
    - hookload is the surface force with no block weight: block weight 0 here;
    - torque arm is the pipe OD / 2: without tool joints ours is the same;
    - its bit force is tension-positive (`wob` is added to the bottom force): WOB 80 kN is passed as -80;
    - its 'static' case is rotating (no axial friction, torque with full friction), 'hoisting' trip out,
      'lowering' trip in (sliding when wob is set);
    - not compensated: each of its 1 m steps takes the weight and mean inclination of the step above
      (an index shift), worth ~0.01 % here.
    The peer's path is its own 1 m J-profile; ours is our generator (exact arcs, 1 m segments).
    """
    import torque_drag as td  # test dependency (setup.py extras "test")
    import well_profile as wp

    def peer(**kw):
        well = wp.get(4000, profile="J", kop=500, eob=500 + 78.3 / 3 * 30, build_angle=78.3)
        traj = well.trajectory
        return td.calc(traj, {"pipe": {"od": 5, "id": 4.276, "shoe": 4000}, "odAnn": 8.5},
                       {"rhof": 1.2, "rhod": 7.85}, case="all", fric=[0.25] * len(traj), torque_calc=True, **kw)

    area = pi / 4 * ((5 * INCH) ** 2 - (4.276 * INCH) ** 2)
    scene = scene_from_dict({
        "well": {"profile": "build_and_hold", "kickoff_md": "500 m", "build_rate": "3 deg/30m",
                 "max_inclination": "78.3 deg", "total_md": "4000 m", "station_interval": "30 m"},
        "hole": [{"type": "open", "bottom": 4000, "diameter": "8.5 in", "friction": 0.25}],
        "string": [{"type": "drill_pipe", "length": "fill", "od": "5 in", "id": "4.276 in",
                    "linear_weight": 7850 * 9.81 * area, "density": 7850}],
        "fluid": {"density": "1.2 sg"},
        "operation": {"rpm": 50, "wob": "80 kN", "bit_torque": "4 kN*m", "block_weight": 0},
    })
    model = SoftStringModel(scene, 1.0)
    off, on = peer(), peer(wob=-80, tbit=4)

    def rel(ours, theirs_k):
        return abs(ours / (theirs_k * 1e3) - 1)

    pairs = [("trip_out", off, "hoisting"), ("trip_in", off, "lowering"), ("rotating", off, "static"),
             ("drilling", on, "static"), ("sliding", on, "lowering")]
    for op, res, case in pairs:
        prof = model.run(op)
        assert rel(prof.hookload_n, res.force[case][0]) < 0.005, op
        # and along MD (peer stations are 1 m apart, ours too): within 0.5 % of the peak force
        peer_f = np.asarray(res.force[case]) * 1e3
        ours_f = np.interp(res.depth, prof.md_m, prof.force_n)
        assert np.max(np.abs(ours_f - peer_f)) < 0.005 * np.max(np.abs(peer_f)), op
    assert rel(model.run("rotating").surface_torque_nm, off.torque["static"][0]) < 0.005
    assert rel(model.run("drilling").surface_torque_nm, on.torque["static"][0]) < 0.005


# --------------------------------------------------------------------------------------------- buckling

def horizontal_scene(wob="120 kN"):
    return pipe_scene({"profile": "horizontal", "kickoff_md": 1000, "build_rate": "6 deg/30m", "total_md": 3000,
                       "station_interval": 10},
                      hole_in=6.125, friction=0.3, mud_sg=1.1,
                      pipe={"type": "drill_pipe", "length": "fill", "od": "4 in", "id": "3.34 in",
                            "linear_weight": "14 lbf/ft"},
                      operation={"wob": wob})


def test_buckling_flags_a_compressed_lateral_and_not_a_string_in_tension():
    scene = horizontal_scene()
    model = SoftStringModel(scene, 2.0)
    eob = 1000 + 90 / 6 * 30  # 1450 m
    # the limits themselves, from the inputs: Dawson-Paslay in the lateral, Chen = sqrt(2) x, Wu in vertical
    ei = 207e9 * pi / 64 * ((4 * INCH) ** 4 - (3.34 * INCH) ** 4)
    w = 14 * LBF_FT * (1 - 1100 / STEEL)
    rc = (6.125 - 4) * INCH / 2
    pulled = model.run("trip_out")
    assert pulled.force_n.min() >= 0.0
    ok = model.buckling(pulled)
    assert ok.sinusoidal_ranges_m == [] and ok.helical_ranges_m == []
    lateral = ok.md_m > eob + 1
    np.testing.assert_allclose(ok.sinusoidal_limit_n[lateral], 2 * sqrt(ei * w / rc), rtol=1e-9)
    np.testing.assert_allclose(ok.helical_limit_n[lateral], 2 * sqrt(2) * sqrt(ei * w / rc), rtol=1e-9)
    vertical = ok.md_m < 1000
    np.testing.assert_allclose(ok.sinusoidal_limit_n[vertical], 2.55 * (ei * w * w) ** (1 / 3), rtol=1e-9)

    pushed = model.run("sliding")
    check = model.buckling(pushed)
    assert check.sinusoidal_ranges_m, "a 120 kN push along a 1550 m lateral must buckle it"
    compression = -0.5 * (pushed.force_n[:-1] + pushed.force_n[1:])
    for a, b in check.sinusoidal_ranges_m:
        inside = (check.md_m > a) & (check.md_m < b)
        assert np.all(compression[inside] > check.sinusoidal_limit_n[inside])
    flagged = np.zeros_like(check.md_m, bool)
    for a, b in check.sinusoidal_ranges_m:
        flagged |= (check.md_m > a) & (check.md_m < b)
    assert np.any(flagged & lateral)
    assert not np.any(~flagged & (compression > check.sinusoidal_limit_n))
    for a, b in check.helical_ranges_m:  # helical lies within sinusoidal
        assert any(a >= c - 1e-9 and b <= d + 1e-9 for c, d in check.sinusoidal_ranges_m)


# -------------------------------------------------------------------------------------------- broomstick

def test_broomstick_in_vertical_hole_is_friction_free():
    scene = load_scene(ROOT / "config" / "scenes" / "vertical.yaml")
    depths = [1000.0, 2000.0, 3000.0]
    data = broomstick(scene, [0.1, 0.4], depths, segment_m=10.0)
    below_top = sum(c.length_m for c in scene.string[:-1])
    w_bha = sum(c.linear_mass_kg_m * c.length_m for c in scene.string[:-1]) * G
    w_dp = scene.string[-1].linear_mass_kg_m * G
    buoy = 1 - scene.fluid.density_kg_m3 / STEEL
    for j, d in enumerate(depths):
        expected = (w_bha + w_dp * (d - below_top)) * buoy + scene.operation.block_weight_n
        for op in ("trip_out", "trip_in", "rotating"):
            np.testing.assert_allclose(data[op][:, j], expected, rtol=1e-12)


# --------------------------------------------------------------------------------------------------- CLI

def test_cli_json_has_the_surface_values_and_profiles(capsys):
    path = ROOT / "config" / "scenes" / "erd_build_hold.yaml"
    assert main(["td", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    s = out["surface"]
    for op in ("trip_out", "trip_in", "rotating"):
        assert np.isfinite(s[op]["hookload_n"])
    assert s["trip_out"]["hookload_n"] > s["rotating"]["hookload_n"] > s["trip_in"]["hookload_n"]
    assert s["rotating"]["torque_nm"] > 0 and s["trip_out"]["torque_nm"] == 0
    prof = out["profiles"]
    assert prof["md_m"][0] == 0 and prof["md_m"][-1] == pytest.approx(4000)
    assert len(prof["trip_out"]["force_n"]) == len(prof["md_m"])
    # hookload = surface force + block weight (350 kN in the scene)
    assert s["trip_out"]["hookload_n"] == pytest.approx(prof["trip_out"]["force_n"][0] + 350e3, abs=1e-2)
    # the drilling torque at the bit is the scene's bit torque
    assert prof["drilling"]["torque_nm"][-1] == pytest.approx(4e3, rel=1e-9)


def test_cli_table_plot_and_broomstick(tmp_path, capsys):
    path = ROOT / "config" / "scenes" / "horizontal.yaml"
    plot, broom = tmp_path / "td.png", tmp_path / "broom.png"
    assert main(["td", str(path), "--plot", str(plot), "--broomstick", str(broom), "--depth-step", "250",
                 "--segment", "5"]) == 0
    text = capsys.readouterr().out
    assert "hookload kN" in text and "trip_out" in text and "sliding" in text
    for f in (plot, broom):
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_options_are_one_line_errors(tmp_path, capsys):
    path = ROOT / "config" / "scenes" / "vertical.yaml"
    assert main(["td", str(path), "--segment", "0"]) == 2
    assert main(["td", str(path), "--plot", str(tmp_path / "nope" / "x.png")]) == 2
    assert main(["td", str(path), "--broomstick", str(tmp_path / "x.png"), "--frictions", "a,b"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("drill-twin td: error: --") for line in err)
