"""The paper formulation (`formulation = "paper"`) derived a second time, for the tests only.

The printed equations, with the readings of the reading notes (eq. 28's transpose fixed, eq. 25's
rotation sign throughout), in physical units on the Hermite finite-element girder of ``fe_beam.py``
(carriages lumped at nodes), sharing nothing with hoistdyn:

* pre-tensing, eq. 21: eta'' + Omega^2 eta = -sum_i W_i k_i v0 t, solved in closed form from rest,
  eta_j = -(sum_i W_ij k_i v0) (t - sin(omega_j t) / omega_j) / omega_j^2;
* lift-off, eq. 22: the first t with sum_i k_i (v0 t + y(x_i, t)) = m g (bracketed, then brentq);
* lifting, eq. 27-28: the lifting time tau restarts at 0, no gravity, no stretch carried over:
  F_i = k_i (v0 tau + y(x_i) - p_i), p_1 = y + l1 theta, p_2 = y - l2 theta; the girder loaded by
  -F_i at x_i, m y'' = sum F_i, J theta'' = sum (x_c - x_i) F_i; from eta(t1), eta'(t1) and the
  payload at rest, stepped exactly by the matrix exponential of the system with tau and 1 appended
  to its state.

Every peak is found on a sample at ``dt`` and polished next to its largest sample on the exact
solution at any instant (the closed form before t1, the matrix exponential from t1 after).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq, minimize, minimize_scalar

from lift_off_reference import _girder, _hermite


def _peak(f, ts: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """The largest value of f(t), sampled as ``values`` at ``ts``, refined next to its largest sample."""
    j = int(np.argmax(values))
    lo, hi = ts[max(j - 1, 0)], ts[min(j + 1, len(ts) - 1)]
    r = minimize_scalar(lambda t: -f(t), bounds=(lo, hi), method="bounded", options={"xatol": 1e-13})
    return (float(-r.fun), float(r.x)) if -r.fun > values[j] else (float(values[j]), float(ts[j]))


def paper_reference(d: dict, dt: float = 2e-5) -> dict:
    """Summary quantities of the paper formulation of ``d`` (from ``lift_off_reference.read_case``)."""
    n, m, J, g, v0 = d["modes"], d["m"], d["J"], d["g"], d["v"]
    x, (W, Wslope), om, node, static, _, _ = _girder(d, n)
    ropes = d["ropes"]
    Y = np.array([W[node[r["x"]]] for r in ropes])  # (2, n): y(x_i) = Y_i eta
    k = np.array([r["k"] for r in ropes])
    arm = d["xc"] - np.array([r["x"] for r in ropes])

    # pre-tensing, eq. 21, in closed form
    P = -(Y.T @ k) * v0  # modal load per unit time

    def eta_pre(t):
        t = np.atleast_1d(t)[None, :]
        w = om[:, None]
        return P[:, None] / w**2 * (t - np.sin(w * t) / w), P[:, None] / w**2 * (1 - np.cos(w * t))

    def hold_margin(t):  # eq. 22
        eta, _ = eta_pre(t)
        return float(k @ (v0 * t + Y @ eta[:, 0]) - m * g)

    grid = np.arange(0.0, 100.0, 1e-3)
    eta_g, _ = eta_pre(grid)
    margin = k @ (v0 * grid[None, :] + Y @ eta_g) - m * g
    j = int(np.argmax(margin >= 0))
    t1 = brentq(hold_margin, grid[j - 1], grid[j], xtol=1e-15, rtol=1e-15)

    # lifting, eq. 27-28: state [eta, y, theta, eta', y', theta', tau, 1]
    nq = n + 2
    G = np.zeros((2, nq))  # stretch s_i = v0 tau + G_i q
    G[:, :n] = Y
    G[:, n] = -1.0
    G[:, n + 1] = -arm
    Minv = np.diag(np.r_[np.ones(n), 1 / m, 1 / J])
    K = np.zeros((nq, nq))
    K[:n, :n] = np.diag(om**2)
    # forces on q per unit stretch: the girder -Y_i, the payload's rise +1 and rotation +arm_i
    B = -G.T  # (nq, 2)
    A = np.zeros((2 * nq + 2, 2 * nq + 2))
    A[:nq, nq : 2 * nq] = np.eye(nq)
    A[nq : 2 * nq, :nq] = Minv @ (-K + B @ (k[:, None] * G))
    A[nq : 2 * nq, 2 * nq] = Minv @ B @ (k * v0)
    A[2 * nq, 2 * nq + 1] = 1.0
    e1, de1 = eta_pre(t1)
    X0 = np.zeros(2 * nq + 2)
    X0[:n], X0[nq : nq + n], X0[2 * nq + 1] = e1[:, 0], de1[:, 0], 1.0
    step = expm(A * dt)
    steps = int(np.ceil(d["T"] / dt))
    X = np.zeros((steps + 1, 2 * nq + 2))
    X[0] = X0
    for s_ in range(steps):
        X[s_ + 1] = step @ X[s_]
    tl = t1 + dt * np.arange(steps + 1)
    tp = np.r_[np.arange(0.0, t1, dt), t1]

    def lifting(t):
        """q and tau at a lifting instant, exactly."""
        Xt = expm(A * (t - t1)) @ X0
        return Xt[:nq], Xt[2 * nq]

    def eta_at(t):
        return eta_pre(t)[0][:, 0] if t <= t1 else lifting(t)[0][:n]

    def forces(t):
        """Both rope forces at t: eq. 22's stretch before t1, eq. 27-28's after."""
        if t <= t1:
            return k * (v0 * t + Y @ eta_pre(t)[0][:, 0])
        q, tau = lifting(t)
        return k * (v0 * tau + G @ q)

    q, tau = X[:, :nq], X[:, 2 * nq]
    F_lift = k[None, :] * (v0 * tau[:, None] + q @ G.T)
    eta_p, _ = eta_pre(tp)
    F_pre = k[None, :] * (v0 * tp[:, None] + (Y @ eta_p).T)
    ts = np.r_[tp, tl[1:]]
    F = np.concatenate([F_pre, F_lift[1:]])
    eta_all = np.concatenate([eta_p, q[1:, :n].T], axis=1)
    fsum, fsum_t = _peak(lambda t: forces(t).sum() if t >= t1 else -np.inf, tl, F_lift.sum(axis=1))
    f_max = [_peak(lambda t, i=i: forces(t)[i], ts, F[:, i])[0] for i in range(2)]
    car = [
        _peak(lambda t, p=p: abs(W[node[p]] @ eta_at(t)), ts, np.abs(W[node[p]] @ eta_all))[0]
        for p, _ in d["carriages"]
    ]
    # D3: the largest |y(x, t)| over the span and both phases, polished in (x, t) from the
    # largest sample (at the FE nodes)
    w = W @ eta_all
    i3, j3 = np.unravel_index(np.argmax(np.abs(w)), w.shape)

    def minus_deflection(p):
        xx, t = p
        e = eta_at(t)
        return -abs(float(_hermite(x, W @ e, Wslope @ e, np.array([np.clip(xx, 0, d["span"])]))[0]))

    r = minimize(
        minus_deflection, [x[i3], ts[j3]], method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-15}
    )
    d3, x3 = -float(r.fun), float(r.x[0])
    l1, l2 = arm[0], -arm[1]
    f = np.zeros(2 * len(x))
    for rp, load in zip(ropes, (m * g * l2 / (l1 + l2), m * g * l1 / (l1 + l2))):
        f[2 * node[rp["x"]]] -= load
    ys = abs(float(_hermite(x, *static(f), np.array([x3]))[0]))
    return {
        "frequencies_hz": (om / 2 / np.pi).tolist(),
        "lift_off_time": t1,
        "max_rope_force_sum": fsum,
        "phi2": fsum / (m * g),
        "max_rope_force": f_max,
        "max_carriage_displacement": car,
        "max_beam_deflection": d3,
        "max_beam_deflection_position": x3,
        "max_beam_deflection_time": float(r.x[1]),
        "phi1": d3 / ys,
    }


def lifted_frequencies_hz(d: dict) -> np.ndarray:
    """Natural frequencies [Hz] of the lifted crane (girder, both ropes, the payload free), by the FE
    girder: the eigenvalues of eq. 27-28's stiffness and mass (the same in both formulations)."""
    n, m, J = d["modes"], d["m"], d["J"]
    _, (W, _), om, node, _, _, _ = _girder(d, n)
    ropes = d["ropes"]
    Y = np.array([W[node[r["x"]]] for r in ropes])
    k = np.array([r["k"] for r in ropes])
    arm = d["xc"] - np.array([r["x"] for r in ropes])
    G = np.zeros((2, n + 2))
    G[:, :n], G[:, n], G[:, n + 1] = Y, -1.0, -arm
    K = np.diag(np.r_[om**2, 0.0, 0.0]) + G.T @ (k[:, None] * G)
    M = np.diag(np.r_[np.ones(n), m, J])
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sqrt(np.sort(np.maximum(w2, 0.0))) / (2 * np.pi)
