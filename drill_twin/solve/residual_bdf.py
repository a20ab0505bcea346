"""Incremental IDA (scikit-sundae) on an implicit residual F(t, y, y') = 0 with a band Jacobian
dF/dy + cj dF/dy': the paper's DAE/BDF form (section 2.3) for models with a mass matrix, such as the ANCF
string (M v' + f(q, v) = Q). Same stepping interface as drill_twin.solve.bdf.BDFIntegrator (advance,
reinit, snapshot/restore, stats), so a rung may bring either.

Knows nothing about drilling.
"""
from __future__ import annotations

import numpy as np

from drill_twin.solve.bdf import IncrementalSundials, Snapshot


class ResidualBDF(IncrementalSundials):
    """Variable-order, variable-step BDF (IDA) on resfn(t, y, yp, res) with jacfn(t, y, yp, cj, J) filling the
    band of a dense (N, N) J with dF/dy + cj dF/dyp (None: IDA's difference quotients). yp0: a consistent
    initial derivative (the caller's; IDA does not correct it); consistent_yp(t, y), when given, supplies it
    again at every reinit and restore (after an input jump the old y' is no longer consistent)."""

    solver_name = "IDA"

    def __init__(self, resfn, y0, yp0, t0: float = 0.0, *, lband: int, uband: int, jacfn=None, rtol: float = 1e-4,
                 atol=1e-6, max_order: int = 5, max_step: float = 0.0, first_step: float = 0.0,
                 max_num_steps: int = 100_000, exact_frames: bool = False, consistent_yp=None):
        import sksundae as sun

        self.n = int(np.asarray(y0).shape[0])
        self.exact_frames = exact_frames
        self._consistent_yp = consistent_yp  # (t, y) -> y' used by reinit/restore when no y' is given
        self._reset_counts()
        counter = self._step_counter(residual=True)
        opts = dict(rtol=rtol, atol=atol, linsolver="band", lband=int(lband), uband=int(uband), max_order=int(max_order),
                    max_step=max_step, first_step=first_step, max_num_steps=max_num_steps, eventsfn=counter, num_events=1)
        if jacfn is not None:
            def jac(t, y, yp, res, cj, JJ):
                jacfn(t, y, yp, cj, JJ)
            opts["jacfn"] = jac
        self._solver = sun.ida.IDA(resfn, **opts)
        self._init(float(t0), np.asarray(y0, float), np.asarray(yp0, float))
        self.n_reinit = 0

    def _init(self, t, y, yp):
        self._bank_counts()
        res = self._solver.init_step(t, y, yp)
        self._initialised(res, t)
        self.t = float(t)
        self.y = np.array(y, dtype=float)
        self.yp = np.array(yp, dtype=float)

    def reinit(self, t: float | None = None, y=None, yp=None):
        """Restart the history at (t, y, yp) (defaults: the current state; yp from consistent_yp if given)."""
        t = self.t if t is None else float(t)
        y = self.y if y is None else np.asarray(y, float)
        if yp is None:
            yp = self._consistent_yp(t, y) if self._consistent_yp is not None else self.yp
        self._init(t, y, np.asarray(yp, float))
        self.n_reinit += 1

    def snapshot(self, **extra) -> Snapshot:
        return Snapshot(self.t, np.concatenate([self.y, self.yp]), dict(extra))

    def restore(self, snap: Snapshot):
        yp = None if self._consistent_yp is not None else snap.y[self.n:]
        self.reinit(snap.t, snap.y[:self.n], yp)

    def _accept(self, res, y: np.ndarray):
        self.y = np.array(y)
        self.yp = np.array(res.yp)
