"""The paper's Krylov-function route to the mass-loaded beam (eq. 7-11).

Everything here is non-dimensional: ``xi`` = x / l_b, ``M`` = m_i / (rho A l_b) and
``beta`` from eq. 5. The functions are exponentially scaled so that they never
overflow, but eq. 10-11 remain a shooting method from xi = 0: the growing terms
cancel and about ``2 beta / ln 10`` decimal digits are lost. They are kept as the
paper's method and as a cross-check for the low modes; the production path is
:mod:`hoistdyn.model.beam`, which solves the same boundary-value problem in a bounded
basis.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def krylov_functions(x: ArrayLike, beta: float, scale: ArrayLike = 0.0) -> NDArray:
    """Krylov functions S, T, U, V of eq. 8 at ``x = beta * xi``, times ``exp(-scale)``.

    Returns an array of shape ``(4, *x.shape)``. With ``scale = x`` the values stay
    O(1) for any ``x`` (the hyperbolic part is divided by ``e^x``).
    """
    x = np.asarray(x, dtype=float)
    s = np.broadcast_to(np.asarray(scale, dtype=float), x.shape)
    ch = 0.5 * (np.exp(x - s) + np.exp(-x - s))
    sh = 0.5 * (np.exp(x - s) - np.exp(-x - s))
    c = np.cos(x) * np.exp(-s)
    sn = np.sin(x) * np.exp(-s)
    return np.stack(
        [
            0.5 * (ch + c),
            0.5 * (sh + sn) / beta,
            0.5 * (ch - c) / beta**2,
            0.5 * (sh - sn) / beta**3,
        ]
    )


def _scaled_w(beta: float, xi: NDArray, M: NDArray) -> NDArray:
    """Operation symbols W_k^(i) of eq. 10, each divided by ``exp(beta xi_i)``.

    Shape ``(N, 4)``. The recursion uses V[beta (xi_i - xi_j)]; the printed
    ``xi_{j+1} - xi_j`` agrees with it only for N <= 2.
    """
    n = len(xi)
    w = np.zeros((n, 4))
    for i in range(n):
        acc = krylov_functions(beta * xi[i], beta, beta * xi[i])
        for j in range(i):
            d = beta * (xi[i] - xi[j])
            acc = acc + krylov_functions(d, beta, d)[3] * w[j]
        w[i] = beta**4 * M[i] * acc
    return w


def frequency_determinant(beta: float, xi: ArrayLike, M: ArrayLike) -> float:
    """Eq. 11 (simply supported mass-loaded beam) divided by ``exp(2 beta)``.

    ``xi`` must be sorted ascending. Zero at the eigenvalues beta_j.
    """
    xi = np.asarray(xi, dtype=float)
    M = np.asarray(M, dtype=float)
    S, T, U, V = krylov_functions(beta, beta, beta)
    w = _scaled_w(beta, xi, M)
    d = beta * (1.0 - xi)
    k = krylov_functions(d, beta, d)  # scaled by exp(-beta(1 - xi_i))
    a11 = T + np.sum(k[3] * w[:, 1])
    a12 = V + np.sum(k[3] * w[:, 3])
    a21 = beta**4 * V + np.sum(k[1] * w[:, 1])
    a22 = T + np.sum(k[1] * w[:, 3])
    return float(a11 * a22 - a12 * a21)


def mode_shape(xi_eval: ArrayLike, beta: float, xi: ArrayLike, M: ArrayLike) -> NDArray:
    """Eq. 10 with Y(0) = Y''(0) = 0 and Y'(0) = 1 (not normalised).

    Y'''(0) follows from Y(1) = 0 (first row of eq. 11).
    """
    xi = np.asarray(xi, dtype=float)
    M = np.asarray(M, dtype=float)
    xe = np.asarray(xi_eval, dtype=float)
    w = _scaled_w(beta, xi, M) * np.exp(beta * xi)[:, None]
    S, T, U, V = krylov_functions(beta, beta)
    kv1 = krylov_functions(beta * (1.0 - xi), beta)[3]
    a11 = T + np.sum(kv1 * w[:, 1])
    a12 = V + np.sum(kv1 * w[:, 3])
    y3 = -a11 / a12
    base = krylov_functions(beta * xe, beta)
    y = base[1] + y3 * base[3]
    for i in range(len(xi)):
        d = xe - xi[i]
        step = (d > 0).astype(float)
        vi = krylov_functions(beta * np.maximum(d, 0.0), beta)[3]
        y = y + step * vi * (w[i, 1] + y3 * w[i, 3])
    return y
