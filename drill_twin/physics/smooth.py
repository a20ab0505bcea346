"""Smooth (C-infinity) stand-ins for max(x, 0) and its step, so CVODE's Newton iteration sees a smooth
right-hand side at contact onset, bit bounce and limits."""
import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def softplus(x, eps):
    """Smooth max(x, 0) with transition width eps (exact to 1e-13 relative beyond 30 eps)."""
    z = x / eps
    if z > 30.0:
        return x
    if z < -30.0:
        return eps * np.exp(z)
    return eps * np.log1p(np.exp(z))


@njit(cache=True, inline="always")
def sigmoid(x, eps):
    """Derivative of softplus: the smooth contact indicator 0..1."""
    z = x / eps
    if z > 30.0:
        return 1.0
    if z < -30.0:
        return np.exp(z)
    return 1.0 / (1.0 + np.exp(-z))
