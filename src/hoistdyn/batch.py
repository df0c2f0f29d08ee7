"""Many cases at once: the closed-form (exact) solution vectorised over cases that share girder modes.

Each phase of each case is ``p0 + p1 tau + A cos(W tau) + B sin(W tau)`` in its own modes, so
every reported quantity is a linear functional of that closed form. Peaks are located on a coarse
grid (1/4 of the shortest period) and then polished by Newton's method on the analytic time
derivatives (and on the mode-shape derivatives in x for D3), so no dense time grid is needed.
:func:`summaries` returns the same dicts as ``simulate(case).summary`` (to ~1e-12).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .case import Case
from .core.phases import CraneParameters, LinearPhase, lifting, pretensing, weight_balance
from .metrics import hanging_rope_forces, static_deflection
from .modes import BeamModes, beam_modes
from .simulate import crane_parameters

GRID_PER_PERIOD = 4  # coarse grid: a sample lies within T/8 of each peak, inside its concave basin
CANDIDATES = 4
NEWTON_STEPS = 4  # quadratic convergence from inside the basin: ~1e-12 after 3
_MODES_CACHE: dict[tuple, BeamModes] = {}


class BatchPhase:
    """Closed form of one phase for B cases with the same number of coordinates."""

    def __init__(self, phases: LinearPhase, z0: NDArray, v0: NDArray, duration: NDArray):
        """``phases``: one LinearPhase whose arrays carry the batch as leading dimension."""
        m, K, f0, f1 = phases.mass, phases.stiffness, phases.load0, phases.load1
        r = 1.0 / np.sqrt(m)
        w2, phi = np.linalg.eigh(r[:, :, None] * K * r[:, None, :])
        if np.any(w2[:, 0] <= 0):
            raise ValueError("phase stiffness is not positive definite")
        self.W = np.sqrt(w2)  # (B, nd)
        self.to_z = r[:, :, None] * phi  # z = to_z @ eta
        phiT = np.swapaxes(phi, 1, 2)
        self.p0 = np.einsum("bij,bj->bi", phiT, r * f0) / w2
        self.p1 = np.einsum("bij,bj->bi", phiT, r * f1) / w2
        eta0 = np.einsum("bij,bj->bi", phiT, np.sqrt(m) * z0)
        etad0 = np.einsum("bij,bj->bi", phiT, np.sqrt(m) * v0)
        self.A = eta0 - self.p0
        self.B = (etad0 - self.p1) / self.W
        self.duration = np.asarray(duration, float)
        self.phases = phases
        self._grid = None
        self._eta_grid: dict = {}

    def subset(self, rows: NDArray) -> BatchPhase:
        """The same phase for the cases ``rows`` only."""
        sub = object.__new__(BatchPhase)
        for name in ("W", "to_z", "p0", "p1", "A", "B", "duration"):
            setattr(sub, name, getattr(self, name)[rows])
        sub.phases = self.phases[rows]
        sub._grid, sub._eta_grid = None, {}
        return sub

    def set_duration(self, duration: NDArray) -> None:
        self.duration = np.asarray(duration, float)
        self._grid = None
        self._eta_grid = {}

    def weights(self, c: NDArray) -> NDArray:
        """Modal weights of the functional c . z (c: (B, nd) or (nd,))."""
        return np.einsum("bji,bj->bi", self.to_z, np.broadcast_to(c, self.W.shape))

    def eta(self, tau: NDArray, k: int = 0) -> NDArray:
        """k-th time derivative of the modal coordinates at tau (B, nt) -> (B, nt, nd)."""
        return self.etas(tau, (k,))[0]

    def etas(self, tau: NDArray, orders: Sequence[int]) -> list[NDArray]:
        """Several derivative orders at the same times, sharing one cos/sin evaluation."""
        W = self.W[:, None, :]
        wt = W * tau[:, :, None]
        c, s = np.cos(wt), np.sin(wt)
        A, B = self.A[:, None, :], self.B[:, None, :]
        out = []
        for k in orders:
            # d^k/dtau^k of A cos + B sin = W^k (A cos(. + k pi/2) + B sin(. + k pi/2))
            ck, sk = ((c, s), (-s, c), (-c, -s), (s, -c))[k % 4]
            osc = (W**k) * (A * ck + B * sk)
            if k == 0:
                osc = osc + self.p0[:, None, :] + self.p1[:, None, :] * tau[:, :, None]
            elif k == 1:
                osc = osc + self.p1[:, None, :]
            out.append(osc)
        return out

    def line(self, tau: NDArray, e: NDArray, k: int = 0, d0=0.0, d1=0.0) -> NDArray:
        """f^(k)(tau) for f = e . eta + d0 + d1 tau, shape (B, nt)."""
        v = np.einsum("btm,bm->bt", self.eta(tau, k), e)
        d0 = np.asarray(d0, float).reshape(-1, 1)
        d1 = np.asarray(d1, float).reshape(-1, 1)
        if k == 0:
            return v + d0 + d1 * tau
        if k == 1:
            return v + d1
        return v

    def grid(self) -> NDArray:
        """(B, nt) grid on [0, duration] with at most 1/GRID_PER_PERIOD of each case's shortest period."""
        if self._grid is None:
            step = 2 * np.pi / self.W.max(axis=1) / GRID_PER_PERIOD
            nt = int(np.ceil(np.max(self.duration / step))) + 1
            nt = -(-max(nt, 3) // GRID_PER_PERIOD) * GRID_PER_PERIOD  # whole blocks of candidates
            self._grid = np.linspace(0.0, 1.0, nt)[None, :] * self.duration[:, None]
        return self._grid

    def grid_trig(self) -> tuple[NDArray, NDArray]:
        """cos(W tau) and sin(W tau) on :meth:`grid`, (B, nt, nd), from one cumulative complex product."""
        if "rot" not in self._eta_grid:
            tau = self.grid()
            step = np.exp(1j * self.W * (tau[:, 1] - tau[:, 0])[:, None])  # (B, nd)
            rot = np.empty((tau.shape[0], tau.shape[1], self.W.shape[1]), complex)
            rot[:, 0] = 1.0
            rot[:, 1:] = step[:, None, :]
            rot = np.cumprod(rot, axis=1)
            self._eta_grid["rot"] = (np.ascontiguousarray(rot.real), np.ascontiguousarray(rot.imag))
        return self._eta_grid["rot"]

    def eta_grid(self, k: int) -> NDArray:
        """eta^(k) (k = 0, 1) on :meth:`grid`, (B, nt, nd), evaluated once per phase and order.

        On the uniform grid e^{i W tau_j} = (e^{i W h})^j: one cumulative complex product instead of
        cos and sin everywhere (rounding grows as j eps, ~1e-13 here; these values only pick the
        starting points that Newton then polishes with the direct formula).
        """
        if k not in self._eta_grid:
            tau = self.grid()
            c, s = self.grid_trig()
            A, B = self.A[:, None, :], self.B[:, None, :]
            if k == 0:
                self._eta_grid[0] = (
                    self.p0[:, None, :] + self.p1[:, None, :] * tau[:, :, None] + A * c + B * s
                )
            else:
                self._eta_grid[1] = self.p1[:, None, :] + self.W[:, None, :] * (B * c - A * s)
        return self._eta_grid[k]


def _top_local_maxima(v: NDArray, k: int) -> NDArray:
    """Indices (rows, k) of the largest samples of the k best blocks of GRID_PER_PERIOD samples.

    A block spans one shortest period, so distinct peaks of the highest mode fall in distinct blocks.
    """
    rows, nt = v.shape
    nb = -(-nt // GRID_PER_PERIOD)
    pad = np.full((rows, nb * GRID_PER_PERIOD), -np.inf)
    pad[:, :nt] = v
    blocks = pad.reshape(rows, nb, GRID_PER_PERIOD)
    inner = np.argmax(blocks, axis=2)
    bmax = np.take_along_axis(blocks, inner[:, :, None], axis=2)[:, :, 0]
    k = min(k, nb)
    top = np.argpartition(-bmax, k - 1, axis=1)[:, :k]
    return top * GRID_PER_PERIOD + np.take_along_axis(inner, top, axis=1)


def _ascent(g1: NDArray, g2: NDArray, h) -> NDArray:
    """Newton step towards a maximum where f'' < 0, else a step of one grid spacing uphill."""
    return np.where(g2 < 0, -g1 / np.where(g2 < 0, g2, -1.0), np.sign(g1) * h)


def _values(ph: BatchPhase, fn: tuple, tt: NDArray, orders: Sequence[int]) -> list[NDArray]:
    """sign * f^(order) at times tt (B, nf, m) for functionals fn = (E (B, nf, nd), k, d0, d1, sign)."""
    E, k, d0, d1, sign = fn
    Bn, nf, m = tt.shape
    out = []
    for order, et in zip(orders, ph.etas(tt.reshape(Bn, -1), orders)):
        v = np.einsum("bfmn,bfn->bfm", et.reshape(Bn, nf, m, -1), E)
        if order == k:
            v = v + (d0 + d1 * tt if k == 0 else d1)
        elif order == k + 1 and k == 0:
            v = v + d1
        out.append(sign * v)
    return out


def extrema(ph: BatchPhase, specs: Sequence[tuple]) -> tuple[NDArray, NDArray]:
    """Largest (sign +1) or smallest (sign -1) value of several functionals on [0, duration].

    ``specs``: (e (B, nd), k, d0 (B,), d1 (B,), sign) for f = e . eta^(k) + d0 + d1 tau (d only for k = 0,
    d1 for k = 1); sign 0 asks for the largest |f|. Returns (tau, value), each (B, number of specs).
    """
    tau = ph.grid()
    Bn = tau.shape[0]
    out_t = np.empty((Bn, len(specs)))
    out_v = np.empty((Bn, len(specs)))
    h = (tau[:, 1] - tau[:, 0])[:, None, None]
    tmax = ph.duration[:, None, None]
    for k in (0, 1):
        sel = [i for i, sp in enumerate(specs) if sp[1] == k]
        if not sel:
            continue
        E = np.stack([np.broadcast_to(specs[i][0], ph.W.shape) for i in sel], axis=1)  # (B, nf, nd)
        sign = np.array([specs[i][4] for i in sel], float)[None, :, None]
        d0 = np.stack([np.broadcast_to(np.asarray(specs[i][2], float), (Bn,)) for i in sel], axis=1)[
            :, :, None
        ]
        d1 = np.stack([np.broadcast_to(np.asarray(specs[i][3], float), (Bn,)) for i in sel], axis=1)[
            :, :, None
        ]
        V = np.swapaxes(np.matmul(ph.eta_grid(k), np.swapaxes(E, 1, 2)), 1, 2)  # (B, nf, nt)
        if k == 0:
            V = V + d0 + d1 * tau[:, None, :]
        else:
            V = V + d1
        absolute = sign == 0
        nf, nt = V.shape[1], V.shape[2]
        idx = _top_local_maxima(
            np.where(absolute, np.abs(V), sign * V).reshape(Bn * nf, nt), CANDIDATES
        ).reshape(Bn, nf, -1)
        t = np.take_along_axis(np.broadcast_to(tau[:, None, :], V.shape), idx, axis=2)
        # maximise s f with s the requested sign, or the sign of f at the candidate for |f|
        s_c = np.where(absolute, np.sign(np.take_along_axis(V, idx, axis=2)), sign)
        fn = (E, k, d0, d1, s_c)
        for _ in range(NEWTON_STEPS):  # Newton on f' = 0, each step kept within one grid spacing
            g1, g2 = _values(ph, fn, t, (k + 1, k + 2))
            t = np.clip(t + np.clip(_ascent(g1, g2, h), -h, h), 0.0, tmax)
        # the two ends of the interval are candidates too
        ends = np.broadcast_to(np.array([0, nt - 1]), (Bn, nf, 2))
        t = np.concatenate(
            [t, np.take_along_axis(np.broadcast_to(tau[:, None, :], V.shape), ends, axis=2)], axis=2
        )
        s_c = np.concatenate(
            [s_c, np.where(absolute, np.sign(np.take_along_axis(V, ends, axis=2)), sign)], axis=2
        )
        fn = (E, k, d0, d1, s_c)
        (v,) = _values(ph, fn, t, (k,))
        j = np.argmax(v, axis=2)[:, :, None]
        out_t[:, sel] = np.take_along_axis(t, j, axis=2)[:, :, 0]
        out_v[:, sel] = np.where(absolute, 1.0, sign)[:, :, 0] * np.take_along_axis(v, j, axis=2)[:, :, 0]
    return out_t, out_v


def mean_value(ph: BatchPhase, e: NDArray) -> NDArray:
    """Time mean of e . eta over [0, duration], in closed form."""
    T, W = ph.duration[:, None], ph.W
    integral = ph.p0 * T + ph.p1 * T**2 / 2 + (ph.A * np.sin(W * T) - ph.B * (np.cos(W * T) - 1)) / W
    return np.sum(e * integral, axis=1) / ph.duration


def first_crossing(ph: BatchPhase, c: NDArray, d0: NDArray, d1: NDArray, tau_max: NDArray) -> NDArray:
    """First tau with c . z + d0 + d1 tau = 0 (from below) per case: grid scan, then bracketed Newton.

    Intervals whose ends are both negative but where the closed form's curvature bound
    (g <= chord + |g''|max h^2 / 8) allows an excursion above zero go to the scalar solver.
    """
    e = ph.weights(c)
    curv = np.sum(np.abs(e) * ph.W**2 * np.hypot(ph.A, ph.B), axis=1)
    h = 2 * np.pi / ph.W.max(axis=1) / 32
    B = len(h)
    lo = np.full(B, np.nan)
    start = np.zeros(B)
    todo = np.ones(B, bool)
    suspicious = np.zeros(B, bool)
    n = 256
    while todo.any():
        rows = np.flatnonzero(todo)  # only the cases that have not lifted off yet
        sub = ph if len(rows) == B else ph.subset(rows)
        t = start[rows, None] + h[rows, None] * np.arange(n + 1)[None, :]
        g = sub.line(t, e[rows], 0, d0[rows], d1[rows])
        cross = g[:, 1:] >= 0
        hidden = (g[:, 1:] < 0) & (
            np.maximum(g[:, :-1], g[:, 1:]) + (curv[rows] * h[rows] ** 2 / 8)[:, None] >= 0
        )
        first = np.where(cross.any(axis=1), np.argmax(cross, axis=1), n)
        first_hidden = np.where(hidden.any(axis=1), np.argmax(hidden, axis=1), n)
        done = first < n
        suspicious[rows] |= first_hidden < first
        lo[rows[done]] = t[done, first[done]]
        todo[rows[done]] = False
        start[rows] = t[:, -1]
        if np.any(todo & (start > tau_max)):
            raise RuntimeError("no lift-off found")
    a, b = lo, lo + h
    x = 0.5 * (a + b)
    for _ in range(60):  # Newton kept inside the shrinking bracket [a, b] (bisection when it leaves)
        et0, et1 = ph.etas(x[:, None], (0, 1))
        g0 = np.einsum("bm,bm->b", et0[:, 0], e) + d0 + d1 * x
        g1 = np.einsum("bm,bm->b", et1[:, 0], e) + d1
        a, b = np.where(g0 < 0, x, a), np.where(g0 < 0, b, x)
        nx = x - g0 / np.where(g1 != 0, g1, np.inf)
        nx = np.where((nx > a) & (nx < b), nx, 0.5 * (a + b))
        converged = (np.abs(nx - x) <= 1e-15 * x) | (b - a <= 4e-16 * b) | (g0 == 0)
        x = np.where(g0 == 0, x, nx)
        if converged.all():
            break
    out = x
    if suspicious.any():
        from .solvers.exact import ExactPhaseSolution

        for i in np.flatnonzero(suspicious):
            p = ph.phases[i]  # the single case
            sol = ExactPhaseSolution(p, np.zeros(p.ndof), np.zeros(p.ndof))
            out[i] = sol.first_crossing(c[i], float(d0[i]), float(d1[i]), float(tau_max[i]))
    return out


def _shape_parts(ph: BatchPhase, modes: BeamModes, span: float, xc: NDArray, tc: NDArray, orders):
    """x-derivatives 0..2 of y(x) = E(x) . eta at xc (B, c), and eta^(orders) at tc (B, c)."""
    to_q = ph.to_z[:, : modes.n, :]
    Yd = [Y / span**d for d, Y in enumerate(modes.shapes(xc, (0, 1, 2)))]  # d^d/dx^d, (B, c, n)
    Ed = [span * np.einsum("bcj,bjm->bcm", Yk, to_q) for Yk in Yd]
    return Ed, ph.etas(tc, orders)


def _deflection_peak(phases: list[BatchPhase], modes: BeamModes, span: float) -> tuple[NDArray, ...]:
    """D3 = max |y(x, t)| over the span and both phases: grid in (x, t), then 2-D Newton."""
    x = np.union1d(np.linspace(0, span, 25), modes.carriage_positions)
    dx = float(np.max(np.diff(x)))
    Y = modes.shape(x)  # (nx, n)
    best = None
    for ip, ph in enumerate(phases):
        B = ph.W.shape[0]
        to_q = ph.to_z[:, : modes.n, :]
        E = span * np.einsum("xj,bjm->bmx", Y, to_q)  # y(x) = eta . E[:, :, x]
        tau = ph.grid()
        y = np.matmul(ph.eta_grid(0), E)  # (B, nt, nx)
        idx = _top_local_maxima(np.maximum(y.max(axis=2), -y.min(axis=2)), 3)
        rows = np.arange(B)[:, None]
        t = tau[rows, idx]
        ay = np.abs(y[rows, idx, :])  # (B, 3, nx) at the candidate times only
        ix = np.argmax(ay, axis=2)
        xs = x[ix]
        sign = np.sign(y[rows, idx, ix])
        h = (tau[:, 1] - tau[:, 0])[:, None]

        for _ in range(NEWTON_STEPS):
            Ed, et = _shape_parts(ph, modes, span, xs, t, (0, 1, 2))
            gx, gt = (np.sum(Ed[1] * et[0], -1) * sign, np.sum(Ed[0] * et[1], -1) * sign)
            hxx, hxt, htt = (
                np.sum(Ed[2] * et[0], -1) * sign,
                np.sum(Ed[1] * et[1], -1) * sign,
                np.sum(Ed[0] * et[2], -1) * sign,
            )
            det = hxx * htt - hxt**2
            ok = (hxx < 0) & (det > 0)
            safe = np.where(ok, det, 1.0)
            # 2-D Newton where the peak is a proper maximum inside the time; elsewhere a 1-D Newton
            # step where concave, a bounded ascent step where not
            st = np.where(ok, -(hxx * gt - hxt * gx) / safe, _ascent(gt, htt, h))
            # where the step would leave [0, duration] the peak is on that edge: Newton in x alone
            inside = ok & (t + st >= 0.0) & (t + st <= ph.duration[:, None])
            sx = np.where(inside, -(htt * gx - hxt * gt) / safe, _ascent(gx, hxx, dx))
            xs = np.clip(xs + np.clip(sx, -dx, dx), 0.0, span)
            t = np.clip(t + np.clip(st, -h, h), 0.0, ph.duration[:, None])
        Ed, et = _shape_parts(ph, modes, span, xs, t, (0,))
        val = np.abs(np.sum(Ed[0] * et[0], -1))
        grid_val = np.take_along_axis(ay, ix[:, :, None], axis=2)[:, :, 0]
        use_grid = grid_val > val
        val = np.where(use_grid, grid_val, val)
        xs = np.where(use_grid, x[ix], xs)
        t = np.where(use_grid, tau[rows, idx], t)
        j = np.argmax(val, axis=1)
        r = np.arange(B)
        cand = (val[r, j], xs[r, j], t[r, j], np.full(B, ip))
        if best is None:
            best = cand
        else:
            better = cand[0] > best[0]
            best = tuple(np.where(better, c_, b_) for c_, b_ in zip(cand, best))
    return best


def _parameters(cases: list[Case], modes: BeamModes) -> CraneParameters:
    """crane_parameters() of many cases stacked into one batch (eq. 2, 20, 26)."""
    each = [crane_parameters(cs, modes) for cs in cases]
    return CraneParameters(
        *(np.array([getattr(p, f) for p in each], float) for f in CraneParameters.__dataclass_fields__)
    )


def _group_columns(cases: list[Case], modes: BeamModes, formulation: str) -> dict[str, NDArray]:
    """The summary quantities of many cases (same girder, same formulation) as arrays over cases."""
    n = modes.n
    B = len(cases)
    p = _parameters(cases, modes)
    pre_phase = pretensing(p, formulation)
    c, d0, d1 = weight_balance(pre_phase, p)
    zero = np.zeros((B, n))
    pre = BatchPhase(pre_phase, zero, zero, np.ones(B))
    t_max = 10 * p.M * p.Omega2 / (p.K.sum(axis=1) * p.V0) + 1.0
    t1 = first_crossing(pre, c, d0, d1, t_max)
    pre.set_duration(t1)
    q1 = np.einsum("bim,bm->bi", pre.to_z, pre.eta(t1[:, None])[:, 0])
    qd1 = np.einsum("bim,bm->bi", pre.to_z, pre.eta(t1[:, None], 1)[:, 0])
    lift_phase = lifting(p, formulation, t1)
    z0 = np.concatenate([q1, np.zeros((B, 2))], axis=1)
    v0 = np.concatenate([qd1, np.zeros((B, 2))], axis=1)
    lift = BatchPhase(lift_phase, z0, v0, np.array([cs.analysis.duration for cs in cases]))
    span = cases[0].beam.span
    ncar = len(cases[0].carriage)
    kk = p.K * (cases[0].beam.mass_per_length * span)  # k_i [N/m]
    zeros = np.zeros(B)
    results = {}
    for name, ph, phase, extra in (("pre", pre, pre_phase, 0), ("lift", lift, lift_phase, 2)):
        specs = []
        for i in range(ncar):  # largest |carriage displacement|
            e = ph.weights(np.concatenate([span * modes.at_carriages[i], np.zeros(extra)]))
            specs.append((e, 0, zeros, zeros, 0.0))
        S, s0, s1 = phase.stretch_matrix, phase.stretch0, phase.stretch1
        for i in range(2):  # rope forces F_i = k l_b (S z + s0 + s1 tau), smallest
            sc = kk[:, i] * span
            specs.append((ph.weights(sc[:, None] * S[:, i]), 0, sc * s0[:, i], sc * s1[:, i], -1.0))
        if name == "lift":
            csum = np.einsum("bi,bij->bj", kk * span, S)
            specs.append((ph.weights(csum), 0, np.sum(kk * span * s0, 1), np.sum(kk * span * s1, 1), 1.0))
            ey = ph.weights(np.eye(n + 2)[n] * span)
            eth = ph.weights(np.eye(n + 2)[n + 1])
            specs += [
                (ey, 1, zeros, zeros, -1.0),
                (ey, 1, zeros, zeros, 1.0),
                (eth, 0, zeros, zeros, -1.0),
                (eth, 0, zeros, zeros, 1.0),
            ]
        results[name] = extrema(ph, specs)[1]
    pre_v, lift_v = results["pre"], results["lift"]
    d3, x3, t3, which = _deflection_peak([pre, lift], modes, span)
    ys = np.abs([static_deflection(cs, float(x), hanging_rope_forces(cs)) for cs, x in zip(cases, x3)])
    weight = np.array([cs.payload.mass * cs.analysis.gravity for cs in cases])
    fmax = lift_v[:, ncar + 2]
    l0 = np.array([[cs.carriage[i].rope.length for i in cs.roped_carriages] for cs in cases])
    speed = np.array([cs.hoist.speed for cs in cases])
    return {
        "modes": np.full(B, n),
        "frequencies_hz": np.broadcast_to(modes.frequencies_hz, (B, n)),
        "lift_off_time": t1,
        "carriage_displacement_at_lift_off": span * q1 @ modes.at_carriages.T,
        "carriage_velocity_at_lift_off": span * qd1 @ modes.at_carriages.T,
        "max_carriage_displacement": np.maximum(pre_v[:, :ncar], lift_v[:, :ncar]),
        "max_beam_deflection": d3,
        "max_beam_deflection_position": x3,
        "max_beam_deflection_time": t3 + np.where(which == 1, t1, 0.0),
        "static_deflection": ys,
        "max_rope_force_sum": fmax,
        "min_rope_force": np.minimum(pre_v[:, ncar : ncar + 2], lift_v[:, ncar : ncar + 2]),
        "phi1": d3 / ys,
        "phi2": fmax / weight,
        "payload_velocity_range": lift_v[:, ncar + 3 : ncar + 5],
        "payload_angle_range_deg": np.degrees(lift_v[:, ncar + 5 : ncar + 7]),
        "payload_angle_mean_deg": np.degrees(mean_value(lift, lift.weights(np.eye(n + 2)[n + 1]))),
        "rope_length_change": np.max(speed[:, None] * (t1 + lift.duration)[:, None] / l0, axis=1),
    }


def girder_key(case: Case) -> tuple:
    """Cases with equal keys share the mass-loaded girder's modes."""
    b = case.beam
    return (
        b.span,
        b.mass,
        b.bending_stiffness,
        tuple((c.position, c.mass) for c in case.carriage),
        case.analysis.modes,
    )


def summary_columns(cases: Sequence[Case]) -> dict[str, NDArray]:
    """The summary quantities of ``cases`` (exact solver) as arrays over the cases, in case order."""
    cache = _MODES_CACHE
    if len(cache) > 256:  # bounded: a sweep over carriage positions makes one entry per position
        cache.clear()
    groups: dict[tuple, list[int]] = {}
    for i, c in enumerate(cases):
        groups.setdefault((girder_key(c), c.analysis.formulation), []).append(i)
    parts = []
    for (key, formulation), idx in groups.items():
        if key not in cache:
            cache[key] = beam_modes(cases[idx[0]])
        parts.append((idx, _group_columns([cases[i] for i in idx], cache[key], formulation)))
    out: dict[str, NDArray] = {}
    for name in parts[0][1] if parts else ():
        # groups may differ in mode or carriage count: narrower rows are padded with NaN
        width = max(np.shape(cols[name])[1:] for _, cols in parts)
        out[name] = np.full((len(cases), *width), np.nan)
        for idx, cols in parts:
            v = np.asarray(cols[name], float)
            out[name][(np.array(idx), *[slice(0, w) for w in v.shape[1:]])] = v
    return out


def summaries(cases: Sequence[Case]) -> list[dict]:
    """``simulate(case).summary`` for every case (exact solver), batched over cases sharing modes."""
    cols = summary_columns(cases)
    out = []
    for b, cs in enumerate(cases):
        d = {"case": cs.name, "formulation": cs.analysis.formulation, "solver": "exact"}
        for name, v in cols.items():
            x = v[b]
            if np.ndim(x):
                x = x[~np.isnan(x)]  # drop the padding of narrower groups
                d[name] = x.tolist()
            else:
                d[name] = int(x) if name == "modes" else float(x)
        out.append(d)
    return out
