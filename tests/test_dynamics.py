"""The engine: closed form vs RK4 vs scipy, energy balance, limit cases, symmetry, modal convergence."""

import numpy as np
import pytest

import hoistdyn as hd
from conftest import edit
from hoistdyn.engine.exact import ExactSolver
from hoistdyn.engine.ivp import IVPSolver
from hoistdyn.results.batch import solve_group
from hoistdyn.results.trajectory import Trajectory

SCALARS = [
    "lift_off_time",
    "max_beam_deflection",
    "max_rope_force_sum",
    "max_bending_moment",
    "total_max_bending_moment",
    "phi1",
    "phi2",
    "payload_angle_mean_deg",
]


def _trajectory(case, solver):
    run, modes = solve_group([case], solver)
    assert run.errors[0] is None, run.errors[0]
    return Trajectory(case, modes, run, 0)


@pytest.mark.parametrize("name", ["paper", "paper-paper-form", "paper-on-ground"])
def test_exact_equals_scipy_solve_ivp(paper, name):
    """DOP853 at rtol 1e-12, with solve_ivp's own event location, is an independent integrator of the
    same regimes: states agree to 1e-7 of their range, event times to 1e-9."""
    case = {
        "paper": paper,
        "paper-paper-form": edit(paper, analysis={"formulation": "paper"}),
        "paper-on-ground": hd.builtin_case("paper-on-ground"),
    }[name]
    ex = _trajectory(case, ExactSolver())
    iv = _trajectory(case, IVPSolver(rtol=1e-12, atol=1e-16, samples_per_period=256))
    assert iv.lift_off_time == pytest.approx(ex.lift_off_time, rel=1e-9)
    assert [r[2] for r in iv.regimes] == [r[2] for r in ex.regimes]
    for (a0, _, _), (b0, _, _) in zip(ex.regimes, iv.regimes):
        assert b0 == pytest.approx(a0, rel=1e-9, abs=1e-12)
    t = np.linspace(0, ex.end_time, 700)
    z, v = ex.generalized(t)
    zr, vr = iv.generalized(t)
    for k in range(z.shape[1]):
        np.testing.assert_allclose(z[:, k], zr[:, k], atol=1e-7 * np.abs(zr[:, k]).max() + 1e-300)
        np.testing.assert_allclose(v[:, k], vr[:, k], atol=1e-7 * np.abs(vr[:, k]).max() + 1e-300)


@pytest.mark.parametrize("name", ["consistent", "paper", "on-ground"])
def test_rk4_matches_exact(paper, name):
    """RK4 at the paper's 5e-4 s: |omega h| ~ 0.2 for the highest mode, whose phase drifts by
    N (omega h)^5 / 120 ~ 0.016 rad over the N = 6000 steps; that mode carries ~1 % of a carriage
    displacement, so the peaks may differ by ~1e-4 relative: tolerance 2e-4."""
    case = {
        "consistent": paper,
        "paper": edit(paper, analysis={"formulation": "paper"}),
        "on-ground": hd.builtin_case("paper-on-ground"),
    }[name]
    ex = hd.simulate(case).summary
    rk = hd.simulate(case, solver=hd.RK4(5e-4)).summary
    for k in SCALARS:
        assert rk[k] == pytest.approx(ex[k], rel=2e-4), k
    np.testing.assert_allclose(rk["max_carriage_displacement"], ex["max_carriage_displacement"], rtol=2e-4)
    np.testing.assert_allclose(rk["support_lift_off_times"], ex["support_lift_off_times"], rtol=1e-5)


def test_rk4_converges_at_fourth_order(paper):
    """Halving the step cuts the largest state error over the run by about 2^4 = 16 (> 14 asked),
    with the lift-off and the supports' opening located inside the step (measured 15.2-15.9)."""
    for case in (paper, hd.builtin_case("paper-on-ground")):
        exact = hd.simulate(case).trajectory
        t = np.linspace(0.05, exact.end_time - 0.05, 400)
        ref = exact.generalized(t)[0]
        errs = []
        for h in (1e-3, 5e-4, 2.5e-4):
            tr = hd.simulate(case, solver=hd.RK4(h)).trajectory
            errs.append(np.abs(tr.generalized(t)[0] - ref).max())
        assert errs[0] / errs[1] > 14 and errs[1] / errs[2] > 14, errs


def test_lift_off_balances_the_weight(paper):
    for form in ("consistent", "paper"):
        r = hd.simulate(paper, formulation=form)
        f = r.trajectory.rope_forces(np.array([r.lift_off_time - 1e-12]))[0]
        assert f.sum() == pytest.approx(paper.payload.mass * 9.81, rel=1e-9)


def test_supports_open_when_their_reaction_vanishes():
    """Paper-on-ground: each support leaves the ground when its reaction reaches 0; at t = 0 the
    reactions are the lever-rule shares m g (x_b - x_c) / (x_b - x_a) and m g (x_c - x_a) / (x_b - x_a)."""
    r = hd.simulate(hd.builtin_case("paper-on-ground"))
    tr, s = r.trajectory, r.summary
    mg = 1e4 * 9.81
    np.testing.assert_allclose(
        tr.support_reactions(np.array([0.0]))[0], [mg * 1.4 / 3.7, mg * 2.3 / 3.7], rtol=1e-12
    )
    ta, tb = s["support_lift_off_times"]
    assert ta < tb == s["lift_off_time"]
    R = tr.support_reactions(np.array([ta - 1e-9, ta + 1e-6, tb - 1e-9]))
    assert R[0, 0] > 0 and R[1, 0] == 0 and R[2, 1] > 0
    assert abs(R[0, 0]) < 1e-9 * mg * 1e3 and abs(R[2, 1]) < 1e-9 * mg * 1e3


def _energy(traj, t):
    """Kinetic + strain + rope + ground + gravity energy [J] from physical fields (quadrature in x)."""
    case, m = traj.case, traj.modes
    lb, rho_a, ei = case.beam.span, case.beam.mass_per_length, case.beam.bending_stiffness
    z, v = traj.generalized(t)
    n = m.n
    nodes = np.concatenate([[0], np.sort(m.carriage_positions), [lb]])
    xg, wg = np.polynomial.legendre.leggauss(80)
    kin = strain = 0.0
    for a, b in zip(nodes[:-1], nodes[1:]):
        x = a + (b - a) * (xg + 1) / 2
        w = wg * (b - a) / 2
        Y, Y2 = m.shape(x), m.shape(x, derivative=2)
        kin = kin + 0.5 * rho_a * ((lb * v[:, :n] @ Y.T) ** 2) @ w
        strain = strain + 0.5 * ei * ((z[:, :n] @ Y2.T / lb) ** 2) @ w
    masses = np.array([c.mass for c in case.carriage])
    yc, vc = traj.carriage_displacement(t)
    kin = kin + 0.5 * (vc**2) @ masses
    py, pv, th, thd = traj.payload_motion(t)
    kin = kin + 0.5 * case.payload.mass * pv**2 + 0.5 * case.payload.rotary_inertia * thd**2
    k = np.array([case.carriage[i].rope.spring_rate for i in case.roped_carriages])
    s = traj.rope_stretch(t)
    taut = traj.rope_forces(t) > 0
    rope = 0.5 * (k * np.where(taut, s, 0.0) ** 2).sum(axis=1)
    ground = 0.0
    if case.ground.kind == "compliant":
        xa, xb = case.ground.supports
        xc = case.payload.centre
        R0 = case.payload.mass * case.analysis.gravity * np.array([xb - xc, xc - xa]) / (xb - xa)
        kg = case.ground.stiffness
        p = py[:, None] + (xc - np.array([xa, xb]))[None, :] * th[:, None]
        d = np.maximum(R0 / kg - p, 0.0)
        ground = 0.5 * kg * (d**2).sum(axis=1)
    return kin + strain + rope + ground + case.payload.mass * case.analysis.gravity * py


def _integral(traj, f, t_end):
    """int_0^t_end f(t) dt by Gauss on 40 panels per regime (each regime is smooth)."""
    xg, wg = np.polynomial.legendre.leggauss(30)
    total = 0.0
    for a, b, _ in traj.regimes:
        b = min(b, t_end)
        if b <= a:
            continue
        edges = np.linspace(a, b, 41)
        for lo, hi in zip(edges[:-1], edges[1:]):
            ts = lo + (hi - lo) * (xg + 1) / 2
            total += f(ts) @ (wg * (hi - lo) / 2)
    return total


def _work(traj):
    return lambda ts: traj.hoist_speed(ts) * traj.rope_forces(ts).sum(axis=1)


@pytest.mark.parametrize("name", ["paper", "paper-on-ground", "ramp-and-slack"])
def test_energy_balance_undamped(paper, name):
    """Work of the hoist, int u'(t) (F1 + F2) dt, equals the change of the system's energy (no damping,
    no impact): 1e-8. The ground supports do no work (their points do not move while they push)."""
    case = {
        "paper": paper,
        "paper-on-ground": hd.builtin_case("paper-on-ground"),
        "ramp-and-slack": hd.builtin_case("paper-on-ground").replace(
            hoist={"acceleration": 0.4, "speed": 0.35},
            carriage=[
                {"position": 2.0, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25, "slack": 0.01}},
                {"position": 5.7, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25}},
            ],
        ),
    }[name]
    traj = hd.simulate(case).trajectory
    assert traj.run.landings[0] == 0
    e0 = _energy(traj, np.array([0.0]))[0]
    t1 = traj.lift_off_time
    for t in [0.5 * t1, t1, t1 + 0.77, t1 + 2.2, traj.end_time]:
        work = _integral(traj, _work(traj), t)
        e = _energy(traj, np.array([t]))[0] - e0
        assert e == pytest.approx(work, rel=1e-8), t


def test_energy_balance_with_damping_and_plastic_landings(paper):
    """Damped girder (modal 2 %), rope dashpots, a compliant damped ground, a hoist fast enough to
    slacken the ropes: work = change of energy + energy dissipated in the dashpots (1e-6)."""
    case = hd.builtin_case("paper-on-ground").replace(
        beam={"damping_ratio": 0.02},
        carriage=[
            {"position": 2.0, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25, "damping": 3e3}},
            {"position": 5.7, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25, "damping": 3e3}},
        ],
        hoist={"speed": 0.5},
    )
    d = case.model_dump(exclude_none=True)
    d["ground"] = {"model": "supports", "supports": [2.0, 5.7], "stiffness": 5e8, "damping": 2e5}
    case = hd.case_from_dict(d)
    traj = hd.simulate(case).trajectory
    lb, rho_a = case.beam.span, case.beam.mass_per_length
    n = traj.modes.n
    w = traj.modes.angular_frequencies
    c = np.array([cr.rope.damping for cr in case.carriage])
    xa, xb = case.ground.supports
    xc, cg = case.payload.centre, case.ground.damping

    def dissipation(ts):
        z, v = traj.generalized(ts)
        beam = rho_a * lb**3 * (2 * 0.02 * w * v[:, :n] ** 2).sum(axis=1)
        dt = 1e-7  # the stretch rate by a central difference within the regime
        rate = (traj.rope_stretch(ts + dt) - traj.rope_stretch(ts - dt)) / (2 * dt)
        taut = traj.rope_forces(ts) > 0
        rope = (c * rate**2 * taut).sum(axis=1)
        _, pv, _, thd = traj.payload_motion(ts)
        pdot = pv[:, None] + (xc - np.array([xa, xb]))[None, :] * thd[:, None]
        contact = traj.support_reactions(ts) > 0
        ground = (cg * pdot**2 * contact).sum(axis=1)
        return beam + rope + ground

    e0 = _energy(traj, np.array([0.0]))[0]
    for t in [traj.lift_off_time, traj.end_time]:
        work = _integral(traj, _work(traj), t)
        lost = _integral(traj, dissipation, t)
        e = _energy(traj, np.array([t]))[0] - e0
        assert e + lost == pytest.approx(work, rel=1e-6), t


def test_rigid_beam_limit(paper):
    """EI -> infinity, symmetric payload: phi2 -> 1 + v0 sqrt((k1 + k2) / m) / g (closed form).

    The error is the beam's compliance relative to the ropes, so it must fall as 1/EI.
    """
    sym = edit(paper, payload={"centre": 3.85}, analysis={"duration": 1.0})
    k, m, g, v0 = 5.0e6, 1.0e4, 9.81, 0.133
    target = 1 + v0 * np.sqrt(k / m) / g
    errs = []
    for factor in (10.0, 100.0, 1000.0):
        case = edit(sym, beam={"second_moment": 9.0e-3 * factor})
        errs.append(abs(hd.simulate(case).summary["phi2"] - target) / target)
    assert errs[2] < 5e-4
    assert errs[1] < errs[0] / 5 and errs[2] < errs[1] / 5
    # and lift-off at the rigid value t1 = m g / ((k1 + k2) v0) to the same order
    t1 = hd.simulate(edit(sym, beam={"second_moment": 9.0}), modes=1).summary["lift_off_time"]
    assert t1 == pytest.approx(m * g / (k * v0), rel=1e-3)


def test_mirror_symmetry(paper, paper_result):
    lb = paper.beam.span
    for case in (paper, hd.builtin_case("paper-on-ground")):
        data = case.model_dump(exclude_none=True)
        for c in data["carriage"]:
            c["position"] = lb - c["position"]
        data["payload"]["centre"] = lb - data["payload"]["centre"]
        if "supports" in data["ground"]:
            data["ground"]["supports"] = [lb - x for x in data["ground"]["supports"][::-1]]
        mir = hd.simulate(hd.case_from_dict(data)).summary
        ref = hd.simulate(case).summary
        np.testing.assert_allclose(mir["frequencies_hz"], ref["frequencies_hz"], rtol=1e-12)
        for k in ("lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi1", "phi2"):
            assert mir[k] == pytest.approx(ref[k], rel=1e-7), k
        np.testing.assert_allclose(
            mir["max_carriage_displacement"], ref["max_carriage_displacement"], rtol=1e-7
        )
        np.testing.assert_allclose(
            mir["support_lift_off_times"], ref["support_lift_off_times"][::-1], rtol=1e-7
        )
        assert mir["max_beam_deflection_position"] == pytest.approx(
            lb - ref["max_beam_deflection_position"], rel=1e-6
        )
        np.testing.assert_allclose(
            mir["payload_angle_range_deg"], [-a for a in ref["payload_angle_range_deg"][::-1]], rtol=1e-7
        )


def test_convergence_in_modes(paper):
    """3 -> 6 -> 12 modes: D3 and F settle; the second doubling changes less than the first."""
    for case in (paper, hd.builtin_case("paper-on-ground")):
        s = {n: hd.simulate(case, modes=n).summary for n in (3, 6, 12)}
        for k in ("max_beam_deflection", "max_rope_force_sum", "phi2"):
            d1 = abs(s[6][k] / s[3][k] - 1)
            d2 = abs(s[12][k] / s[6][k] - 1)
            assert d1 < 0.02, (k, d1)
            assert d2 < 0.005, (k, d2)


def _symmetric(paper, **ground):
    data = {
        **paper.model_dump(exclude_none=True),
        "carriage": [
            {"position": 7.9, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25}},
            {"position": 11.6, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25}},
        ],
        "payload": {"mass": 1e4, "rotary_inertia": 3e4, "centre": 9.75},
    }
    if ground:
        data["ground"] = ground
    return hd.case_from_dict(data)


def test_quasi_static_hoisting_gives_static_loads(paper):
    """A very slow hoist, symmetric payload: the dynamic factors tend to 1 (phi2 - 1 ~ v0 sqrt(k/m)/g ~ 2e-3).

    (With the release model and l1 != l2 they do not: the rope forces at the release are not
    those of the hanging payload, so the release itself sets the payload rocking; the supports
    model lets each side leave the ground by itself, and then they do: see the next test.)
    """
    s = hd.simulate(edit(_symmetric(paper), hoist={"speed": 1e-3}), modes=8).summary
    assert s["phi2"] == pytest.approx(1.0, abs=3e-3)
    assert s["phi1"] == pytest.approx(1.0, abs=1e-2)


def test_slow_hoist_on_supports_gives_static_loads():
    """Paper-on-ground at 1 mm/s: each side leaves the ground by itself, so phi2 -> 1 (asked: <= 1.01),
    although the payload is unsymmetric (the release model gives 1.26 here)."""
    case = hd.builtin_case("paper-on-ground").replace(hoist={"speed": 1e-3})
    s = hd.simulate(case).summary
    assert 1.0 < s["phi2"] <= 1.01
    assert s["phi1"] == pytest.approx(1.0, abs=1e-2)
    d = case.model_dump(exclude_none=True)
    d["ground"] = {"model": "release"}
    assert hd.simulate(hd.case_from_dict(d)).summary["phi2"] > 1.2


def test_symmetric_supports_equal_the_release_model(paper):
    """Supports under the suspension points of a mirror-symmetric crane and payload: both open at t1
    together (a tie settled by the next time derivative), and every result equals the release model's."""
    rel = hd.simulate(_symmetric(paper)).summary
    sup = hd.simulate(_symmetric(paper, model="supports", supports=[7.9, 11.6])).summary
    assert sup["support_lift_off_times"][0] == pytest.approx(sup["support_lift_off_times"][1], rel=1e-12)
    for k in SCALARS + ["max_beam_deflection_position"]:
        assert sup[k] == pytest.approx(rel[k], rel=1e-6, abs=1e-9), k
    np.testing.assert_allclose(sup["max_carriage_displacement"], rel["max_carriage_displacement"], rtol=1e-6)


def test_small_damping_tends_to_undamped():
    """zeta -> 0 (girder and rope dashpots) gives the undamped results; the error falls with zeta."""
    base = hd.builtin_case("paper-on-ground")
    ref = hd.simulate(base).summary
    errs = []
    for z in (1e-3, 1e-5):
        case = base.replace(
            beam={"damping_ratio": z},
            carriage=[
                {
                    "position": 2.0,
                    "mass": 2e3,
                    "rope": {"stiffness": 2.5e6, "length": 14.25, "damping": 1e5 * z},
                },
                {
                    "position": 5.7,
                    "mass": 2e3,
                    "rope": {"stiffness": 2.5e6, "length": 14.25, "damping": 1e5 * z},
                },
            ],
        )
        s = hd.simulate(case).summary
        errs.append(max(abs(s[k] / ref[k] - 1) for k in SCALARS))
    assert errs[1] < 1e-4 and errs[1] < errs[0] / 20


def test_taut_ropes_same_as_linear():
    """Ropes that never go slack: tension-only and linear ropes give the same results (to rounding)."""
    base = hd.builtin_case("paper-on-ground")
    a = hd.simulate(base).summary
    b = hd.simulate(base.replace(analysis={"ropes": "linear"})).summary
    assert a["slack_events"] == 0 and min(a["min_rope_force"]) > 0
    for k in SCALARS:
        assert a[k] == pytest.approx(b[k], rel=1e-12), k


def test_tension_only_ropes_never_push():
    """At 0.6 m/s linear ropes push (min force < 0); tension-only ones go slack instead (force 0)."""
    base = hd.builtin_case("paper-on-ground").replace(hoist={"speed": 0.6})
    lin = hd.simulate(base.replace(analysis={"ropes": "linear"})).summary
    ten = hd.simulate(base).summary
    assert min(lin["min_rope_force"]) < -1e4
    assert ten["min_rope_force"] == [0.0, 0.0] and ten["slack_events"] > 0
    # the read-outs themselves, before the clip at 0 that removes roundoff at the slackening instants
    from hoistdyn.model.regimes import RegimeSystem

    tr = hd.simulate(base).trajectory
    f = tr.read(np.linspace(0, tr.end_time, 20001), RegimeSystem.rope_force)
    assert f.min() >= -1e-9 * f.max()


def test_compliant_ground_tends_to_rigid():
    """A stiffer compliant ground converges to the rigid one; the error falls as 1/k_g."""
    base = hd.builtin_case("paper-on-ground")
    ref = hd.simulate(base).summary
    errs = []
    for kg in (1e9, 1e10, 1e11):
        d = base.model_dump(exclude_none=True)
        d["ground"] = {"model": "supports", "supports": [2.0, 5.7], "stiffness": kg}
        s = hd.simulate(hd.case_from_dict(d)).summary
        errs.append(max(abs(s[k] / ref[k] - 1) for k in ("lift_off_time", "phi1", "phi2")))
    assert errs[2] < 2e-4
    assert errs[1] < errs[0] / 4 and errs[2] < errs[1] / 4


def test_acceleration_and_creep_profiles():
    """The drive: a ramp delays lift-off and lowers phi2; HD3 (creep until lift-off) lifts off at the
    creep speed and then accelerates; the hoist speed u'(t) follows the profile."""
    base = hd.builtin_case("paper-on-ground")
    jump = hd.simulate(base).summary
    ramp = hd.simulate(base.replace(hoist={"acceleration": 0.3})).summary
    assert ramp["lift_off_time"] > jump["lift_off_time"] and ramp["phi2"] < jump["phi2"]
    hd3 = hd.simulate(base.replace(hoist={"acceleration": 0.3, "creep_speed": 0.0133}))
    t1 = hd3.lift_off_time
    v = hd3.trajectory.hoist_speed(np.array([0.01, t1 - 1e-6, t1 + 0.01, t1 + 0.5]))
    np.testing.assert_allclose(v, [0.003, 0.0133, 0.0133 + 0.003, 0.133], rtol=1e-9)
    creep_alone = hd.simulate(base.replace(hoist={"speed": 0.0133, "acceleration": 0.3})).summary
    assert t1 == pytest.approx(creep_alone["lift_off_time"], rel=1e-12)


@pytest.mark.parametrize("name", ["fast_hoist_plastic_landing", "fast_hoist_bouncing_landing"])
def test_energy_balance_with_landings(name):
    """A fast hoist whose slack rope lets the payload come down onto the rigid ground again, landing
    once (plastic) or bouncing some twenty times (restitution 0.6): the kinetic energy the impacts
    take (the engine's impact record, summed over them) closes the balance (1e-6)."""
    from test_lift_off_reference import CASES

    case = hd.loads_case(CASES[name])
    traj = hd.simulate(case).trajectory
    assert traj.run.landings[0] >= (10 if "bouncing" in name else 1) and traj.run.impact_energy[0] > 0
    e0 = _energy(traj, np.array([0.0]))[0]
    t_land = traj.run.first_landing_time[0]
    work = _integral(traj, _work(traj), traj.end_time)
    e = _energy(traj, np.array([traj.end_time]))[0] - e0
    loss = traj.run.impact_energy[0]
    assert e + loss == pytest.approx(work, rel=1e-6)
    # the landing is gentle (0.1 J of 92 kJ), and the balance resolves it: the residual is below 1 %
    assert abs(e + loss - work) < 0.01 * loss
    # before the first landing the undamped balance holds on its own
    w_before = _integral(traj, _work(traj), t_land - 1e-6)
    e_before = _energy(traj, np.array([t_land - 1e-6]))[0] - e0
    assert e_before == pytest.approx(w_before, rel=1e-8)


@pytest.mark.filterwarnings("ignore::hoistdyn.AssumptionWarning")
def test_tension_only_ropes_never_push_in_a_sweep():
    """1,000 sweep cases on the paper-on-ground crane over hoisting speed, rope slack and stiffness:
    no rope force below 0 anywhere (tension-only), while linear ropes push in a good part of them."""
    base = hd.builtin_case("paper-on-ground")
    ranges = {
        "hoist.speed": ("uniform", 0.02, 1.2),
        "carriage[0].rope.slack": ("uniform", 0.0, 0.05),
        "carriage[1].rope.stiffness": ("uniform", 5e5, 1e7),
    }
    df = hd.sample(base, ranges, 1000, seed=11)
    assert df["error"].isna().all()
    assert (df[["min_rope_force_1", "min_rope_force_2"]] >= 0).all().all()
    assert (df["slack_events"] > 0).mean() > 0.3
    lin = hd.sample(
        base.replace(
            analysis={"ropes": "linear"}, carriage=[c.model_dump(exclude_none=True) for c in base.carriage]
        ),
        {k: v for k, v in ranges.items() if "slack" not in k},
        300,
        seed=11,
    )
    assert (lin[["min_rope_force_1", "min_rope_force_2"]].min(axis=1) < 0).mean() > 0.3


def test_an_undamped_slack_rope_has_one_event_function(paper):
    """A slack rope ends its regime when k s (or, with a dashpot, min(k s, k s + c s')) rises
    through 0. Without a dashpot the pair is one function twice, bit for bit, so the root search
    treats it as one function (and may finish the root by Newton) instead of bisecting a pair."""
    from hoistdyn.model.crane import crane_model
    from hoistdyn.model.modes import beam_modes
    from hoistdyn.model.regimes import Regime

    damped = edit(
        paper,
        carriage=[
            {
                **paper.carriage[0].model_dump(exclude_none=True),
                "rope": {"stiffness": 2.5e6, "length": 14.25, "damping": 5e3},
            },
            paper.carriage[1].model_dump(exclude_none=True),
        ],
    )
    md = crane_model([paper, damped], beam_modes(paper))
    drive = np.array([[1.3e-3, 7.1e-3, 2.9e-4]] * 2)  # u / l_b of a ramp: the winding term in k s
    sys = md.system(Regime(False, False, False, False, False), drive)
    for ev in sys.events():
        a, b = ev.parts[0], ev.parts[1]
        same = [
            all(np.array_equal(getattr(a, k)[r], getattr(b, k)[r]) for k in ("E0", "E1", "E2", "D"))
            for r in (0, 1)
        ]
        rope = int(ev.element[-1]) - 1
        assert same == [True, rope == 1], ev.element  # case 2's rope 1 has a dashpot
