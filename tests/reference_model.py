"""An independent implementation of the consistent crane model, for the acceptance tests only.

It shares nothing with hoistdyn but the reading of the case file: the girder modes come from a
Hermite finite-element model in physical units (not from eq. 11), the equations of motion are
assembled here from the Lagrangian, integrated by scipy's DOP853 with lift-off as an event, and
the peaks are read off a dense sample of the dense output.
"""

import numpy as np
from scipy.integrate import solve_ivp

from fe_beam import _lowest, element


def _fe_girder(d, per_metre=12):
    span, ei, rho_a = d["beam"]["span"], d["beam"]["EI"], d["beam"]["mass"] / d["beam"]["span"]
    pts = np.unique(np.r_[0.0, span, [c["position"] for c in d["carriage"]]])
    x = [0.0]
    for a, b in zip(pts[:-1], pts[1:]):
        k = max(int(np.ceil((b - a) * per_metre)), 2)
        x.extend(np.linspace(a, b, k + 1)[1:])
    x = np.array(x)
    n = 2 * len(x)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for e in range(len(x) - 1):
        ke, me = element(x[e + 1] - x[e])
        idx = np.arange(2 * e, 2 * e + 4)
        K[np.ix_(idx, idx)] += ei * ke
        M[np.ix_(idx, idx)] += rho_a * me
    node = {}
    for c in d["carriage"]:
        j = int(np.argmin(np.abs(x - c["position"])))
        M[2 * j, 2 * j] += c["mass"]
        node[c["position"]] = j
    free = [i for i in range(n) if i not in (0, n - 2)]
    return x, K, M, free, node


def reference_summary(d, n_modes, dt=1e-4):
    """``d``: plain dict with beam {span, mass, EI}, carriage [{position, mass, k?}], payload, v0, g, T."""
    x, K, M, free, node = _fe_girder(d)
    w2, v = _lowest(K[np.ix_(free, free)], M[np.ix_(free, free)], n_modes, vectors=True)
    phi = np.zeros((K.shape[0], n_modes))
    phi[free] = v  # physical modes: phi^T M phi = I, u = phi eta
    w = phi[0::2]  # deflection at every node, (nodes, modes)
    roped = sorted([c for c in d["carriage"] if c.get("k")], key=lambda c: c["position"])
    Yr = np.array([w[node[c["position"]]] for c in roped])  # (2, n)
    k = np.array([c["k"] for c in roped])
    m, J, xc = d["payload"]["mass"], d["payload"]["J"], d["payload"]["centre"]
    l1, l2 = xc - roped[0]["position"], roped[1]["position"] - xc
    v0, g = d["v0"], d["g"]
    n = n_modes

    def stretch(t, eta, y, th):
        return v0 * t + Yr @ eta - np.array([y + l1 * th, y - l2 * th])

    def pre(t, s):
        eta, deta = s[:n], s[n:]
        F = k * stretch(t, eta, 0.0, 0.0)
        return np.r_[deta, -w2 * eta - Yr.T @ F]

    def lift(t, s):
        eta, y, th = s[:n], s[n], s[n + 1]
        F = k * stretch(t, eta, y, th)
        acc = np.r_[-w2 * eta - Yr.T @ F, (F.sum() - m * g) / m, (l1 * F[0] - l2 * F[1]) / J]
        return np.r_[s[n + 2 :], acc]

    def lift_off(t, s):
        return (k * stretch(t, s[:n], 0.0, 0.0)).sum() - m * g

    lift_off.terminal, lift_off.direction = True, 1
    opts = dict(method="DOP853", rtol=1e-11, atol=1e-14, dense_output=True)
    a = solve_ivp(pre, (0, 100.0), np.zeros(2 * n), events=lift_off, **opts)
    t1 = a.t_events[0][0]
    s1 = a.y_events[0][0]
    b = solve_ivp(lift, (t1, t1 + d["T"]), np.r_[s1[:n], 0, 0, s1[n:], 0, 0], **opts)
    ta = np.arange(0, t1, dt)
    tb = np.arange(t1, t1 + d["T"] + dt / 2, dt)
    sa, sb = a.sol(ta), b.sol(tb)
    eta = np.hstack([sa[:n], sb[:n]])
    defl = w @ eta  # (nodes, time)
    car = np.array([defl[node[c["position"]]] for c in d["carriage"]])
    iD3 = np.unravel_index(np.argmax(np.abs(defl)), defl.shape)
    F = (
        k[:, None] * np.array([stretch(t, sb[:n, i], sb[n, i], sb[n + 1, i]) for i, t in enumerate(tb)]).T
    ).sum(0)
    # static deflection by the full FE model under the hanging payload's rope forces
    f = np.zeros(K.shape[0])
    for c, P in zip(roped, (m * g * l2 / (l1 + l2), m * g * l1 / (l1 + l2))):
        f[2 * node[c["position"]]] -= P
    us = np.zeros(K.shape[0])
    us[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
    ys = abs(us[0::2][iD3[0]])
    d3 = float(np.abs(defl).max())
    s1f = a.sol(t1)
    return {
        "frequencies_hz": (np.sqrt(w2) / 2 / np.pi).tolist(),
        "lift_off_time": t1,
        "carriage_displacement_at_lift_off": [float(w[node[c["position"]]] @ s1f[:n]) for c in d["carriage"]],
        "max_carriage_displacement": np.abs(car).max(axis=1).tolist(),
        "max_beam_deflection": d3,
        "max_beam_deflection_position": float(x[iD3[0]]),
        "max_rope_force_sum": float(F.max()),
        "phi1": d3 / ys,
        "phi2": float(F.max()) / (m * g),
        "payload_velocity_range": [float(sb[2 * n + 2].min()), float(sb[2 * n + 2].max())],
        "payload_angle_range_deg": np.degrees([sb[n + 1].min(), sb[n + 1].max()]).tolist(),
    }
