"""An independent flexible multibody model of the crane in Exudyn (the paper's Section 7, open source).

Built from the case's physical data only: nothing of the analytical model (modes, Krylov
functions, closed forms) is used. Girder: 2-D ANCF cable elements (``ObjectANCFCable2D`` on
``NodePoint2DSlope1``), pinned left and on a roller right, meshed so that every carriage sits on
a node; carriages: mass points on those nodes; payload: a 2-D rigid body held by the ground until
the rope forces reach its weight, then released; ropes: springs whose unstretched length shortens
at v0 t (default) or, as in the paper's ADAMS model, chains of short ANCF cable segments wound in
at the top. Self-weight of girder, carriages and ropes is excluded, as in the analytical model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import xarray as xr

from ..model.case import Case
from ..results.dataset import carriage_coords

#: density used for the girder's cross-section area when the case gives no area (EA for ANCF)
STEEL_DENSITY = 7850.0


@dataclass(frozen=True)
class MultibodyOptions:
    """Settings of the Exudyn model.

    elements: girder elements (>= 40, more are added so that every carriage is a node);
    step: generalized-alpha step [s]; spectral_radius: generalized-alpha rho_inf (1 = no
    numerical damping); rope: "spring" or "segments" (chain of ANCF cables, ``segment_length``);
    rope_mass_per_length: kg/m for segmented ropes when the case gives no ``rope.mass_per_length``.
    """

    elements: int = 48
    step: float = 1.0e-4
    spectral_radius: float = 0.9
    rope: Literal["spring", "segments"] = "spring"
    segment_length: float = 0.2
    rope_mass_per_length: float = 1.0
    steel_density: float = STEEL_DENSITY
    relative_tolerance: float = 1e-6
    absolute_tolerance: float = 1e-2

    def __post_init__(self):
        if self.elements < 40:
            raise ValueError(f"elements must be at least 40 (got {self.elements})")
        for name in ("step", "segment_length", "rope_mass_per_length", "steel_density"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 (got {getattr(self, name)!r})")
        if not 0 <= self.spectral_radius <= 1:
            raise ValueError(f"spectral_radius must lie in [0, 1] (got {self.spectral_radius!r})")
        if self.rope not in ("spring", "segments"):
            raise ValueError(f"rope must be 'spring' or 'segments' (got {self.rope!r})")


def girder_mesh(case: Case, elements: int) -> np.ndarray:
    """Node positions [m]: about ``elements`` equal elements, every carriage exactly on a node."""
    lb = case.beam.span
    pts = np.unique(np.r_[0.0, lb, [c.position for c in case.carriage]])
    x = [0.0]
    for a, b in zip(pts[:-1], pts[1:]):
        k = max(int(np.ceil((b - a) / (lb / elements) - 1e-9)), 1)
        x.extend(np.linspace(a, b, k + 1)[1:])
    return np.array(x)


def axial_stiffness(case: Case, density: float = STEEL_DENSITY) -> float:
    """EA of the girder from its mass per length and the density of steel (the case has no area)."""
    return case.beam.elastic_modulus * case.beam.mass_per_length / density


@dataclass
class _Girder:
    x: np.ndarray
    nodes: list
    elements: list
    carriage_nodes: list  # case order
    ground_marker: int
    supports: list = field(default_factory=list)


def _exudyn():
    import exudyn as exu
    import exudyn.itemInterface as ii

    return exu, ii


def _add_girder(mbs, case: Case, opt: MultibodyOptions, supports: bool = True) -> _Girder:
    exu, ii = _exudyn()
    x = girder_mesh(case, opt.elements)
    b = case.beam
    nodes = [mbs.AddNode(ii.NodePoint2DSlope1(referenceCoordinates=[xi, 0.0, 1.0, 0.0])) for xi in x]
    ea = axial_stiffness(case, opt.steel_density)
    damping = bending_damping(case, opt) if b.damping_ratio > 0 else 0.0
    elements = [
        mbs.AddObject(
            ii.ObjectANCFCable2D(
                length=float(x1 - x0),
                massPerLength=b.mass_per_length,
                bendingStiffness=b.bending_stiffness,
                axialStiffness=ea,
                bendingDamping=damping,
                nodeNumbers=[n0, n1],
            )
        )
        for x0, x1, n0, n1 in zip(x[:-1], x[1:], nodes[:-1], nodes[1:])
    ]
    cnodes = [nodes[int(np.argmin(np.abs(x - c.position)))] for c in case.carriage]
    for nd, c in zip(cnodes, case.carriage):
        mbs.AddObject(ii.ObjectMassPoint2D(mass=c.mass, nodeNumber=nd))
    ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    gm = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    g = _Girder(x, nodes, elements, cnodes, gm)
    if supports:  # pinned left (x, y), roller right (y)
        g.supports = [_fix(mbs, gm, nodes[0], 0), _fix(mbs, gm, nodes[0], 1), _fix(mbs, gm, nodes[-1], 1)]
    return g


def _fix(mbs, ground_marker: int, node: int, coordinate: int, **kw) -> int:
    _, ii = _exudyn()
    mk = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
    return mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[ground_marker, mk], **kw))


def bending_damping(case: Case, opt: MultibodyOptions) -> float:
    """The ANCF girder's bending damping d (moment d * curvature rate) for the case's damping ratio.

    Material damping of this kind is stiffness-proportional, zeta_j = d omega_j / (2 EI): it is matched
    at the first bending mode (from Exudyn's own eigen solver); higher modes are damped more than the
    analytical model's constant modal ratio.
    """
    f1 = multibody_frequencies(case.replace(beam={"damping_ratio": 0.0}), 1, opt)[0][0]
    return 2.0 * case.beam.damping_ratio * case.beam.bending_stiffness / (2 * np.pi * f1)


def multibody_frequencies(case: Case, n: int, opt: MultibodyOptions | None = None) -> tuple[np.ndarray, int]:
    """First ``n`` bending frequencies [Hz] of girder + carriages by Exudyn's eigen solver.

    Axial modes of the ANCF girder are recognised by their shape (more axial than transverse
    motion) and left out; returns (frequencies, number of axial modes skipped).
    """
    exu, _ = _exudyn()
    opt = opt or MultibodyOptions()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g = _add_girder(mbs, case, opt, supports=False)
    mbs.Assemble()
    idx = [mbs.GetNodeODE2Index(nd) for nd in g.nodes]
    fixed = [idx[0], idx[0] + 1, idx[-1] + 1]
    total = mbs.systemData.ODE2Size()
    free = np.array([i for i in range(total) if i not in fixed])
    want = 2 * n + 8
    while True:
        w2, vecs = mbs.ComputeODE2Eigenvalues(constrainedCoordinates=fixed, numberOfEigenvalues=want)
        full = np.asarray(vecs)
        if full.shape[0] != total:  # eigenvectors on the free coordinates only
            full = np.zeros((total, vecs.shape[1]))
            full[free] = vecs
        ux = full[np.array(idx)]
        uy = full[np.array(idx) + 1]
        bending = np.linalg.norm(uy, axis=0) > np.linalg.norm(ux, axis=0)
        if bending.sum() >= n or want >= len(free):
            break
        want = min(2 * want, len(free))
    f = np.sqrt(np.abs(np.asarray(w2))) / (2 * np.pi)
    keep = np.flatnonzero(bending)[:n]
    return f[keep], int(np.sum(~bending[: keep[-1] + 1]))


def _hermite(x_nodes: np.ndarray, y: np.ndarray, slope: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Deflection between nodes by the cubic Hermite shape of the ANCF element (nodal y and dy/dx)."""
    x = np.asarray(x, float)
    e = np.clip(np.searchsorted(x_nodes, x, side="right") - 1, 0, len(x_nodes) - 2)
    h = x_nodes[e + 1] - x_nodes[e]
    s = (x - x_nodes[e]) / h
    return (
        (2 * s**3 - 3 * s**2 + 1) * y[e]
        + (s**3 - 2 * s**2 + s) * h * slope[e]
        + (-2 * s**3 + 3 * s**2) * y[e + 1]
        + (s**3 - s**2) * h * slope[e + 1]
    )


def static_deflection_multibody(case: Case, x: float, opt: MultibodyOptions | None = None) -> float:
    """|y_s| at ``x`` under the hanging payload's rope forces, by a static solve of the ANCF girder."""
    exu, ii = _exudyn()
    opt = opt or MultibodyOptions()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g = _add_girder(mbs, case, opt)
    l1, l2 = case.arms
    mg = case.payload.mass * case.analysis.gravity
    for i, P in zip(case.roped_carriages, (mg * l2 / (l1 + l2), mg * l1 / (l1 + l2))):
        mk = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=g.carriage_nodes[i]))
        mbs.AddLoad(ii.LoadForceVector(markerNumber=mk, loadVector=[0.0, -P, 0.0]))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.staticSolver.verboseMode = 0
    # tighter tolerances stall on the stiff axial terms (as in the dynamic runs)
    ss.staticSolver.newton.relativeTolerance = opt.relative_tolerance
    ss.staticSolver.newton.absoluteTolerance = opt.absolute_tolerance
    exu.SolveStatic(mbs, ss)
    q = np.array([mbs.GetNodeOutput(nd, exu.OutputVariableType.Coordinates) for nd in g.nodes])
    return abs(float(_hermite(g.x, q[:, 1], q[:, 3] / (1.0 + q[:, 2]), np.array([x]))[0]))


@dataclass
class MultibodyResult:
    """Sampled time histories of the Exudyn run and the summary with the keys of ``hoistdyn run --json``."""

    case: Case
    options: MultibodyOptions
    time: np.ndarray
    lift_off_time: float
    release_time: float
    positions: np.ndarray  # girder nodes [m]
    beam_deflection: np.ndarray  # (time, node)
    beam_slope: np.ndarray  # (time, node), dy/dx
    carriage_velocity: np.ndarray  # (time, carriage)
    rope_force: np.ndarray  # (time, 2), left rope first
    payload_displacement: np.ndarray
    payload_velocity: np.ndarray
    payload_angle: np.ndarray  # rad, clockwise positive
    frequencies_hz: np.ndarray
    axial_modes_skipped: int
    wall_time: float
    support_reaction: np.ndarray | None = None  # (time, 2): ground contact forces (release: holding force)
    summary: dict = field(default_factory=dict)

    @property
    def carriage_displacement(self) -> np.ndarray:
        idx = [int(np.argmin(np.abs(self.positions - c.position))) for c in self.case.carriage]
        return self.beam_deflection[:, idx]

    def to_xarray(self) -> xr.Dataset:
        t1 = self.lift_off_time
        lifting = self.time >= self.release_time
        return xr.Dataset(
            {
                "carriage_displacement": (("time", "carriage"), self.carriage_displacement, {"units": "m"}),
                "carriage_velocity": (("time", "carriage"), self.carriage_velocity, {"units": "m/s"}),
                "beam_deflection": (("time", "position"), self.beam_deflection, {"units": "m"}),
                "rope_force": (("time", "rope"), self.rope_force, {"units": "N"}),
                "rope_force_sum": (("time",), self.rope_force.sum(axis=1), {"units": "N"}),
                "payload_displacement": (("time",), self.payload_displacement, {"units": "m"}),
                "payload_velocity": (("time",), self.payload_velocity, {"units": "m/s"}),
                "payload_angle": (("time",), np.degrees(self.payload_angle), {"units": "deg"}),
            },
            coords={
                "time": ("time", self.time, {"units": "s"}),
                "lifting_time": ("time", np.where(lifting, self.time - t1, np.nan), {"units": "s"}),
                "position": ("position", self.positions, {"units": "m"}),
                **carriage_coords(self.case),
            },
            attrs={"source": "exudyn multibody model", "lift_off_time": t1, "case": self.case.name},
        )


def _add_ropes(mbs, case, opt, g, payload_body, drive):
    """Ropes between carriage nodes and payload suspension points.

    Returns ``forces(t)`` (the current rope forces, for the release check) and
    ``history()`` (sampled rope forces, shape (time, 2), from sensors).
    """
    exu, ii = _exudyn()
    xc = case.payload.centre
    roped = case.roped_carriages
    ropes = [case.carriage[i].rope for i in roped]
    bottoms = [
        mbs.AddMarker(
            ii.MarkerBodyPosition(
                bodyNumber=payload_body, localPosition=[case.carriage[i].position - xc, 0, 0]
            )
        )
        for i in roped
    ]
    if opt.rope == "spring":
        tops = [mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=g.carriage_nodes[i])) for i in roped]
        tension_only = case.analysis.tension_only

        def law(s_, sd_, r):
            """Rope force from stretch and its rate: k s + c s', tension-only unless linear ropes."""
            f = r.spring_rate * s_ + r.damping * sd_
            if tension_only and (s_ <= 0 or f <= 0):
                return 0.0
            return f

        for top, bot, r in zip(tops, bottoms, ropes):
            mbs.AddObject(
                ii.ObjectConnectorSpringDamper(
                    markerNumbers=[top, bot],
                    referenceLength=r.length,
                    stiffness=r.spring_rate,
                    # deltaL = current length - l0; the hoist shortens the unstretched length by u(t)
                    springForceUserFunction=lambda mbs_, t, i, dl, dlt, k_, d_, f_, r=r: law(
                        dl + drive.u(t) - r.slack, dlt + drive.du(t), r
                    ),
                )
            )

        def stretch(a, b, t, r):
            return np.linalg.norm(a - b) - r.length + drive.u(t) - r.slack

        def forces(t):
            out = []
            for top, bot, r in zip(tops, bottoms, ropes):
                a = np.asarray(mbs.GetMarkerOutput(top, exu.OutputVariableType.Position))
                b = np.asarray(mbs.GetMarkerOutput(bot, exu.OutputVariableType.Position))
                va = np.asarray(mbs.GetMarkerOutput(top, exu.OutputVariableType.Velocity))
                vb = np.asarray(mbs.GetMarkerOutput(bot, exu.OutputVariableType.Velocity))
                e = (a - b) / max(np.linalg.norm(a - b), 1e-300)
                out.append(law(stretch(a, b, t, r), float(e @ (va - vb)) + drive.du(t), r))
            return np.array(out)

        pos, vel = exu.OutputVariableType.Position, exu.OutputVariableType.Velocity
        sensors = [
            [
                mbs.AddSensor(ii.SensorMarker(markerNumber=mk, outputVariableType=o, storeInternal=True))
                for mk in pair
                for o in (pos, vel)
            ]
            for pair in zip(tops, bottoms)
        ]

        def history():
            cols = []
            for (sp, sv, bp, bv), r in zip(sensors, ropes):
                a, va = np.asarray(mbs.GetSensorStoredData(sp)), np.asarray(mbs.GetSensorStoredData(sv))
                b, vb = np.asarray(mbs.GetSensorStoredData(bp)), np.asarray(mbs.GetSensorStoredData(bv))
                t = a[:, 0]
                d = a[:, 1:3] - b[:, 1:3]
                length = np.linalg.norm(d, axis=1)
                rate = np.einsum("ij,ij->i", d / length[:, None], va[:, 1:3] - vb[:, 1:3])
                st = length - r.length + drive.u(t) - r.slack
                f = r.spring_rate * st + r.damping * (rate + drive.du(t))
                cols.append(np.where((st > 0) & (f > 0), f, 0.0) if tension_only else f)
            return np.stack(cols, axis=1)

        return forces, history
    last_elements, seg = [], []  # bottom element of each rope and its length
    for i, bot, r in zip(roped, bottoms, ropes):
        xr_ = case.carriage[i].position
        nseg = max(int(np.ceil(r.length / opt.segment_length)), 2)
        ys = np.linspace(0.0, -r.length, nseg + 1)
        rn = [mbs.AddNode(ii.NodePoint2DSlope1(referenceCoordinates=[xr_, y, 0.0, -1.0])) for y in ys]
        ea = r.spring_rate * r.length  # the chain has the rope's spring rate k = EA / l0
        mu = r.mass_per_length or opt.rope_mass_per_length
        ei = ea * 1e-6  # a wire rope is nearly limp; enough bending stiffness to keep the chain regular
        els = [
            mbs.AddObject(
                ii.ObjectANCFCable2D(
                    length=float(r.length / nseg),
                    massPerLength=mu,
                    bendingStiffness=ei,
                    axialStiffness=ea,
                    nodeNumbers=[a, b],
                )
            )
            for a, b in zip(rn[:-1], rn[1:])
        ]
        last_elements.append(els[-1])
        seg.append(float(r.length / nseg))
        car = g.carriage_nodes[i]
        for c in (0, 1):  # rope top follows the carriage; the drum winds in at v0
            m0 = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=car, coordinate=c))
            m1 = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=rn[0], coordinate=c))
            kw = {"offsetUserFunction": lambda mbs_, t, item, off: drive.u(t)} if c == 1 else {}
            mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[m0, m1], **kw))
        mbs.AddObject(
            ii.ObjectJointRevolute2D(
                markerNumbers=[mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=rn[-1])), bot]
            )
        )

    force_local = exu.OutputVariableType.ForceLocal

    def forces(t):
        return np.array(
            [
                float(np.ravel(mbs.GetObjectOutputBody(e, force_local, localPosition=[s, 0, 0]))[0])
                for e, s in zip(last_elements, seg)
            ]
        )

    sensors = [
        mbs.AddSensor(
            ii.SensorBody(
                bodyNumber=e, localPosition=[s, 0, 0], outputVariableType=force_local, storeInternal=True
            )
        )
        for e, s in zip(last_elements, seg)
    ]

    def history():
        return np.stack([np.asarray(mbs.GetSensorStoredData(sn))[:, 1] for sn in sensors], axis=1)

    return forces, history


class _Drive:
    """The hoist profile u(t) for the multibody user functions (written here, not taken from the kernel).

    From rest the speed moves at the acceleration towards the creep speed, then the rated speed
    (jumps without an acceleration); the creep ends at a time or, set once known, at lift-off.
    """

    def __init__(self, case: Case):
        h = case.hoist
        self.v, self.a, self.vc = h.speed, h.acceleration, h.creep_speed
        self.switch = None if h.creep_end in (None, "lift-off") else float(h.creep_end)
        self._key, self._pieces = object(), []

    def pieces(self):
        if self._key != self.switch:
            self._key, self._pieces = self.switch, self._build()
        return self._pieces

    def _build(self):
        targets = [(0.0, self.v)] if self.vc is None else [(0.0, self.vc)]
        if self.vc is not None and self.switch is not None:
            targets.append((self.switch, self.v))
        out, u, v, t = [], 0.0, 0.0, 0.0
        for k, (start, target) in enumerate(targets):
            end = targets[k + 1][0] if k + 1 < len(targets) else np.inf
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

    def _piece(self, t):
        for p in reversed(self.pieces()):
            if t >= p[0]:
                return p
        return self.pieces()[0]

    def u(self, t):
        if np.ndim(t):
            return np.array([self.u(x) for x in np.asarray(t)])
        t0, u0, v0, a0 = self._piece(t)
        return u0 + v0 * (t - t0) + a0 * (t - t0) ** 2 / 2

    def du(self, t):
        if np.ndim(t):
            return np.array([self.du(x) for x in np.asarray(t)])
        t0, _, v0, a0 = self._piece(t)
        return v0 + a0 * (t - t0)


#: penalty stiffness of a rigid ground per support, relative to the ropes' total stiffness
RIGID_GROUND_PENALTY = 4.0e3


def _add_ground(mbs, case: Case, g: _Girder, pn: int, pb: int, l0: float):
    """Compression-only contact at the payload's two supports (rigid: a stiff penalty), x held.

    Returns ``reactions()`` (the current contact forces) and ``history()`` (sampled, (time, 2)).
    """
    exu, ii = _exudyn()
    gr = case.ground
    xc, (xa, xb) = case.payload.centre, gr.supports
    mg = case.payload.mass * case.analysis.gravity
    react0 = np.array([mg * (xb - xc), mg * (xc - xa)]) / (xb - xa)
    k_ropes = sum(case.carriage[i].rope.spring_rate for i in case.roped_carriages)
    if gr.kind == "compliant":
        kc, cc = gr.stiffness, gr.damping or 0.0
    else:  # stiff and, for a plastic landing, critically damped on the payload's mass
        kc = RIGID_GROUND_PENALTY * k_ropes
        cc = 2.0 * np.sqrt(kc * case.payload.mass)
    delta0 = react0 / kc
    _fix(mbs, g.ground_marker, pn, 0)  # ropes vertical: no horizontal motion of the payload
    markers, nodes = [], []
    for x_s in (xa, xb):
        nd = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[x_s, -l0, 0.0]))
        m0 = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=nd))
        m1 = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=pb, localPosition=[x_s - xc, 0.0, 0.0]))
        markers.append(m1)
        nodes.append(nd)

    def law(rise, rate, k):
        d = delta0[k] - rise
        f = kc * d - cc * rate
        return f if (d > 0 and f > 0) else 0.0

    for k, m1 in enumerate(markers):
        m0 = mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=nodes[k]))
        mbs.AddObject(
            ii.ObjectConnectorCartesianSpringDamper(
                markerNumbers=[m0, m1],
                stiffness=[0.0, 0.0, 0.0],
                # the connector's force acts against the displacement of marker 1: return -F to push up
                springForceUserFunction=lambda mbs_, t, i, u, v, k_, d_, off, k=k: [
                    0.0,
                    -law(u[1], v[1], k),
                    0.0,
                ],
            )
        )
    pos, vel = exu.OutputVariableType.Position, exu.OutputVariableType.Velocity
    sensors = [
        [
            mbs.AddSensor(ii.SensorMarker(markerNumber=m1, outputVariableType=o, storeInternal=True))
            for o in (pos, vel)
        ]
        for m1 in markers
    ]

    def reactions():
        out = []
        for k, m1 in enumerate(markers):
            p = np.asarray(mbs.GetMarkerOutput(m1, pos))[1] + l0
            v = np.asarray(mbs.GetMarkerOutput(m1, vel))[1]
            out.append(law(p, v, k))
        return np.array(out)

    def history():
        cols = []
        for k, (sp, sv) in enumerate(sensors):
            p = np.asarray(mbs.GetSensorStoredData(sp))[:, 2] + l0
            v = np.asarray(mbs.GetSensorStoredData(sv))[:, 2]
            d = delta0[k] - p
            f = kc * d - cc * v
            cols.append(np.where((d > 0) & (f > 0), f, 0.0))
        return np.stack(cols, axis=1)

    return reactions, history


def simulate_multibody(
    case: Case, opt: MultibodyOptions | None = None, progress: bool = False
) -> MultibodyResult:
    """Hoisting from rest, the lift-off (release at F1 + F2 = m g, or off two ground supports), then
    ``duration`` of lifting."""
    import time

    exu, ii = _exudyn()
    opt = opt or MultibodyOptions()
    a = case.analysis
    m, g_acc = case.payload.mass, a.gravity
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g = _add_girder(mbs, case, opt)
    l0 = case.carriage[case.roped_carriages[0]].rope.length
    pn = mbs.AddNode(ii.NodeRigidBody2D(referenceCoordinates=[case.payload.centre, -l0, 0.0]))
    pb = mbs.AddObject(ii.ObjectRigidBody2D(mass=m, inertia=case.payload.rotary_inertia, nodeNumber=pn))
    mbs.AddLoad(
        ii.LoadForceVector(
            markerNumber=mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=pn)),
            loadVector=[0.0, -m * g_acc, 0.0],
        )
    )
    drive = _Drive(case)
    release = case.ground.kind == "release"
    if release:
        holds = [_fix(mbs, g.ground_marker, pn, c) for c in range(3)]  # the ground holds x, y, rotation
    else:
        reactions, reaction_history = _add_ground(mbs, case, g, pn, pb, l0)
    forces, rope_history = _add_ropes(mbs, case, opt, g, pb, drive)
    ov = exu.OutputVariableType
    s_nodes = [
        mbs.AddSensor(ii.SensorNode(nodeNumber=nd, outputVariableType=ov.Coordinates, storeInternal=True))
        for nd in g.nodes
    ]
    s_cvel = [
        mbs.AddSensor(ii.SensorNode(nodeNumber=nd, outputVariableType=ov.Velocity, storeInternal=True))
        for nd in g.carriage_nodes
    ]
    s_pay = [
        mbs.AddSensor(ii.SensorNode(nodeNumber=pn, outputVariableType=o, storeInternal=True))
        for o in (ov.Displacement, ov.Velocity, ov.Rotation)
    ]
    state: dict = {"t1": None, "previous": None, "steps": 0}
    weight = m * g_acc
    k_sum = sum(case.carriage[i].rope.spring_rate for i in case.roped_carriages)
    slack = max(case.carriage[i].rope.slack for i in case.roped_carriages)
    # generous bound on the time to lift-off: the slack and 20 times the rigid stretch m g / sum k, wound in
    need = slack + 20 * weight / k_sum
    t_bound, t_probe = 0.0, 1e-3
    while drive.u(t_probe) < need and t_probe < 1e4:
        t_probe *= 1.5
    t_bound = t_probe + 1.0
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=None,
            unit=" sim-s",
            desc="multibody",
            leave=False,
            bar_format="{desc}: {n:.3f} sim-s [{elapsed}]",
        )

    def lifted(t):
        """Whether the ground carries nothing now; t1 interpolated within the last step."""
        if release:
            s = float(forces(t).sum())
            if s >= weight:  # released at the start of this step
                tp, sp = state["previous"] or (t, s)
                state["t1"] = tp + (weight - sp) / (s - sp) * (t - tp) if s > sp else t
                for o in holds:
                    mbs.SetObjectParameter(o, "activeConnector", False)
                return True
            state["previous"] = (t, s)
            return False
        r = reactions()
        if np.all(r <= 0):
            tp, rp = state["previous"] or (t, r)
            last = int(np.argmax(rp))  # the support that let go last
            state["t1"] = tp + rp[last] / (rp[last] - r[last]) * (t - tp) if rp[last] > 0 else t
            return True
        state["previous"] = (t, r)
        return False

    def pre_step(mbs_, t):
        state["steps"] += 1
        if bar is not None and state["steps"] % 200 == 0:
            bar.n = round(t, 3)
            bar.refresh()
        if state["t1"] is None:
            if lifted(t):
                state["release"] = t
                if drive.vc is not None and drive.switch is None:  # HD3: creep until lift-off
                    drive.switch = state["t1"]
            return True
        return t < state["release"] + a.duration - 0.5 * opt.step

    mbs.SetPreStepUserFunction(pre_step)
    mbs.Assemble()
    ss = exu.SimulationSettings()
    t_end = t_bound + a.duration
    ss.timeIntegration.endTime = t_end
    ss.timeIntegration.numberOfSteps = int(np.ceil(t_end / opt.step))
    ss.timeIntegration.newton.relativeTolerance = opt.relative_tolerance
    ss.timeIntegration.newton.absoluteTolerance = opt.absolute_tolerance
    ss.timeIntegration.generalizedAlpha.spectralRadius = opt.spectral_radius
    ss.timeIntegration.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = opt.step
    t0 = time.perf_counter()
    exu.SolveDynamic(mbs, ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    wall = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    if state["t1"] is None:
        raise RuntimeError("the payload did not lift off within the simulated time")
    data = [np.asarray(mbs.GetSensorStoredData(s)) for s in s_nodes]
    t = data[0][:, 0]
    defl = np.stack([d[:, 2] for d in data], axis=1)
    # nodal slope dy/dx = (0 + d sy) / (1 + d sx) from the ANCF slope coordinates
    slope = np.stack([d[:, 4] / (1.0 + d[:, 3]) for d in data], axis=1)
    cvel = np.stack([np.asarray(mbs.GetSensorStoredData(s))[:, 2] for s in s_cvel], axis=1)
    pd, pv, pr = (np.asarray(mbs.GetSensorStoredData(s)) for s in s_pay)
    rope = rope_history()
    if release:
        held = (t < state["release"])[:, None]
        react = np.where(held, np.maximum(weight - rope.sum(axis=1), 0.0)[:, None], 0.0) * np.ones((1, 2))
    else:
        react = reaction_history()
    freqs, skipped = multibody_frequencies(case, a.modes, opt)
    res = MultibodyResult(
        case,
        opt,
        t,
        float(state["t1"]),
        float(state["release"]),
        g.x,
        defl,
        slope,
        cvel,
        rope,
        pd[:, 2],
        pv[:, 2],
        -pr[:, 3],
        freqs,
        skipped,
        wall,  # Exudyn's rotation is counter-clockwise
        react,
    )
    res.summary = multibody_summary(res)
    return res


def _max_deflection(r: MultibodyResult) -> tuple[float, float, int]:
    """D3 over nodes and samples, refined between nodes by the cubic Hermite shape of the ANCF element."""
    absd = np.abs(r.beam_deflection)
    it, ix = np.unravel_index(np.argmax(absd), absd.shape)
    lo, hi = r.positions[max(ix - 1, 0)], r.positions[min(ix + 1, len(r.positions) - 1)]
    xs = np.linspace(lo, hi, 401)
    w = np.abs(_hermite(r.positions, r.beam_deflection[it], r.beam_slope[it], xs))
    k = int(np.argmax(w))
    return float(max(w[k], absd[it, ix])), float(xs[k] if w[k] >= absd[it, ix] else r.positions[ix]), int(it)


def _max_moment(r: MultibodyResult) -> tuple[float, float, float]:
    """Largest |M| = EI |w''| over nodes and samples, and where and when.

    w'' at each end of an element from its cubic Hermite shape (nodal deflections and slopes, as the
    ANCF cable element interpolates), averaged where two elements meet: the elements' own bending.
    """
    x, w, th = r.positions, r.beam_deflection, r.beam_slope
    h = np.diff(x)
    left = (-6 * w[:, :-1] - 4 * h * th[:, :-1] + 6 * w[:, 1:] - 2 * h * th[:, 1:]) / h**2
    right = (6 * w[:, :-1] + 2 * h * th[:, :-1] - 6 * w[:, 1:] + 4 * h * th[:, 1:]) / h**2
    curv = np.zeros_like(w)
    curv[:, :-1] += left
    curv[:, 1:] += right
    curv[:, 1:-1] /= 2
    M = np.abs(r.case.beam.bending_stiffness * curv)
    it, ix = np.unravel_index(np.argmax(M), M.shape)
    return float(M[it, ix]), float(x[ix]), float(r.time[it])


def multibody_summary(r: MultibodyResult) -> dict:
    """The quantities of ``hoistdyn run --json`` from the sampled multibody histories (same definitions)."""
    case = r.case
    t, t1 = r.time, r.lift_off_time
    lifting = t >= r.release_time
    yc = r.carriage_displacement
    at = [float(np.interp(t1, t, yc[:, i])) for i in range(yc.shape[1])]
    vt = [float(np.interp(t1, t, r.carriage_velocity[:, i])) for i in range(yc.shape[1])]
    d3, x3, it = _max_deflection(r)
    ys = static_deflection_multibody(case, x3, r.options)
    fsum = r.rope_force.sum(axis=1)  # over the whole time, as the analytical model's
    weight = case.payload.mass * case.analysis.gravity
    after = t >= t1
    R = r.support_reaction if r.support_reaction is not None else np.zeros((len(t), 2))
    opened = []
    for k in range(2):
        if case.ground.kind == "release":
            opened.append(t1)
            continue
        z = np.flatnonzero(R[:, k] <= 0)
        if not len(z):
            opened.append(float("nan"))
            continue
        i = z[0]  # interpolated within the last step, as t1
        opened.append(
            float(t[i - 1] + R[i - 1, k] / (R[i - 1, k] - R[i, k]) * (t[i] - t[i - 1])) if i else float(t[i])
        )
    taut = r.rope_force > 0
    contact = R > 0
    ang = r.payload_angle[lifting]
    tl = t[lifting]
    return {
        "case": case.name,
        "model": f"exudyn {r.options.rope} ropes, {len(r.positions) - 1} girder elements, "
        f"h = {r.options.step:g} s",
        "frequencies_hz": r.frequencies_hz.tolist(),
        "lift_off_time": t1,
        "carriage_displacement_at_lift_off": at,
        "carriage_velocity_at_lift_off": vt,
        "max_carriage_displacement": np.abs(yc).max(axis=0).tolist(),
        "max_beam_deflection": d3,
        "max_beam_deflection_position": x3,
        "max_beam_deflection_time": float(t[it]),
        "static_deflection": ys,
        **dict(
            zip(
                ("max_bending_moment", "max_bending_moment_position", "max_bending_moment_time"),
                _max_moment(r),
            )
        ),
        "max_rope_force_sum": float(fsum.max()),
        "max_rope_force": r.rope_force.max(axis=0).tolist(),
        "min_rope_force": r.rope_force[after].min(axis=0).tolist(),
        "support_lift_off_times": opened,
        "max_support_reaction": float(R.max()),
        "slack_events": int(np.sum(taut[:-1] & ~taut[1:])),
        "landings": int(np.sum(~contact[:-1] & contact[1:] & after[1:, None])),
        "phi1": d3 / ys,
        "phi2": float(fsum.max()) / weight,
        "payload_velocity_range": [
            float(r.payload_velocity[lifting].min()),
            float(r.payload_velocity[lifting].max()),
        ],
        "payload_angle_range_deg": np.degrees([ang.min(), ang.max()]).tolist(),
        "payload_angle_mean_deg": float(np.degrees(np.trapezoid(ang, tl) / (tl[-1] - tl[0]))),
        "wall_time_s": r.wall_time,
    }
