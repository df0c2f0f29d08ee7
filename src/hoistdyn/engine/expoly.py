"""Exponential polynomials: the closed form of every read-out of a linear regime.

In a regime with constant coefficients and a load polynomial in time, every coordinate, rate,
force or reaction is ``g(tau) = p(tau) + Re sum_j w_j exp(lambda_j tau)`` with a real polynomial p
(rigid-body motion and the particular solution) and complex exponents lambda_j (i omega_j undamped,
the state-space eigenvalues damped). :class:`ExpPolyFamily` holds F such functions for B cases
on [0, duration] and gives values, derivatives, integrals and the bounds on |g^(k)| over an
interval that make the searches of :mod:`hoistdyn.engine.search` guaranteed.
"""

from __future__ import annotations

import functools
from math import factorial

import numpy as np
from numpy.typing import NDArray

from .._compiled import _complex, _real
from . import kernels

#: grid points per shortest period for scans (the bounds make the searches exact; this sets the cost)
GRID_PER_PERIOD = 8


def poly_derivative(p: NDArray, k: int) -> NDArray:
    """Coefficients (ascending, last axis) of the k-th derivative, same length (zero padded)."""
    if k == 0:
        return p
    P = p.shape[-1]
    out = np.zeros_like(p)
    if k < P:
        out[..., : P - k] = p[..., k:] * _falling(P, k)
    return out


@functools.cache
def _falling(P: int, k: int) -> NDArray:
    """i! / (i - k)!, i = k .. P - 1: the factors of the k-th derivative's coefficients."""
    return np.array([factorial(i) / factorial(i - k) for i in range(k, P)])


def poly_values(p: NDArray, tau: NDArray) -> NDArray:
    """Horner: p (..., P) at tau broadcast against p[..., 0]."""
    P = p.shape[-1]
    out = np.empty(np.broadcast_shapes(p.shape[:-1], np.shape(tau)))
    out[...] = p[..., P - 1]
    for i in range(P - 2, -1, -1):
        out *= tau
        out += p[..., i]
    return out


class ExpPolyFamily:
    """``g_bf(tau) = p_bf(tau) + Re sum_j w_bfj exp(lam_bj tau)`` for B cases, F functions.

    lam (B, m) complex; w (B, F, m) complex; p (B, F, P) real, ascending powers;
    duration (B,): each case's function lives on [0, duration].
    """

    #: every derivative is continuous, so a search may bound g by its cubic Hermite interpolant
    smooth = True

    def __init__(self, lam: NDArray, w: NDArray, p: NDArray, duration: NDArray):
        # trim the polynomial to its highest non-zero power (most read-outs are at most linear)
        nonzero = np.flatnonzero(np.any(p != 0, axis=(0, 1)))
        p = p[:, :, : (nonzero[-1] + 1 if len(nonzero) else 1)]
        # (fixed dtypes: a regime without oscillating modes, whose lam is empty and real, would
        # otherwise compile every kernel a second time)
        self.lam, self.w, self.p = _complex(lam), _complex(w), _real(p)
        self.duration = np.asarray(duration, float)
        wmax = np.abs(lam).max(axis=1) if lam.shape[1] else np.zeros(len(lam))
        # a slowly varying function (only polynomial parts) still gets a finite grid
        self.step = np.where(wmax > 0, 2 * np.pi / np.maximum(wmax, 1e-300) / GRID_PER_PERIOD, np.inf)
        self.step = np.minimum(self.step, np.maximum(self.duration, 1e-300) / 4)
        self.step = np.where(np.isfinite(self.step), self.step, 1.0)

    @property
    def shape(self) -> tuple[int, int]:
        return self.w.shape[0], self.w.shape[1]

    def curvature_step(self, eps: float, weights: NDArray | None = None) -> NDArray:
        """A grid step (B,) on which the interval bound M_2 h^2 / 8 stays below ``eps`` of each function's
        size: h = sqrt(8 eps S / M_2), S = sum |w| + |p(0)|, M_2 = sum |w| |lambda|^2 (+ |p''|).

        A step longer than the shortest period is fine: the bound, not the sampling, makes the searches
        exact, and a small fast component only adds a little to M_2. Never finer than the default.
        ``weights`` (F,): combine the functions as sum_f weights_f |g_f| (e.g. a field over modes).
        """
        lam2 = np.abs(self.lam) ** 2
        aw = np.abs(self.w)
        S = aw.sum(axis=2) + np.abs(self.p[:, :, 0])
        p2 = poly_derivative(self.p, 2)
        M2 = np.einsum("bfm,bm->bf", aw, lam2) + np.abs(p2).sum(axis=2)
        if weights is not None:
            S = (S * weights).sum(axis=1, keepdims=True)
            M2 = (M2 * weights).sum(axis=1, keepdims=True)
        h = np.sqrt(8 * eps * S / np.maximum(M2, 1e-300))
        h = np.where(S > 0, h, np.inf).min(axis=1)
        return np.clip(
            np.where(np.isfinite(h), h, self.step), self.step, np.maximum(self.duration / 2, self.step)
        )

    def with_step(self, step: NDArray) -> ExpPolyFamily:
        out = ExpPolyFamily.__new__(ExpPolyFamily)
        out.lam, out.w, out.p, out.duration = self.lam, self.w, self.p, self.duration
        out.step = np.asarray(step, float)
        return out

    def subset(self, rows) -> ExpPolyFamily:
        """The same functions for the cases ``rows`` only (and their grid steps)."""
        out = ExpPolyFamily.__new__(ExpPolyFamily)
        out.lam, out.w, out.p = self.lam[rows], self.w[rows], self.p[rows]
        out.duration, out.step = self.duration[rows], self.step[rows]
        return out

    @staticmethod
    def concat(families: list[ExpPolyFamily]) -> ExpPolyFamily:
        """Families of the same functions stacked over cases (the exponent and power counts padded)."""
        m = max(f.lam.shape[1] for f in families)
        P = max(f.p.shape[2] for f in families)
        lam = _stack_padded([f.lam for f in families], m)
        w = _stack_padded([f.w for f in families], m)
        p = _stack_padded([f.p for f in families], P)
        out = ExpPolyFamily.__new__(ExpPolyFamily)
        out.lam, out.w, out.p = lam, w, p
        out.duration = np.concatenate([f.duration for f in families])
        out.step = np.concatenate([f.step for f in families])
        return out

    def select(self, functions) -> ExpPolyFamily:
        """Some of the functions (an index array on the F axis)."""
        return ExpPolyFamily(self.lam, self.w[:, functions], self.p[:, functions], self.duration)

    def values(self, tau: NDArray, order: int = 0) -> NDArray:
        """g^(order) at per-case times tau (B, k) -> (B, F, k)."""
        tau = np.asarray(tau, float)
        B, k = tau.shape
        out = self.point_all(np.repeat(np.arange(B), k), tau.reshape(-1), order)  # (B k, F)
        return np.swapaxes(out.reshape(B, k, -1), 1, 2)

    def grid_values(self, start: NDArray, h: NDArray, count: int) -> NDArray:
        """g at tau = start + j h, j = 0 .. count - 1 (B, F, count), the exponentials advanced by one
        complex product per step.

        Rounding grows as j eps (count <= a few thousand: ~1e-13); the searches only use these
        values to bracket and prune, and every accepted point is evaluated directly.
        """
        return kernels.grid(self.lam, self.w, self.p, start, h, count)

    def point_values(self, b: NDArray, f: NDArray, tau: NDArray, order: int = 0) -> NDArray:
        """g_{b f}^(order)(tau) for individual (case, function, time) triples, each (N,)."""
        return kernels.points(self.lam, self.w, self.p, b, f, tau, (order,))[0]

    def point_all(self, b: NDArray, tau: NDArray, order: int = 0) -> NDArray:
        """All F functions of cases b at times tau (each (N,)) -> (N, F), one exponential per point."""
        return self.point_all_orders(b, tau, (order,))[0]

    def point_all_orders(self, b: NDArray, tau: NDArray, orders) -> NDArray:
        """:meth:`point_all` for each derivative order of ``orders`` (len(orders), N, F), from one
        exponential per point."""
        return kernels.points_all(self.lam, self.w, self.p, b, tau, orders)

    def bound(self, b: NDArray, f: NDArray, lo: NDArray, hi: NDArray, order: int) -> NDArray:
        """An upper bound of |g^(order)| on [lo, hi] for individual (case, function) pairs (N,)."""
        return kernels.bounds(self.lam, self.w, self.p, b, f, lo, hi, order)

    def grid_bound(self, tau: NDArray, order: int) -> NDArray:
        """Bounds of |g^(order)| on the intervals of per-case grids tau (B, k+1) -> (B, F, k)."""
        lo, hi = tau[:, :-1], tau[:, 1:]
        lam = self.lam
        mag = np.abs(self.w) * (np.abs(lam) ** order)[:, None, :]  # (B, F, m)
        if np.all(lam.real == 0):
            osc = mag.sum(axis=2)[:, :, None]
        else:
            grow = np.exp(
                np.maximum(lam.real[:, None, :] * lo[:, :, None], lam.real[:, None, :] * hi[:, :, None])
            )
            osc = np.einsum("bfm,bkm->bfk", mag, grow)
        # the polynomial part over the whole grid at once (it is smooth and usually small)
        shape = (*self.w.shape[:2], lo.shape[1])
        if self.p.shape[-1] <= order:
            return np.broadcast_to(osc, shape)
        poly = kernels.poly_bound(self.p, lo[:, 0], hi[:, -1], order)
        return np.broadcast_to(osc + poly[:, :, None], shape)

    def field_bounds(self, tau: NDArray, Y0: NDArray, Y2: NDArray, Y4: NDArray) -> tuple[NDArray, ...]:
        """For a field sum_j Y_j(x) g_j(tau) over the intervals of per-case grids tau (B, k+1), each
        (B, k): sum_j Y0_j sup|g_j''|, sum_j Y2_j sup|g_j|, sum_j Y4_j sup|g_j|, sum_j Y2_j sup|g_j''|
        (the bounds of :meth:`grid_bound` weighted by the shapes' norms, in one compiled pass)."""
        lo, hi = tau[:, 0], tau[:, -1]
        poly0, poly2 = kernels.poly_bound(self.p, lo, hi, 0), kernels.poly_bound(self.p, lo, hi, 2)
        return kernels.field_bounds(self.lam, self.w, poly0, poly2, Y0, Y2, Y4, tau)

    def integral(self) -> NDArray:
        """int_0^duration g dtau (B, F)."""
        T = self.duration
        P = self.p.shape[-1]
        poly = sum(self.p[:, :, i] * (T[:, None] ** (i + 1) / (i + 1)) for i in range(P))
        lam = self.lam
        safe = np.where(lam == 0, 1.0, lam)
        g = np.where(lam == 0, T[:, None], (np.exp(lam * T[:, None]) - 1.0) / safe)  # (B, m)
        return poly + np.einsum("bfm,bm->bf", self.w, g).real


def _stack_padded(parts: list[NDArray], width: int) -> NDArray:
    """The arrays stacked on their first axis, each zero-padded on its last axis to ``width``
    (np.concatenate of np.pad, without np.pad's cost per call)."""
    rows = sum(a.shape[0] for a in parts)
    out = np.zeros((rows, *parts[0].shape[1:-1], width), np.result_type(*parts))
    at = 0
    for a in parts:
        out[at : at + a.shape[0], ..., : a.shape[-1]] = a
        at += a.shape[0]
    return out
