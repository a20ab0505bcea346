"""Linearisation of an ANCF beam about a (static) state: constant mass matrix and tangent stiffness on the
free coordinates, and natural frequencies and modes from them (scipy.linalg.eigh, dense: for models up to
a few thousand coordinates)."""
from __future__ import annotations

import numpy as np
import scipy.linalg

from drill_twin.physics.ancf_assembly import band_to_dense


def mass_and_stiffness(beam, q, lam=1.0):
    """(M_ff, K_ff, free): mass and tangent stiffness d(residual)/dq at q on the free solver coordinates."""
    free = beam.free
    K = band_to_dense(beam.jacobian(q, lam))[np.ix_(free, free)]
    M = beam.mass_dense(solver_coordinates=True)[np.ix_(free, free)]
    return M, 0.5 * (K + K.T), free


def natural_frequencies(beam, q, n_modes=6, lam=1.0):
    """Lowest n_modes natural frequencies (Hz) and mode shapes (full coordinate vectors, held ones zero)."""
    M, K, free = mass_and_stiffness(beam, q, lam)
    n_modes = min(n_modes, K.shape[0])
    w2, v = scipy.linalg.eigh(K, M, subset_by_index=[0, n_modes - 1])
    modes = np.zeros((beam.n, n_modes))
    modes[free] = v
    modes = beam.from_solver(modes.T).T
    return np.sqrt(np.maximum(w2, 0.0)) / (2.0 * np.pi), modes
