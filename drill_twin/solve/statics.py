"""Static equilibrium solvers, generic over residual and Jacobian callables (know nothing about drilling):
Newton-Raphson with adaptive load stepping, and dynamic relaxation (the paper's initial statics,
section 3) with viscous or kinetic damping. Convergence history is returned, never hidden.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from drill_twin.errors import SolverError


@dataclass
class StaticResult:
    q: np.ndarray
    converged: bool
    iterations: int  # total Newton iterations (or relaxation steps)
    residual_norms: list = field(default_factory=list)  # final residual norm of each load step
    load_factors: list = field(default_factory=list)  # converged load factors
    message: str = ""


def newton(residual: Callable, jacobian: Callable, solve: Callable, q0, *, lam=1.0, rtol=1e-9, atol=0.0,
           r_scale=None, max_iter=30, max_step_norm=None):
    """Newton-Raphson for residual(q, lam) = 0 with solve(J, r) -> J^-1 r.

    Converged when |r| <= atol + rtol * r_scale (r_scale defaults to |residual(q0, lam)|) or the update
    is below rtol times |q|. Returns (q, converged, iterations, history of residual norms)."""
    q = np.array(q0, dtype=float)
    r = residual(q, lam)
    rn = float(np.linalg.norm(r))
    scale = rn if r_scale is None else float(r_scale)
    hist = [rn]
    if not np.isfinite(rn):
        return q, False, 0, hist
    for it in range(1, max_iter + 1):
        if rn <= atol + rtol * scale:
            return q, True, it - 1, hist
        dq = solve(jacobian(q, lam), r)
        if not np.all(np.isfinite(dq)):
            return q, False, it, hist
        if max_step_norm is not None:
            dn = np.linalg.norm(dq)
            if dn > max_step_norm:
                dq *= max_step_norm / dn
        q -= dq
        r = residual(q, lam)
        rn = float(np.linalg.norm(r))
        hist.append(rn)
        if not np.isfinite(rn):
            return q, False, it, hist
        if np.linalg.norm(dq) <= rtol * max(1.0, np.linalg.norm(q)) and rn <= 1e3 * (atol + rtol * scale):
            return q, True, it, hist
    return q, rn <= atol + rtol * scale, max_iter, hist


def newton_load_stepping(residual: Callable, jacobian: Callable, solve: Callable, q0, *, n_steps=10,
                         rtol=1e-9, atol=0.0, r_scale=None, max_iter=25, min_increment=1e-4, max_step_norm=None,
                         raise_on_failure=False):
    """Newton with the load factor lam stepped 0 -> 1 (n_steps equal increments, halved on failure).

    r_scale: the residual norm convergence is relative to (default |residual(q0, 1)|, the full load)."""
    q = np.array(q0, dtype=float)
    scale = float(np.linalg.norm(residual(q, 1.0))) if r_scale is None else float(r_scale)
    lam = 0.0
    inc = 1.0 / n_steps
    total = 0
    res = StaticResult(q=q, converged=False, iterations=0)
    while lam < 1.0 - 1e-14:
        target = min(1.0, lam + inc)
        qn, ok, it, hist = newton(residual, jacobian, solve, q, lam=target, rtol=rtol, atol=atol, r_scale=scale,
                                  max_iter=max_iter, max_step_norm=max_step_norm)
        total += it
        if ok:
            q, lam = qn, target
            res.load_factors.append(lam)
            res.residual_norms.append(hist[-1])
            if it <= 4:
                inc = min(2.0 * inc, 1.0)
        else:
            inc *= 0.5
            if inc < min_increment:
                res.q, res.iterations = q, total
                res.message = f"load stepping stalled at load factor {lam:.4g} (residual {hist[-1]:.3e})"
                if raise_on_failure:
                    raise SolverError(res.message)
                return res
    res.q, res.iterations, res.converged = q, total, True
    res.message = f"converged in {len(res.load_factors)} load steps, {total} Newton iterations"
    return res


def dynamic_relaxation(residual: Callable, q0, mass, *, dt=1.0, damping="kinetic", zeta=0.01, omega=None,
                       rtol=1e-8, atol=0.0, r_scale=None, max_steps=200000, free=None, mass_update=None):
    """Dynamic relaxation: integrate mass q'' + c mass q' + residual(q) = 0 (central differences) to rest.

    mass: positive diagonal fictitious mass (for stability choose mass_i >= dt^2/4 sum_j |K_ij|, see
    gershgorin_mass or AncfBeam.relaxation_mass, which is isotropic per node and so stays stable when the
    string rotates). mass_update(q) -> new mass: called at every kinetic-damping restart (from rest), for
    loads that raise the tangent stiffness well above the one the mass was sized on.
    The paper's viscous variant (damping ratio zeta = 0.01 of the lowest mode) is kept for reference, but
    with a Gershgorin mass the fictitious spectrum of a string spans ~1e5 (omega_min ~ 1e-5 / step for a
    1000 m hanging pipe), so it needs ~1 / (zeta omega_min) steps: use kinetic damping, or Newton.
    damping='kinetic' zeroes the velocity at each kinetic-energy peak; 'viscous' uses c = 2 zeta omega
    (omega: the lowest frequency estimate, required). free: mask of coordinates that move."""
    q = np.array(q0, dtype=float)
    mass = np.asarray(mass_update(q) if mass is None and mass_update is not None else mass, dtype=float)
    v = np.zeros_like(q)
    r = residual(q)
    scale = float(np.linalg.norm(r)) if r_scale is None else float(r_scale)
    if damping == "viscous":
        if omega is None:
            raise SolverError("dynamic_relaxation: viscous damping needs omega (rad/s)")
        c = 2.0 * zeta * omega
    ke_prev = 0.0
    for step in range(1, max_steps + 1):
        a = -r / mass
        if free is not None:
            a[~free] = 0.0
        v_old = v
        if damping == "viscous":
            v = ((1.0 - 0.5 * c * dt) * v + dt * a) / (1.0 + 0.5 * c * dt)
        else:
            v = v + dt * a
        ke = float(v @ (mass * v))
        if damping == "kinetic" and ke < ke_prev:
            # peak passed: go back half of the last step (with the velocity that made it: a convex
            # combination of the last two positions; the new velocity would amplify modes near the
            # stability limit by 1 + (omega dt)^2 / 2), restart from rest (Barnes kinetic damping)
            q -= 0.5 * dt * v_old
            v = np.zeros_like(v)
            ke = 0.0
            if mass_update is not None:
                mass = np.asarray(mass_update(q), dtype=float)
        else:
            q += dt * v
        ke_prev = ke
        r = residual(q)
        rn = float(np.linalg.norm(r))
        if not np.isfinite(rn):
            return StaticResult(q=q, converged=False, iterations=step, residual_norms=[rn],
                                message="dynamic relaxation diverged (reduce dt or increase mass)")
        if rn <= atol + rtol * scale:
            return StaticResult(q=q, converged=True, iterations=step, residual_norms=[rn],
                                message=f"dynamic relaxation converged in {step} steps")
    return StaticResult(q=q, converged=False, iterations=max_steps, residual_norms=[rn],
                        message=f"dynamic relaxation not converged after {max_steps} steps (residual {rn:.3e})")


def gershgorin_mass(jacobian_abs_row_sums, dt=1.0, safety=1.1):
    """Fictitious diagonal mass that keeps central-difference relaxation stable: m_i = safety dt^2/4 sum|K_ij|."""
    return safety * 0.25 * dt * dt * np.maximum(np.asarray(jacobian_abs_row_sums, dtype=float), 1e-300)
