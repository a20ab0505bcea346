"""Quasi-static compression of a pipe on the low side of an inclined hole (the ANCF string in the hole,
drill_twin.models.ancf_hole.AncfInHole, frictionless wall, lateral weight of a 60 deg hole, ends held
sideways): Newton continuation along the sinusoidal branch, which starts at the Dawson-Paslay load, with the
lowest eigenvalue of the tangent stiffness and the buckled ranges (drill_twin.models.ancf_lateral) at each
load. The branch ends where Newton no longer finds it (the pipe snaps to the helix): the helical onset on
loading of this model, printed against Chen et al. (2 sqrt(2) sqrt(E I w / r)) and Wu & Juvkam-Wold
(2 (2 sqrt(2) - 1) sqrt(E I w / r)).

loading_and_unloading: the two variants of the helical onset (Wu & Juvkam-Wold 1993: on loading the helix forms
at 2 (2 sqrt(2) - 1) sqrt(E I w / r) = 1.83 F_DP, where the sinusoidal branch ends; on unloading it persists
down to 2 sqrt(2) sqrt(E I w / r) = 1.41 F_DP, Chen et al.'s load). Loading: the load raised in steps, each
state found by energy descent from the last (drill_twin.models.ancf_static.energy_descent: a stable state; an
unstable sinusoid is left along its lowest mode), read for a helix; unloading: from that helix the load lowered in
steps, each state found by energy descent from the last, until no helical range is left. At the helix the pitch
(against pi sqrt(8 E I / F), Lubinski et al.) and the mean wall contact force per length (against r_c F^2 / (4 E
I), Mitchell) are read.

energy_crossover: the potential energy of the two branches against the load: energy descent keeps the loaded pipe
on (meta)stable sinusoids far past Chen's load (2.6 F_DP), but above the crossover the helix is the lower-energy
state, the one a slow ramp with disturbances enough to cross the barrier ends in. dynamic_ramp: the ramp in time
(IDA, damped), where the pipe leaves the sinusoid for the helix (minutes of CPU at the snap; not in the tests).
`python -m drill_twin.verify.helical_onset [--unloading | --from-helix | --energy | --ramp]`; tests/test_helical_onset.py.
"""
from __future__ import annotations

import sys
import time

import numpy as np

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.models.ancf_hole import AncfInHole
from drill_twin.models.ancf_lateral import LateralOutputs
from drill_twin.models.ancf_static import energy_descent
from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import contact as C
from drill_twin.physics.buckling_shape import chen_helical_n, dawson_paslay_n, helix_pitch_m

OD, ID, E, RHO = 0.127, 0.1086, 2.07e11, 7850.0
A = np.pi / 4 * (OD**2 - ID**2)
I = np.pi / 64 * (OD**4 - ID**4)
WB = RHO * A * 9.81 * (1 - 1200 / 7850)
R, RC = 0.108, OD / 2
CLR = R - RC
INC = np.radians(60.0)


def _setup(n_el, L, k):
    """The pipe in the hole (ends held sideways, lateral weight of the 60 deg hole) with its Newton solver."""
    w_lat = WB * np.sin(INC)
    f_dp = float(dawson_paslay_n(E * I, WB, INC, CLR))
    beam = AncfBeam.straight(np.full(n_el, L), E * A, E * I, 8.0e10 * 2 * I, RHO * A, RHO * 2 * I,
                             direction=(1.0, 0.0, 0.0))
    beam.add_line_load(np.array([0.0, 0.0, -w_lat]))
    beam.hold(n_el, ("x", "y", "dy"))
    beam.hold(0, ("theta", "y", "dy"))
    cp = np.zeros((n_el + 1, AC.CP_COLS))
    cp[:-1, AC.CP_ELEM], cp[:-1, AC.CP_S] = np.arange(n_el), -1.0
    cp[-1, AC.CP_ELEM], cp[-1, AC.CP_S] = n_el - 1, 1.0
    cp[:, AC.CP_RC], cp[:, AC.CP_RH] = RC, R
    axis = (np.array([[-5.0, 0, 0], [n_el * L + 5.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([n_el * L + 10.0]))
    m = AncfInHole(beam, cp, axis, C.contact_parameters(k, onset_m=1e-8))
    lat = LateralOutputs(m, [], down=(0.0, 0.0, -1.0))
    n, free = beam.n, ~beam.fixed
    J0, r, zero = np.zeros((m.neq, m.neq)), np.empty(m.neq), np.zeros(m.neq)

    def stiffness(y):
        J0[:] = 0.0
        m.jacobian(0.0, y, zero, 0.0, J0)
        K = J0[1::2, 0::2][np.ix_(free, free)]
        return 0.5 * (K + K.T)

    def solve(q, F):
        beam.Q_const[0] = F
        for it in range(300):
            y = m.state(q, np.zeros(n))
            m.residual(0.0, y, zero, r)
            f = r[1::2][free]
            if np.abs(f).max() < 1e-6 * w_lat * L:
                return q, y
            J0[:] = 0.0
            m.jacobian(0.0, y, zero, 0.0, J0)
            dq = np.linalg.solve(J0[1::2, 0::2][np.ix_(free, free)], f)
            q = q.copy()
            q[free] -= min(1.0, 0.1 * CLR / np.abs(dq).max()) * dq
        return None, y

    return beam, m, lat, solve, stiffness, f_dp, w_lat


def _helical_stats(beam, m, lat, y, F):
    """Helical ranges of the state y, pitch over the longest one and its mean wall force per length."""
    ranges = [b for b in lat.buckled(y) if b.kind == "helical"]
    if not ranges:
        return ranges, float("nan"), float("nan")
    h = max(ranges, key=lambda b: b.md_bottom_m - b.md_top_m)
    sh = lat.shape(y)
    sel = (sh["md_m"] >= h.md_top_m) & (sh["md_m"] <= h.md_bottom_m)
    phi = np.unwrap(np.arctan2(sh["v_m"][sel], sh["u_m"][sel]))
    md = sh["md_m"][sel]
    pitch = 2 * np.pi * (md[-1] - md[0]) / abs(phi[-1] - phi[0])
    mdc, fn = lat.contact_force(y)
    selc = (mdc >= h.md_top_m) & (mdc < h.md_bottom_m)
    per_length = float(fn[selc].sum() / (h.md_bottom_m - h.md_top_m))
    return ranges, float(pitch), per_length


def _helix_laid(beam, n_el, L, F):
    """The pipe laid on the wall as a helix of pitch pi sqrt(8 E I / F) (a whole number of turns between the held
    ends, which stay on the low side)."""
    length = n_el * L
    turns = max(1, int(round(length / float(helix_pitch_m(E * I, F)))))
    q = beam.q_ref.copy().reshape(-1, 7)
    s = np.arange(n_el + 1) * L
    phi = 2 * np.pi * turns * s / length
    dphi = 2 * np.pi * turns / length
    rad = CLR - 1e-4
    q[:, 1] += rad * np.sin(phi)
    q[:, 2] += -rad * np.cos(phi)
    t = np.stack([np.ones_like(s), rad * dphi * np.cos(phi), rad * dphi * np.sin(phi)], axis=1)
    q[:, 4:7] = t / np.linalg.norm(t, axis=1)[:, None]
    q = q.ravel()
    held = beam.fixed
    q[held] = beam.q_ref[held]
    return q


def _potential_energy(beam, m, q, F, k):
    """Potential energy of the pipe in the hole under the end load F: elastic (eq. 11) less the work of the constant
    loads (lateral weight, end load) plus the wall's penalty energy k delta^2 / 2 per check point (the linear contact
    law; its onset width, 1e-8 m, is far below the penetrations N / k ~ 1e-5 m). Its gradient is the net force at
    rest, which energy descent zeroes."""
    beam.Q_const[0] = F
    m.forces(0.0, q, np.zeros(beam.n), False)
    wall = 0.5 * k * float((np.maximum(m.delta, 0.0) ** 2).sum())
    return beam.energy(q) - float(beam.Q_const @ (q - beam.q_ref)) + wall


def energy_crossover(step=0.05, top_ratio=2.2, n_el=60, L=2.0, k=5.0e7, echo=print):
    """Where the helix becomes the lower-energy state (the Maxwell load of the two branches): the sinusoidal branch
    loaded from 1.1 F_DP to top_ratio in steps (each state by energy descent from the last, as loading_and_unloading:
    stable sinusoids all the way, no helix forms on its own) and the helical branch unloaded from a helix laid at
    top_ratio down to 1.1 F_DP; the potential energy of both at each load; the crossover is the load (linear in the
    energy difference between grid loads) above which the helix's energy stays below the sinusoid's, read where both
    states are of their kind (all ranges sinusoidal / a helical range and no sinusoidal one).
    {"crossover" (F / F_DP or None), "chen", "wjw", "rows": [(ratio, E_sinusoid J, E_helix J, sinusoid kinds,
    helix kinds)]}."""
    beam, m, lat, solve, stiffness, f_dp, w_lat = _setup(n_el, L, k)
    n = beam.n
    descend = _descender(beam, m, w_lat, L)
    ratios = np.round(np.arange(1.1, top_ratio + 0.5 * step, step), 6)

    def kinds(q):
        return sorted({b.kind for b in lat.buckled(m.state(q, np.zeros(n)))})

    q = beam.q_ref.copy()
    q[2::7] -= CLR + w_lat * L / k
    q, y = solve(q, ratios[0] * f_dp)  # straight, past the onset: left along its unstable mode
    w, V = np.linalg.eigh(stiffness(y))
    mode = np.zeros(n)
    mode[~beam.fixed] = V[:, 0]
    q = q + 0.5 * CLR * mode / np.abs(mode[1::7]).max()
    sin_rows = {}
    for r in ratios:
        q = descend(q, r * f_dp)
        sin_rows[r] = (_potential_energy(beam, m, q, r * f_dp, k), kinds(q))
    qh = _helix_laid(beam, n_el, L, ratios[-1] * f_dp)
    rows = []
    for r in ratios[::-1]:
        qh = descend(qh, r * f_dp)
        e_h = _potential_energy(beam, m, qh, r * f_dp, k)
        rows.append((float(r), sin_rows[r][0], e_h, sin_rows[r][1], kinds(qh)))
        echo(f"F/F_DP {r:.3f}: sinusoid {sin_rows[r][0]:.1f} J {sin_rows[r][1]}, helix {e_h:.1f} J {kinds(qh)}, "
             f"helix - sinusoid {e_h - sin_rows[r][0]:+.1f} J")
    rows.reverse()
    crossover = None
    for (r0, s0, h0, k0s, k0h), (r1, s1, h1, k1s, k1h) in zip(rows[:-1], rows[1:]):
        pure = all(ks == ["sinusoidal"] for ks in (k0s, k1s)) and all(kh == ["helical"] for kh in (k0h, k1h))
        d0, d1 = h0 - s0, h1 - s1
        if pure and d0 > 0.0 >= d1 and all(h - s < 0.0 for r, s, h, _, _ in rows if r >= r1):
            crossover = r0 + (r1 - r0) * d0 / (d0 - d1)
            break
    return {"crossover": crossover, "chen": float(chen_helical_n(E * I, WB, INC, CLR) / f_dp),
            "wjw": 2 * np.sqrt(2) - 1, "rows": rows}


def dynamic_ramp(duration_s=60.0, start_ratio=1.1, end_ratio=2.5, mass_damping=1.0, wall_damping=2000.0, n_el=60,
                 L=2.0, k=5.0e7, sample_s=1.0, stop_past=0.1, echo=print):
    """The slow compression ramp in time: from the stable sinusoid at start_ratio F_DP (energy descent) the end load
    raised linearly to end_ratio over duration_s, the pipe's dynamics integrated by IDA (drill_twin.solve.residual_bdf,
    order <= 2) with mass-proportional damping mass_damping (1/s) and the wall's damping wall_damping (N s/m, eq. 13
    with e2 = 1, e3 = 0), the helical ranges read every sample_s; stops stop_past F_DP past the first helix.
    {"onset": F / F_DP of the first sample with a helical range (None: none up to end_ratio), "last_straight": the
    sample before it, "chen", "wjw", "rows": [(t, F / F_DP, helical ranges)]}. Costly where the pipe snaps (minutes)."""
    from drill_twin.solve.residual_bdf import ResidualBDF

    beam, m, lat, solve, stiffness, f_dp, w_lat = _setup(n_el, L, k)
    n = beam.n
    descend = _descender(beam, m, w_lat, L)
    q = beam.q_ref.copy()
    q[2::7] -= CLR + w_lat * L / k
    q, y = solve(q, start_ratio * f_dp)
    w, V = np.linalg.eigh(stiffness(y))
    mode = np.zeros(n)
    mode[~beam.fixed] = V[:, 0]
    q = descend(q + 0.5 * CLR * mode / np.abs(mode[1::7]).max(), start_ratio * f_dp)
    m.D = m.D + mass_damping * m.M
    m.prm[C.C_C] = wall_damping

    def load(t):
        beam.Q_const[0] = f_dp * (start_ratio + (end_ratio - start_ratio) * min(max(t, 0.0), duration_s) / duration_s)

    def res(t, yy, yp, out):
        load(t)
        m.residual(t, yy, yp, out)

    def jac(t, yy, yp, cj, ab):
        load(t)
        m.residual_band_jacobian(t, yy, yp, cj, ab)

    def cyp(t, yy):
        load(t)
        return m.consistent_yp(t, yy)

    y0 = m.state(q, np.zeros(n))
    solver = ResidualBDF(res, y0, cyp(0.0, y0), lband=m.lband, uband=m.uband, band_jacfn=jac, rtol=1e-5, atol=1e-8,
                         max_order=2, max_num_steps=2_000_000, consistent_yp=cyp)
    rows, onset, before, t = [], None, start_ratio, 0.0
    while t < duration_s - 1e-9:
        t = min(t + sample_s, duration_s)
        yy = solver.advance_to(t)
        ratio = start_ratio + (end_ratio - start_ratio) * t / duration_s
        hel = [(b.md_top_m, b.md_bottom_m, b.turns) for b in lat.buckled(np.asarray(yy)) if b.kind == "helical"]
        rows.append((t, ratio, hel))
        echo(f"t {t:.1f} s, F/F_DP {ratio:.3f}: helical {[(round(a), round(b), round(c, 1)) for a, b, c in hel]}")
        if hel and onset is None:
            onset = ratio
        elif onset is None:
            before = ratio
        if onset is not None and ratio >= onset + stop_past:
            break
    return {"onset": onset, "last_straight": before, "chen": float(chen_helical_n(E * I, WB, INC, CLR) / f_dp),
            "wjw": 2 * np.sqrt(2) - 1, "rows": rows}


def _descender(beam, m, w_lat, L):
    """descend(q, F): the stable state reached by energy descent from q under the end load F."""
    n, held = beam.n, beam.fixed.copy()

    def gradient(q, want_jac):
        m.forces(0.0, q, np.zeros(n), want_jac)
        return m.net_force, (m.stiffness_band if want_jac else None)

    def descend(q, F):
        beam.Q_const[0] = F
        return energy_descent(gradient, q, held, beam.q_ref, CLR, 1e-6 * w_lat * L, max_iter=800)[0]

    return descend


def _unload(beam, m, lat, descend, q, start_ratio, unload_step, f_dp, echo):
    """Lower the load from start_ratio F_DP in steps of unload_step, each state by energy descent from the last,
    until the helix unwinds (or 0.9 F_DP): the lowest F / F_DP that still holds a helix."""
    n = beam.n
    last = start_ratio
    ratio = round(start_ratio - unload_step, 6)
    while ratio > 0.9:
        q = descend(q, ratio * f_dp)
        y = m.state(q, np.zeros(n))
        ranges, _, _ = _helical_stats(beam, m, lat, y, ratio * f_dp)
        echo(f"unloading F/F_DP {ratio:.3f}: "
             f"{[(round(b.md_top_m), round(b.md_bottom_m), round(b.turns, 2)) for b in ranges] or 'no helix'}")
        if not ranges:
            break
        last = ratio
        ratio = round(ratio - unload_step, 6)
    return last


def loading_and_unloading(n_el=60, L=2.0, k=5.0e7, load_step=0.02, unload_step=0.02, echo=print):
    """{"loading_onset", "unloading_onset" (F / F_DP), "chen", "wjw" (F / F_DP), "pitch_m", "pitch_ref_m",
    "contact_n_m", "contact_ref_n_m", "force_n" (where the helix was read)}."""
    beam, m, lat, solve, stiffness, f_dp, w_lat = _setup(n_el, L, k)
    n = beam.n
    descend = _descender(beam, m, w_lat, L)

    q = beam.q_ref.copy()
    q[2::7] -= CLR + w_lat * L / k
    q, y = solve(q, 1.1 * f_dp)
    w, V = np.linalg.eigh(stiffness(y))
    mode = np.zeros(n)
    mode[~beam.fixed] = V[:, 0]
    q = q + 0.5 * CLR * mode / np.abs(mode[1::7]).max()
    ratio, loading = 1.1, None
    while ratio < 2.6:  # each load's state by energy descent from the last: a stable one (a saddle is left)
        q = descend(q, ratio * f_dp)
        y = m.state(q, np.zeros(n))
        ranges, pitch, fc = _helical_stats(beam, m, lat, y, ratio * f_dp)
        if ranges:
            echo(f"loading F/F_DP {ratio:.3f}: helix {[(round(b.md_top_m), round(b.md_bottom_m)) for b in ranges]}")
            loading = ratio
            break
        ratio = round(ratio + load_step, 6)
    out = {"loading_onset": loading, "chen": float(chen_helical_n(E * I, WB, INC, CLR) / f_dp),
           "wjw": 2 * np.sqrt(2) - 1, "f_dp_n": f_dp}
    if loading is None:
        out["unloading_onset"] = None
        return out
    F = loading * f_dp
    y = m.state(q, np.zeros(n))
    _, pitch, fc = _helical_stats(beam, m, lat, y, F)
    out.update(force_n=F, pitch_m=pitch, pitch_ref_m=float(helix_pitch_m(E * I, F)), contact_n_m=fc,
               contact_ref_n_m=CLR * F ** 2 / (4 * E * I))
    echo(f"helix at F/F_DP {loading:.3f}: pitch {pitch:.2f} m (pi sqrt(8EI/F) {out['pitch_ref_m']:.2f} m), wall "
         f"force {fc:.1f} N/m (r_c F^2/(4EI) {out['contact_ref_n_m']:.1f} N/m)")
    out["unloading_onset"] = _unload(beam, m, lat, descend, q, loading, unload_step, f_dp, echo)
    return out


def continuation(ratios, n_el=60, L=2.0, k=5.0e7, echo=print):
    """[(F / F_DP, converged, lowest eigenvalue, max |angle from the low side|, ranges)] along the branch."""
    beam, m, lat, solve, stiffness, f_dp, w_lat = _setup(n_el, L, k)
    n, free = beam.n, ~beam.fixed
    q = beam.q_ref.copy()
    q[2::7] -= CLR + w_lat * L / k
    q, y = solve(q, 1.1 * f_dp)  # straight, just above the onset: unstable
    w, V = np.linalg.eigh(stiffness(y))
    mode = np.zeros(n)
    mode[free] = V[:, 0]
    q = q + 0.5 * CLR * mode / np.abs(mode[1::7]).max()  # onto the sinusoidal branch along the unstable mode
    out = []
    for ratio in ratios:
        t0 = time.perf_counter()
        qn, y = solve(q, ratio * f_dp)
        if qn is None:
            out.append((ratio, False, float("nan"), float("nan"), []))
            echo(f"F/F_DP {ratio:.3f}: no equilibrium on the branch (Newton, 300 iterations)")
            break
        q = qn
        lam = float(np.linalg.eigvalsh(stiffness(y))[0])
        sh = lat.shape(y)
        phi = float(np.abs(np.arctan2(sh["v_m"], sh["u_m"])).max())
        ranges = lat.buckled(y)
        out.append((ratio, True, lam, phi, ranges))
        echo(f"F/F_DP {ratio:.3f}: lowest eigenvalue {lam:.3e}, max angle {phi:.3f} rad, ranges "
             f"{[(round(b.md_top_m), round(b.md_bottom_m), b.kind) for b in ranges]} ({time.perf_counter() - t0:.1f} s)")
    return out


def main():
    if "--ramp" in sys.argv[1:]:
        out = dynamic_ramp()
        print(f"dynamic ramp: sinusoidal at {out['last_straight']:.3f} F_DP, helical at {out['onset']} F_DP "
              f"(Chen {out['chen']:.3f}, Wu & Juvkam-Wold loading {out['wjw']:.3f})")
        return
    if "--energy" in sys.argv[1:]:
        out = energy_crossover()
        print(f"the helix's energy falls below the sinusoid's at {out['crossover']} F_DP (Chen {out['chen']:.3f}, "
              f"Wu & Juvkam-Wold loading {out['wjw']:.3f})")
        return
    if "--from-helix" in sys.argv[1:]:
        out = unloading_from_helix()
        print(f"helix persists on unloading down to {out['unloading_onset']} F_DP (Chen {out['chen']:.3f}, "
              f"Wu & Juvkam-Wold loading {out['wjw']:.3f})")
        return
    if "--unloading" in sys.argv[1:]:
        out = loading_and_unloading()
        print(f"helical onset on loading {out['loading_onset']} F_DP (Wu & Juvkam-Wold {out['wjw']:.3f}), on "
              f"unloading {out['unloading_onset']} F_DP (Chen {out['chen']:.3f})")
        return
    ratios = np.concatenate([np.arange(1.1, 1.7, 0.2), np.arange(1.7, 1.79, 0.05), np.arange(1.80, 2.0, 0.01)])
    out = continuation(ratios)
    last = max((o[0] for o in out if o[1]), default=float("nan"))
    chen = float(chen_helical_n(E * I, WB, INC, CLR) / dawson_paslay_n(E * I, WB, INC, CLR))
    wjw = (2 * np.sqrt(2) - 1)  # in units of F_DP = 2 sqrt(E I w / r)
    print(f"sinusoidal branch found up to {last:.3f} F_DP; Chen {chen:.3f} F_DP (ratio {last / chen:.3f}), "
          f"Wu & Juvkam-Wold {wjw:.3f} F_DP (ratio {last / wjw:.3f})")



def unloading_from_helix(start_ratio=2.2, unload_step=0.02, n_el=60, L=2.0, k=5.0e7, echo=print):
    """The unloading variant from a helix laid on the wall (pitch pi sqrt(8 E I / F) at start_ratio F_DP, the
    held ends on the low side), relaxed by energy descent, then the load lowered in steps until the helix
    unwinds: {"start_helix": ranges at the start, "unloading_onset": lowest F / F_DP with a helix, "pitch_m",
    "pitch_ref_m", "contact_n_m", "contact_ref_n_m", "force_n" (at the start), "chen", "wjw"}."""
    beam, m, lat, solve, stiffness, f_dp, w_lat = _setup(n_el, L, k)
    n, held = beam.n, beam.fixed.copy()
    descend = _descender(beam, m, w_lat, L)

    F0 = start_ratio * f_dp
    q = descend(_helix_laid(beam, n_el, L, F0), F0)
    y = m.state(q, np.zeros(n))
    ranges, pitch, fc = _helical_stats(beam, m, lat, y, F0)
    out = {"start_helix": [(b.md_top_m, b.md_bottom_m, b.turns) for b in ranges], "force_n": F0, "pitch_m": pitch,
           "pitch_ref_m": float(helix_pitch_m(E * I, F0)), "contact_n_m": fc, "contact_ref_n_m": CLR * F0 ** 2 / (4 * E * I),
           "chen": float(chen_helical_n(E * I, WB, INC, CLR) / f_dp), "wjw": 2 * np.sqrt(2) - 1, "unloading_onset": None}
    echo(f"helix at F/F_DP {start_ratio:.3f}: {out['start_helix']}, pitch {pitch:.2f} m (ref {out['pitch_ref_m']:.2f}),"
         f" wall force {fc:.1f} N/m (ref {out['contact_ref_n_m']:.1f})")
    if not ranges:
        return out
    out["unloading_onset"] = _unload(beam, m, lat, descend, q, start_ratio, unload_step, f_dp, echo)
    return out


if __name__ == "__main__":
    main()
