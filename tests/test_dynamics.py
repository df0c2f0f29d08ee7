"""Both phases: closed form vs RK4 vs scipy, energy balance, limit cases, symmetry, modal convergence."""

import numpy as np
import pytest

import hoistdyn as hd
from conftest import edit
from hoistdyn.core.phases import weight_balance
from hoistdyn.solvers.ivp import IVPPhaseSolution


def _ivp(phase, z0, v0, t_end, event=None):
    return IVPPhaseSolution(phase, z0, v0, t_end, rtol=1e-12, atol=1e-16, event=event)


@pytest.mark.parametrize("formulation", ["consistent", "paper"])
def test_exact_equals_scipy_solve_ivp(paper, formulation):
    """DOP853 at rtol 1e-12 is an independent integrator; agreement to 1e-8 of the peak values."""
    r = hd.simulate(paper, formulation=formulation)
    tr = r.trajectory
    pre, lift = tr.pretensing, tr.lifting
    n = tr.modes.n
    sol = _ivp(pre.phase, np.zeros(n), np.zeros(n), 5.0, weight_balance(pre.phase, tr.parameters))
    t1 = sol.duration
    assert t1 == pytest.approx(tr.lift_off_time, rel=1e-10)
    tau = np.linspace(0, t1, 50)
    z, _ = pre.states(tau)
    ref = sol.states(tau)[0]
    np.testing.assert_allclose(z, ref, atol=1e-8 * np.abs(ref).max())
    q1, qd1 = sol.states(t1)
    sol2 = _ivp(lift.phase, np.r_[q1[0], 0, 0], np.r_[qd1[0], 0, 0], 3.0)
    tau = np.linspace(0, 3.0, 400)
    z, v = lift.states(tau)
    zr, vr = sol2.states(tau)
    for k in range(n + 2):
        np.testing.assert_allclose(z[:, k], zr[:, k], atol=1e-7 * np.abs(zr[:, k]).max())
        np.testing.assert_allclose(v[:, k], vr[:, k], atol=1e-7 * np.abs(vr[:, k]).max())


SCALARS = [
    "lift_off_time",
    "max_beam_deflection",
    "max_rope_force_sum",
    "phi1",
    "phi2",
    "payload_angle_mean_deg",
]


@pytest.mark.parametrize("formulation", ["consistent", "paper"])
def test_rk4_matches_exact(paper, formulation):
    """RK4 at the paper's 5e-4 s: |omega h| ~ 0.2 for the highest mode, whose phase drifts by
    N (omega h)^5 / 120 ~ 0.016 rad over the N = 6000 steps; that mode carries ~1 % of a carriage
    displacement, so the peaks may differ by ~1e-4 relative: tolerance 2e-4."""
    ex = hd.simulate(paper, formulation=formulation).summary
    rk = hd.simulate(paper, formulation=formulation, solver=hd.RK4(5e-4)).summary
    for k in SCALARS:
        assert rk[k] == pytest.approx(ex[k], rel=2e-4), k
    np.testing.assert_allclose(rk["max_carriage_displacement"], ex["max_carriage_displacement"], rtol=2e-4)


def test_rk4_converges_at_fourth_order(paper):
    """Halving the step cuts the state error at the end of lifting by at least 2^4 = 16 (>= 14 asked).

    (Measured ~43: at these steps part of the error is RK4's h^5 amplitude decay.)"""
    exact = hd.simulate(paper).trajectory
    t = np.array([exact.end_time])
    ref = exact.generalized(t)[0]
    errs = []
    for h in (1e-3, 5e-4):
        tr = hd.simulate(paper, solver=hd.RK4(h)).trajectory
        errs.append(np.abs(tr.generalized(t)[0] - ref).max())
    assert errs[0] / errs[1] > 14


def test_lift_off_balances_the_weight(paper):
    for form in ("consistent", "paper"):
        r = hd.simulate(paper, formulation=form)
        f = r.trajectory.rope_forces(np.array([r.lift_off_time - 1e-12]))[0]
        assert f.sum() == pytest.approx(paper.payload.mass * 9.81, rel=1e-9)


def _energy(traj, t):
    """Kinetic + strain + rope + gravity energy [J] from physical fields (quadrature in x, not eq. 16-17)."""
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
    rope = 0.5 * (traj.rope_forces(t) ** 2 / k).sum(axis=1)
    return kin + strain + rope + case.payload.mass * case.analysis.gravity * py


def test_energy_balance_consistent(paper_result):
    """Work of the hoist, int v0 (F1 + F2) dt, equals the change of the system's energy (no damping)."""
    traj = paper_result.trajectory
    v0, t1 = traj.case.hoist.speed, traj.lift_off_time
    xg, wg = np.polynomial.legendre.leggauss(30)
    checks = [0.5 * t1, t1, t1 + 0.77, t1 + 2.2, traj.end_time]
    for t in checks:
        work = 0.0
        for a, b in ((0.0, min(t, t1)), (t1, t)):  # each phase is smooth: Gauss on 40 panels
            if b > a:
                edges = np.linspace(a, b, 41)
                for lo, hi in zip(edges[:-1], edges[1:]):
                    ts = lo + (hi - lo) * (xg + 1) / 2
                    work += v0 * traj.rope_forces(ts).sum(axis=1) @ (wg * (hi - lo) / 2)
        e = _energy(traj, np.array([t]))[0] - _energy(traj, np.array([0.0]))[0]
        assert e == pytest.approx(work, rel=1e-8), t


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
    data = paper.model_dump(exclude_none=True)
    for c in data["carriage"]:
        c["position"] = lb - c["position"]
    data["payload"]["centre"] = lb - data["payload"]["centre"]
    mir = hd.simulate(hd.case_from_dict(data)).summary
    ref = paper_result.summary
    np.testing.assert_allclose(mir["frequencies_hz"], ref["frequencies_hz"], rtol=1e-12)
    for k in ("lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi1", "phi2"):
        assert mir[k] == pytest.approx(ref[k], rel=1e-7), k
    np.testing.assert_allclose(mir["max_carriage_displacement"], ref["max_carriage_displacement"], rtol=1e-7)
    assert mir["max_beam_deflection_position"] == pytest.approx(
        lb - ref["max_beam_deflection_position"], rel=1e-6
    )
    np.testing.assert_allclose(
        mir["payload_angle_range_deg"], [-a for a in ref["payload_angle_range_deg"][::-1]], rtol=1e-7
    )


def test_convergence_in_modes(paper):
    """3 -> 6 -> 12 modes: D3 and F settle; the second doubling changes less than the first."""
    s = {n: hd.simulate(paper, modes=n).summary for n in (3, 6, 12)}
    for k in ("max_beam_deflection", "max_rope_force_sum", "phi2"):
        d1 = abs(s[6][k] / s[3][k] - 1)
        d2 = abs(s[12][k] / s[6][k] - 1)
        assert d1 < 0.02, (k, d1)
        assert d2 < 0.005, (k, d2)


def test_quasi_static_hoisting_gives_static_loads(paper):
    """A very slow hoist, symmetric payload: the dynamic factors tend to 1 (phi2 - 1 ~ v0 sqrt(k/m)/g ~ 2e-3).

    (With l1 != l2, or carriages placed unsymmetrically on the span, they do not: at lift-off
    the rope forces need not be those of the hanging payload, m g l2 / L and m g l1 / L, so
    the release itself sets the payload rocking.)
    """
    sym = hd.case_from_dict(
        {
            **paper.model_dump(exclude_none=True),
            "carriage": [
                {"position": 7.9, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25}},
                {"position": 11.6, "mass": 2e3, "rope": {"stiffness": 2.5e6, "length": 14.25}},
            ],
            "payload": {"mass": 1e4, "rotary_inertia": 3e4, "centre": 9.75},
        }
    )
    s = hd.simulate(edit(sym, hoist={"speed": 1e-3}), modes=8).summary
    assert s["phi2"] == pytest.approx(1.0, abs=3e-3)
    assert s["phi1"] == pytest.approx(1.0, abs=1e-2)
