"""The crane as a set of linear regimes, non-dimensional (eq. 12-28; LIFT-OFF-PHYSICS).

Coordinates ``z = (q_1 .. q_n, eta, theta)``: the modal coordinates of the mass-loaded girder
(eq. 15), the payload rise ``eta = y_p / l_b`` and its rotation ``theta`` (clockwise, left side up).
The equations are divided by ``rho A l_b^3``: masses are (1, .., 1, M, J) with M = m / (rho A l_b) and
J = J_c / (rho A l_b^3) (eq. 20, 26), girder block ``q'' + 2 zeta omega q' + omega^2 q``, forces in
units of ``rho A l_b^2``, lengths in units of l_b, time in seconds.

A *regime* says which unilateral elements act: the release hold (the paper's ground), the two
ground supports (rigid: closed = the point is on the ground; compliant: in contact), the two ropes
(taut). In a regime the motion is linear with a load polynomial in time (the drive makes it at most
quadratic): ``M z'' + C z' + K z = f(tau)`` on the subspace ``z = T r`` that closed rigid supports
leave free. Each element has one *event function* in each regime, whose rise through zero ends it.

Every array carries a leading batch axis: B cases that share the same number of modes and ground model.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

ROPES = (0, 1)
SUPPORTS = (0, 1)


class Regime(NamedTuple):
    """Which elements act: release hold, ground supports a and b, ropes 1 and 2 (left first)."""

    hold: bool
    contact_a: bool
    contact_b: bool
    taut_1: bool
    taut_2: bool

    @property
    def contact(self) -> tuple[bool, bool]:
        return (self.contact_a, self.contact_b)

    @property
    def taut(self) -> tuple[bool, bool]:
        return (self.taut_1, self.taut_2)

    def on_ground(self) -> bool:
        return self.hold or self.contact_a or self.contact_b

    def with_element(self, element: str, value: bool) -> Regime:
        return self._replace(**{element: value})

    def label(self, ground: str) -> str:
        """A short description in words, e.g. "on support b, rope 1 slack"."""
        if ground == "release":
            where = "held on the ground" if self.hold else "free"
        else:
            word = "support" if ground == "rigid" else "contact"
            on = [s for s, c in zip("ab", self.contact) if c]
            where = f"on {word}{'s' if len(on) > 1 else ''} {' and '.join(on)}" if on else "free"
        slack = [str(i + 1) for i, t in enumerate(self.taut) if not t]
        return where + (f", rope{'s' if len(slack) > 1 else ''} {' and '.join(slack)} slack" if slack else "")


#: unilateral element names, as in Regime
ELEMENTS = ("hold", "contact_a", "contact_b", "taut_1", "taut_2")


def _frozen(a: NDArray) -> NDArray:
    """``a`` made read-only: a cached array that a caller wrote to would change every later use."""
    a.setflags(write=False)
    return a


class CaseMemo:
    """What a solver computes per case and key during one run, kept for that case's next segment
    under the same key: e.g. the modes of a regime's equations, which stay the same for the whole
    run but where the payload lets part go (:meth:`forget`). Rows are the run's batch rows
    (:attr:`CraneModel.root_rows`)."""

    def __init__(self, B: int):
        self.B = B
        self._tables: dict = {}

    def get(self, key, rows: NDArray, compute) -> tuple[NDArray, ...]:
        """The arrays of ``key`` for the cases ``rows`` (each (len(rows), ...)); ``compute(sel)``
        gives them for the positions ``sel`` of ``rows`` not kept yet."""
        table = self._tables.get(key)
        miss = np.arange(len(rows)) if table is None else np.flatnonzero(~table[0][rows])
        if len(miss):
            new = compute(miss)
            if table is None:
                table = [np.zeros(self.B, bool), *(np.zeros((self.B, *a.shape[1:]), a.dtype) for a in new)]
                self._tables[key] = table
            for stored, a in zip(table[1:], new):
                stored[rows[miss]] = a
            table[0][rows[miss]] = True
            if len(miss) == len(rows):
                return tuple(new)
        return tuple(a[rows] for a in table[1:])

    def forget(self, rows) -> None:
        """Drop what is kept for the cases ``rows`` (their equations changed)."""
        for table in self._tables.values():
            table[0][rows] = False


@dataclass(frozen=True)
class CraneModel:
    """Non-dimensional crane data for B cases (eq. 2, 5, 20, 26; LIFT-OFF-PHYSICS).

    omega (B, n): girder frequencies [rad/s]; zeta (B,): modal damping ratio;
    rope_modes (B, 2, n): Y_j at the left and right roped carriage; carriage_modes (B, c, n): at every
    carriage (case order); K, C (B, 2): rope stiffness k / (rho A l_b) [1/s^2] and damping c / (rho A l_b)
    [1/s]; slack (B, 2): rope slack / l_b; M, J, Omega2 (B,): payload mass and inertia ratios, g / l_b;
    arms (B, 2): (l1, l2) / l_b; support_arms (B, 2): (x_c - x_a, x_c - x_b) / l_b; Kg, Cg (B,): ground
    stiffness and damping per support (compliant ground); restitution (B,) (rigid ground);
    delta0 (B, 2): compliant supports' compression at t = 0; length, force (B,): l_b [m] and
    rho A l_b^2 [N], to turn results into SI units.
    """

    omega: NDArray
    zeta: NDArray
    rope_modes: NDArray
    carriage_modes: NDArray
    K: NDArray
    C: NDArray
    slack: NDArray
    M: NDArray
    J: NDArray
    Omega2: NDArray
    arms: NDArray
    length: NDArray
    force: NDArray
    ground: str = "release"  # "release", "rigid" or "compliant"
    support_arms: NDArray = field(default=None)
    Kg: NDArray = field(default=None)
    Cg: NDArray = field(default=None)
    restitution: NDArray = field(default=None)
    delta0: NDArray = field(default=None)
    tension_only: bool = True
    formulation: str = "consistent"
    #: each case's row in its run's batch, and that run's memo (set by the engine's run)
    root_rows: NDArray = field(default=None)
    memo: CaseMemo | None = field(default=None, compare=False, repr=False)

    @property
    def B(self) -> int:
        return self.omega.shape[0]

    @property
    def n(self) -> int:
        return self.omega.shape[1]

    @property
    def nz(self) -> int:
        return self.n + 2

    def __getitem__(self, rows) -> CraneModel:
        """The cases ``rows`` of the batch."""
        changes = {}
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            if isinstance(v, np.ndarray):
                changes[name] = v[rows]
        return replace(self, **changes)

    def case_arrays(self, rows: NDArray) -> list[NDArray]:
        """Every per-case array of the cases ``rows`` (each (R, ...)): two cases' data are equal
        exactly when their rows of these are (which of the batch's rows they are aside)."""
        return [
            v[rows]
            for name in self.__dataclass_fields__
            if name != "root_rows" and isinstance(v := getattr(self, name), np.ndarray)
        ]

    @cached_property
    def _shared(self) -> dict:
        return {}

    def shared(self, key: tuple, build):
        """``build()`` once per model and ``key``: the read-outs that every regime of these cases
        (and of one drive, where the key holds its bytes) has alike, such as the ropes' k s + c s'.
        Settling a tie forms up to sixteen regimes from one state; they share these. Read-only,
        as the geometry rows are: every read-out of a regime is a new array."""
        store = self._shared
        if key not in store:
            value = build()
            for part in value if isinstance(value, tuple) else (value,):
                part = part.parts if isinstance(part, EventFunction) else part
                _frozen(part.packed if isinstance(part, Functional) else part)
            store[key] = value
        return store[key]

    # -- geometry -------------------------------------------------------------------------------
    @cached_property
    def payload_arms(self) -> NDArray:
        """alpha_i (B, 2 ropes, 2): rise of suspension point i per (eta, theta) (eq. 25).

        (This and the other geometry rows are built once per model: the engine reads them for every
        regime; they are never written, and only the payload's M and J change during a run.)"""
        one = np.ones(self.B)
        return _frozen(
            np.stack([np.stack([one, self.arms[:, 0]], -1), np.stack([one, -self.arms[:, 1]], -1)], axis=1)
        )

    @cached_property
    def stretch_rows(self) -> NDArray:
        """S (B, 2, nz): rope stretch / l_b = S z + u(t) / l_b - slack_i (eq. 25 with the drive)."""
        return _frozen(np.concatenate([self.rope_modes, -self.payload_arms], axis=2))

    @cached_property
    def support_rows(self) -> NDArray:
        """G (B, 2, nz): rise / l_b of the payload's ground support points, p_s = eta + (x_c - x_s) theta."""
        G = np.zeros((self.B, 2, self.nz))
        if self.support_arms is not None:
            G[:, :, self.n] = 1.0
            G[:, :, self.n + 1] = self.support_arms
        return _frozen(G)

    @property
    def mass(self) -> NDArray:
        """Diagonal of the mass matrix (B, nz)."""
        return np.concatenate([np.ones((self.B, self.n)), self.M[:, None], self.J[:, None]], axis=1)

    def fixed_payload(self, regime: Regime) -> bool:
        return regime.hold or (self.ground == "rigid" and regime.contact_a and regime.contact_b)

    def pivot(self, regime: Regime) -> int | None:
        """The rigid support the payload pivots about (one closed), or None."""
        if self.ground != "rigid" or regime.contact_a == regime.contact_b:
            return None
        return 0 if regime.contact_a else 1

    def basis(self, regime: Regime) -> NDArray:
        """T (B, nz, nr): z = T r spans the motions the closed rigid supports allow."""
        n, B = self.n, self.B
        if self.fixed_payload(regime):
            T = np.zeros((B, self.nz, n))
            T[:, :n, :n] = np.eye(n)
            return T
        s = self.pivot(regime)
        if s is None:
            return np.broadcast_to(np.eye(self.nz), (B, self.nz, self.nz)).copy()
        T = np.zeros((B, self.nz, n + 1))
        T[:, :n, :n] = np.eye(n)
        T[:, n, n] = -self.support_arms[:, s]  # rotation about support s: eta = -(x_c - x_s) theta
        T[:, n + 1, n] = 1.0
        return T

    def rigid_modes(self, regime: Regime, tol: float = 1e-9) -> NDArray:
        """Number of free rigid-body motions of the payload in ``regime`` (B,), int.

        A payload direction is rigid when no taut rope and no compliant contact resists it (the
        girder modes always have stiffness). Restraints weaker than ``tol`` (a rope right above the
        pivot, to rounding) count as none. The count depends on the geometry alone: a run keeps it
        per case and regime in its memo (a chattering rope's cases re-enter the same regimes, each
        entry an SVD per case).
        """
        if self.memo is None:
            return self._rigid_modes(regime, tol)
        return self.memo.get(
            ("rigid modes", regime, tol), self.root_rows, lambda sel: (self[sel]._rigid_modes(regime, tol),)
        )[0]

    def _rigid_modes(self, regime: Regime, tol: float) -> NDArray:
        T = self.basis(regime)
        P = T[:, self.n :, self.n :]  # payload block of the basis, (B, 2, nr - n)
        free = P.shape[2]
        if free == 0:
            return np.zeros(self.B, int)
        rows = []
        S = self.stretch_rows[:, :, self.n :]
        for i in ROPES:
            if regime.taut[i] or not self.tension_only:
                rows.append(S[:, i])
        if self.ground == "compliant":
            G = self.support_rows[:, :, self.n :]
            for s in SUPPORTS:
                if regime.contact[s]:
                    rows.append(G[:, s])
        if not rows:
            return np.full(self.B, free)
        R = np.einsum("bri,bij->brj", np.stack(rows, axis=1), P)
        sv = np.linalg.svd(R, compute_uv=False)
        rank = np.sum(sv > tol * np.maximum(np.abs(R).max(axis=(1, 2)), 1e-300)[:, None], axis=1)
        return free - rank

    def _girder_terms(self) -> tuple[NDArray, NDArray]:
        """diag(omega^2) and diag(2 zeta omega) (B, nz, nz): the girder's block of K and C, which
        every regime has."""

        def build():
            B, n, nz = self.B, self.n, self.nz
            K, C = np.zeros((B, nz, nz)), np.zeros((B, nz, nz))
            idx = np.arange(n)
            K[:, idx, idx] = self.omega**2
            C[:, idx, idx] = 2 * self.zeta[:, None] * self.omega
            return K, C

        return self.shared(("girder",), build)

    def _rope_terms(self, i: int) -> tuple[NDArray, NDArray]:
        """k_i S_i S_i^T and c_i S_i S_i^T (B, nz, nz): rope i's spring and dashpot while taut."""

        def build():
            Si = self.stretch_rows[:, i]
            return (
                self.K[:, i, None, None] * Si[:, :, None] * Si[:, None, :],
                self.C[:, i, None, None] * Si[:, :, None] * Si[:, None, :],
            )

        return self.shared(("rope", i), build)

    def _contact_terms(self, s: int) -> tuple[NDArray, NDArray]:
        """k_g G_s G_s^T and c_g G_s G_s^T (B, nz, nz): compliant support s's spring and dashpot."""

        def build():
            Gs = self.support_rows[:, s]
            return (
                self.Kg[:, None, None] * Gs[:, :, None] * Gs[:, None, :],
                self.Cg[:, None, None] * Gs[:, :, None] * Gs[:, None, :],
            )

        return self.shared(("contact", s), build)

    def damping(self, regime: Regime) -> NDArray:
        """C (B, nz, nz) of ``regime``: the girder's modal damping, taut ropes' and contacts' dashpots."""
        C = self._girder_terms()[1].copy()
        if self.ropes_load_girder(regime):
            for i in ROPES:
                if self.taut(regime)[i]:
                    C += self._rope_terms(i)[1]
        if self.ground == "compliant":
            for s in SUPPORTS:
                if regime.contact[s]:
                    C += self._contact_terms(s)[1]
        return C

    def damped_rows(self, regime: Regime) -> NDArray:
        """Cases (B,) whose equations in ``regime`` have damping (their C is not 0)."""
        return np.any(self.damping(regime) != 0, axis=(1, 2))

    def taut(self, regime: Regime) -> tuple[bool, bool]:
        """Ropes that act as springs in ``regime`` (linear ropes always do)."""
        return regime.taut if self.tension_only else (True, True)

    # -- regime systems -------------------------------------------------------------------------
    def system(self, regime: Regime, drive: NDArray, lifted: NDArray | None = None) -> RegimeSystem:
        """``M z'' + C z' + K z = f(tau)`` of ``regime`` from a segment start.

        drive (B, 3): u / l_b = drive[0] + drive[1] tau + drive[2] tau^2 over the segment.
        lifted (B,) bool: the paper formulation's lifting equations (eq. 27-28, no gravity) apply.
        """
        B, n, nz = self.B, self.n, self.nz
        m = self.mass
        K = self._girder_terms()[0].copy()
        f = np.zeros((B, nz, 3))
        paper_lifting = np.zeros(B, bool) if lifted is None or self.formulation != "paper" else lifted
        f[:, n, 0] = -np.where(paper_lifting, 0.0, self.M * self.Omega2)
        drive = np.asarray(drive, float)
        key = drive.tobytes()
        s0, s1 = self.rope_drive(drive, key)
        rope_on_beam = self.ropes_load_girder(regime)
        for i in ROPES:
            if not self.taut(regime)[i]:
                continue
            if rope_on_beam:
                K += self._rope_terms(i)[0]
            f -= self.shared(("rope load", i, key), lambda i=i: self._rope_load(i, s0, s1))
        if self.ground == "compliant":
            G = self.support_rows
            for s in SUPPORTS:
                if regime.contact[s]:
                    K += self._contact_terms(s)[0]
                    f[:, :, 0] += (self.Kg * self.delta0[:, s])[:, None] * G[:, s]
        C = self.damping(regime)
        return RegimeSystem(self, regime, m, K, C, f, self.basis(regime), drive)

    def _rope_load(self, i: int, s0: NDArray, s1: NDArray) -> NDArray:
        """(k_i s0_i + c_i s1_i) S_i (B, nz, 3): rope i's load of the drive's stretch offsets."""
        load = self.K[:, i, None] * s0[:, i] + self.C[:, i, None] * s1[:, i]  # (B, 3)
        return load[:, None, :] * self.stretch_rows[:, i][:, :, None]

    def ropes_load_girder(self, regime: Regime) -> bool:
        """Whether the rope stretch loads the girder (eq. 21 as printed leaves it out during the hold)."""
        return not (self.formulation == "paper" and regime.hold)

    def rope_drive(self, drive: NDArray, key: bytes | None = None) -> tuple[NDArray, NDArray]:
        """Rope stretch offsets: sigma_i = S_i z + s0_i(tau), its rate S_i z' + s1_i(tau); (B, 2, 3)
        each, read-only, once per model and drive (``key``: the drive's bytes, if known)."""
        d = np.asarray(drive, float)

        def build():
            s0 = np.repeat(d[:, None, :], 2, axis=1).copy()
            s0[:, :, 0] -= self.slack
            s1 = np.zeros_like(s0)
            s1[:, :, 0] = d[:, None, 1]
            s1[:, :, 1] = 2 * d[:, None, 2]
            return s0, s1

        return self.shared(("stretch", d.tobytes() if key is None else key), build)


class Functional:
    """Linear read-outs ``g = E0 . z + E1 . z' + E2 . z'' + D(tau)`` of B cases, F of them.

    E0, E1, E2 (B, F, nz); D (B, F, 3), polynomial in the segment time (ascending powers). They are
    views of one array side by side, ``packed`` (B, F, 3 nz + 3), so that each operation on a set of
    read-outs is one NumPy operation, not four: settling a tie forms every candidate regime's event
    functions, some twenty operations each (the values are the same, element by element).
    """

    __slots__ = ("packed", "nz")

    def __init__(self, E0: NDArray, E1: NDArray, E2: NDArray, D: NDArray):
        self.packed = np.concatenate((E0, E1, E2, D), axis=2).astype(float, copy=False)
        self.nz = np.shape(E0)[2]

    @classmethod
    def _of(cls, packed: NDArray, nz: int) -> Functional:
        """The read-outs of a packed array (B, F, 3 nz + 3), itself (not a copy)."""
        out = object.__new__(cls)
        out.packed, out.nz = packed, nz
        return out

    @property
    def E0(self) -> NDArray:
        return self.packed[:, :, : self.nz]

    @property
    def E1(self) -> NDArray:
        return self.packed[:, :, self.nz : 2 * self.nz]

    @property
    def E2(self) -> NDArray:
        return self.packed[:, :, 2 * self.nz : 3 * self.nz]

    @property
    def D(self) -> NDArray:
        return self.packed[:, :, 3 * self.nz :]

    @classmethod
    def zeros(cls, B: int, F: int, nz: int) -> Functional:
        return cls._of(np.zeros((B, F, 3 * nz + 3)), nz)

    @classmethod
    def stack(cls, parts: list[Functional]) -> Functional:
        return cls._of(np.concatenate([p.packed for p in parts], axis=1), parts[0].nz)

    def __getitem__(self, sel) -> Functional:
        """Functionals ``sel`` (an index or slice on the F axis)."""
        sel = sel if isinstance(sel, slice | list | np.ndarray) else [sel]
        return Functional._of(self.packed[:, sel], self.nz)

    def rows(self, sel) -> Functional:
        """The same read-outs for the cases ``sel`` of the batch."""
        return Functional._of(self.packed[sel], self.nz)

    def scaled(self, factor) -> Functional:
        """Every read-out times ``factor``: a scalar, (B,) per case or (B, F) per read-out (with
        trailing axes of length 1)."""
        f = np.asarray(factor, float)
        f = f.reshape(f.shape + (1,) * (3 - f.ndim)) if f.ndim else f
        if f.ndim and f.shape[2] != 1:
            raise ValueError(f"a read-out's factor varies along the coordinates: shape {f.shape}")
        return Functional._of(self.packed * f, self.nz)

    def summed(self) -> Functional:
        """The sum of the F read-outs, (B, 1)."""
        return Functional._of(self.packed.sum(axis=1, keepdims=True), self.nz)

    def __add__(self, other: Functional) -> Functional:
        return Functional._of(self.packed + other.packed, self.nz)

    def __neg__(self) -> Functional:
        return self.scaled(-1.0)

    @property
    def F(self) -> int:
        return self.packed.shape[1]


@dataclass(frozen=True)
class EventFunction:
    """The event of one element in one regime: ``min(parts)`` rising through zero ends the regime."""

    element: str
    parts: Functional  # F = 1 (a single function) or 2 (the minimum of two)


@dataclass(frozen=True)
class RegimeSystem:
    """One regime's equations for B cases: ``diag(mass) z'' + C z' + K z = f(tau)``, ``z = T r``."""

    model: CraneModel
    regime: Regime
    mass: NDArray  # (B, nz) diagonal
    K: NDArray  # (B, nz, nz)
    C: NDArray  # (B, nz, nz)
    f: NDArray  # (B, nz, 3)
    T: NDArray  # (B, nz, nr)
    drive: NDArray  # (B, 3)

    @cached_property
    def reduced(self) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """(M_r, C_r, K_r, f_r) = T^T (M, C, K, f) T on the free coordinates r (once per system; the
        matrices once per case and regime in a run: only f_r depends on the drive)."""
        T = self.T
        Tt = np.swapaxes(T, 1, 2)

        def matrices(sel):
            Ts, Tts = T[sel], Tt[sel]
            return Tts @ (self.mass[sel][:, :, None] * Ts), Tts @ self.C[sel] @ Ts, Tts @ self.K[sel] @ Ts

        Mr, Cr, Kr = self.per_case("reduced", matrices)
        return Mr, Cr, Kr, Tt @ self.f

    @cached_property
    def reduced_mass_inverse(self) -> NDArray:
        """M_r^-1 (B, nr, nr) (once per case and regime in a run)."""
        Mr = self.reduced[0]
        return self.per_case("mass inverse", lambda sel: (np.linalg.inv(Mr[sel]),))[0]

    def per_case(self, name: str, compute) -> tuple[NDArray, ...]:
        """``compute(sel)`` for the rows sel of this system, kept per case and regime in the run's
        memo (:class:`CaseMemo`) where there is one."""
        memo = self.model.memo
        if memo is None:
            return compute(np.arange(self.model.B))
        return memo.get((name, self.regime), self.model.root_rows, compute)

    @property
    def damped(self) -> bool:
        return bool(np.any(self.C != 0))

    def project(self, z: NDArray) -> NDArray:
        """r with T r the M-orthogonal projection of z (B, nz) on the regime's subspace."""
        Tt = np.swapaxes(self.T, 1, 2)
        return np.linalg.solve(self.reduced[0], Tt @ (self.mass * z)[..., None])[..., 0]

    # -- read-outs ------------------------------------------------------------------------------
    @cached_property
    def drive_key(self) -> bytes:
        """The drive's bytes: the key of what the model keeps for each drive (:meth:`CraneModel.shared`)."""
        return self.drive.tobytes()

    @cached_property
    def stretch_drive(self) -> tuple[NDArray, NDArray]:
        """The ropes' stretch offsets of this system's drive, s0 and s1 (B, 2, 3) each (see
        :meth:`CraneModel.rope_drive`; once per model and drive: every regime's events and
        read-outs use them)."""
        return self.model.rope_drive(self.drive, self.drive_key)

    def rope_force(self) -> Functional:
        """F_i (B, 2) [N], tension positive; zero while slack (eq. 25; LIFT-OFF-PHYSICS "Ropes").
        (Built once per model, drive and pair of rope states; a read-out is never changed in place.)"""
        taut = self.model.taut(self.regime)
        return self.model.shared(
            ("rope force", taut, self.drive_key),
            lambda: self.rope_potential_force().scaled(np.array(taut, float)[None, :]),
        )

    def rope_potential_force(self) -> Functional:
        """k_i s_i + c_i s_i' (B, 2) [N] whether or not the rope is taut (built once per model and
        drive: every regime's is the same)."""
        md = self.model

        def build():
            S = md.stretch_rows
            s0, s1 = self.stretch_drive
            fs = md.force[:, None, None]
            K, C = md.K[:, :, None], md.C[:, :, None]
            return Functional(fs * K * S, fs * C * S, np.zeros((md.B, 2, md.nz)), fs * (K * s0 + C * s1))

        return md.shared(("rope potential", self.drive_key), build)

    def rope_spring_force(self) -> Functional:
        """k_i s_i (B, 2) [N], the ropes' spring alone, its polynomial written directly (not
        k s + c s' minus c s': no roundoff at 0); once per model and drive."""
        md = self.model

        def build():
            pot = self.rope_potential_force()
            s0, _ = self.stretch_drive
            return Functional(
                pot.E0, np.zeros_like(pot.E1), pot.E2, md.force[:, None, None] * md.K[:, :, None] * s0
            )

        return md.shared(("rope spring", self.drive_key), build)

    def girder_load(self) -> Functional:
        """Downward point loads of the ropes on the girder at the roped carriages (B, 2) [N].

        The rope forces, except in the paper formulation's hold (eq. 21 as printed), where only the
        winding term k u(t) reaches the girder.
        """
        if self.model.ropes_load_girder(self.regime):
            return self.rope_force()
        F = self.rope_force()
        return Functional(np.zeros_like(F.E0), np.zeros_like(F.E1), F.E2, F.D)

    def rope_stretch(self) -> Functional:
        """s_i (B, 2) [m]."""
        md = self.model
        S = md.stretch_rows
        s0, _ = self.stretch_drive
        L = md.length[:, None, None]
        z = np.zeros_like(S)
        return Functional(L * S, z, z.copy(), L * s0)

    def support_reaction(self) -> Functional:
        """Ground reaction on each support (B, 2) [N]; the release model's holding force m g - F1 - F2 twice.

        Rigid supports: from the payload's equations with the closed supports' constraint forces;
        compliant: the spring-dashpot force while in contact.
        """
        md = self.model
        B, n, nz = md.B, md.n, md.nz
        out = Functional.zeros(B, 2, nz)
        F, total = md.shared(
            ("rope force nd", md.taut(self.regime), self.drive_key), self._rope_force_nd
        )  # non-dimensional, and F1 + F2
        weight = Functional.zeros(B, 1, nz)
        weight.D[:, 0, 0] = md.M * md.Omega2
        vertical = weight + (-total)  # m g - F1 - F2 (payload at rest)
        if md.ground == "release":
            if self.regime.hold:
                out = Functional.stack([vertical, vertical])
        elif md.ground == "rigid":
            if md.fixed_payload(self.regime):
                ath = md.payload_arms[:, :, 1]  # (B, 2): d p_i / d theta
                moment = Functional._of(-np.einsum("bi,bik->bk", ath, F.packed)[:, None], F.nz)
                da, db = md.support_arms[:, 0], md.support_arms[:, 1]
                w = 1.0 / (db - da)
                ra = vertical.scaled((db * w)[:, None, None]) + (-moment).scaled(w[:, None, None])
                rb = moment.scaled(w[:, None, None]) + (-vertical).scaled((da * w)[:, None, None])
                out = Functional.stack([ra, rb])
            elif (s := md.pivot(self.regime)) is not None:
                r = vertical
                r.E2[:, 0, n] += md.M
                parts = [r if k == s else Functional.zeros(B, 1, nz) for k in SUPPORTS]
                out = Functional.stack(parts)
        else:
            parts = []
            for s in SUPPORTS:
                parts.append(
                    self.ground_potential_force()[s] if self.regime.contact[s] else Functional.zeros(B, 1, nz)
                )
            return Functional.stack(parts)
        return out.scaled(md.force[:, None, None])

    def _rope_force_nd(self) -> tuple[Functional, Functional]:
        F = self.rope_force().scaled(1.0 / self.model.force[:, None, None])
        return F, F.summed()

    def ground_potential_force(self) -> Functional:
        """Compliant supports' spring-dashpot force k_g delta + c_g delta' (B, 2) [N], contact or not
        (once per model)."""
        md = self.model

        def build():
            G = md.support_rows
            fs = md.force[:, None, None]
            D = np.zeros((md.B, 2, 3))
            D[:, :, 0] = md.Kg[:, None] * md.delta0
            return Functional(
                -fs * md.Kg[:, None, None] * G, -fs * md.Cg[:, None, None] * G, np.zeros_like(G), fs * D
            )

        return md.shared(("ground potential",), build)

    def support_gap(self) -> Functional:
        """Rise of each support point above its rest position (B, 2) [m] (rigid ground: height above
        it; once per model)."""
        md = self.model

        def build():
            G = md.support_rows * md.length[:, None, None]
            z = np.zeros_like(G)
            return Functional(G, z, z, np.zeros((md.B, 2, 3)))

        return md.shared(("support gap",), build)

    def coordinate(self, index: int, derivative: int = 0, scale=1.0) -> Functional:
        """z_index (or its rate) times ``scale`` (B,) as a functional, (B, 1)."""
        md = self.model
        out = Functional.zeros(md.B, 1, md.nz)
        getattr(out, f"E{derivative}")[:, 0, index] = scale
        return out

    def coordinate_block(self, count: int, derivative: int = 0) -> Functional:
        """The first ``count`` coordinates (the girder's modal coordinates q for count = n), (B, count)."""
        md = self.model
        out = Functional.zeros(md.B, count, md.nz)
        getattr(out, f"E{derivative}")[:, np.arange(count), np.arange(count)] = 1.0
        return out

    def carriage_displacement(self, derivative: int = 0) -> Functional:
        """Vertical displacement (or velocity) of every carriage (B, c) [m], up positive (eq. 15)."""
        md = self.model
        c = md.carriage_modes.shape[1]
        out = Functional.zeros(md.B, c, md.nz)
        getattr(out, f"E{derivative}")[:, :, : md.n] = md.length[:, None, None] * md.carriage_modes
        return out

    # -- events ---------------------------------------------------------------------------------
    def events(self) -> list[EventFunction]:
        """Each element's event function in this regime (its rise through 0 ends the regime)."""
        # built once per system: the engine asks for them to solve and to settle ties
        if "_events" not in self.__dict__:
            self.__dict__["_events"] = self._build_events()
        return self.__dict__["_events"]

    def _build_events(self) -> list[EventFunction]:
        md, rg = self.model, self.regime
        out: list[EventFunction] = []
        if md.ground == "release":
            if rg.hold:
                out.append(EventFunction("hold", -self.support_reaction()[0]))
        elif md.ground in ("rigid", "compliant"):
            R = self.support_reaction() if any(rg.contact) else None
            for s, name in zip(SUPPORTS, ("contact_a", "contact_b")):
                # a closed support's reaction is the regime's own; an open one's event is the
                # model's (every regime with the support open has it)
                if rg.contact[s]:
                    out.append(EventFunction(name, -R[s]))
                else:
                    out.append(
                        md.shared(
                            ("open support", s), lambda s=s, name=name: self._open_support_event(s, name)
                        )
                    )
        if md.tension_only:
            key = self.drive_key
            for i, name in zip(ROPES, ("taut_1", "taut_2")):
                # a rope's event depends on its own state alone: a taut rope's is -F_i (F_i = k s + c s'
                # in any regime it is taut in), a slack rope's the drive's
                out.append(
                    md.shared(
                        ("rope event", i, rg.taut[i], key), lambda i=i, name=name: self._rope_event(i, name)
                    )
                )
        return out

    def _open_support_event(self, s: int, name: str) -> EventFunction:
        """An open support's event: rigid ground, its gap falling to 0; compliant, the least of its
        spring's force k_g delta and its spring-dashpot force rising through 0."""
        if self.model.ground == "rigid":
            return EventFunction(name, -self.support_gap()[s])
        pot = self.ground_potential_force()
        spring = Functional(pot.E0, np.zeros_like(pot.E1), pot.E2, pot.D)
        return EventFunction(name, Functional.stack([spring[s], pot[s]]))

    def _rope_event(self, i: int, name: str) -> EventFunction:
        """Rope i's event in this regime (see :meth:`_build_events`)."""
        md = self.model
        if self.regime.taut[i]:
            return EventFunction(name, -self.rope_force()[i])
        pot, spring = self.rope_potential_force(), self.rope_spring_force()
        # without a dashpot both are k s: the same function twice, so the search sees one function
        # and may finish its root by Newton
        damped = (md.C[:, i] > 0)[:, None, None]
        if damped.all() or not damped.any():
            second = pot[i] if damped.all() else spring[i]
        else:
            second = Functional._of(np.where(damped, pot[i].packed, spring[i].packed), md.nz)
        return EventFunction(name, Functional.stack([spring[i], second]))
