"""A reference solver: each regime integrated by scipy's ``solve_ivp`` (DOP853) with its events.

Not used by :func:`hoistdyn.simulate`; the tests use it as a second method on the same equations,
the benchmarks as the time-integration baseline the closed form is timed against. Events are
solve_ivp's terminal events on the regime's event functions; read-outs are cubic Hermite pieces
on a fine sample (1/64 of the shortest period) of the DOP853 dense output.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..model.regimes import RegimeSystem
from .exact import event_functions
from .rk4 import RK4Solution, state_eigenvalues


class IVPSolver:
    """DOP853 at ``rtol`` in every regime; the event times from solve_ivp's root finder."""

    def __init__(self, rtol: float = 1e-10, atol: float | None = None, samples_per_period: int = 64):
        self.rtol, self.atol, self.samples = rtol, atol, samples_per_period
        self.nfev = 0

    def advance(self, system: RegimeSystem, z0, zd0, n_rigid: int, tau_max):
        fn, names = event_functions(system)
        sols, taus, roots = [], [], []
        for b in range(len(tau_max)):
            sol, tau_e, r = self._one(system, fn, b, z0[b], zd0[b], float(tau_max[b]))
            sols.append(sol)
            taus.append(tau_e)
            roots.append(r)
        return (
            RK4Solution.stack(sols),
            np.array(taus),
            np.array(roots).reshape(len(tau_max), len(names)),
            names,
        )

    @staticmethod
    def state(sol, tau):
        return sol.state(tau, 0), sol.state(tau, 1)

    def _one(self, system, fn, b, z0, zd0, tau_max):
        from .rk4 import _row_system

        sub = _row_system(system, b)
        Mr, Cr, Kr, fr = (a[0] for a in sub.reduced)
        T = sub.T[0]
        Minv = np.linalg.inv(Mr)
        nr = Mr.shape[0]
        f = fn.rows([b])
        E = f.F // 2

        def rhs(tau, y):
            load = fr[:, 0] + fr[:, 1] * tau + fr[:, 2] * tau * tau
            return np.concatenate([y[nr:], Minv @ (load - Kr @ y[:nr] - Cr @ y[nr:])])

        def make(e):
            def g(tau, y):
                z, zd = T @ y[:nr], T @ y[nr:]
                zdd = T @ rhs(tau, y)[nr:]
                d = f.D[0, :, 0] + f.D[0, :, 1] * tau + f.D[0, :, 2] * tau * tau
                v = f.E0[0] @ z + f.E1[0] @ zd + f.E2[0] @ zdd + d
                return min(v[2 * e], v[2 * e + 1])

            g.terminal, g.direction = True, 1
            return g

        y0 = np.concatenate([sub.project(z0[None])[0], sub.project(zd0[None])[0]])
        roots = np.full(E, np.inf)
        if tau_max <= 0:
            tau = np.array([0.0])
            Y = y0[None]
        else:
            out = solve_ivp(
                rhs,
                (0.0, tau_max),
                y0,
                method="DOP853",
                rtol=self.rtol,
                atol=self.rtol * 1e-6 if self.atol is None else self.atol,
                dense_output=True,
                events=[make(e) for e in range(E)] or None,
            )
            self.nfev += out.nfev
            end = float(out.t[-1])
            for e in range(E):
                if len(out.t_events[e]):
                    roots[e] = float(out.t_events[e][0])
            w = float(np.abs(state_eigenvalues(sub)).max())
            n = max(int(np.ceil(end * w / (2 * np.pi) * self.samples)), 2)
            tau = np.linspace(0.0, end, n + 1)
            Y = out.sol(tau).T
        return RK4Solution.build(sub, T, tau, Y[:, :nr], Y[:, nr:]), float(tau[-1]), roots
