"""Live wall contact of the axial-torsional twin: the normal force follows the axial force (Johancsik's
vector form over each node's tributary length), so steady tripping gives the soft-string trip-out and
trip-in hookloads, which a normal force frozen at the initial state misses; the band Jacobian holds."""
import numpy as np
import pytest

from drill_twin.models.axial_torsional import AxialTorsionalModel
from drill_twin.models.soft_string import SoftStringModel
from drill_twin.physics import axial_torsional as K
from drill_twin.twin import Twin

from test_twin_core import scene

HOOK_SPEED_M_S = 0.3  # 18 m/min


def erd(contact_normal="live", **sections):
    """ERD build-and-hold well, bit 90 m off bottom, not rotating."""
    sec = {"model": {"contact_normal": contact_normal, "torsional_damping": 0.0},
           "operation": {"bit_depth": "3900 m", "hook_speed": f"{HOOK_SPEED_M_S} m/s"},
           "setpoints": {"rpm": 0}}
    for k, v in sections.items():
        sec.setdefault(k, {}).update(v)
    return scene("erd_build_hold.yaml", **sec)


def steady_trip_hookload(sc, v_hook):
    """Hookload at constant hook speed after a 5 s ramp, mean over the last 8 s (two periods of the
    lightly damped first axial mode), less the mud drag sum(c_a) v the soft-string model does not have."""
    twin = Twin.from_scene(sc, setpoint_ramp_s=5.0)
    rec = twin.run(30.0, setpoints={"hook_velocity_m_s": v_hook})
    t = rec["t_s"]
    drag = twin.model.nodes[:, K.N_CA].sum() * v_hook  # + down: pulling out (v < 0) adds |drag|
    return float(rec["hookload_n"][t > t[-1] - 8.0].mean() + drag)


@pytest.mark.parametrize("operation, v_hook", [("trip_out", -HOOK_SPEED_M_S), ("trip_in", HOOK_SPEED_M_S)])
def test_steady_trip_gives_soft_string_hookload_and_frozen_normal_misses_it(operation, v_hook):
    """Live N within 1 % of the soft-string hookload (1 m segments, the twin 10 m); N frozen at the
    soft-string rotating state (the initial one) misses by more: about 8 % pulling out, where the tension
    and with it the build section's contact load grow, and 2.5 % running in."""
    ref = SoftStringModel(erd(), segment_m=1.0).run(operation).hookload_n
    live = steady_trip_hookload(erd("live"), v_hook)
    frozen = steady_trip_hookload(erd("frozen"), v_hook)
    err_live = abs(live / ref - 1)
    err_frozen = abs(frozen / ref - 1)
    assert err_live < 0.01, (live, ref)
    assert err_frozen > 2 * err_live + 0.01, (frozen, live, ref)


def test_static_normal_force_matches_soft_string_profile():
    """At the static (rotating off bottom) state the live normal force per node, summed over the string
    and over the build section, is the soft-string lateral load of the same string on 1 m segments."""
    sc = erd()
    model = AxialTorsionalModel.from_scene(sc)
    y = model.initial_state()
    fn = model.profiles(y)["normal_force_n"]
    ref = SoftStringModel(sc, segment_m=1.0).run("rotating")
    seg_len = np.diff(ref.md_m)
    assert fn.sum() == pytest.approx(np.sum(ref.normal_n_m * seg_len), rel=5e-3)
    md = model.node_md_m
    build = (md > 600) & (md < 2000)  # kick-off 500 m, 3 deg/30 m to 78.3 deg: build ends near 1283 m
    mids = 0.5 * (ref.md_m[:-1] + ref.md_m[1:])
    seg_build = (mids > md[build][0] - 5) & (mids < md[build][-1] + 5)
    assert fn[build].sum() == pytest.approx(np.sum((ref.normal_n_m * seg_len)[seg_build]), rel=1e-2)
    # frozen mode gives the stored soft-string value back, node by node
    model.prm[K.P_CONTACT_LIVE] = 0.0
    np.testing.assert_array_equal(model.profiles(y)["normal_force_n"], model.nodes[:, K.N_FN])


def test_vertical_well_has_no_wall_contact():
    sc = scene("vertical.yaml", model={"contact_normal": "live"})
    model = AxialTorsionalModel.from_scene(sc)
    y = model.initial_state()
    assert np.all(model.profiles(y)["normal_force_n"] == 0.0)


def test_band_jacobian_with_live_normal_force_equals_dense_differences():
    """The coloured band FD Jacobian against plain column-by-column differences of the whole rhs while
    the string moves (friction active): N_i reads e_(i-1), e_i, all inside half-bandwidth 4, and nothing
    of the dense Jacobian lies outside the band."""
    model = AxialTorsionalModel.from_scene(erd(), segment_m=50.0, bha_segment_m=20.0)
    y = model.initial_state()
    rng = np.random.default_rng(3)
    y[model.idx_v(np.arange(model.n_el + 1))] = -0.3 + 0.01 * rng.standard_normal(model.n_el + 1)
    y[K.TOP + K.NODE * np.arange(model.n_el) + 2] *= 1 + 0.05 * rng.standard_normal(model.n_el)
    model.ytyp = np.full(model.neq, 1e-6)
    band = model.jacobian_dense(0.0, y)
    f0 = np.empty(model.neq)
    model.rhs(0.0, y, f0)
    dense = np.zeros((model.neq, model.neq))
    f1 = np.empty(model.neq)
    for j in range(model.neq):
        h = 1.4901161193847656e-08 * max(abs(y[j]), 1e-6)
        yp = y.copy()
        yp[j] += h
        model.rhs(0.0, yp, f1)
        dense[:, j] = (f1 - f0) / (yp[j] - y[j])
    i, j = np.indices(dense.shape)
    outside = (j - i > model.uband) | (i - j > model.lband)
    assert np.abs(dense[outside]).max() == 0.0
    scale = np.abs(dense).max(axis=1, keepdims=True) + 1e-30
    assert np.max(np.abs(band - dense) / scale) < 1e-6
    # and the live normal force does enter: the element-stretch columns of the node rows are not zero
    model.prm[K.P_CONTACT_LIVE] = 0.0
    frozen = model.jacobian_dense(0.0, y)
    assert np.abs(frozen - band).max() > 0.0
