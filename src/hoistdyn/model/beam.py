"""Simply supported Euler-Bernoulli beam carrying lumped masses (eq. 1-5, 16, 17).

Non-dimensional throughout: positions ``xi`` = x / l_b in (0, 1), mass ratios
``M_i = m_i / (rho A l_b)`` (eq. 2) and the frequency parameter ``beta`` (eq. 5).

Eq. 4 is solved segment by segment between the masses in the bounded basis
``sin(beta s), cos(beta s), exp(-beta s), exp(-beta (L - s))``. This is the same
boundary-value problem as the paper's Krylov form (eq. 10-11, see
:mod:`hoistdyn.model.krylov`) but it loses no digits for large beta. Roots are
isolated by the Wittrick-Williams count (number of eigenvalues below beta), so
none is missed and none is spurious, then refined by Brent's method on the
determinant of the segment matrix, which is entire in beta (no poles).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from .._compiled import _0, _index, _real, kernel, pieces_before

#: segments shorter than this (of the span) take the Krylov basis: the exponential one degenerates
SHORT_SEGMENT = 0.05
#: masses closer than this (of the span) to each other or to a support: the eigenvalue count runs on
#: the beam with them merged (the dynamic stiffness of so short a member, ~1/(beta h)^3, swamps the
#: signs the count reads), and each root is then found on this beam's own determinant near it
COUNT_MERGE = 1e-3


def _krylov_derivatives(bs: NDArray) -> NDArray:
    """Scaled derivatives (k = 0..3) of S, T, U, V (eq. 8) at ``bs``: the identity at 0, so a short
    segment's conditions stay well conditioned however short it is. Shape (4, 4, *bs.shape)."""
    ch, sh, c, sn = np.cosh(bs), np.sinh(bs), np.cos(bs), np.sin(bs)
    S, T, U, V = (ch + c) / 2, (sh + sn) / 2, (ch - c) / 2, (sh - sn) / 2
    f = [S, T, U, V]
    # d/dx: S -> V, T -> S, U -> T, V -> U
    return np.stack([np.stack([f[(j - k) % 4] for j in range(4)]) for k in range(4)])


def _basis_derivatives(beta: float, s: NDArray, length: float) -> NDArray:
    """Scaled derivatives ``beta^-k d^k/ds^k`` (k = 0..3) of the four basis functions.

    Shape ``(4 derivatives, 4 functions, *s.shape)``. On a segment of at least
    :data:`SHORT_SEGMENT` the bounded basis (entries in [-1, 1]); on a shorter one the Krylov
    functions of ``beta s`` (entries below cosh(beta length), a few units for any mode kept).
    """
    s = np.asarray(s, dtype=float)
    bs = beta * s
    if length < SHORT_SEGMENT:
        return _krylov_derivatives(bs)
    k = np.arange(4).reshape(4, *([1] * s.ndim))
    sin_k = np.sin(bs + k * np.pi / 2)
    cos_k = np.cos(bs + k * np.pi / 2)
    dec = (-1.0) ** k * np.exp(-bs)
    grow = np.exp(-beta * (length - s)) * np.ones_like(k, dtype=float)
    return np.stack([sin_k, cos_k, dec, grow], axis=1)


@kernel("f1 f1 f3 f1 i1")
def _modes_at(nodes, betas, coeffs, xi, orders):
    """Y_j^(o)(xi_p) for each order o, point p and mode j: (len(orders), len(xi), len(betas)).

    xi is clamped to [0, 1]; each point takes its segment's basis (:func:`_basis_derivatives`:
    the Krylov functions on a segment shorter than :data:`SHORT_SEGMENT`, the bounded basis on a
    longer one, whose o-th derivatives cycle through +-sin, +-cos and carry (-1)^o on exp(-beta s)).
    """
    K, N, n = len(orders), len(xi), len(betas)
    out = np.empty((K, N, n))
    last = len(nodes) - 2
    for p in range(N):
        x = min(max(xi[p], 0.0), 1.0)
        k = min(max(pieces_before(nodes, _0, len(nodes), x), 0), last)
        s, Lk = x - nodes[k], nodes[k + 1] - nodes[k]
        for j in range(n):
            b = betas[j]
            bs = b * s
            c = coeffs[j, k]
            sn, cs = np.sin(bs), np.cos(bs)
            if Lk < SHORT_SEGMENT:  # S, T, U, V (eq. 8); d/dx: S -> V, T -> S, U -> T, V -> U
                ch, sh = np.cosh(bs), np.sinh(bs)
                f = ((ch + cs) / 2, (sh + sn) / 2, (ch - cs) / 2, (sh - sn) / 2)
                for q in range(K):
                    o = orders[q]
                    acc = 0.0
                    for i in range(4):
                        acc += f[(i - o) % 4] * c[i]
                    out[q, p, j] = acc * b**o
                continue
            grow = np.exp(-b * Lk) * np.exp(bs)  # exp(-beta (L - s)), never overflows
            dec = np.exp(-bs)
            for q in range(K):
                o = orders[q]
                r = o % 4
                s_o = (sn, cs, -sn, -cs)[r]
                c_o = (cs, -sn, -cs, sn)[r]
                val = c[0] * s_o + c[1] * c_o + c[2] * (-1.0) ** o * dec
                out[q, p, j] = (val + c[3] * grow) * b**o
    return out


def clamped_count(lam: NDArray) -> NDArray:
    """Number of clamped-clamped beam eigenvalues below ``lam = beta L`` (Wittrick-Williams J0)."""
    lam = np.asarray(lam, dtype=float)
    i = np.floor(lam / np.pi)
    sgn = np.sign(1.0 - np.cos(lam) * np.cosh(np.minimum(lam, 700.0)))
    return (i - (1.0 - (-1.0) ** i * sgn) / 2.0).astype(int)


@dataclass(frozen=True)
class MassLoadedBeam:
    """Simply supported uniform beam with point masses ``M`` at ``xi`` (both non-dimensional)."""

    xi: tuple[float, ...]
    M: tuple[float, ...]

    @classmethod
    def from_arrays(cls, xi: ArrayLike, M: ArrayLike) -> MassLoadedBeam:
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        M = np.atleast_1d(np.asarray(M, dtype=float))
        if xi.shape != M.shape:
            raise ValueError("xi and M must have the same length")
        if np.any((xi <= 0) | (xi >= 1)) or np.any(M < 0):
            raise ValueError("masses must lie strictly inside (0, 1) and be non-negative")
        order = np.argsort(xi)
        xs = xi[order]
        if np.any(np.diff(xs) <= 0):
            raise ValueError("two masses at the same position")
        return cls(tuple(xs), tuple(M[order]))

    @cached_property
    def _nodes(self) -> NDArray:
        return np.concatenate([[0.0], self.xi, [1.0]])

    @cached_property
    def _lengths(self) -> NDArray:
        return np.diff(self._nodes)

    # -- frequency equation ------------------------------------------------------
    def segment_matrix(self, beta: float) -> NDArray:
        """Matrix A(beta) of the boundary and interface conditions; det A = 0 at eigenvalues."""
        L = self._lengths
        nseg = len(L)
        A = np.zeros((4 * nseg, 4 * nseg))
        d0 = [_basis_derivatives(beta, np.array(0.0), Lk) for Lk in L]
        dL = [_basis_derivatives(beta, np.array(Lk), Lk) for Lk in L]
        A[0, 0:4] = d0[0][0]  # Y(0) = 0
        A[1, 0:4] = d0[0][2]  # Y''(0) = 0
        row = 2
        for i, Mi in enumerate(self.M):
            left, right = slice(4 * i, 4 * i + 4), slice(4 * i + 4, 4 * i + 8)
            for k in range(3):  # continuity of Y, Y', Y''
                A[row, left] = dL[i][k]
                A[row, right] = -d0[i + 1][k]
                row += 1
            # jump of Y''' by beta^4 M_i Y(xi_i) (eq. 4), in scaled derivatives
            A[row, right] = d0[i + 1][3] - beta * Mi * d0[i + 1][0]
            A[row, left] = -dL[i][3]
            row += 1
        A[row, -4:] = dL[-1][0]  # Y(1) = 0
        A[row + 1, -4:] = dL[-1][2]  # Y''(1) = 0
        return A

    def frequency_function(self, beta: float) -> float:
        """det A(beta): continuous, no poles, simple zeros at the eigenvalues."""
        sign, logdet = np.linalg.slogdet(self.segment_matrix(beta))
        return float(sign * np.exp(logdet))

    def dynamic_stiffness(self, beta: float) -> NDArray:
        """Scaled dynamic stiffness on the free nodal DOFs (w, w'/beta), support deflections removed."""
        nodes = len(self._nodes)
        K = np.zeros((2 * nodes, 2 * nodes))
        for m, Lk in enumerate(self._lengths):
            a = _basis_derivatives(beta, np.array(0.0), Lk)
            b = _basis_derivatives(beta, np.array(Lk), Lk)
            E = np.stack([a[0], a[1], b[0], b[1]])
            F = np.stack([a[3], -a[2], -b[3], b[2]])  # work conjugates of E
            Km = np.linalg.solve(E.T, F.T).T
            idx = np.arange(2 * m, 2 * m + 4)
            K[np.ix_(idx, idx)] += 0.5 * (Km + Km.T)
        for i, Mi in enumerate(self.M):
            K[2 * (i + 1), 2 * (i + 1)] -= beta * Mi
        keep = [d for d in range(2 * nodes) if d not in (0, 2 * nodes - 2)]
        return K[np.ix_(keep, keep)]

    def count_below(self, beta: float) -> int:
        """Wittrick-Williams count: number of eigenvalues beta_j < beta."""
        if beta <= 0:
            return 0
        for _ in range(4):
            try:
                K = self.dynamic_stiffness(beta)
                break
            except np.linalg.LinAlgError:  # beta exactly at a clamped member frequency
                beta *= 1.0 + 1e-13
        else:  # pragma: no cover - would need four consecutive singular matrices
            raise RuntimeError("dynamic stiffness singular")
        j0 = int(np.sum(clamped_count(beta * self._lengths)))
        return j0 + int(np.sum(np.linalg.eigvalsh(K) < 0))

    @cached_property
    def _merged(self) -> MassLoadedBeam | None:
        """This beam with masses closer than :data:`COUNT_MERGE` merged (at their centre of mass) and
        masses that close to a support dropped; None when no two are that close."""
        xs, Ms = [], []
        for x, m in zip(self.xi, self.M):
            if xs and x - xs[-1] < COUNT_MERGE:
                total = Ms[-1] + m
                xs[-1] = (xs[-1] * Ms[-1] + x * m) / total if total > 0 else xs[-1]
                Ms[-1] = total
            else:
                xs.append(x)
                Ms.append(m)
        keep = [(x, m) for x, m in zip(xs, Ms) if COUNT_MERGE <= x <= 1 - COUNT_MERGE]
        if len(keep) == len(self.xi):
            return None
        return MassLoadedBeam(tuple(x for x, _ in keep), tuple(m for _, m in keep))

    def roots(self, n: int) -> NDArray:
        """The first ``n`` eigenvalues beta_1 < ... < beta_n of eq. 4 (none missed, none spurious).

        With masses closer than :data:`COUNT_MERGE`, the count brackets the roots of the merged beam
        (:attr:`_merged`), which lie within O(gap) of these; each root of this beam is then the sign
        change of its own determinant found searching outwards from the merged root.
        """
        if self._merged is not None:
            return self._roots_near(self._merged.roots(n))
        N = len(self.M)
        betas = np.empty(n)
        prev = 0.0
        for j in range(1, n + 1):
            # interlacing: each added mass lowers beta_j by at most one bare-beam slot
            lo = max(prev, (j - N) * np.pi * (1 - 1e-12), 0.0)
            hi = j * np.pi * (1 + 1e-12) + 1e-12
            while self.count_below(hi) < j:  # safety net, interlacing makes this dead
                hi *= 1.5
            # shrink [lo, hi] until it holds beta_j and no other eigenvalue
            while not (self.count_below(lo) == j - 1 and self.count_below(hi) == j):
                mid = 0.5 * (lo + hi)
                if self.count_below(mid) >= j:
                    hi = mid
                else:
                    lo = mid
                if hi - lo < 1e-14 * hi:
                    break
            flo, fhi = self.frequency_function(lo), self.frequency_function(hi)
            if lo > 0 and flo * fhi < 0:
                b = brentq(self.frequency_function, lo, hi, xtol=1e-15 * hi, rtol=1e-15)
            else:  # zero at an end or of even order: finish by bisection on the count
                for _ in range(200):
                    if hi - lo <= 4e-16 * hi:
                        break
                    mid = 0.5 * (lo + hi)
                    if self.count_below(mid) >= j:
                        hi = mid
                    else:
                        lo = mid
                b = 0.5 * (lo + hi)
            betas[j - 1] = b
            prev = b
        return betas

    def _roots_near(self, approx: NDArray) -> NDArray:
        f = self.frequency_function
        out = np.empty(len(approx))
        for j, b in enumerate(approx):
            # the neighbours bound the search: half-way to the merged roots on either side
            lo_lim = 0.5 * (approx[j - 1] + b) if j > 0 else 0.5 * b
            hi_lim = 0.5 * (b + approx[j + 1]) if j + 1 < len(approx) else b + 0.5 * np.pi
            fb = f(b)
            d = 1e-12 * b
            while True:
                lo, hi = max(b - d, lo_lim), min(b + d, hi_lim)
                flo, fhi = f(lo), f(hi)
                if fb == 0.0:
                    out[j] = b
                    break
                if flo * fb <= 0 or fhi * fb <= 0:
                    a, c = (lo, b) if flo * fb <= 0 else (b, hi)
                    out[j] = brentq(f, a, c, xtol=1e-15 * c, rtol=1e-15)
                    break
                if lo <= lo_lim and hi >= hi_lim:  # pragma: no cover - a merged gap too wide to merge
                    raise RuntimeError("no eigenvalue near the merged beam's: masses too far apart to merge")
                d *= 4.0
        return out

    # -- mode shapes ------------------------------------------------------------
    def shape_coefficients(self, beta: float) -> NDArray:
        """Null vector of A(beta), shape ``(segments, 4)``, normalised by eq. 16 with Y'(0) > 0."""
        _, _, vt = np.linalg.svd(self.segment_matrix(beta))
        c = vt[-1].reshape(-1, 4)
        d0 = _basis_derivatives(beta, np.array(0.0), self._lengths[0])
        slope, third = d0[1] @ c[0], d0[3] @ c[0]
        sign = np.sign(slope) if abs(slope) > 1e-8 * abs(third) else np.sign(third)
        c = c * sign
        return c / np.sqrt(self._modal_mass(beta, c))

    def _modal_mass(self, beta: float, c: NDArray) -> float:
        """Left side of eq. 16 for one mode: int Y^2 dxi + sum M_i Y(xi_i)^2."""
        total = 0.0
        for k, Lk in enumerate(self._lengths):
            nq = int(beta * Lk) + 24
            x, w = np.polynomial.legendre.leggauss(nq)
            s = 0.5 * Lk * (x + 1.0)
            y = c[k] @ _basis_derivatives(beta, s, Lk)[0]
            total += 0.5 * Lk * np.sum(w * y**2)
        for i, Mi in enumerate(self.M):
            y0 = c[i + 1] @ _basis_derivatives(beta, np.array(0.0), self._lengths[i + 1])[0]
            total += Mi * y0**2
        return float(total)

    def evaluate_modes(self, betas: NDArray, coeffs: NDArray, xi: ArrayLike, orders=(0,)) -> list[NDArray]:
        """Y_j^(o)(xi) of several modes at once: betas (n,), coeffs (n, segments, 4) -> [(*xi.shape, n)]
        (compiled, :func:`_modes_at`: the searches call it on a few points at a time, often)."""
        xi = np.asarray(xi, dtype=float)
        out = _modes_at(
            self._nodes,
            _real(betas),
            _real(coeffs),
            _real(xi.ravel()),
            _index(orders),
        )
        return [o.reshape(*xi.shape, out.shape[2]) for o in out]

    def evaluate(self, beta: float, coeffs: NDArray, xi: ArrayLike, derivative: int | tuple = 0):
        """Y^(derivative)(xi) of the mode with ``coeffs`` (true, unscaled derivative).

        ``derivative`` may be a tuple of orders (0..3): a list of arrays is then returned, all from
        one evaluation of the basis.
        """
        orders = (derivative,) if isinstance(derivative, int) else tuple(derivative)
        xi = np.asarray(xi, dtype=float)
        flat = np.clip(xi.ravel(), 0.0, 1.0)
        seg = np.clip(np.searchsorted(self._nodes, flat, side="right") - 1, 0, len(self._lengths) - 1)
        out = np.empty((len(orders), flat.size))
        for k, Lk in enumerate(self._lengths):
            sel = seg == k
            if np.any(sel):
                d = _basis_derivatives(beta, flat[sel] - self._nodes[k], Lk)
                for i, o in enumerate(orders):
                    out[i, sel] = coeffs[k] @ d[o]
        res = [(out[i] * beta**o).reshape(xi.shape) for i, o in enumerate(orders)]
        return res[0] if isinstance(derivative, int) else res
