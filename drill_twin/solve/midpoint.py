"""Implicit midpoint rule for M q'' + D q' + F(q) = 0 with a constant banded mass matrix: a simple,
symplectic, second-order test integrator (no numerical damping, energy error bounded without drift),
used to verify that the beam's forces are conservative and to run prescribed-motion cases.

Generic over callables (knows nothing about beams): the static residual F(q) and its band Jacobian in
"solver coordinates" with held rows zeroed (as AncfBeam.residual / AncfBeam.jacobian give them), the
mass band in the same coordinates, to_solver for a generalised force vector, and solve(ab, r) returning
an increment in q. Held coordinates follow prescribe(t) (or stay where they are).

One step from (q0, v0) to t + h, with the increment d = q1 - q0 as unknown:
    M (v1 - v0) / h + D d / h + F(q0 + d / 2) = 0,   v1 = 2 d / h - v0,
Newton on d with Jacobian 2 M / h^2 + D / h + K(q_mid) / 2 (banded).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from drill_twin.errors import SolverError


@dataclass
class MidpointStats:
    steps: int = 0
    newton_iterations: int = 0
    max_newton: int = 0
    residual_norms: list = field(default_factory=list)  # final residual norm of each step


class ImplicitMidpoint:
    """Fixed-step implicit midpoint integrator over banded matrices (KL = KU = band).

    residual(q) -> F(q) (solver coordinates, held entries zero); jacobian(q) -> band of dF/dq in solver
    coordinates with held rows/columns replaced by identity; mass_band: constant M (q space, band form)
    and mass_band_solver the same in solver coordinates (equal when no coordinate is rotated);
    to_solver(v) maps a q-space generalised force to solver coordinates; solve(ab, r) -> increment in q;
    fixed: boolean mask of held (solver) coordinates; damping_band(_solver): optional constant D likewise;
    prescribe(t) -> values of q[fixed] at time t (None: held coordinates stay where they are).
    energy(q), force(q): the potential U(q) and its full q-space gradient; when given, the midpoint force
    is replaced by Gonzalez's discrete gradient, which conserves M-kinetic + potential energy exactly
    (Simo & Tarnow 1992: the plain midpoint rule can blow up in stiff nonlinear elastodynamics, and does
    here in the flexible-arm spin-up). Newton keeps the midpoint Jacobian (the correction is O(|d|^2))."""

    def __init__(self, residual: Callable, jacobian: Callable, mass_band, to_solver: Callable, solve: Callable,
                 fixed, *, band: int, mass_band_solver=None, damping_band=None, damping_band_solver=None,
                 prescribe: Callable | None = None, energy: Callable | None = None, force: Callable | None = None,
                 rtol: float = 1e-10,
                 max_iter: int = 25):
        self.residual = residual
        self.jacobian = jacobian
        self.to_solver = to_solver
        self.solve = solve
        self.fixed = np.asarray(fixed, dtype=bool)
        self.band = int(band)
        self.M = np.array(mass_band, dtype=float)
        self.Ms = self._zero_held(np.array(mass_band if mass_band_solver is None else mass_band_solver, float))
        self.D = None if damping_band is None else np.array(damping_band, dtype=float)
        self.Ds = None if damping_band is None else self._zero_held(
            np.array(damping_band if damping_band_solver is None else damping_band_solver, float))
        self.prescribe = prescribe
        self.energy = energy
        self.force = force
        if energy is not None and force is None:
            raise SolverError("implicit midpoint: the energy-conserving variant needs force(q) = dU/dq (q space)")
        self.rtol = float(rtol)
        self.max_iter = int(max_iter)
        self.stats = MidpointStats()

    def _zero_held(self, ab):
        n = ab.shape[1]
        b = self.band
        for j in np.flatnonzero(self.fixed):
            for i in range(max(0, j - b), min(n, j + b + 1)):
                ab[b + i - j, j] = 0.0
                ab[b + j - i, i] = 0.0
        return ab

    def matvec(self, ab, x):
        """y = A x for A in band form (diagonal k of A is ab[band - k])."""
        n = x.shape[0]
        b = self.band
        y = np.zeros(n)
        for k in range(-b, b + 1):
            if k >= 0:
                y[:n - k] += ab[b - k, k:] * x[k:]
            else:
                y[-k:] += ab[b - k, :n + k] * x[:n + k]
        return y

    def step(self, t, q0, v0, h):
        """One step of size h from (t, q0, v0); returns (q1, v1). Raises SolverError if Newton fails."""
        q0 = np.asarray(q0, float)
        v0 = np.asarray(v0, float)
        d = h * v0  # predictor: constant velocity
        if self.prescribe is not None:
            d[self.fixed] = np.asarray(self.prescribe(t + h), float) - q0[self.fixed]
        Mv0 = self.matvec(self.M, v0)
        U0 = self.energy(q0) if self.energy is not None else 0.0
        scale = max(float(np.linalg.norm(self.to_solver(Mv0))) / h, float(np.linalg.norm(self.residual(q0))), 1e-300)
        rn = np.inf
        qn = max(1.0, float(np.linalg.norm(q0)))
        for it in range(1, self.max_iter + 1):
            qm = q0 + 0.5 * d
            inertia = (self.matvec(self.M, 2.0 * d / h) - 2.0 * Mv0) / h
            if self.D is not None:
                inertia += self.matvec(self.D, d) / h
            r = self.to_solver(inertia) + self.residual(qm)
            if self.energy is not None:
                # Gonzalez's discrete gradient: F(q_mid) + [U(q1) - U(q0) - F(q_mid).d] d / |d|^2, so that
                # the discrete force does exactly the work U(q1) - U(q0) (energy-conserving midpoint)
                dd2 = float(d @ d)
                if dd2 > 0.0:
                    fq = self.force(qm)
                    c = (self.energy(q0 + d) - U0 - float(fq @ d)) / dd2
                    r += self.to_solver(c * d)
            r[self.fixed] = 0.0
            rn = float(np.linalg.norm(r))
            if it == 1:
                scale = max(scale, rn)  # relative to the predictor's residual as well
            if not np.isfinite(rn):
                raise SolverError(f"implicit midpoint: residual not finite at t={t:.6g} s")
            if rn <= self.rtol * scale:
                break
            J = 0.5 * self.jacobian(qm) + (2.0 / h**2) * self.Ms
            if self.Ds is not None:
                J += self.Ds / h
            dd = self.solve(J, r)
            dd[self.fixed] = 0.0
            d -= dd
            if float(np.linalg.norm(dd)) <= 1e-13 * qn:  # at the round-off floor of |K| |q|
                break
        else:
            raise SolverError(f"implicit midpoint: Newton did not converge at t={t:.6g} s (|r| = {rn:.3e}, "
                              f"scale {scale:.3e})")
        self.stats.steps += 1
        self.stats.newton_iterations += it - 1
        self.stats.max_newton = max(self.stats.max_newton, it - 1)
        self.stats.residual_norms.append(rn)
        return q0 + d, 2.0 * d / h - v0

    def run(self, t0, q0, v0, t1, h, callback: Callable | None = None):
        """Integrate from t0 to t1 in round((t1 - t0) / h) equal steps; callback(t, q, v) after each step."""
        n = max(1, int(round((t1 - t0) / h)))
        hh = (t1 - t0) / n
        q = np.array(q0, dtype=float)
        v = np.array(v0, dtype=float)
        for k in range(1, n + 1):
            q, v = self.step(t0 + (k - 1) * hh, q, v, hh)
            if callback is not None:
                callback(t0 + k * hh, q, v)
        return q, v


class BDF2(ImplicitMidpoint):
    """Fixed-step second-order BDF for M q'' + D q' + F(q) = 0 (same wiring as ImplicitMidpoint, energy
    and force unused): L-stable, so unresolved stiff modes (axial waves at steps far above their period)
    are damped instead of carried, at a bending-mode damping of order (omega h)^3 per cycle. The first
    step is an implicit-midpoint step.
        v1 = (3 q1 - 4 q0 + q_-1) / (2 h),  a1 = (3 v1 - 4 v0 + v_-1) / (2 h),  M a1 + D v1 + F(q1) = 0."""

    def __init__(self, *args, **kw):
        kw.pop("energy", None)
        kw.pop("force", None)
        super().__init__(*args, **kw)
        self._prev = None  # (q_-1, v_-1, h)

    def step(self, t, q0, v0, h):
        if self._prev is None or abs(self._prev[2] - h) > 1e-12 * h:
            q1, v1 = super().step(t, q0, v0, h)
            self._prev = (np.array(q0, float), np.array(v0, float), h)
            return q1, v1
        qm1, vm1, _ = self._prev
        q0 = np.asarray(q0, float)
        v0 = np.asarray(v0, float)
        d = h * v0
        if self.prescribe is not None:
            d[self.fixed] = np.asarray(self.prescribe(t + h), float) - q0[self.fixed]
        qn = max(1.0, float(np.linalg.norm(q0)))
        scale = max(float(np.linalg.norm(self.to_solver(self.matvec(self.M, v0)))) / h,
                    float(np.linalg.norm(self.residual(q0))), 1e-300)
        rn = np.inf
        for it in range(1, self.max_iter + 1):
            q1 = q0 + d
            v1 = (3.0 * q1 - 4.0 * q0 + qm1) / (2.0 * h)
            a1 = (3.0 * v1 - 4.0 * v0 + vm1) / (2.0 * h)
            f = self.matvec(self.M, a1)
            if self.D is not None:
                f += self.matvec(self.D, v1)
            r = self.to_solver(f) + self.residual(q1)
            r[self.fixed] = 0.0
            rn = float(np.linalg.norm(r))
            if it == 1:
                scale = max(scale, rn)
            if not np.isfinite(rn):
                raise SolverError(f"BDF2: residual not finite at t={t:.6g} s")
            if rn <= self.rtol * scale:
                break
            J = self.jacobian(q1) + (9.0 / (4.0 * h * h)) * self.Ms
            if self.Ds is not None:
                J += (1.5 / h) * self.Ds
            dd = self.solve(J, r)
            dd[self.fixed] = 0.0
            d -= dd
            if float(np.linalg.norm(dd)) <= 1e-13 * qn:
                break
        else:
            raise SolverError(f"BDF2: Newton did not converge at t={t:.6g} s (|r| = {rn:.3e}, scale {scale:.3e})")
        self.stats.steps += 1
        self.stats.newton_iterations += it - 1
        self.stats.max_newton = max(self.stats.max_newton, it - 1)
        self.stats.residual_norms.append(rn)
        q1 = q0 + d
        v1 = (3.0 * q1 - 4.0 * q0 + qm1) / (2.0 * h)
        self._prev = (q0.copy(), v0.copy(), h)
        return q1, v1


def for_beam(beam, conserve_energy=True, method="midpoint", **kw) -> ImplicitMidpoint:
    """ImplicitMidpoint wired to an AncfBeam-like object (residual/jacobian/solve_band/to_solver/mass_band,
    fixed mask, Rayleigh damping if set); kw goes to ImplicitMidpoint (prescribe, rtol, max_iter).
    conserve_energy: discrete-gradient force with U = elastic energy - Q_const.q (needs no tip moments,
    whose load is not conservative in this form)."""
    if conserve_energy:
        if beam.moments:
            raise SolverError("implicit midpoint: conserve_energy needs a beam without follower tip moments")
        kw.setdefault("energy", lambda q: beam.energy(q) - float(beam.Q_const @ q))
        kw.setdefault("force", lambda q: beam.internal_force(q) - beam.Q_const)
    D = Ds = None
    if getattr(beam, "alpha_m", 0.0) or getattr(beam, "beta_k", 0.0):
        D = beam.damping_band()
        Ds = D.copy()
        beam._band_to_solver(Ds)
    cls = {"midpoint": ImplicitMidpoint, "bdf2": BDF2}[method]
    return cls(lambda q: beam.residual(q), lambda q: beam.jacobian(q), beam.mass_band(),
                            beam.to_solver, beam.solve_band, beam.fixed, band=beam_band(beam),
                            mass_band_solver=beam.mass_band(solver_coordinates=True), damping_band=D,
                            damping_band_solver=Ds, **kw)


def beam_band(beam) -> int:
    return (beam.mass_band().shape[0] - 1) // 2
