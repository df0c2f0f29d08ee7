"""The paper's fixed-step classical fourth-order Runge-Kutta (``solver = "rk4"``, Section 6.1).

Each regime is stepped from its start; an event (an element switching) is located inside the step
where its event function rises through zero, by a partial RK4 step (Brent on the step fraction),
as the paper's lift-off is. Between steps every read-out is the cubic Hermite interpolant of its
values and rates at the steps (rates from the equations of motion), whose error is of the
method's order; the searches for peaks run on those cubics.
"""

from __future__ import annotations

from itertools import product
from math import factorial

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from ..model.regimes import CraneModel, Functional, Regime, RegimeSystem
from .exact import event_functions
from .taylor import regime_series

#: |omega h| up to which RK4 is stable for an undamped oscillator
RK4_STABILITY_LIMIT = 2.0 * np.sqrt(2.0)
MAX_STEPS = 10**7


class UnstableStepError(ValueError):
    """The step exceeds the RK4 stability limit for the highest frequency of a regime."""

    def __init__(self, step: float, max_step: float, omega_max: float):
        self.step, self.max_step, self.omega_max = step, max_step, omega_max
        super().__init__(
            f"time step {step:g} s is unstable for RK4: the highest frequency of the system is "
            f"{omega_max / (2 * np.pi):.4g} Hz, so the step must be below {max_step:.4g} s "
            f"(|omega h| <= 2 sqrt 2 undamped); for accuracy use {0.1 * max_step:.2g} s or less"
        )


def _amplification(mu: NDArray) -> NDArray:
    return np.abs(1 + mu + mu**2 / 2 + mu**3 / 6 + mu**4 / 24)


def state_eigenvalues(system: RegimeSystem) -> NDArray:
    """Eigenvalues of the first-order form of a regime (B, 2 nr)."""
    Mr, Cr, Kr, _ = system.reduced
    Minv = np.linalg.inv(Mr)
    B, nr, _ = Mr.shape
    A = np.zeros((B, 2 * nr, 2 * nr))
    A[:, :nr, nr:] = np.eye(nr)
    A[:, nr:, :nr] = -Minv @ Kr
    A[:, nr:, nr:] = -Minv @ Cr
    return np.linalg.eigvals(A)


def all_regimes(model: CraneModel) -> list[Regime]:
    """Every regime the case could pass through."""
    ropes = list(product((False, True), repeat=2)) if model.tension_only else [(True, True)]
    if model.ground == "release":
        grounds = [(True, False, False), (False, False, False)]
    else:
        grounds = [(False, a, b) for a, b in product((False, True), repeat=2)]
    return [Regime(*g, *r) for g in grounds for r in ropes]


def check_step(model: CraneModel, step: float) -> float:
    """Raise :class:`UnstableStepError` if ``step`` is unstable in any regime; return the highest |mu|."""
    mus = np.concatenate(
        [state_eigenvalues(model.system(rg, np.zeros((model.B, 3)))).ravel() for rg in all_regimes(model)]
    )
    if np.all(_amplification(mus * step) <= 1 + 1e-9):
        return float(np.abs(mus).max())
    lo, hi = 0.0, step  # the largest stable step, by bisection
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.all(_amplification(mus * mid) <= 1 + 1e-9) else (lo, mid)
    raise UnstableStepError(step, lo, float(np.abs(mus).max()))


class RK4Solver:
    """Fixed step ``step`` [s] in every regime; events inside the step."""

    def __init__(self, step: float):
        self.step = float(step)

    def prepare(self, model: CraneModel) -> None:
        check_step(model, self.step)

    def advance(self, system: RegimeSystem, z0, zd0, n_rigid: int, tau_max):
        fn, names = event_functions(system)
        sols, taus, roots = [], [], []
        for b in range(len(tau_max)):
            sub = _row_system(system, b)
            sol, tau_e, r = _step_regime(sub, fn.rows([b]), z0[b], zd0[b], self.step, float(tau_max[b]))
            sols.append(sol)
            taus.append(tau_e)
            roots.append(r)
        sol = RK4Solution.stack(sols)
        return sol, np.array(taus), np.array(roots).reshape(len(tau_max), len(names)), names

    @staticmethod
    def state(sol, tau):
        return sol.state(tau, 0), sol.state(tau, 1)


def _row_system(system: RegimeSystem, b: int) -> RegimeSystem:
    return RegimeSystem(
        system.model[[b]],
        system.regime,
        system.mass[[b]],
        system.K[[b]],
        system.C[[b]],
        system.f[[b]],
        system.T[[b]],
        system.drive[[b]],
    )


def _step_regime(system: RegimeSystem, fn: Functional, z0, zd0, h: float, tau_max: float):
    """RK4 in one regime for one case, to tau_max or the first event. Returns (solution, tau_e, roots)."""
    Mr, Cr, Kr, fr = (a[0] for a in system.reduced)
    T = system.T[0]
    Minv = np.linalg.inv(Mr)
    nr = Mr.shape[0]
    r0 = system.project(z0[None])[0]
    rd0 = system.project(zd0[None])[0]
    E = fn.F // 2

    def rhs(tau, y):
        f = fr[:, 0] + fr[:, 1] * tau + fr[:, 2] * tau * tau
        return np.concatenate([y[nr:], Minv @ (f - Kr @ y[:nr] - Cr @ y[nr:])])

    def step_from(tau, y, dt):
        k1 = rhs(tau, y)
        k2 = rhs(tau + dt / 2, y + dt / 2 * k1)
        k3 = rhs(tau + dt / 2, y + dt / 2 * k2)
        k4 = rhs(tau + dt, y + dt * k3)
        return y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def events(tau, y):
        z, zd = T @ y[:nr], T @ y[nr:]
        zdd = T @ rhs(tau, y)[nr:]
        d = fn.D[0, :, 0] + fn.D[0, :, 1] * tau + fn.D[0, :, 2] * tau * tau
        g = fn.E0[0] @ z + fn.E1[0] @ zd + fn.E2[0] @ zdd + d
        return np.minimum(g[0::2], g[1::2])

    y = np.concatenate([r0, rd0])
    taus, ys = [0.0], [y]
    roots = np.full(E, np.inf)
    nmax = int(np.ceil(tau_max / h - 1e-9)) if np.isfinite(tau_max) else MAX_STEPS
    if nmax > MAX_STEPS:
        raise ValueError(f"RK4 would need {nmax} steps of {h:g} s in one regime")
    tau = 0.0
    for _ in range(nmax):
        dt = min(h, tau_max - tau)
        if dt <= 0:
            break
        ynew = step_from(tau, y, dt)
        if E:
            g = events(tau + dt, ynew)
            hit = np.flatnonzero(g >= 0)
            if len(hit):
                g0 = events(tau, y)
                fracs = []
                for e in hit:

                    def ge(s, e=e, t0=tau, y0=y, dt=dt):
                        return events(t0 + s * dt, step_from(t0, y0, s * dt))[e]

                    # a function tied at 0 at the start of the regime counts as negative there
                    if g0[e] >= 0 and len(taus) == 1:
                        lo = 1e-9
                        fracs.append(brentq(ge, lo, 1.0, xtol=1e-14, rtol=1e-15) if ge(lo) < 0 else 0.0)
                    else:
                        fracs.append(brentq(ge, 0.0, 1.0, xtol=1e-14, rtol=1e-15) if g0[e] < 0 else 0.0)
                frac = min(fracs)
                for e, fr_ in zip(hit, fracs):
                    roots[e] = tau + fr_ * dt
                ynew = step_from(tau, y, frac * dt)
                tau = tau + frac * dt
                taus.append(tau)
                ys.append(ynew)
                roots = np.where(roots <= tau * (1 + 1e-12) + 1e-15, roots, np.inf)
                break
        tau, y = (tau + dt if dt == h else tau_max), ynew
        taus.append(tau)
        ys.append(y)
    tau_arr = np.array(taus)
    Y = np.array(ys)
    sol = RK4Solution.build(system, T, tau_arr, Y[:, :nr], Y[:, nr:])
    return sol, float(tau_arr[-1]), roots


class RK4Solution:
    """Step states of one or more cases in one regime; read-outs as cubic Hermite pieces."""

    def __init__(self, parts: list[dict]):
        self.parts = parts
        self.duration = np.array([p["tau"][-1] for p in parts])

    @classmethod
    def build(cls, system: RegimeSystem, T, tau, r, rd) -> RK4Solution:
        z = r @ T.T
        # derivatives of the state at the steps, from the equations of motion
        B1 = np.zeros(len(tau), int)
        rep = RegimeSystem(
            system.model[B1],
            system.regime,
            system.mass[B1],
            system.K[B1],
            system.C[B1],
            system.f[B1],
            system.T[B1],
            system.drive[B1],
        )
        series = regime_series(rep, z, rd @ T.T, 4, tau)
        w = np.abs(state_eigenvalues(system)).max()
        return cls([{"tau": tau, "series": series, "system": system, "omega": w}])

    @classmethod
    def stack(cls, sols: list[RK4Solution]) -> RK4Solution:
        return cls([p for s in sols for p in s.parts])

    def subset(self, rows) -> RK4Solution:
        return RK4Solution([self.parts[i] for i in np.atleast_1d(rows)])

    @property
    def frequencies(self) -> NDArray:
        return np.array([[p["omega"]] for p in self.parts])

    def family(self, fn: Functional, duration=None) -> HermiteFamily:
        """Read-outs g = E0 z + E1 z' + E2 z'' + D(tau) as cubic Hermite pieces over the steps."""
        coefs, knots = [], []
        for b, p in enumerate(self.parts):
            tau, S = p["tau"], p["series"]  # S (steps, orders, nz)
            D = fn.D[b]  # (F, 3): D0 + D1 tau + D2 tau^2
            base = S[:, 0] @ fn.E0[b].T + S[:, 1] @ fn.E1[b].T + S[:, 2] @ fn.E2[b].T
            rate = S[:, 1] @ fn.E0[b].T + S[:, 2] @ fn.E1[b].T + S[:, 3] @ fn.E2[b].T
            g = base + (D[:, 0] + D[:, 1] * tau[:, None] + D[:, 2] * tau[:, None] ** 2)
            d = rate + (D[:, 1] + 2 * D[:, 2] * tau[:, None])
            coefs.append(_hermite_coefficients(tau, g.T, d.T))
            knots.append(tau)
        return HermiteFamily(knots, coefs, self.duration if duration is None else duration)

    def state(self, tau: NDArray, order: int = 0) -> NDArray:
        return self.states(np.asarray(tau, float)[:, None], order)[:, 0]

    def states(self, tau: NDArray, order: int = 0) -> NDArray:
        """z^(order) at times tau (B, k) -> (B, k, nz): the Hermite cubic of z^(order) and z^(order+1)."""
        out = []
        for b, p in enumerate(self.parts):
            S = p["series"]
            c = _hermite_coefficients(p["tau"], S[:, order].T, S[:, order + 1].T)
            out.append(_evaluate(p["tau"], c, np.asarray(tau[b], float), 0).T)
        return np.stack(out)


def _hermite_coefficients(tau: NDArray, g: NDArray, d: NDArray) -> NDArray:
    """Cubic pieces g(tau_k + u) = c0 + c1 u + c2 u^2 + c3 u^3 through values g and slopes d (F, steps)."""
    dt = np.diff(tau)
    if len(dt) == 0:
        c = np.zeros((g.shape[0], 1, 4))
        c[:, 0, 0], c[:, 0, 1] = g[:, 0], d[:, 0]
        return c
    g0, g1, d0, d1 = g[:, :-1], g[:, 1:], d[:, :-1], d[:, 1:]
    safe = np.where(dt > 0, dt, 1.0)
    c2 = (3 * (g1 - g0) / safe - 2 * d0 - d1) / safe
    c3 = (2 * (g0 - g1) / safe + d0 + d1) / safe**2
    return np.stack([g0, d0, c2, c3], axis=2)


def _evaluate(tau_k: NDArray, c: NDArray, t: NDArray, order: int) -> NDArray:
    """g^(order)(t) of the pieces c (F, pieces, 4) on the knots tau_k -> (F, len(t))."""
    j = np.clip(np.searchsorted(tau_k, t, side="right") - 1, 0, c.shape[1] - 1)
    u = t - tau_k[j]
    cj = c[:, j, :]  # (F, nt, 4)
    out = np.zeros(cj.shape[:2])
    for i in range(3, order - 1, -1):
        out = out * u + cj[:, :, i] * (factorial(i) / factorial(i - order))
    return out


class HermiteFamily:
    """Piecewise cubic read-outs of B cases (each with its own knots), the family the searches use."""

    def __init__(self, knots: list[NDArray], coefs: list[NDArray], duration):
        self.knots, self.coefs = knots, coefs
        self.duration = np.asarray(duration, float)
        self.step = np.array(
            [
                np.max(np.diff(k)) if len(k) > 1 else max(float(d), 1e-300)
                for k, d in zip(knots, self.duration)
            ]
        )

    @property
    def shape(self):
        return len(self.coefs), self.coefs[0].shape[0]

    @staticmethod
    def concat(families: list[HermiteFamily]) -> HermiteFamily:
        return HermiteFamily(
            [k for f in families for k in f.knots],
            [c for f in families for c in f.coefs],
            np.concatenate([f.duration for f in families]),
        )

    def subset(self, rows) -> HermiteFamily:
        rows = np.atleast_1d(rows)
        return HermiteFamily(
            [self.knots[i] for i in rows], [self.coefs[i] for i in rows], self.duration[rows]
        )

    def values(self, tau: NDArray, order: int = 0) -> NDArray:
        return np.stack(
            [_evaluate(k, c, np.asarray(t, float), order) for k, c, t in zip(self.knots, self.coefs, tau)]
        )

    def grid_values(self, start, h, count):
        tau = start[:, None] + h[:, None] * np.arange(count)[None, :]
        return self.values(np.minimum(tau, self.duration[:, None]), 0)

    def point_values(self, b, f, tau, order=0):
        out = np.empty(len(b))
        for i in np.unique(b):
            sel = b == i
            v = _evaluate(self.knots[i], self.coefs[i], tau[sel], order)  # (F, n)
            out[sel] = v[f[sel], np.arange(sel.sum())]
        return out

    def point_all(self, b, tau, order=0):
        F = self.shape[1]
        out = np.empty((len(b), F))
        for i in np.unique(b):
            sel = b == i
            out[sel] = _evaluate(self.knots[i], self.coefs[i], tau[sel], order).T
        return out

    def point_all_orders(self, b, tau, orders):
        return [self.point_all(b, tau, k) for k in orders]

    def _piece_bound(self, i, f, lo, hi, order):
        k, c = self.knots[i], self.coefs[i]
        j = np.clip(np.searchsorted(k, 0.5 * (lo + hi), side="right") - 1, 0, c.shape[1] - 1)
        u = lo - k[j]
        w = hi - lo
        cj = c[f, j, :]  # (n, 4)
        out = np.zeros(len(lo))
        # Taylor coefficients of the order-th derivative at lo, bounded over the width
        for i2 in range(order, 4):
            ci = np.zeros(len(lo))
            for m in range(i2, 4):
                ci += cj[:, m] * (factorial(m) / factorial(m - i2)) * u ** (m - i2)
            out += np.abs(ci) / factorial(i2 - order) * w ** (i2 - order)
        return out

    def bound(self, b, f, lo, hi, order):
        out = np.empty(len(b))
        for i in np.unique(b):
            sel = b == i
            out[sel] = self._piece_bound(i, f[sel], lo[sel], hi[sel], order)
        return out

    def grid_bound(self, tau, order):
        B, K = tau.shape
        F = self.shape[1]
        out = np.empty((B, F, K - 1))
        for i in range(B):
            lo = np.tile(tau[i, :-1], F)
            hi = np.tile(tau[i, 1:], F)
            f = np.repeat(np.arange(F), K - 1)
            out[i] = self._piece_bound(i, f, lo, np.maximum(hi, lo), order).reshape(F, K - 1)
        return out

    def field_bounds(self, tau, Y0, Y2, Y4):
        """:meth:`hoistdyn.engine.expoly.ExpPolyFamily.field_bounds` from :meth:`grid_bound`."""
        Qa, Q2 = self.grid_bound(tau, 0), self.grid_bound(tau, 2)
        return tuple(np.einsum("n,bnw->bw", Y, Q) for Y, Q in ((Y0, Q2), (Y2, Qa), (Y4, Qa), (Y2, Q2)))

    def integral(self) -> NDArray:
        out = []
        for k, c in zip(self.knots, self.coefs):
            dt = np.diff(k)
            if not len(dt):
                out.append(np.zeros(c.shape[0]))
                continue
            seg = c[:, :, 0] * dt + c[:, :, 1] * dt**2 / 2 + c[:, :, 2] * dt**3 / 3 + c[:, :, 3] * dt**4 / 4
            out.append(seg.sum(axis=1))
        return np.array(out)
