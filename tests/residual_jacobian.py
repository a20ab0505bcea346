"""Test helper: a residual rung's band Jacobian dF/dy + cj dF/dyp as a dense matrix, beside central differences
of its residual along y + h e_j, yp + cj h e_j (one directional derivative per column)."""
import numpy as np


def band_and_central_differences(model, t, y, yp, cj, h_rel=1e-7):
    """(J, fd): the model's residual_band_jacobian at (t, y, yp, cj) unpacked to (neq, neq), and central
    differences of model.residual with step h_rel * max(1, |y_j|)."""
    n, U = model.neq, model.uband
    ab = np.zeros((model.lband + U + 1, n), order="F")
    model.residual_band_jacobian(t, y, yp, cj, ab)
    J = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - U), min(n, j + model.lband + 1)):
            J[i, j] = ab[U + i - j, j]
    fd = np.zeros_like(J)
    r1, r2 = np.empty(n), np.empty(n)
    for j in range(n):
        h = h_rel * max(1.0, abs(y[j]))
        for sgn, r in ((1, r1), (-1, r2)):
            yy, pp = y.copy(), yp.copy()
            yy[j] += sgn * h
            pp[j] += sgn * cj * h
            model.residual(t, yy, pp, r)
        fd[:, j] = (r1 - r2) / (2 * h)
    return J, fd
