"""Incremental BDF integration with SUNDIALS (scikit-sundae CVODE or IDA): build once, `advance(dt)`
repeatedly, re-initialise only at discontinuities, snapshot/restore, solver statistics.

Knows nothing about drilling: it takes `rhs(t, y, ydot)`, optionally a Jacobian `jac(t, y, f, J)` that
fills the band of a dense (N, N) array with df/dy, and the band widths.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drill_twin.errors import SolverError

METHODS = ("cvode", "ida")


@dataclass
class Snapshot:
    """Integrator state at time t (the BDF history is not kept: restore re-initialises there)."""

    t: float
    y: np.ndarray
    extra: dict = field(default_factory=dict)


class BDFIntegrator:
    """Variable-order, variable-step BDF (CVODE, or IDA on the residual y' - f(t, y)) with a band solver.

    advance(dt) integrates from the current time in CVODE's NORMAL mode: the solver may step past the
    output time and interpolates back, so frames cost nothing unless `exact_frames` stops there (tstop).
    At a discontinuous input change call `reinit(t, y)` (or advance with `tstop=` first).
    """

    def __init__(self, rhs, y0, t0: float = 0.0, *, lband: int, uband: int, jac=None, rtol: float = 1e-4,
                 atol=1e-6, method: str = "cvode", max_step: float = 0.0, first_step: float = 0.0,
                 max_order: int = 5, max_num_steps: int = 1_000_000, exact_frames: bool = False,
                 count_steps: bool = True):
        import sksundae as sun

        if method not in METHODS:
            raise SolverError(f"unknown integrator {method!r} (one of {', '.join(METHODS)})")
        self.method = method
        self.exact_frames = exact_frames
        self._rhs = rhs
        self.n = int(np.asarray(y0).shape[0])
        self._steps = 0
        self.n_reinit = 0
        self.n_advance = 0
        self._nfev_base = 0
        self._njev_base = 0
        self._last = None
        opts = dict(rtol=rtol, atol=atol, linsolver="band", lband=int(lband), uband=int(uband),
                    max_step=max_step, first_step=first_step, max_order=max_order,
                    max_num_steps=max_num_steps)
        counter = None
        if count_steps:
            # The root function is evaluated once at the end of every successful internal step.
            def counter(t, y, events):
                self._steps += 1
                events[0] = 1.0
            counter.terminal = [False]
            counter.direction = [0]
            opts.update(eventsfn=counter, num_events=1)
        if method == "cvode":
            if jac is not None:
                opts["jacfn"] = jac
            self._solver = sun.cvode.CVODE(rhs, **opts)
        else:
            fbuf = np.empty(self.n)

            def resfn(t, y, yp, res):
                rhs(t, y, fbuf)
                res[:] = yp - fbuf

            if counter is not None:
                def ida_counter(t, y, yp, events):
                    self._steps += 1
                    events[0] = 1.0
                ida_counter.terminal = [False]
                ida_counter.direction = [0]
                opts["eventsfn"] = ida_counter
            self._solver = sun.ida.IDA(resfn, **opts)
            self._fbuf = fbuf
        self.t = float(t0)
        self.y = np.array(y0, dtype=float)
        self._init(self.t, self.y)
        self.n_reinit = 0

    # -- state control -------------------------------------------------------------------------------
    def _init(self, t: float, y: np.ndarray):
        if self._last is not None:
            self._nfev_base += int(self._last.nfev)
            self._njev_base += int(self._last.njev)
        if self.method == "cvode":
            res = self._solver.init_step(t, y)
        else:
            yp = np.empty(self.n)
            self._rhs(t, y, yp)
            res = self._solver.init_step(t, y, yp)
        if not res.success:
            raise SolverError(f"t={t:.6g} s: initialisation failed: {res.message}")
        self._last = res
        self.t = float(t)
        self.y = np.array(y, dtype=float)

    def reinit(self, t: float | None = None, y: np.ndarray | None = None):
        """Restart the BDF history at (t, y) (defaults: the current state), e.g. after an input jump."""
        self._init(self.t if t is None else t, self.y if y is None else np.asarray(y, float))
        self.n_reinit += 1

    def snapshot(self, **extra) -> Snapshot:
        return Snapshot(self.t, self.y.copy(), dict(extra))

    def restore(self, snap: Snapshot):
        self.reinit(snap.t, snap.y)

    # -- stepping ------------------------------------------------------------------------------------
    def advance_to(self, t_out: float, tstop: float | None = None) -> np.ndarray:
        """Integrate to t_out; with tstop the solver never steps beyond it (use at a known discontinuity)."""
        if t_out <= self.t:
            return self.y
        if tstop is None and self.exact_frames:
            tstop = t_out
        try:
            res = self._solver.step(t_out, "normal", tstop)
        except Exception as exc:  # a Python error inside a callback
            raise SolverError(f"t={self.t:.6g} s: {type(exc).__name__}: {exc}") from None
        self.n_advance += 1
        self._last = res
        if not res.success:
            raise SolverError(f"t={float(res.t):.6g} s: CVODE/IDA flag {res.status}: {res.message}")
        y = np.asarray(res.y)
        if not np.all(np.isfinite(y)):
            raise SolverError(f"t={float(res.t):.6g} s: the state became NaN or infinite")
        self.t = float(res.t)
        self.y = y
        return y

    def advance(self, dt: float, tstop: float | None = None) -> np.ndarray:
        return self.advance_to(self.t + dt, tstop)

    @property
    def stats(self) -> dict:
        nfev = self._nfev_base + (int(self._last.nfev) if self._last is not None else 0)
        njev = self._njev_base + (int(self._last.njev) if self._last is not None else 0)
        # the root function also runs once at each output time: subtract those to count internal steps
        return {"steps": max(self._steps - self.n_advance, 0), "rhs_evals": nfev, "jac_evals": njev, "reinits": self.n_reinit,
                "advances": self.n_advance}
