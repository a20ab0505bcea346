"""Sinusoidal buckling onset of a pipe on the low side of a straight inclined hole (ANCF beam + wall contact
of drill_twin.physics.contact): the compressed straight state loses stability (the tangent stiffness, beam
plus contact, gets a negative eigenvalue) within 5 % of Dawson & Paslay (1984),
F_s = 2 sqrt(E I w_b sin(inc) / r_c), in a lateral sinusoid of half wavelength pi (E I r_c / (w_b sin inc))^(1/4).
The wall's lateral restoring stiffness here is the contact law's own f_n / d (the pipe rolling up the wall
against its weight), so this holds the contact geometry and its Jacobian against the closed form."""
import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.physics import ancf_contact as AC
from drill_twin.physics import contact as C
from drill_twin.physics.ancf_assembly import BAND, band_to_dense
from drill_twin.solve.statics import newton

OD, ID, E, RHO = 0.127, 0.1086, 2.07e11, 7850.0
A = np.pi / 4 * (OD**2 - ID**2)
I = np.pi / 64 * (OD**4 - ID**4)
WB = RHO * A * 9.81 * (1 - 1200 / 7850)
R, RC = 0.108, OD / 2
CLR = R - RC
W_LAT = WB * np.sin(np.radians(60.0))
N_EL, L, K = 60, 2.0, 5.0e7
F_DP = 2 * np.sqrt(E * I * W_LAT / CLR)
HALF_WAVE = np.pi * (E * I * CLR / W_LAT) ** 0.25
AXIS = (np.array([[-5.0, 0, 0], [N_EL * L + 5.0, 0, 0]]), np.array([[1.0, 0, 0]]), np.array([N_EL * L + 10.0]))
PRM = C.contact_parameters(K, onset_m=1e-8)


def _contact(beam, cp, q, jac):
    n = q.size
    Q, abK, abC = np.zeros(n), np.zeros((2 * BAND + 1, n)), np.zeros((2 * BAND + 1, n))
    npt = cp.shape[0]
    AC.assemble_contact(q, np.zeros(n), beam.L, cp, np.zeros(npt, dtype=np.int64), *AXIS, PRM, Q, abK, abC, jac,
                        np.zeros(npt), np.zeros(npt), np.zeros(npt))
    return Q, abK


def _stiffness(F):
    """Tangent stiffness (free coordinates) of the 120 m pipe compressed by F on the low side. Lateral weight
    only (the axial force is F all along); ends held sideways (y, y') so no end mode comes first."""
    beam = AncfBeam.straight(np.full(N_EL, L), E * A, E * I, 8.0e10 * 2 * I, RHO * A, RHO * 2 * I,
                             direction=(1.0, 0.0, 0.0))
    beam.add_line_load(np.array([0.0, 0.0, -W_LAT]))
    beam.hold(N_EL, ("x", "y", "dy"))
    beam.hold(0, ("theta", "y", "dy"))
    beam.add_point_force(0, (F, 0.0, 0.0))
    cp = np.zeros((N_EL + 1, AC.CP_COLS))
    cp[:-1, AC.CP_ELEM], cp[:-1, AC.CP_S] = np.arange(N_EL), -1.0
    cp[-1, AC.CP_ELEM], cp[-1, AC.CP_S] = N_EL - 1, 1.0
    cp[:, AC.CP_RC], cp[:, AC.CP_RH] = RC, R

    def residual(q, lam=1.0):
        r = beam.residual(q, lam) - _contact(beam, cp, q, False)[0]
        r[beam.fixed] = 0.0
        return r

    def jacobian(q, lam=1.0):
        _, abK = _contact(beam, cp, q, True)
        abK[:, beam.fixed] = 0.0
        for j in np.flatnonzero(beam.fixed):
            for i in range(max(0, j - BAND), min(beam.n, j + BAND + 1)):
                abK[BAND + j - i, i] = 0.0
        return beam.jacobian(q, lam) + abK

    q0 = beam.q_ref.copy()
    q0[2::7] -= CLR + W_LAT * L / K
    q, ok, _, hist = newton(residual, jacobian, beam.solve_band, q0, rtol=1e-9, max_iter=40)
    assert ok, hist
    J = band_to_dense(jacobian(q))
    free = ~beam.fixed
    return 0.5 * (J + J.T)[np.ix_(free, free)], np.flatnonzero(free)


def _unstable(F):
    return np.linalg.eigvalsh(_stiffness(F)[0])[0] < 0.0


@pytest.mark.slow
def test_sinusoidal_buckling_onset_and_half_wavelength_match_dawson_paslay():
    lo, hi = 0.9 * F_DP, 1.1 * F_DP
    assert not _unstable(lo) and _unstable(hi)
    for _ in range(4):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _unstable(mid) else (mid, hi)
    onset = 0.5 * (lo + hi)
    assert onset == pytest.approx(F_DP, rel=0.05)
    # the mode at the onset: a lateral (y) sinusoid along the low side
    Kf, idx = _stiffness(hi)
    w, V = np.linalg.eigh(Kf)
    mode = np.zeros(7 * (N_EL + 1))
    mode[idx] = V[:, 0]
    y = mode[1::7][10:-10]
    z = mode[2::7][10:-10]
    assert np.abs(y).max() > 10 * np.abs(z).max()
    crossings = np.flatnonzero(np.diff(np.sign(y)) != 0)
    half_wave = L * (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    assert half_wave == pytest.approx(HALF_WAVE, rel=0.1)
