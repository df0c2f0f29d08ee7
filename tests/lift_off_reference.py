"""An independent implementation of the lift-off physics (LIFT-OFF-PHYSICS.md), for the tests only.

It shares nothing with hoistdyn: it reads the case file with tomllib, takes the girder's modes from
the Hermite finite-element model of ``fe_beam.py`` in physical units, writes the equations of
motion in physical coordinates (modal girder coordinates, payload rise y and rotation theta),
keeps closed rigid supports by Lagrange multipliers (solved with the accelerations), integrates
each regime with scipy's DOP853 and stops at the regime's events (solve_ivp's root finder), and
reads every reported quantity off a dense sample of the solution.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

from fe_beam import _lowest, element


def read_case(text: str) -> dict:
    """The case file as plain numbers (only what the physics needs), without hoistdyn."""
    d = tomllib.loads(text)
    b = d["beam"]
    if "second_moment" in b:
        inertia = b["second_moment"]
    else:
        s = b["section"]
        inertia = ((s["h1"] + s["h2"]) * s["h"] ** 3 + (s["h3"] ** 3 + s["h4"] ** 3) * s["b"]) / 12 + s[
            "b"
        ] * (s["h3"] + s["h4"]) * (s["h"] / 2) ** 2
    ropes = []
    for c in d["carriage"]:
        r = c.get("rope")
        if r is None:
            continue
        if "stiffness" in r:
            k = r["stiffness"]
        else:
            c1, c2 = (
                math.cos(math.radians(r["wire_lay_angle"])),
                math.cos(math.radians(r["strand_lay_angle"])),
            )
            k = math.pi * r["diameter"] ** 2 * r["elastic_modulus"] * c1**4 * c2**4 / (4 * r["length"])
        ropes.append({"x": c["position"], "k": k, "c": r.get("damping", 0.0), "slack": r.get("slack", 0.0)})
    ropes.sort(key=lambda r: r["x"])
    g = d.get("ground", {})
    h = d["hoist"]
    a = d.get("analysis", {})
    return {
        "span": b["span"],
        "mass": b["mass"],
        "EI": b["elastic_modulus"] * inertia,
        "zeta": b.get("damping_ratio", 0.0),
        "carriages": [(c["position"], c["mass"]) for c in d["carriage"]],
        "ropes": ropes,
        "m": d["payload"]["mass"],
        "J": d["payload"]["rotary_inertia"],
        "xc": d["payload"]["centre"],
        "ground": g.get("model", "release"),
        "supports": g.get("supports"),
        "kg": g.get("stiffness"),
        "cg": g.get("damping", 0.0) or 0.0,
        "e": g.get("restitution", 0.0) or 0.0,
        "v": h["speed"],
        "acc": h.get("acceleration"),
        "vc": h.get("creep_speed"),
        "creep": h.get("creep", "until-lift-off" if h.get("creep_speed") else None),
        "modes": a.get("modes", 3),
        "T": a.get("duration", 3.0),
        "g": a.get("gravity", 9.81),
        "linear": a.get("ropes") == "linear",
        "release": d["payload"].get("release"),
    }


class Drive:
    """u(t): from rest, speed changes at a constant acceleration (or jumps) towards creep then rated."""

    def __init__(self, d):
        self.v, self.a, self.vc, self.creep = d["v"], d["acc"], d["vc"], d["creep"]
        self.switch = None if self.creep == "until-lift-off" else self.creep
        self._cache = None

    def pieces(self):
        if self._cache is None or self._cache[0] != self.switch:
            self._cache = (self.switch, self._pieces())
        return self._cache[1]

    def _pieces(self):
        """[(t0, u0, v0, acc)] with the last piece open-ended."""
        targets = [(0.0, self.v)] if self.vc is None else [(0.0, self.vc)]
        if self.vc is not None and self.switch is not None:
            targets.append((float(self.switch), self.v))
        out, u, v, t = [], 0.0, 0.0, 0.0
        for i, (start, target) in enumerate(targets):
            end = targets[i + 1][0] if i + 1 < len(targets) else math.inf
            if out and start > t:
                t0, u0, v0, a0 = out[-1]
                u, v, t = u0 + v0 * (start - t0) + a0 * (start - t0) ** 2 / 2, v0 + a0 * (start - t0), start
            if self.a is None or v == target:
                out.append((t, u, target, 0.0))
                v = target
                continue
            acc = self.a if target > v else -self.a
            ramp = t + (target - v) / acc
            out.append((t, u, v, acc))
            if ramp < end:
                u, v, t = u + v * (ramp - t) + acc * (ramp - t) ** 2 / 2, target, ramp
                out.append((t, u, v, 0.0))
        return out

    def at(self, t):
        """(u, u') at t (a number or an array)."""
        if np.ndim(t) == 0:
            for t0, u0, v0, a0 in reversed(self.pieces()):
                if t >= t0 - 1e-15:
                    s = t - t0
                    return np.asarray(u0 + v0 * s + a0 * s * s / 2), np.asarray(v0 + a0 * s)
        t = np.asarray(t, float)
        u, du = np.zeros(t.shape), np.zeros(t.shape)
        for t0, u0, v0, a0 in self.pieces():
            s = t - t0
            sel = s >= -1e-15
            u = np.where(sel, u0 + v0 * s + a0 * s * s / 2, u)
            du = np.where(sel, v0 + a0 * s, du)
        return u, du

    def breaks(self):
        return [p[0] for p in self.pieces()[1:]]


def _girder(d, n, per_metre=12):
    L, ei, rho_a = d["span"], d["EI"], d["mass"] / d["span"]
    pts = np.unique(np.r_[0.0, L, [x for x, _ in d["carriages"]]])
    x = [0.0]
    for a, b in zip(pts[:-1], pts[1:]):
        k = max(int(np.ceil((b - a) * per_metre)), 2)
        x.extend(np.linspace(a, b, k + 1)[1:])
    x = np.array(x)
    nd = 2 * len(x)
    K, M = np.zeros((nd, nd)), np.zeros((nd, nd))
    for e in range(len(x) - 1):
        ke, me = element(x[e + 1] - x[e])
        idx = np.arange(2 * e, 2 * e + 4)
        K[np.ix_(idx, idx)] += ei * ke
        M[np.ix_(idx, idx)] += rho_a * me
    node = {}
    for p, mass in d["carriages"]:
        j = int(np.argmin(np.abs(x - p)))
        M[2 * j, 2 * j] += mass
        node[p] = j
    free = [i for i in range(nd) if i not in (0, nd - 2)]
    w2, v = _lowest(K[np.ix_(free, free)], M[np.ix_(free, free)], n, vectors=True)
    phi = np.zeros((nd, n))
    phi[free] = v
    # static deflection of the full FE model under loads at nodes (for y_s and the self-weight)
    Kf = K[np.ix_(free, free)]

    def static(f):
        """Nodal deflections and slopes of the full FE model under nodal loads f."""
        u = np.zeros(nd)
        u[free] = np.linalg.solve(Kf, f[free])
        return u[0::2], u[1::2]

    # bending moment at the nodes by force summation: the FE statics of every load on the girder
    # (ropes, inertia, damping), M = EI w'' of the element ends, averaged at shared nodes
    flex = np.zeros((nd, nd))
    flex[np.ix_(free, free)] = np.linalg.inv(Kf)
    curv = np.zeros((len(x), nd))
    for e in range(len(x) - 1):
        h = x[e + 1] - x[e]
        idx = np.arange(2 * e, 2 * e + 4)
        curv[e, idx] += np.array([-6, -4 * h, 6, -2 * h]) / h**2 / (1 if e == 0 else 2)
        curv[e + 1, idx] += np.array([6, 2 * h, -6, 4 * h]) / h**2 / (1 if e == len(x) - 2 else 2)
    moment_of_loads = ei * curv @ flex  # nodal moments per nodal load vector
    inertia = moment_of_loads @ M @ phi  # per unit (eta'' + 2 zeta omega eta')

    f_sw = np.zeros(nd)
    for e in range(len(x) - 1):  # consistent nodal loads of the uniform self-weight
        h = x[e + 1] - x[e]
        q = rho_a * d["g"]
        f_sw[2 * e : 2 * e + 4] -= q * np.array([h / 2, h * h / 12, h / 2, -h * h / 12])
    for p, mass in d["carriages"]:
        f_sw[2 * node[p]] -= mass * d["g"]
    moments = (moment_of_loads, inertia, moment_of_loads @ f_sw)
    return x, (phi[0::2], phi[1::2]), np.sqrt(w2), node, static, static(f_sw)[0], moments


def reference(d: dict, dt: float = 2e-5) -> dict:
    """Simulate ``d`` (from :func:`read_case`) and return the summary quantities."""
    n = d["modes"]
    x, (W, Wslope), om, node, static, w_sw, moments = _girder(d, n)
    ropes = d["ropes"]
    Yr = np.array([W[node[r["x"]]] for r in ropes])  # (2, n)
    k = np.array([r["k"] for r in ropes])
    c = np.array([r["c"] for r in ropes])
    slack = np.array([r["slack"] for r in ropes])
    m, J, xc, g = d["m"], d["J"], d["xc"], d["g"]
    arm = xc - np.array([r["x"] for r in ropes])  # suspension point i rises by y + arm_i theta
    zeta = d["zeta"]
    ground = d["ground"]
    rigid = ground == "supports" and d["kg"] is None
    compliant = ground == "supports" and d["kg"] is not None
    if ground == "supports":
        xs = np.array(d["supports"], float)
        ds = xc - xs
        R0 = m * g * np.array([xs[1] - xc, xc - xs[0]]) / (xs[1] - xs[0])
        delta0 = R0 / d["kg"] if compliant else np.zeros(2)
    drive = Drive(d)
    N = 2 * n + 4  # eta, eta', y, theta, y', theta'

    def unpack(s):
        return s[:n], s[n : 2 * n], s[2 * n], s[2 * n + 1], s[2 * n + 2], s[2 * n + 3]

    def rope(t, s, mode):
        """Stretch, its rate, the force (0 while slack) and k s + c s' of both ropes; s may be (N, nt)."""
        eta, deta, y, th, dy, dth = unpack(s)
        u, du = drive.at(t)
        st = u - slack[:, None] + Yr @ np.atleast_2d(eta.T).T.reshape(n, -1) - (y + arm[:, None] * th)
        rate = du + Yr @ np.atleast_2d(deta.T).T.reshape(n, -1) - (dy + arm[:, None] * dth)
        pot = k[:, None] * st + c[:, None] * rate
        taut = np.ones(2, bool) if d["linear"] else np.array(mode["taut"])
        F = np.where(taut[:, None], pot, 0.0)
        if np.ndim(t) == 0:
            return st[:, 0], rate[:, 0], F[:, 0], pot[:, 0]
        return st, rate, F, pot

    def ground_force(s, mode):
        """Compliant supports: the force (0 out of contact) and (compression, k delta + c delta')."""
        if not compliant:
            return np.zeros(2), (np.zeros(2), np.zeros(2))
        _, _, y, th, dy, dth = unpack(s)
        dl = delta0[:, None] - (y + ds[:, None] * th)
        ddl = -(dy + ds[:, None] * dth)
        pot = d["kg"] * dl + d["cg"] * ddl
        R = np.where(np.array(mode["contact"])[:, None], pot, 0.0)
        if np.ndim(y) == 0:
            return R[:, 0], (dl[:, 0], pot[:, 0])
        return R, (dl, pot)

    def accel(t, s, mode):
        """Accelerations and the reactions of the closed rigid supports (or the hold force); s may be (N, nt)."""
        eta, deta, y, th, dy, dth = unpack(s)
        m, J = mode["m"], mode["J"]  # the payload's, which a release changes
        _, _, F, _ = rope(t, s, mode)
        F2 = np.atleast_2d(F.T).T.reshape(2, -1)
        ddeta = (
            -(om[:, None] ** 2) * eta.reshape(n, -1)
            - 2 * zeta * om[:, None] * deta.reshape(n, -1)
            - Yr.T @ F2
        )
        Fy = F2.sum(axis=0) - m * g
        Mt = arm @ F2
        if compliant:
            Rg, _ = ground_force(s, mode)
            Rg = np.atleast_2d(Rg.T).T.reshape(2, -1)
            Fy, Mt = Fy + Rg.sum(axis=0), Mt + ds @ Rg
        R = np.zeros((2, len(Fy)))
        zero = np.zeros(len(Fy))
        closed = [i for i in range(2) if rigid and mode["contact"][i]]
        if mode["hold"]:
            out = ddeta, zero, zero, np.array([-Fy, -Fy])
        elif len(closed) == 2:
            # y'' = theta'' = 0: R_a + R_b = -Fy, d_a R_a + d_b R_b = -Mt
            R = np.linalg.solve(np.array([[1.0, 1.0], [ds[0], ds[1]]]), np.array([-Fy, -Mt]))
            out = ddeta, zero, zero, R
        elif len(closed) == 1:
            i = closed[0]
            # m y'' = Fy + R, J th'' = Mt + d R, y'' + d th'' = 0
            A = np.array([[m, 0.0, -1.0], [0.0, J, -ds[i]], [1.0, ds[i], 0.0]])
            ddy, ddth, Ri = np.linalg.solve(A, np.array([Fy, Mt, zero]))
            R[i] = Ri
            out = ddeta, ddy, ddth, R
        else:
            out = ddeta, Fy / m, Mt / J, R
        if np.ndim(s) == 1:
            return out[0][:, 0], float(out[1][0]), float(out[2][0]), out[3][:, 0]
        return out

    def rhs(mode):
        out = np.empty(N)

        def f(t, s):
            ddeta, ddy, ddth, _ = accel(t, s, mode)
            out[:n] = s[n : 2 * n]
            out[n : 2 * n] = ddeta
            out[2 * n : 2 * n + 2] = s[2 * n + 2 : 2 * n + 4]
            out[2 * n + 2], out[2 * n + 3] = ddy, ddth
            return out.copy()

        return f

    def events(mode):
        ev = []

        def mk(fun, name):
            fun.terminal, fun.direction, fun.name = True, 1, name
            ev.append(fun)

        if mode["hold"]:
            mk(lambda t, s: -accel(t, s, mode)[3][0], "hold")
        if not d["linear"]:
            for i in range(2):
                if mode["taut"][i]:
                    mk(lambda t, s, i=i: -rope(t, s, mode)[3][i], f"rope{i}")
                elif c[i] > 0:
                    mk(
                        lambda t, s, i=i: min(rope(t, s, mode)[0][i] * k[i], rope(t, s, mode)[3][i]),
                        f"rope{i}",
                    )
                else:
                    mk(lambda t, s, i=i: rope(t, s, mode)[0][i], f"rope{i}")
        if rigid:
            for i in range(2):
                if mode["contact"][i]:
                    mk(lambda t, s, i=i: -accel(t, s, mode)[3][i], f"support{i}")
                elif mode["armed"][i]:
                    mk(lambda t, s, i=i: -(s[2 * n] + ds[i] * s[2 * n + 1]), f"support{i}")
                else:  # just bounced: its landing is watched again from the top of the bounce
                    mk(lambda t, s, i=i: -(s[2 * n + 2] + ds[i] * s[2 * n + 3]), f"arm{i}")
        if compliant:
            for i in range(2):
                if mode["contact"][i]:
                    mk(lambda t, s, i=i: -ground_force(s, mode)[1][1][i], f"support{i}")
                else:
                    mk(
                        lambda t, s, i=i: min(
                            ground_force(s, mode)[1][0][i] * d["kg"], ground_force(s, mode)[1][1][i]
                        ),
                        f"support{i}",
                    )
        return ev

    mode = {
        "hold": ground == "release",
        "contact": [ground == "supports"] * 2,
        "taut": list(slack <= 0),
        "armed": [True, True],
        "m": m,
        "J": J,
    }
    t_rel = None  # when part of the payload is let go
    s = np.zeros(N)
    t = 0.0
    t1 = None
    t_end = math.inf
    segments = []  # (t0, t1, dense solution, mode copy)
    opened = [None, None]
    landings, first_landing, slack_events = 0, None, 0

    def pull_off():
        """A closed rigid support pulled on now opens now: a rope's dashpot pulls c s' at once when
        it takes load (at t = 0, or taut after its slack), which may exceed a light support's share."""
        while rigid:
            R = accel(t, s, mode)[3]
            pulled = [i for i in range(2) if mode["contact"][i] and R[i] < -1e-9 * m * g]
            if not pulled:
                return
            i = min(pulled, key=lambda j: R[j])
            mode["contact"][i] = False
            mode["armed"][i] = False  # watched for a landing again from its apex
            opened[i] = t if opened[i] is None else opened[i]

    def check_lift_off():
        nonlocal t1, t_end, t_rel, opened
        on_ground = mode["hold"] or any(mode["contact"])
        if t1 is None and not on_ground:
            t1 = t
            t_end = t1 + d["T"]
            if d["release"] is not None:
                t_rel = t1 + d["release"]["at"]
            if ground == "release":
                opened = [t, t]
            if drive.creep == "until-lift-off" and drive.switch is None:  # (it ends once)
                drive.switch = t
                press_back()

    def press_back():
        """The creep's end jumps the speed, and with it the dashpots' pull: a rigid support that
        opened at this instant and would now bear on the ground (a reaction > 0 with it closed) has
        not opened after all, and the load has not left the ground (it leaves when it opens again)."""
        nonlocal t1, t_end, t_rel
        for i in range(2):
            if not (rigid and opened[i] == t):
                continue
            mode["contact"][i] = True
            if accel(t, s, mode)[3][i] > 1e-9 * m * g:
                opened[i], mode["armed"][i] = None, True
                t1, t_end, t_rel = None, math.inf, None
            else:
                mode["contact"][i] = False

    pull_off()
    check_lift_off()  # (a light load the dashpots take off both supports at once)
    while t < t_end - 1e-12:
        limit = t_end if t1 is not None else 200.0
        pending = [t_rel] if t_rel is not None and t_rel > t + 1e-12 else []
        nxt = min([b for b in drive.breaks() if b > t + 1e-12] + [limit] + pending)
        ev = events(mode)
        sol = solve_ivp(
            rhs(mode),
            (t, nxt),
            s,
            method="DOP853",
            rtol=1e-11,
            atol=1e-15,
            events=ev or None,
            dense_output=True,
        )
        seg_mode = {k_: list(v) if isinstance(v, list) else v for k_, v in mode.items()}
        # (no events at all, e.g. linear ropes after the release: solve_ivp gives None)
        hit = [(e.name, te[0]) for e, te in zip(ev, sol.t_events or []) if len(te)]
        t_new = sol.t[-1]
        segments.append((t, t_new, sol.sol, seg_mode))
        s = sol.y[:, -1].copy()
        t = t_new
        if not hit:
            if t_rel is not None and abs(t - t_rel) <= 1e-12 and mode["m"] == m:
                keep = 1 - d["release"]["mass"] / m
                mode["m"], mode["J"] = m * keep, J * keep
            continue  # a drive breakpoint, the release or the end
        names = [h for h, th in hit if abs(th - t) <= 1e-12 + 1e-10 * t]
        for name in names:
            if name == "hold":
                mode["hold"] = False
            elif name.startswith("arm"):
                mode["armed"][int(name[-1])] = True
            elif name.startswith("rope"):
                i = int(name[-1])
                if mode["taut"][i]:
                    slack_events += 1
                mode["taut"][i] = not mode["taut"][i]
            else:
                i = int(name[-1])
                if mode["contact"][i]:
                    mode["contact"][i] = False
                    if opened[i] is None:
                        opened[i] = t
                else:
                    mode["contact"][i] = True
                    if t1 is not None:
                        landings += 1
                        first_landing = t if first_landing is None else first_landing
                    if rigid:
                        # (the velocity scale is the approach's: after a plastic impact on both
                        # supports the payload's velocity is roundoff, no scale at all)
                        vy, vth = s[2 * n + 2], s[2 * n + 3]
                        scale = max(abs(vy) + abs(vth) * max(abs(ds)), 1e-300)
                        s = _impact(s, n, mode["m"], mode["J"], ds, mode, i, d["e"], d["span"])
                        # a support that rises after the impulse (a bounce, or one the impulse
                        # pulls off) leaves the ground; a landing one pulled off at once stays open
                        vy, vth = s[2 * n + 2], s[2 * n + 3]
                        for j in range(2):
                            if mode["contact"][j] and vy + ds[j] * vth > 1e-9 * scale:
                                mode["contact"][j] = False
                                mode["armed"][j] = False
                        if mode["contact"][i] and accel(t, s, mode)[3][i] < 0:
                            mode["contact"][i] = False
        if any(name.startswith("rope") for name in names):
            pull_off()
        check_lift_off()
    return _summary(
        d,
        x,
        (W, Wslope),
        om,
        node,
        static,
        w_sw,
        segments,
        t1,
        t_end,
        opened,
        landings,
        first_landing,
        slack_events,
        rope,
        accel,
        ground_force,
        dt,
        n,
        Yr,
        t_rel,
        moments,
    )


def _impact(s, n, m, J, ds, mode, i, e, span):
    """Plastic (or restitution e) impact at support i, the other support kept if closed.

    A bounce whose approach rate has fallen below 1e-6 of the payload's rates (in span lengths per
    second and radians per second) lands plastically: the bounces of a rigid body on rigid ground
    are infinitely many in a finite time (their heights fall as e^2)."""
    v = s[2 * n + 2 : 2 * n + 4].copy()
    Minv = np.diag([1 / m, 1 / J])
    rows = [i] + [j for j in range(2) if j != i and mode["contact"][j]]
    G = np.array([[1.0, ds[j]] for j in rows])
    approach = G[0] @ v
    if abs(approach) / span < 1e-6 * max(abs(v[0]) / span, abs(v[1]), 1e-300):
        e = 0.0
    target = np.array([-e * approach] + [0.0] * (len(rows) - 1))
    lam = np.linalg.solve(G @ Minv @ G.T, target - G @ v)
    if len(rows) == 2 and lam[1] < 0:  # the other support would be pulled down: it lets go
        G, target = G[:1], target[:1]
        lam = np.linalg.solve(G @ Minv @ G.T, target - G @ v)
    out = s.copy()
    out[2 * n + 2 : 2 * n + 4] = v + Minv @ G.T @ lam
    return out


def _hermite(xn, y, slope, xq):
    """The FE field between nodes by the elements' cubic Hermite shape."""
    e = np.clip(np.searchsorted(xn, xq, side="right") - 1, 0, len(xn) - 2)
    h = xn[e + 1] - xn[e]
    s = (xq - xn[e]) / h
    return (
        (2 * s**3 - 3 * s**2 + 1) * y[e]
        + (s**3 - 2 * s**2 + s) * h * slope[e]
        + (-2 * s**3 + 3 * s**2) * y[e + 1]
        + (s**3 - s**2) * h * slope[e + 1]
    )


def _summary(
    d,
    x,
    Ws,
    om,
    node,
    static,
    w_sw,
    segments,
    t1,
    t_end,
    opened,
    landings,
    first_landing,
    slack_events,
    rope,
    accel,
    ground_force,
    dt,
    n,
    Yr,
    t_rel=None,
    moments=None,
):
    W, Wslope = Ws
    m, g = d["m"], d["g"]
    rows = []
    for a, b, sol, mode in segments:
        ts = np.unique(np.r_[np.arange(a, b, dt), b])
        S = sol(ts)
        rows.append((ts, S, mode))
    T = np.concatenate([r[0] for r in rows])
    S = np.concatenate([r[1] for r in rows], axis=1)
    F = np.concatenate([rope(ts, S_, mode)[2].T for ts, S_, mode in rows])
    R = np.concatenate(
        [
            (ground_force(S_, mode)[0] if d["kg"] is not None else accel(ts, S_, mode)[3]).T
            for ts, S_, mode in rows
        ]
    )
    eta = S[:n]
    # after lift-off: the segments from t1 on (the one that ends at t1 holds the values before the
    # instant, e.g. a rope still slack whose taking load is the lift-off)
    after = np.concatenate([np.full(len(ts), a >= t1 - 1e-12) for (ts, _, _), (a, *_) in zip(rows, segments)])
    car = np.array([W[node[p]] @ eta for p, _ in d["carriages"]])
    i1 = int(np.flatnonzero(after)[0])  # the lift-off instant (the first sample from t1 on)
    at_carriages = np.array([W[node[p]] for p, _ in d["carriages"]])
    # D3 and the total deflection over the FE nodes, in chunks
    best, best_tot = (0.0, 0, 0), (0.0, 0, 0)
    # (per sample, the largest over the nodes: when each peak occurs)
    d_at, tot_at = np.zeros(len(T)), np.zeros(len(T))
    for lo in range(0, eta.shape[1], 20000):
        w = W @ eta[:, lo : lo + 20000]
        d_at[lo : lo + 20000] = np.abs(w).max(axis=0)
        tot_at[lo : lo + 20000] = np.abs(w + w_sw[:, None]).max(axis=0)
        j = np.unravel_index(np.argmax(np.abs(w)), w.shape)
        if abs(w[j]) > best[0]:
            best = (abs(w[j]), j[0], lo + j[1])
        wt = np.abs(w + w_sw[:, None])
        jt = np.unravel_index(np.argmax(wt), wt.shape)
        if wt[jt] > best_tot[0]:
            best_tot = (wt[jt], jt[0], lo + jt[1])
    _, i3, j3 = best
    # the bending moment: rope loads (downward on the girder) less inertia and damping
    per_load, inertia, m_sw = moments
    rope_nodes = [2 * node[r["x"]] for r in d["ropes"]]
    M_best, M_tot = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    m_at, mtot_at = [], []
    for ts, S_, mode in rows:
        for lo in range(0, len(ts), 20000):
            tt, Sc = ts[lo : lo + 20000], S_[:, lo : lo + 20000]
            Fc = rope(tt, Sc, mode)[2]
            acc = accel(tt, Sc, mode)[0] + 2 * d["zeta"] * om[:, None] * Sc[n : 2 * n]
            Mx = -per_load[:, rope_nodes] @ Fc - inertia @ acc
            m_at.append(np.abs(Mx).max(axis=0))
            mtot_at.append(np.abs(Mx + m_sw[:, None]).max(axis=0))
            for M_, tot in ((Mx, False), (Mx + m_sw[:, None], True)):
                j = np.unravel_index(np.argmax(np.abs(M_)), M_.shape)
                best_m = M_tot if tot else M_best
                if abs(M_[j]) > best_m[0]:
                    best_m = (abs(float(M_[j])), float(x[j[0]]), float(tt[j[1]]))
                if tot:
                    M_tot = best_m
                else:
                    M_best = best_m
    # refine the position between the nodes by the FE shape at that instant
    xq = np.linspace(x[max(i3 - 1, 0)], x[min(i3 + 1, len(x) - 1)], 401)
    wq = np.abs(_hermite(x, W @ eta[:, j3], Wslope @ eta[:, j3], xq))
    d3, x3 = float(wq.max()), float(xq[np.argmax(wq)])
    # y_s: the full FE model under the hanging payload's rope forces, at x3
    l1, l2 = d["xc"] - d["ropes"][0]["x"], d["ropes"][1]["x"] - d["xc"]
    f = np.zeros(2 * len(x))
    for r, P in zip(d["ropes"], (m * g * l2 / (l1 + l2), m * g * l1 / (l1 + l2))):
        f[2 * node[r["x"]]] -= P
    ys = abs(float(_hermite(x, *static(f), np.array([x3]))[0]))
    fsum = F.sum(axis=1)
    y, th, dy = S[2 * n], S[2 * n + 1], S[2 * n + 2]
    ta = T[after]
    return {
        "frequencies_hz": (om / 2 / np.pi).tolist(),
        "lift_off_time": t1,
        "support_lift_off_times": opened,
        "max_carriage_displacement": np.abs(car).max(axis=1).tolist(),
        "max_beam_deflection": d3,
        "max_beam_deflection_position": x3,
        "total_max_beam_deflection": best_tot[0],
        "max_rope_force_sum": float(fsum.max()),
        "max_bending_moment": M_best[0],
        "max_bending_moment_position": M_best[1],
        "total_max_bending_moment": M_tot[0],
        "total_max_bending_moment_position": M_tot[1],
        "self_weight_bending_moment": float(m_sw.max()),
        "max_rope_force": F.max(axis=0).tolist(),
        "min_rope_force": F[after].min(axis=0).tolist(),
        "max_support_reaction": float(R.max()),
        "phi1": d3 / ys,
        "phi2": float(fsum.max()) / (m * g),
        "payload_velocity_range": [float(dy[after].min()), float(dy[after].max())],
        "payload_angle_range_deg": np.degrees([th[after].min(), th[after].max()]).tolist(),
        "payload_angle_mean_deg": float(np.degrees(np.trapezoid(th[after], ta) / (ta[-1] - ta[0]))),
        "landings": landings,
        "first_landing_time": first_landing,
        "slack_events": slack_events,
        "rise_at_end": float(y[-1]),
        "carriage_displacement_at_lift_off": (at_carriages @ S[:n, i1]).tolist(),
        "carriage_velocity_at_lift_off": (at_carriages @ S[n : 2 * n, i1]).tolist(),
        "min_payload_rise": float(y[after].min()),
        # a rope slack in a regime after lift-off
        "rope_went_slack": [
            any(not mode["taut"][i] for a, _, _, mode in segments if a >= t1 - 1e-12) for i in (0, 1)
        ],
        # the sampled histories (after lift-off where the quantity counts only then), to check the
        # instant of each peak: the largest over the girder of |deflection| and |moment| per sample
        "history": {
            "time": T,
            "after_lift_off": after,
            "rope_force_sum": fsum,
            "rope_force": F,
            "deflection": d_at,
            "total_deflection": tot_at,
            "moment": np.concatenate(m_at),
            "total_moment": np.concatenate(mtot_at),
        },
        **(
            {}
            if t_rel is None
            else {
                "release_time": t_rel,
                "min_rope_force_sum_after_release": float(fsum[T >= t_rel - 1e-12].min()),
                "phi3": float(fsum[T >= t_rel - 1e-12].min()) / (m * g),
            }
        ),
    }
