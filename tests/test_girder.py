"""Issue 10: the girder's bending moment and stress (hoistdyn.results.girder), against closed forms and limits.

The dynamic moment is checked against the independent force-summation moment of
tests/lift_off_reference.py (test_lift_off_reference.py) and against RK4 (test_dynamics.py).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
from conftest import edit
from hoistdyn.model.case import CaseError
from hoistdyn.model.modes import beam_modes
from hoistdyn.model.statics import largest_static_moment, point_load_moment
from hoistdyn.results.girder import field_shapes, moment_field


def _unit_load_response(case, n):
    modes = beam_modes(case, n)
    L = case.beam.span
    roped = list(case.roped_carriages)
    # q_j of the n modes under a unit downward load at each roped carriage (static, eq. 15-16)
    w = -modes.at_carriages[roped] / (modes.angular_frequencies**2 * case.beam.mass_per_length * L**2)
    return modes, w


@pytest.mark.parametrize("n", [3, 6, 12])
def test_moment_field_is_exact_in_statics_whatever_the_modes(paper, n):
    """With the static correction, the field of the n modes' static response to a point load is the
    closed-form moment P x (L - a) / L (to roundoff); the modes alone are far off with few modes."""
    modes, w = _unit_load_response(paper, n)
    field, _ = moment_field(modes, paper)
    x = np.linspace(0, paper.beam.span, 1001)
    Z = field(x)[0]
    for i, a in enumerate(modes.carriage_positions[list(paper.roped_carriages)]):
        exact = point_load_moment(paper.beam.span, [a], [1.0], x)[0]
        modal = Z[:, :n] @ w[i]
        np.testing.assert_allclose(modal + Z[:, n + i], exact, rtol=0, atol=1e-12 * exact.max())
        if n == 3:
            assert np.abs(modal - exact).max() > 0.1 * exact.max()  # what the correction is for


def test_the_modes_alone_converge_to_the_closed_form_moment(paper):
    """The correction's other half: sum_j EI y_j'' q_j tends to the closed form as modes are added
    (slowly, like 1/n for a point load), and the deflection much faster; this checks w's scale."""
    x = np.linspace(0, paper.beam.span, 1001)
    errs = []
    for n in (6, 12, 24):
        modes, w = _unit_load_response(paper, n)
        field, _ = moment_field(modes, paper)
        a = modes.carriage_positions[paper.roped_carriages[0]]
        exact = point_load_moment(paper.beam.span, [a], [1.0], x)[0]
        errs.append(np.abs(field(x)[0][:, :n] @ w[0] - exact).max() / exact.max())
        y = field_shapes(modes)[0](x)[0] @ w[0]
        from hoistdyn.model.statics import point_load_deflection

        yc = point_load_deflection(paper.beam.span, paper.beam.bending_stiffness, [a], [1.0], x)[0]
        assert np.abs(y - yc).max() < 2e-3 * np.abs(yc).max()
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.01


def test_field_derivatives_and_norms(paper):
    """The x-derivatives the peak search uses are those of the field (central differences), and its
    sup norms bound the field and its curvature on a fine grid."""
    modes = beam_modes(paper, 4)
    field, norms = moment_field(modes, paper)
    x = np.linspace(0.3, 19.2, 50)
    x = x[np.min(np.abs(x[:, None] - modes.carriage_positions[None, :]), axis=1) > 0.01]
    h = 1e-4
    f0, f1, f2 = field(x, (0, 1, 2))
    fp, fm = field(x + h)[0], field(x - h)[0]
    np.testing.assert_allclose(f1, (fp - fm) / (2 * h), rtol=1e-6, atol=1e-9 * np.abs(f0).max())
    np.testing.assert_allclose(f2, (fp - 2 * f0 + fm) / h**2, rtol=1e-4, atol=1e-5 * np.abs(f2).max())
    # every sup norm k = 0..4, of the moment field and of the deflection shapes, bounds a fine
    # sample (with both one-sided values at the carriages, where the odd derivatives jump)
    a = modes.carriage_positions
    g = np.union1d(np.linspace(0, paper.beam.span, 20001), np.r_[a, a - 1e-9])
    shapes, dnorms = field_shapes(modes)
    for fn, bound in ((field, norms), (shapes, dnorms)):
        for k, (G, n) in enumerate(zip(fn(g, (0, 1, 2, 3, 4)), bound)):
            assert np.all(np.abs(G).max(axis=0) <= n * (1 + 1e-9) + 1e-300), k


@settings(max_examples=200, deadline=None)
@given(
    span=st.floats(1.0, 60.0),
    a=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=4),
    P=st.lists(st.floats(0.0, 1e6), min_size=4, max_size=4),
    q=st.one_of(st.just(0.0), st.floats(1.0, 1e5)),
)
def test_largest_static_moment_is_the_maximum(span, a, P, q):
    pos = np.array(a) * span
    loads = np.array(P[: len(a)])
    x = np.union1d(np.linspace(0, span, 20001), pos)
    M = point_load_moment(span, pos, loads, x)[0] + q * x * (span - x) / 2
    got = largest_static_moment(span, pos, loads, q)
    assert got == pytest.approx(M.max(), rel=1e-8, abs=1e-9 * (M.max() + 1.0))
    assert got >= M.max() * (1 - 1e-12)


def test_summary_moments_and_stress(paper_result, paper):
    s = paper_result.summary
    g = paper.analysis.gravity
    # the hanging payload: its rope shares at the carriages, largest at the right rope (x = 5.7 m)
    F1, F2 = paper.payload.mass * g * np.array([1.4, 2.3]) / 3.7
    L = paper.beam.span
    M57 = F1 * 2.0 * (L - 5.7) / L + F2 * 5.7 * (L - 5.7) / L
    assert s["static_bending_moment"] == pytest.approx(M57, rel=1e-12)
    q = paper.beam.mass_per_length * g
    sw = point_load_moment(L, [2.0, 5.7], [2e3 * g] * 2, np.array([5.7]))[0][0] + q * 5.7 * (L - 5.7) / 2
    assert s["self_weight_bending_moment"] >= sw
    # the dynamic peak is under a carriage, above the static one by about the hoist load's phi2
    assert s["max_bending_moment_position"] == pytest.approx(5.7)
    assert 1.0 < s["max_bending_moment"] / s["static_bending_moment"] < 1.1 * s["phi1"]
    # with the self-weight: at least the larger of each alone, at most their sum
    assert s["total_max_bending_moment"] <= s["max_bending_moment"] + s["self_weight_bending_moment"] + 1e-6
    assert s["total_max_bending_moment"] >= max(s["max_bending_moment"], s["self_weight_bending_moment"])
    assert s["max_bending_stress"] is None  # the paper gives I only
    W = 1.5e-3
    st_ = hd.simulate(edit(paper, beam={"section_modulus": W})).summary
    assert st_["max_bending_stress"] == pytest.approx(s["total_max_bending_moment"] / W, rel=1e-12)


def test_box_section_gives_its_section_modulus(paper):
    sec = {"h": 1.0, "h1": 0.01, "h2": 0.01, "h3": 0.02, "h4": 0.016, "b": 0.5}
    c = edit(paper, beam={"second_moment": None, "section": sec})
    Ibox = ((0.02) * 1.0**3 + (0.02**3 + 0.016**3) * 0.5) / 12 + 0.5 * 0.036 * 0.25
    assert c.beam.section.second_moment == pytest.approx(Ibox)
    assert c.beam.elastic_section_modulus == pytest.approx(Ibox / (0.5 + 0.01))
    with pytest.raises(CaseError, match="beam.section_modulus only with beam.second_moment"):
        edit(paper, beam={"second_moment": None, "section": sec, "section_modulus": 0.01})
    with pytest.raises(CaseError, match="section_modulus"):
        edit(paper, beam={"section_modulus": -1.0})


def test_moment_with_damping_and_paper_formulation_is_finite(paper):
    """The paper formulation's hold (eq. 21: only k u(t) reaches the girder) and a damped girder."""
    for c in (
        edit(paper, analysis={"formulation": "paper"}),
        edit(paper, beam={"damping_ratio": 0.03}),
    ):
        s = hd.simulate(c).summary
        assert np.isfinite(s["max_bending_moment"]) and s["max_bending_moment"] > s["static_bending_moment"]


@settings(max_examples=100, deadline=None)
@given(
    span=st.floats(1.0, 60.0),
    a=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=3),
    P=st.lists(st.lists(st.floats(0.0, 1e6), min_size=3, max_size=3), min_size=1, max_size=4),
)
def test_point_load_peak_is_the_largest_static_moment(span, a, P):
    from hoistdyn.model.statics import point_load_peak

    pos = np.array(a) * span
    loads = np.array(P)[:, : len(a)]
    got = point_load_peak(span, pos, loads)
    for row, g in zip(loads, got):
        assert g == pytest.approx(largest_static_moment(span, pos, row), rel=1e-12, abs=1e-6)


def test_a_sweep_over_gravity_takes_each_rows_self_weight(paper):
    """Gravity is part of the batch key: each row's self-weight (deflection and moment) is its own,
    as in a single run (a shared batch used the first row's gravity for the totals)."""
    df = hd.sweep(paper, {"analysis.gravity": [9.81, 1.62]})
    ratio = df["self_weight_bending_moment"].iloc[1] / df["self_weight_bending_moment"].iloc[0]
    assert ratio == pytest.approx(1.62 / 9.81, rel=1e-12)
    moon = hd.simulate(paper.replace(analysis={"gravity": 1.62})).summary
    for key in ("total_max_beam_deflection", "total_max_bending_moment"):
        assert df[key].iloc[1] == pytest.approx(moon[key], rel=1e-9), key


@settings(max_examples=30, deadline=None)
@given(
    span=st.floats(5.0, 40.0),
    a1=st.floats(0.02, 0.45),
    a2=st.floats(0.55, 0.98),
    m=st.floats(100.0, 20000.0),
    rho_a=st.floats(50.0, 2000.0),
)
def test_self_weight_pieces_equal_the_closed_forms(span, a1, a2, m, rho_a):
    """The self-weight moment and deflection as piecewise polynomials (PPoly, built once per
    search) equal the closed forms at every x, the carriages included: M = sum P g(x, a) +
    q x (L - x) / 2 and its shear, w and w' of the beam formulas, w'' = M / EI, w''' = M' / EI."""
    from hoistdyn.model.statics import self_weight_deflection, self_weight_moment, self_weight_slope

    pos = [round(a1 * span, 6), round(a2 * span, 6)]
    rope = {"stiffness": 2e6, "length": 10.0}
    carriages = [{"position": p, "mass": m, "rope": rope} for p in pos]
    case = hd.builtin_case("paper").replace(
        beam={"span": span, "mass": rho_a * span}, carriage=carriages, payload={"centre": sum(pos) / 2}
    )
    g, L, ei = case.analysis.gravity, span, case.beam.bending_stiffness
    q = case.beam.mass_per_length * g
    x = np.union1d(np.linspace(0.0, L, 301), pos)
    M, V = point_load_moment(L, pos, [m * g] * len(pos), x)
    M, V = M + q * x * (L - x) / 2, V + q * (L - 2 * x) / 2
    w, w1 = self_weight_slope(case, x)
    Ms, ws = self_weight_moment(case), self_weight_deflection(case)
    off = ~np.isin(x, pos)  # (the shear jumps at a load: compared off the loads)
    for got, ref in ((Ms[0](x), M), (Ms[1](x)[off], V[off]), (ws[0](x), w), (ws[1](x), w1)):
        assert np.all(np.abs(got - ref) <= 1e-13 * np.abs(ref).max())
    assert np.all(np.abs(ws[2](x) - M / ei) <= 1e-13 * np.abs(M / ei).max())
    assert np.all(np.abs(Ms[2](x) + q) <= 1e-13 * q)
    assert np.all(np.abs(ws[0].derivative(3)(x)[off] - V[off] / ei) <= 1e-12 * np.abs(V / ei).max())
