"""ANCF beam dynamics with the fixed-step test integrators of drill_twin.solve.midpoint: energy conservation
in an undamped large-amplitude free vibration, and the Simo & Vu-Quoc (1986) flexible-arm spin-up."""
import math

import numpy as np
import pytest

from drill_twin.models.ancf_beam import AncfBeam
from drill_twin.solve.midpoint import for_beam
from drill_twin.solve.statics import newton_load_stepping

T1 = 2 * math.pi / 1.8751040687**2  # first cantilever period for EI = rho A = L = 1


def _released_cantilever(ne=8):
    """Unit cantilever (EA = 1e4, rotary inertia on) deflected by an oblique tip load of PL^2/EI ~ 1 (tip
    w/L ~ 0.3, out of plane too), then released: a large-amplitude, nonlinear free vibration."""
    b = AncfBeam.straight(np.full(ne, 1.0 / ne), 1e4, 1.0, 1.0, 1.0, 0.01, direction=(1.0, 0, 0), rho_i=1e-3)
    b.clamp(0)
    b.add_point_force(ne, (0.0, 0.3, -1.0))
    q0 = newton_load_stepping(b.residual, b.jacobian, b.solve_band, b.q_ref, n_steps=2).q
    b.Q_const[:] = 0.0
    return b, q0


def _energy_history(b, q0, h, periods, **kw):
    integ = for_beam(b, **kw)
    E = []
    integ.run(0.0, q0, np.zeros(b.n), periods * T1, h,
              lambda t, q, v: E.append(b.energy(q) + b.kinetic_energy(v)))
    return np.array(E), integ


def test_energy_conserving_midpoint_keeps_energy_of_free_vibration():
    """Discrete-gradient midpoint: elastic + kinetic energy constant to the Newton tolerance. This fails if
    the elastic force is not the gradient of the energy or the mass matrix is not symmetric."""
    b, q0 = _released_cantilever()
    E0 = b.energy(q0)
    assert E0 > 0.1  # really deflected: 0.15 J
    E, integ = _energy_history(b, q0, T1 / 100, 5)
    assert np.abs(E - E0).max() / E0 < 1e-6
    assert integ.stats.max_newton <= 8


def test_plain_midpoint_energy_error_is_bounded_and_second_order():
    """Plain implicit midpoint (symplectic): energy error oscillates without drift and falls ~h^2."""
    b, q0 = _released_cantilever()
    E0 = b.energy(q0)
    errs = []
    for n in (50, 100):
        E, _ = _energy_history(b, q0, T1 / n, 4, conserve_energy=False)
        dev = np.abs(E - E0) / E0
        k = len(dev) // 4
        assert dev[-k:].max() < 3.0 * dev[:k].max() + 1e-9  # no drift from the first to the last period
        errs.append(dev.max())
    assert errs[1] < 2e-3
    assert errs[0] / errs[1] > 3.0  # at least second order


def _theta(t):
    """Root angle of the Simo & Vu-Quoc spin-up: 6/15 (t^2/2 + (15/(2 pi))^2 (cos(2 pi t/15) - 1)) for
    t < 15 s, then 6 t - 45 (6 rad/s)."""
    if t < 15.0:
        return 6.0 / 15.0 * (t * t / 2 + (15 / (2 * math.pi)) ** 2 * (math.cos(2 * math.pi * t / 15) - 1))
    return 6.0 * t - 45.0


def test_flexible_arm_spin_up_simo_vu_quoc():
    """Simo & Vu-Quoc (1986) arm: L = 10 m, EA = 2.8e7 N, EI = 1.4e4 N m^2, rho A = 1.2 kg/m, root angle
    prescribed (root slope held along (cos theta, sin theta, 0), unit length), spun up to 6 rad/s in 15 s
    (45 rad, 7 turns), BDF2 at h = 0.02 s. Checked against what can be derived independently:
    - the arm lags (negative deflection in the rotating frame) and its peak stays below the quasi-static
      deflection of the non-rotating cantilever under the peak inertial load rho A alpha_max x
      (11 (rho A alpha_max L) L^4 / (120 EI) = 0.629 m; centrifugal tension only stiffens), and above half of it;
    - after the spin-up (constant speed) the deflection returns to near zero;
    - the steady centrifugal stretch approaches rho A omega^2 L^3 / (3 EA) (5.14e-4 m; the held root
      slope length removes the root element's strain, hence the 6 % bound);
    - the motion stays in its plane (no spurious out-of-plane growth: the twist frame with t0 = +z, the
      spin axis, never meets its singular direction).
    The plain midpoint rule fails on this case near t = 13 s (Newton diverges: stiff axial modes keep their
    energy, Simo & Tarnow 1992), hence the L-stable BDF2."""
    L, ne = 10.0, 8
    b = AncfBeam.straight(np.full(ne, L / ne), 2.8e7, 1.4e4, 1.4e4, 1.2, 1.2e-3, direction=(1.0, 0, 0),
                          t0=(0.0, 0.0, 1.0))
    b.clamp(0, axial_stretch=False)
    integ = for_beam(b, method="bdf2",
                     prescribe=lambda t: np.array([0, 0, 0, 0, math.cos(_theta(t)), math.sin(_theta(t)), 0.0]))
    rows = []

    def record(t, q, v):
        th = _theta(t)
        tip = b.node_positions(q)[-1]
        rows.append((t, tip @ [-math.sin(th), math.cos(th), 0.0], tip @ [math.cos(th), math.sin(th), 0.0] - L,
                     tip[2]))

    integ.run(0.0, b.q_ref.copy(), np.zeros(b.n), 24.0, 0.02, record)
    t, w, u, z = np.array(rows).T
    bound = 11 * (1.2 * 0.8 * L) * L**4 / (120 * 1.4e4)  # triangular load, peak rho A alpha_max L
    i = int(np.argmin(w))
    assert 0.5 * bound < -w[i] < bound
    assert 4.0 < t[i] < 10.0  # during the acceleration (alpha peaks at 7.5 s)
    assert np.abs(w[t > 20.0]).max() < 0.05 * -w[i]
    stretch = 1.2 * 36.0 * L**3 / (3 * 2.8e7)
    assert u[t > 20.0].mean() == pytest.approx(stretch, rel=0.06)
    assert np.abs(z).max() < 1e-6
    assert integ.stats.max_newton <= 6
