"""An independent Hermite-cubic finite-element model of the mass-loaded beam (tests only).

Nothing here uses hoistdyn: it is the second method the analytical kernel is checked against.
Non-dimensional: span 1, EI = 1, rho A = 1, so eigenvalues are beta^4.
"""

import numpy as np
from scipy.linalg import eigh


def mesh(xi, per_unit=240):
    """Nodes on [0, 1] with every mass position a node."""
    pts = np.unique(np.concatenate([[0.0, 1.0], np.asarray(xi, float)]))
    nodes = [0.0]
    for a, b in zip(pts[:-1], pts[1:]):
        k = max(int(np.ceil((b - a) * per_unit)), 2)
        nodes.extend(np.linspace(a, b, k + 1)[1:])
    return np.array(nodes)


def element(h):
    k = (
        np.array(
            [
                [12, 6 * h, -12, 6 * h],
                [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                [-12, -6 * h, 12, -6 * h],
                [6 * h, 2 * h * h, -6 * h, 4 * h * h],
            ]
        )
        / h**3
    )
    m = (
        h
        / 420
        * np.array(
            [
                [156, 22 * h, 54, -13 * h],
                [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                [54, 13 * h, 156, -22 * h],
                [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
            ]
        )
    )
    return k, m


def assemble(xi, M, per_unit=240, ei=1.0):
    x = mesh(xi, per_unit)
    n = 2 * len(x)
    K = np.zeros((n, n))
    Mm = np.zeros((n, n))
    for e in range(len(x) - 1):
        k, m = element(x[e + 1] - x[e])
        idx = np.arange(2 * e, 2 * e + 4)
        K[np.ix_(idx, idx)] += ei * k
        Mm[np.ix_(idx, idx)] += m
    for p, mass in zip(xi, M):
        j = int(np.argmin(np.abs(x - p)))
        Mm[2 * j, 2 * j] += mass
    free = [d for d in range(n) if d not in (0, n - 2)]  # pinned: deflection zero at both ends
    return x, K, Mm, free


def _lowest(K, Mm, n, vectors):
    """Lowest n of K v = w2 M v, solved as M v = (1/w2) K v: the low modes are then the largest
    eigenvalues and keep their relative accuracy however fine the mesh (K grows as 1/h^3)."""
    N = K.shape[0]
    out = eigh(Mm, K, subset_by_index=[N - n, N - 1], eigvals_only=not vectors)
    lam, v = (out, None) if not vectors else out
    order = np.argsort(lam)[::-1]
    w2 = 1.0 / lam[order]
    return w2, (None if v is None else v[:, order] / np.sqrt(np.einsum("ij,ik,kj->j", v, Mm, v))[order])


def betas(xi, M, n, per_unit=240):
    x, K, Mm, free = assemble(xi, M, per_unit)
    w2, _ = _lowest(K[np.ix_(free, free)], Mm[np.ix_(free, free)], n, vectors=False)
    return w2**0.25


def modes(xi, M, n, per_unit=240):
    """(nodes, beta, shapes at nodes (nodes, n), full vectors) mass-normalised (int Y^2 + sum M Y^2 = 1)."""
    x, K, Mm, free = assemble(xi, M, per_unit)
    w2, v = _lowest(K[np.ix_(free, free)], Mm[np.ix_(free, free)], n, vectors=True)
    full = np.zeros((K.shape[0], n))
    full[free] = v
    return x, w2**0.25, full[0::2], full
