"""The event-driven engine: regime after regime, for one case or a batch of many (a case is a batch of one).

Each round takes every unfinished case through one regime: the cases in the same regime are solved
together (closed form, or RK4), the first event of each is found (an element switching, a drive
breakpoint, the end of the simulated time), the state is carried to it, a landing applies its
impact impulse, and the next regime is settled from the state and the Taylor series of the
candidate regimes' event functions (so ties, e.g. both supports of a symmetric crane opening at
once, are decided by the next time derivative). The segments are kept for the read-outs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np
from numpy.typing import NDArray

from ..model.drive import Drive, PieceTable
from ..model.regimes import ELEMENTS, CaseMemo, CraneModel, Functional, Regime, RegimeSystem
from . import taylor

#: Taylor orders used to settle ties
TIE_ORDER = 4
#: a coefficient is zero when below this fraction of the sum of its terms' magnitudes
TIE_RTOL = 1e-9
#: the same for the value now of the event functions of an element whose root the search has just
#: located: they are zero, and what is left is the closed form's roundoff, which a very stiff girder
#: raises to ~1e-9 of the terms (paper-on-ground with EI >= 600 m^4: girder modes at 1e5 rad/s
#: against the payload's 10)
ROOT_RTOL = 1e-6
MAX_SEGMENTS = 5000
MAX_ZERO_SEGMENTS = 20
#: a landing whose approach rate is below this fraction of the payload's rates is plastic
BOUNCE_CUTOFF = 1e-6


class EngineError(RuntimeError):
    """A case the engine cannot carry to its end (the message says why, in words)."""


@dataclass
class Segment:
    """One regime of some cases: ``cases`` (global indices), from ``t0`` for ``duration`` [s]."""

    cases: NDArray
    t0: NDArray
    duration: NDArray
    regime: Regime
    system: RegimeSystem
    solution: object  # ClosedForm (exact) or the RK4 solution, batched like ``cases``
    lifting: NDArray  # (len(cases),) bool: after lift-off
    fired: NDArray | None = None  # (len(cases), events) bool: the events that ended it
    event_names: tuple = ()

    @property
    def ended_by(self) -> list[list[str]]:
        """Per case, the elements whose events ended the segment."""
        if self.fired is None:
            return [[] for _ in self.cases]
        return [[n for n, f in zip(self.event_names, row) if f] for row in self.fired]


@dataclass
class Run:
    """The solved motion of B cases: segments and the events' record."""

    model: CraneModel
    drives: list[Drive]
    segments: list[Segment]
    lift_off_time: NDArray
    end_time: NDArray
    support_lift_off_times: NDArray  # (B, 2)
    landings: NDArray
    first_landing_time: NDArray
    slack_events: NDArray
    impact_energy: NDArray  # kinetic energy lost in impacts [J], (B,)
    lift_off_state: NDArray  # (B, 2, nz): z and z' at lift-off
    drive_switch: list  # creep end per case (time or None)
    errors: list = field(default_factory=list)
    release_time: NDArray | None = None  # (B,) when part of the payload was let go [s], NaN: never

    def segments_of(self, case: int) -> list[tuple[Segment, int]]:
        """(segment, row) pairs of one case in time order."""
        out = []
        for s in self.segments:
            rows = np.flatnonzero(s.cases == case)
            out.extend((s, int(r)) for r in rows)
        return sorted(out, key=lambda sr: sr[0].t0[sr[1]])


def initial_regime(model: CraneModel) -> NDArray:
    """At t = 0: the release hold on (release model), every support in contact, ropes to be settled."""
    B = model.B
    r = np.zeros((B, 5), bool)
    if model.ground == "release":
        r[:, 0] = True
    else:
        r[:, 1:3] = True
    r[:, 3:5] = True
    return r


def run(
    model: CraneModel,
    drives: Sequence[Drive],
    durations: NDArray,
    bounds: NDArray,
    solver,
    releases: NDArray | None = None,
) -> Run:
    """Carry B cases from rest at t = 0 to ``durations`` after lift-off.

    bounds (B,): a time by which the payload must have left the ground (else the case fails).
    releases (B, 3): [delay after lift-off s, M, J of the payload after it lets part go] (NaN: no
    release). The release is a breakpoint: the state is continuous (the part let go leaves with the
    payload's velocity), the mass and rotary inertia drop, and the regime is settled anew.
    """
    B, nz = model.B, model.nz
    run_model = model
    # what a regime's equations give for a case (its reduced matrices, modes) once per run: this
    # run's memo (the returned run's model has none, so nothing outlives the run's payload masses)
    model = replace(model, root_rows=np.arange(B), memo=CaseMemo(B))
    release_at = np.full(B, np.inf)
    released = np.full(B, np.nan)  # when the payload let part go
    if releases is not None and np.isfinite(releases[:, 0]).any():
        releases = np.asarray(releases, float)
        model = model[np.arange(B)]  # a working copy (fancy indexing copies) whose payload masses change
    t = np.zeros(B)
    z = np.zeros((B, nz))
    zd = np.zeros((B, nz))
    reg = initial_regime(model)
    lifted = np.zeros(B, bool)
    t1 = np.full(B, np.nan)
    t_end = np.full(B, np.inf)
    switch: list = [None] * B
    offset = np.zeros(B)
    sup_open = np.full((B, 2), np.nan)
    landings = np.zeros(B, int)
    first_landing = np.full(B, np.nan)
    slack_events = np.zeros(B, int)
    impact = np.zeros(B)
    state_t1 = np.zeros((B, 2, nz))
    errors: list = [None] * B
    done = np.zeros(B, bool)
    nseg = np.zeros(B, int)
    nzero = np.zeros(B, int)
    segments: list[Segment] = []
    durations = np.asarray(durations, float)
    bounds = np.asarray(bounds, float)

    pieces = PieceTable(list(drives), switch)

    def drive_coeffs(rows):
        """u / l_b over the coming segment as a quadratic in tau, and the next breakpoint (absolute)."""
        start, u0, v0, a, nxt = pieces.at(rows, t[rows])
        s = t[rows] - start
        D = np.stack([u0 + v0 * s + 0.5 * a * s * s - offset[rows], v0 + a * s, 0.5 * a], axis=1)
        return D, nxt

    # settle the regime at t = 0 (ropes with no slack are tied: their stretch starts at 0)
    rows = np.arange(B)
    D0, _ = drive_coeffs(rows)
    # rigid supports are tied too: a rope's dashpot pulls c du/dt at once, which may take a light
    # support's whole share (an off-centre load); the lever-rule shares keep the others closed
    tied = np.zeros((B, 5), bool)
    tied[:, 3:5] = True
    tied[:, 1:3] = reg[:, 1:3] & (model.ground == "rigid")

    def lift_off(b: int) -> None:
        """Case b leaves the ground now (t1)."""
        lifted[b] = True
        t1[b] = t[b]
        t_end[b] = t[b] + durations[b]
        if releases is not None and np.isfinite(releases[b, 0]):
            release_at[b] = t[b] + releases[b, 0]
        state_t1[b] = (z[b], zd[b])
        if model.ground == "release":
            sup_open[b] = t[b]
        if model.formulation == "paper":  # eq. 27-28 restart the stretch at lift-off
            offset[b] = drives[b].wound_in(np.array([t[b]]))[0]

    start = reg[rows, 1:3].copy()
    reg[rows] = settle(model, rows, reg, z, zd, D0, lifted, tied)
    sup_open[start & ~reg[rows, 1:3]] = 0.0  # a support the ropes take off the ground at once
    # a light load that the dashpots take off both supports at once lifts off at t = 0 (a creep
    # until lift-off ends there: the ropes settle again at the drive's next speed)
    at_once = np.flatnonzero(~(reg[:, 0] | reg[:, 1] | reg[:, 2]))
    for b in at_once:
        lift_off(b)
        if drives[b].creeps_until_lift_off and switch[b] is None:
            switch[b] = 0.0
            pieces.update(b, 0.0)
    if len(at_once):
        Da, _ = drive_coeffs(at_once)
        tie0 = np.zeros((len(at_once), 5), bool)
        tie0[:, 3:5] = True
        reg[at_once] = settle(model, at_once, reg, z, zd, Da, lifted, tie0)

    while not done.all():
        act = np.flatnonzero(~done)
        nrig = np.zeros(B, int)
        keys: dict[tuple, list[int]] = {}
        for rg in {tuple(r) for r in reg[act].tolist()}:  # (tolist: Python bools, fast)
            sel = act[np.all(reg[act] == np.array(rg), axis=1)]
            sub = model[sel]
            nrig[sel] = sub.rigid_modes(Regime(*rg))
            # undamped cases keep the undamped closed form whatever the others in the batch do, so
            # a batch computes each case exactly as a single run would
            damp = sub.damped_rows(Regime(*rg))
            for nr in np.unique(nrig[sel]):
                for d in (False, True):
                    pick = sel[(nrig[sel] == nr) & (damp == d)]
                    if len(pick):
                        keys[(rg, int(nr), d)] = list(pick)
        for (rg, nr, _), idx in keys.items():
            rows = np.array(idx)
            regime = Regime(*rg)
            D, nxt = drive_coeffs(rows)
            sub = model[rows]
            sys = sub.system(regime, D, lifted[rows])
            limit = np.where(lifted[rows], np.minimum(t_end[rows], release_at[rows]), bounds[rows])
            tau_max = np.maximum(np.minimum(nxt, limit) - t[rows], 0.0)
            try:
                sol, tau_e, roots, names = solver.advance(sys, z[rows], zd[rows], nr, tau_max)
            except (ValueError, np.linalg.LinAlgError) as exc:
                for b in rows:
                    errors[b] = str(exc)
                done[rows] = True
                continue
            seg = Segment(rows, t[rows].copy(), tau_e, regime, sys, sol, lifted[rows].copy())
            segments.append(seg)
            nseg[rows] += 1
            nzero[rows] = np.where(tau_e <= 1e-12 * np.maximum(t[rows], 1.0), nzero[rows] + 1, 0)
            z1, zd1 = solver.state(sol, tau_e)
            t_new = t[rows] + tau_e
            t[rows], z[rows], zd[rows] = t_new, z1, zd1
            tol = 1e-12 * np.maximum(tau_e, 1e-3) + 1e-15
            fired = roots <= (tau_e + tol)[:, None]  # (R, E) elements switching now
            seg.fired, seg.event_names = fired, tuple(names)
            at_end = ~fired.any(axis=1) & (t_new >= limit - 1e-12 * np.maximum(limit, 1.0))
            # the payload lets part of itself go: not an end, a breakpoint with the lighter payload
            drop = at_end & lifted[rows] & (limit == release_at[rows])
            if drop.any():
                b = rows[drop]
                model.M[b], model.J[b] = releases[b, 1], releases[b, 2]
                model.memo.forget(b)  # (their modes change with the payload)
                released[b] = t_new[drop]
                release_at[b] = np.inf
                at_end = at_end & ~drop
            # the run ends; or it failed to lift off
            stop = at_end & lifted[rows]
            fail = at_end & ~lifted[rows]
            for k in np.flatnonzero(fail):
                errors[rows[k]] = no_lift_off_message(bounds[rows[k]])
            if fail.any():
                # a regime that no longer holds at the bound (a support kept on the ground pulling
                # the load down) is the engine's failure, not the ropes': say so
                kf = np.flatnonzero(fail)
                Df, _ = drive_coeffs(rows[kf])
                held = violations(sub[kf].system(regime, Df, lifted[rows[kf]]), z[rows[kf]], zd[rows[kf]])
                for k in kf[held > 0]:
                    errors[rows[k]] = lost_regime_message(regime.label(model.ground), seg.t0[k])
            done[rows[stop | fail]] = True
            bad = (nseg[rows] > MAX_SEGMENTS) | (nzero[rows] > MAX_ZERO_SEGMENTS)
            for k in np.flatnonzero(bad & ~done[rows]):
                errors[rows[k]] = (
                    f"the motion switches regime more than {MAX_SEGMENTS} times or keeps switching at "
                    f"t = {t_new[k]:.6g} s (chattering on the ground or a rope, e.g. a restitution near 1)"
                )
                done[rows[k]] = True
            live = ~done[rows] & fired.any(axis=1)
            # otherwise a drive breakpoint: re-settle the ropes (their rate may jump)
            brk = (~done[rows] & ~fired.any(axis=1) & ~at_end) | drop
            if not (live | brk).any():
                continue
            cur = reg[rows].copy()
            at_root = np.zeros((len(rows), 5), bool)  # the elements whose events fired now
            for e, name in enumerate(names):
                at_root[:, ELEMENTS.index(name)] |= fired[:, e]
            tie = at_root.copy()
            tie[brk, 3:5] = True
            if model.ground == "rigid":
                # a rope that takes load (or a drive's speed step) jumps its dashpot's force, and so
                # a closed rigid support's reaction: it may open at this instant
                tie[:, 1:3] |= tie[:, 3:5].any(axis=1)[:, None] & cur[:, 1:3]
            # a support that comes down touches the ground: a landing after lift-off (every ground
            # model; LIFT-OFF-PHYSICS "Ground")
            landing = tie[:, 1:3] & ~cur[:, 1:3]
            touched = np.flatnonzero(landing.any(axis=1) & (live | brk) & lifted[rows])
            landings[rows[touched]] += landing[touched].sum(axis=1)
            new_first = np.isnan(first_landing[rows[touched]])
            first_landing[rows[touched[new_first]]] = t_new[touched[new_first]]
            # rigid ground: it lands with an impulse; a support that bounces (restitution) or is
            # pulled off by the impulse leaves the ground at once, whatever the forces then
            if model.ground == "rigid":
                hit = np.flatnonzero(landing.any(axis=1) & (live | brk))
                if len(hit):
                    zd_h, loss, parting = impact_velocities(
                        sub[hit], zd[rows[hit]], cur[hit, 1:3], landing[hit]
                    )
                    zd[rows[hit]] = zd_h
                    impact[rows[hit]] += loss
                    tie[hit, 1:3] |= cur[hit, 1:3]
                    tie[hit, 3:5] |= cur[hit, 3:5]  # the impulse jumps the taut ropes' dashpot forces
                    reg[rows[hit], 1:3] &= ~parting
                    tie[hit, 1:3] &= ~parting
            moving = np.flatnonzero(live | brk)
            if not len(moving):
                continue
            Dm, _ = drive_coeffs(rows[moving])
            new = settle(model, rows[moving], reg, z, zd, Dm, lifted, tie[moving], at_root[moving])
            old = reg[rows[moving]]
            reg[rows[moving]] = new
            gm = rows[moving]
            slack_events[gm] += np.sum(old[:, 3:5] & ~new[:, 3:5], axis=1)
            for s in (0, 1):
                opened = old[:, 1 + s] & ~new[:, 1 + s] & np.isnan(sup_open[gm, s])
                sup_open[gm[opened], s] = t[gm[opened]]
            off = np.flatnonzero(~lifted[gm] & ~(new[:, 0] | new[:, 1] | new[:, 2]))
            # a creep until lift-off ends now: the drive's rate jumps, which may press a support
            # that has just opened back onto the ground at this same instant (then the load has not
            # left it: the support stays, and lift-off comes when it opens again)
            creep = [k for k in off if drives[gm[k]].creeps_until_lift_off and switch[gm[k]] is None]
            if creep:
                kc = np.array(creep)
                for k in kc:
                    switch[gm[k]] = t[gm[k]]
                    pieces.update(gm[k], switch[gm[k]])
                Dc, _ = drive_coeffs(gm[kc])
                tie_c = np.zeros((len(kc), 5), bool)
                tie_c[:, 1:3] = old[kc, 1:3] & ~new[kc, 1:3]  # the supports that opened now
                tie_c[:, 3:5] = True  # the ropes' rates jump with the drive
                again = settle(model, gm[kc], reg, z, zd, Dc, lifted, tie_c)
                slack_events[gm[kc]] += np.sum(reg[gm[kc], 3:5] & ~again[:, 3:5], axis=1)
                reg[gm[kc]] = again
                stays = again[:, 1:3].any(axis=1)
                for k, back in zip(kc, again[:, 1:3]):
                    for s in np.flatnonzero(back & old[k, 1:3]):  # it did not open after all
                        if sup_open[gm[k], s] == t[gm[k]]:
                            sup_open[gm[k], s] = np.nan
                off = np.setdiff1d(off, kc[stays])
            for k in off:
                lift_off(gm[k])
    return Run(
        run_model,
        list(drives),
        segments,
        t1,
        np.where(lifted, t_end, t),
        sup_open,
        landings,
        first_landing,
        slack_events,
        impact,
        state_t1,
        switch,
        errors,
        released,
    )


def lost_regime_message(regime: str, since: float) -> str:
    return (
        f"the engine lost this case: from t = {since:.6g} s it carried on with the payload {regime}, "
        "although that regime's constraints no longer held (an event it could not decide, e.g. a "
        "support kept on the ground pulling the load down); the results would be wrong, so none are "
        "given. Please report the case file"
    )


def no_lift_off_message(bound: float) -> str:
    return (
        f"the payload does not leave the ground within {bound:.4g} s: the ropes cannot lift it "
        "(e.g. the paper formulation's eq. 21 with ropes stiffer than the girder never reaches the "
        "payload weight, or the hoist creeps too slowly)"
    )


def impact_velocities(model: CraneModel, zd: NDArray, closed: NDArray, landing: NDArray):
    """Rigid ground: post-impact rates of the landing cases and the kinetic energy lost [J].

    Newton's restitution at every support that lands (approach rate times -e, e = 0 plastic), a
    closed support kept from sinking; impulses >= 0 (linear complementarity, solved by trying the
    active sets). Only the payload's rates change: the ropes transmit no impulse. Also returns which
    supports part from the ground after the impulse (B, 2): their rate is upward (a bounce, or a
    closed support that the impulse pulls off).
    """
    B, n = model.B, model.n
    out = zd.copy()
    loss = np.zeros(B)
    parting = np.zeros((B, 2), bool)
    G = model.support_rows[:, :, n:]  # (B, 2, 2)
    mp = np.stack([model.M, model.J], axis=1)
    for b in range(B):
        v = zd[b, n:]
        inv = 1.0 / mp[b]
        inv_W = G[b] * inv[None, :]
        W = inv_W @ G[b].T
        pm = G[b] @ v
        e = model.restitution[b]  # (a rigid ground's model always has it: 0 plastic)
        involved = np.flatnonzero(landing[b] | closed[b])
        target = np.where(landing[b], -e * pm, 0.0)
        # tiny approach rates (a bounce that has died out) land plastically: no Zeno sequence (a
        # rigid body's bounces are infinitely many in a finite time), and no bounce too short for
        # the event search to resolve
        target = np.where(np.abs(pm) < BOUNCE_CUTOFF * np.maximum(np.abs(v).max(), 1e-300), 0.0, target)
        chosen, rate = None, pm
        for k in range(1 << len(involved)):
            A = [involved[i] for i in range(len(involved)) if k >> i & 1]
            lam = np.zeros(2)
            if A:
                lam[A] = np.linalg.solve(W[np.ix_(A, A)], target[A] - pm[A])
            pp = pm + W @ lam
            if np.all(lam >= -1e-12 * max(np.abs(lam).max(), 1e-300)) and np.all(
                pp[involved] >= target[involved] - 1e-12 * max(np.abs(pm).max(), 1e-300)
            ):
                chosen, rate = lam, pp  # pp: each support point's rate after the impulse, up +
                break
        if chosen is None:  # pragma: no cover - the LCP of a positive definite W always has a solution
            chosen = np.zeros(2)
        vn = v + inv_W.T @ chosen
        out[b, n:] = vn
        # (relative to the payload's own rates, as the plastic cut-off above: a bounce's roundoff
        # is no bounce)
        parting[b, involved] = rate[involved] > 1e-9 * max(np.abs(v).max(), 1e-300)
        scale = model.force[b] * model.length[b]  # energy unit rho A l_b^3 (1/s^2) ... in J
        loss[b] = 0.5 * scale * (np.sum(mp[b] * v**2) - np.sum(mp[b] * vn**2))
    return out, loss, parting


def settle(
    model: CraneModel,
    rows: NDArray,
    reg: NDArray,
    z: NDArray,
    zd: NDArray,
    D: NDArray,
    lifted: NDArray,
    tied: NDArray,
    at_root: NDArray | None = None,
) -> NDArray:
    """The regime that the state of cases ``rows`` leads into (R, 5), given which elements are tied.

    Candidates change tied elements only (the release hold never re-engages); a candidate is
    consistent when each element's event function in it is <= 0 just after the instant (the sign of
    the first non-zero Taylor coefficient). The consistent candidate nearest to "every tied element
    switched" is chosen; where none is consistent, the one with the fewest violations. Of equally
    good candidates the first is kept: the natural one, then the tied elements' values counted up
    (False before True, the first element the slowest).

    at_root (R, 5): the elements whose events have just fired (their roots located). Their event
    functions are at zero now in every candidate, or clearly not: the function that fired where the
    element keeps its state, and where it switches the one that takes over at the same threshold
    (the gap of a support that opens, the stretch of a rope that goes slack; a landing's reaction is
    no such function, and is far from zero). So a value below :data:`ROOT_RTOL` of its terms is the
    closed form's roundoff and the next derivative decides (a stiff girder's roundoff of 1e-9, taken
    for a value, kept a support that had just lifted on the ground, pulling the load down).
    """
    # cases alike in every input (a sweep of the hoist's speed starts them all alike) are settled once
    # (cases in distinct states are distinct: the whole of their inputs is compared only otherwise)
    first, alike = distinct_rows(z[rows], zd[rows])
    if len(first) < len(rows):
        extra = [] if at_root is None else [at_root]
        first, alike = distinct_rows(
            *model.case_arrays(rows), reg[rows], z[rows], zd[rows], D, lifted[rows], tied, *extra
        )
    if len(first) < len(rows):
        some = None if at_root is None else at_root[first]
        return _settle(model, rows[first], reg, z, zd, D[first], lifted, tied[first], some)[alike]
    return _settle(model, rows, reg, z, zd, D, lifted, tied, at_root)


def distinct_rows(*arrays: NDArray) -> tuple[NDArray, NDArray]:
    """(first, inverse): the first of each set of equal rows of ``arrays`` (each (R, ...), read as
    bytes and side by side), ascending, and for each row the index of its set in ``first``."""
    R = len(arrays[0])
    if not R:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    rows = np.concatenate([np.ascontiguousarray(a).reshape(R, -1).view(np.uint8) for a in arrays], axis=1)
    as_one = rows.view(np.dtype((np.void, rows.shape[1])))[:, 0]
    _, first, inverse = np.unique(as_one, return_index=True, return_inverse=True)
    order = np.argsort(first)  # (the sets in the order of their first rows)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return first[order], rank[inverse.reshape(-1)]


def _settle(model, rows, reg, z, zd, D, lifted, tied, at_root=None) -> NDArray:
    """:func:`settle` of cases that are all distinct."""
    R = len(rows)
    cur = reg[rows]
    natural = cur ^ tied
    natural[:, 0] &= cur[:, 0]
    best = natural.copy()
    best_score = np.full(R, np.inf)

    subs: dict[bytes, CraneModel] = {}  # the candidates of the same cases share one sub-model

    def score(cand, todo):
        for c in {tuple(c) for c in cand[todo].tolist()}:
            sel = todo[np.all(cand[todo] == np.array(c), axis=1)]
            key = sel.tobytes()
            if key not in subs:
                subs[key] = model[rows[sel]]
            sys = subs[key].system(Regime(*c), D[sel], lifted[rows[sel]])
            viol = violations(sys, z[rows[sel]], zd[rows[sel]], None if at_root is None else at_root[sel])
            s = viol * 16.0 + np.sum(np.array(c)[None, :] != natural[sel], axis=1)
            better = s < best_score[sel]
            best[sel[better]] = np.array(c)
            best_score[sel[better]] = s[better]

    # the natural candidate first: where it is consistent (score 0) nothing can be nearer
    score(natural, np.arange(R))
    todo = np.flatnonzero(best_score > 0)
    if not len(todo):
        return best
    elements = [e for e in range(5) if tied[todo, e].any()]
    for bits in product((False, True), repeat=len(elements)):
        cand = cur.copy()
        for e, v in zip(elements, bits):
            cand[:, e] = np.where(tied[:, e], v, cur[:, e])
        cand[:, 0] &= cur[:, 0]
        score(cand, todo[np.any(cand[todo] != natural[todo], axis=1)])
    return best


def violations(sys: RegimeSystem, z: NDArray, zd: NDArray, at_root: NDArray | None = None) -> NDArray:
    """Number of elements whose event function in ``sys`` would rise above 0 just after now (R,).

    at_root (R, 5): elements whose event functions are at a located root now (their value counts as
    zero below :data:`ROOT_RTOL` of its terms, see :func:`settle`)."""
    K = TIE_ORDER
    events = sys.events()
    if not events:
        return np.zeros(len(z), int)
    series = taylor.regime_series(sys, z, zd, K + 2)  # (R, K + 3, nz)
    fn = Functional.stack([e.parts for e in events])
    rtol0 = None
    if at_root is not None and at_root.any():
        rtol0 = np.concatenate(
            [
                np.repeat(
                    np.where(at_root[:, ELEMENTS.index(e.element)], ROOT_RTOL, TIE_RTOL)[:, None],
                    e.parts.F,
                    1,
                )
                for e in events
            ],
            axis=1,
        )
    sign = first_signs(fn, series, K, time_scale(sys), rtol0)  # (R, parts)
    # an event holds where any of its parts (one or two, the minimum of them) is <= 0
    starts = np.cumsum([0] + [ev.parts.F for ev in events[:-1]])
    held = np.logical_or.reduceat(sign <= 0, starts, axis=1)  # (R, events)
    return np.sum(~held, axis=1)


def time_scale(sys: RegimeSystem) -> NDArray:
    """1 / (the regime's fastest rate) per case, by Gershgorin on M^-1 K and M^-1 C (R,)."""
    m = sys.mass
    w2 = np.max(np.abs(sys.K).sum(axis=2) / m, axis=1)
    c = np.max(np.abs(sys.C).sum(axis=2) / m, axis=1)
    return 1.0 / np.maximum(np.sqrt(w2) + c, 1e-300)


def first_signs(fn: Functional, series: NDArray, K: int, tau: NDArray, rtol0=None) -> NDArray:
    """Sign of the first non-zero Taylor coefficient g^(k)(0), k = 0..K, of each functional (R, F).

    A coefficient is zero when it is below TIE_RTOL of the magnitude of its own terms (cancellation)
    or when its contribution g^(k) tau^k / k! over the regime's time scale tau is below TIE_RTOL of
    the largest contribution of any order (roundoff left in a rate that is 0, e.g. after an impact).
    rtol0 (R, F): the cancellation tolerance of g^(0) per functional instead (default TIE_RTOL).
    g^(k) = sum_d E_d z^(k + d) + k! D_k (compiled: :func:`hoistdyn.engine.taylor.first_signs`).
    """
    return taylor.first_signs(fn.packed, series, K, tau, TIE_RTOL, rtol0)
