"""Girder fatigue (FATIGUE.md): the counting, the EN 13001-3-1 numbers, the study and its inputs.

Checked against things outside the code under test: a rainflow count written here from ASTM E1049-85
(and the standard's own example), numbers worked out by hand, the closed-form static moment of a
near-static lift, a count of the same run's M(x, t) as ``hoistdyn run --out`` writes it, and dense
sampling of the closed form.
"""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from html.parser import HTMLParser

import numpy as np
import pytest
import rainflow
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
from hoistdyn.model.statics import hanging_rope_forces, point_load_moment
from hoistdyn.studies import fatigue_codes as fc
from hoistdyn.studies.fatigue import count_cycles, fatigue, lift_cases

X = 4.875  # a quarter of the span: a point of the stored fields (19.5 m / 80 * 20)


def _case(**fatigue_table) -> hd.Case:
    base = hd.builtin_case("paper-fatigue")
    table = base.fatigue.model_dump(exclude_none=True, by_alias=False)
    if "class" in fatigue_table or fatigue_table.get("lifts") is not None:
        table.pop("lift_class", None)  # the duty given anew
    table.update(fatigue_table)
    table = {k: v for k, v in table.items() if v is not None}
    data = base.model_dump(exclude_none=True)
    data["fatigue"] = table
    return hd.case_from_dict(data)


def _quiet(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fatigue(case)


# --- counting ------------------------------------------------------------------------------------


def astm_rainflow(series) -> list[tuple[float, float]]:
    """ASTM E1049-85 5.4.4 (three-point rainflow), written here from the standard's text: the
    (range, count) of each cycle, residual ranges counted as half cycles."""
    s = np.asarray(series, float)
    # the reversals (turning points)
    rev = [s[0]]
    for v in s[1:]:
        if v == rev[-1]:
            continue
        if len(rev) >= 2 and (rev[-1] - rev[-2]) * (v - rev[-1]) > 0:
            rev[-1] = v  # still rising (or falling)
        else:
            rev.append(v)
    out, stack = [], []
    for v in rev:
        stack.append(v)
        while len(stack) >= 3:
            x, y = abs(stack[-1] - stack[-2]), abs(stack[-2] - stack[-3])
            if x < y:
                break
            if len(stack) == 3:  # Y contains the starting point: a half cycle, drop the start
                out.append((y, 0.5))
                stack.pop(0)
            else:
                out.append((y, 1.0))
                last = stack.pop()
                stack.pop()
                stack.pop()
                stack.append(last)
    out += [(abs(b - a), 0.5) for a, b in zip(stack, stack[1:])]
    return out


def _binned(cycles) -> dict:
    d: dict = {}
    for r, n in cycles:
        d[round(r, 9)] = d.get(round(r, 9), 0.0) + n
    return d


def test_the_standards_example_by_the_library_and_by_hand():
    """ASTM E1049-85 Fig. 6 (as its 5.4.4 works it out): ranges 3, 4, 6, 8, 9 counted 0.5, 1.5,
    0.5, 1, 0.5."""
    series = [-2, 1, -3, 5, -1, 3, -4, 4, -2]
    expected = {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}
    assert _binned(rainflow.count_cycles(series)) == expected
    assert _binned(astm_rainflow(series)) == expected


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-(10**6), 10**6).map(lambda i: 100.0 * i), min_size=2, max_size=60))  # Pa
def test_count_cycles_is_astm_e1049_between_unloaded_ends(values):
    """hoistdyn's count of a lift (the library between two unloaded instants) against the count
    written here, on random histories."""
    ours = count_cycles(np.array(values))
    ref = astm_rainflow([0.0, *values, 0.0])
    top = max([r for r, _ in ref], default=0.0)
    ref = [(r, n) for r, n in ref if r > 1e-6 * top]
    a = np.array(sorted(zip(ours[:, 0], ours[:, 2]))).reshape(-1, 2)
    b = np.array(sorted(ref)).reshape(-1, 2)
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-6)


def test_turning_points_are_the_extrema_of_the_closed_form():
    """The refined turning points of a lift equal dense sampling's extrema (2e6 points, 1.6 us
    apart: the samples' own error is below 1e-10 of the moment)."""
    from hoistdyn.results.reversals import moment_turning_points

    r = hd.simulate(hd.builtin_case("paper-fatigue"))
    tr = r.trajectory
    ((t, m),), _ = moment_turning_points(tr, [X])
    fine = np.linspace(0, tr.end_time, 2_000_001)
    M = tr.bending_moment([X], fine)[:, 0]
    scale = np.abs(M).max()
    for ti, mi in zip(t[1:-1], m[1:-1]):
        near = np.abs(fine - ti) <= 3e-3
        ref = M[near].max() if mi >= M[near].mean() else M[near].min()
        assert abs(mi - ref) <= 1e-10 * scale
    # and no extremum of the dense samples is missed: every sampled reversal is one of ours
    d = np.sign(np.diff(M))
    turns = np.flatnonzero(d[1:] * d[:-1] < 0) + 1
    big = turns[np.abs(M[turns] - np.roll(M, 1)[turns]) >= 0]
    assert len(t) - 2 == len(big)


def test_turning_points_are_stationary_to_roundoff():
    """Between samples a turning point is where dM/dt = 0: Newton on the closed form's dM/dt puts it
    there to roundoff (10 bisections alone would leave |dM/dt| ~ 1e-4 of its largest); a kink (a
    regime change) is a sample and keeps its slope. The first and last instants close the history."""
    from hoistdyn.results.reversals import moment_turning_points

    tr = hd.simulate(hd.builtin_case("paper-fatigue")).trajectory
    ((t, m),), (ts, _) = moment_turning_points(tr, [X])
    rate = tr.bending_moment_rates([X], ts, (1,))[0][:, 0]
    # the history starts and ends with the lift's first and last instants
    assert t[0] == 0.0 and t[-1] == ts[-1] == tr.end_time
    ends = tr.bending_moment([X], np.array([0.0, tr.end_time]))[:, 0]
    np.testing.assert_allclose([m[0], m[-1]], ends, rtol=1e-12, atol=1e-9 * np.abs(m).max())
    inner = t[1:-1][~np.isin(t[1:-1], ts)]
    assert len(inner) > 20
    d1 = tr.bending_moment_rates([X], inner, (1,))[0][:, 0]
    assert np.abs(d1).max() <= 1e-9 * np.abs(rate).max()


class _SharpTurns:
    """A moment history M(t) = -ln cosh(k (t - c)) / k at two positions (k = 200 and 400 per s):
    one maximum, M(c) = 0, where dM/dt = -tanh(k (t - c)) turns within a small part of a sample
    interval, as when a rope snaps taut. Duck-typed as the Trajectory the turning points read."""

    end_time = 1.0
    regimes = [(0.0, None, None)]
    centre = 0.537  # inside the sample interval [0.5, 0.6], 0.013 s from its middle
    k = np.array([200.0, 400.0])

    def search_step(self):
        return 0.1

    def _z(self, x, t):
        return np.asarray(t, float)[:, None] * np.ones(len(x)) - self.centre

    def bending_moment(self, x, t):
        z = self._z(x, t)
        return -np.logaddexp(self.k * z, -self.k * z) / self.k + np.log(2) / self.k

    def bending_moment_rates(self, x, t, orders):
        z = self._z(x, t)
        rates = {0: self.bending_moment(x, t), 1: -np.tanh(self.k * z), 2: -self.k / np.cosh(self.k * z) ** 2}
        return tuple(rates[o] for o in orders)


def test_a_turn_sharper_than_a_sample_is_found_by_the_safeguard():
    """Newton from the bracket's middle leaves it when dM/dt turns within a fraction of a sample (a
    step to 0.32 s and to -20 s here, from 0.55 s): the step must be refused and the bracket
    bisected until Newton converges. The maximum is then at t = c exactly, M = 0 (closed form), and
    the history is the first instant, the maximum and the last instant."""
    from hoistdyn.results.reversals import moment_turning_points

    sharp = _SharpTurns()
    out, (ts, _) = moment_turning_points(sharp, [1.0, 2.0])
    np.testing.assert_allclose(ts, np.linspace(0.0, 1.0, 11), rtol=0, atol=1e-15)
    for (t, m), k in zip(out, sharp.k):
        assert len(t) == 3 and t[0] == 0.0 and t[-1] == 1.0
        assert t[1] == pytest.approx(sharp.centre, abs=1e-12), k
        assert m[1] == pytest.approx(0.0, abs=1e-12), k
        ends = -np.log(np.cosh(k * (np.array([0.0, 1.0]) - sharp.centre))) / k
        np.testing.assert_allclose([m[0], m[-1]], ends, rtol=1e-12)


def test_turning_points_up_to_an_end_are_those_of_the_whole_lift_before_it():
    """moment_turning_points(..., end): the turning points before `end` are the whole lift's, the
    last point is the moment at `end` (the history is cut there), and an end past the run's is
    the run's own."""
    from hoistdyn.results.reversals import moment_turning_points

    tr = hd.simulate(hd.builtin_case("paper-fatigue")).trajectory
    ((t, m),), _ = moment_turning_points(tr, [X])
    cut = 0.5 * tr.end_time
    ((tc, mc),), (ts, _) = moment_turning_points(tr, [X], end=cut)
    assert ts[-1] == cut and tc[-1] == cut
    assert mc[-1] == pytest.approx(tr.bending_moment([X], np.array([cut]))[0, 0], rel=1e-12)
    inner = (t > 0) & (t < cut - 0.05)  # (away from the cut, where a last extremum may end)
    np.testing.assert_allclose(tc[: inner.sum() + 1], t[: inner.sum() + 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(mc[: inner.sum() + 1], m[: inner.sum() + 1], rtol=1e-12)
    ((tl, ml),), _ = moment_turning_points(tr, [X], end=10 * tr.end_time)
    np.testing.assert_array_equal(tl, t)
    np.testing.assert_array_equal(ml, m)


# --- the EN 13001-3-1 numbers by hand -------------------------------------------------------------


def test_stress_history_parameter_and_limit_range_by_hand():
    """Two ranges, 100 MPa 1e5 times and 50 MPa 1e6 times, m = 3, Δσ_c = 71 MPa, γ_mf = 1.1:
    N_t = 1.1e6, ν = 0.55, k_m = (1e5 + 1e6 / 8) / 1.1e6 = 0.204545..., s_m = 0.1125 (S4),
    Δσ_Rd = 71 / (1.1 * 0.1125^(1/3)) = 133.705 MPa, D = (1e5 (110/71)^3 + 1e6 (55/71)^3) / 2e6."""
    h = fc.stress_history([100e6, 50e6], [1e5, 1e6], 3)
    assert h["max_stress_range"] == 100e6 and h["total_cycles"] == 1.1e6
    assert h["nu"] == pytest.approx(0.55, rel=1e-15)
    assert h["k_m"] == pytest.approx(2.25e5 / 1.1e6, rel=1e-15)
    assert h["s_m"] == pytest.approx(0.1125, rel=1e-14)
    assert fc.s_class(h["s_m"]) == "S4"
    rd = fc.limit_stress_range(71e6, 1.1, h["s_m"], 3)
    assert rd == pytest.approx(133.705156e6, rel=1e-8)
    D = fc.miner_damage([100e6, 50e6], [1e5, 1e6], 71e6, 1.1, 3)
    assert D == pytest.approx((1e5 * (110 / 71) ** 3 + 1e6 * (55 / 71) ** 3) / 2e6, rel=1e-14)
    assert D == pytest.approx((100e6 / rd) ** 3, rel=1e-13)  # D = (Δσ̂ / Δσ_Rd)^m


def test_the_stress_history_of_edge_histories():
    """No cycles: every number 0 and an infinite limit range (no proof to make); one range: k_m = 1,
    s_m = nu; a range counted 0 times or of 0 Pa is no cycle; a tiny range is a cycle that counts in
    N_t (and nu, k_m) but adds nothing to s_m = sum (r / r_max)^m n / N_ref."""
    zero = {"max_stress_range": 0.0, "total_cycles": 0.0, "nu": 0.0, "k_m": 0.0, "s_m": 0.0}
    assert fc.stress_history([], [], 3) == zero
    assert fc.stress_history([0.0, 50e6], [10.0, 0.0], 3) == zero
    assert fc.limit_stress_range(71e6, 1.1, 0.0, 3) == float("inf")
    one = fc.stress_history([80e6], [1e4], 5)
    assert one == {"max_stress_range": 80e6, "total_cycles": 1e4, "nu": 5e-3, "k_m": 1.0, "s_m": 5e-3}
    mixed = fc.stress_history([100e6, 0.0, 50e6, 0.5], [1e5, 5.0, 0.0, 1e5], 3)
    assert mixed["total_cycles"] == 2e5 and mixed["nu"] == pytest.approx(0.1, rel=1e-15)
    assert mixed["k_m"] == pytest.approx((1e5 + 1e5 * (0.5 / 100e6) ** 3) / 2e5, rel=1e-15)
    assert mixed["s_m"] == pytest.approx(fc.stress_history([100e6], [1e5], 3)["s_m"], rel=1e-15)


@pytest.mark.parametrize(
    "s, cls",
    [
        (0.002, "S02"),
        (0.0021, "S01"),
        (0.008, "S0"),
        (0.0081, "S1"),
        (0.063, "S3"),
        (0.0631, "S4"),
        (0.25, "S5"),
        (0.5, "S6"),
        (1.0, "S7"),
        (1.01, "S8"),
        (4.0, "S9"),
        (4.01, "above S9"),
    ],
)
def test_s_classes_at_their_limits(s, cls):
    """EN 13001-1 classes S (FATIGUE.md): S0 <= 0.008 < S1 <= 0.016 ... < S9 <= 4."""
    assert fc.s_class(s) == cls


def test_u_classes():
    """EN 13001-1 / ISO 4301-1 classes U: a class stands for its upper bound."""
    assert _case(lifts=None, **{"class": "U6"}).fatigue.total_lifts == 1.0e6
    assert _case(lifts=None, **{"class": "U1"}).fatigue.total_lifts == 3.15e4
    assert _case(lifts=None, **{"class": "U8"}).fatigue.total_lifts == 4.0e6
    assert fc.phi_fat(1.3) == pytest.approx(1.15)


# --- the study ------------------------------------------------------------------------------------


def test_a_near_static_lift_is_one_cycle_of_the_static_range():
    """At 1 mm/s the lift is quasi-static: one main cycle per lift whose range is the hanging
    payload's static moment at the detail over W (closed form), within the lift's dynamic
    overshoot (below 0.3 % at this speed)."""
    case = _case(spectrum=[{"mass": 1.0e4, "share": 1.0, "speed": 0.001}], lifts=1.0e5)
    case = case.replace(analysis={"duration": 2.0})
    r = _quiet(case)
    lift = r.lifts[0]
    x = case.fatigue.detail[0].position
    a = [case.carriage[i].position for i in case.roped_carriages]
    static = point_load_moment(case.beam.span, a, hanging_rope_forces(lift.case), np.array([x]))[0][0] / 0.01
    c = lift.cycles[0]
    top = c[:, 0].max()
    assert top == pytest.approx(static, rel=3e-3)
    # one cycle of that range (two residual halves: up at the lift, down at the set-down) ...
    assert c[c[:, 0] > 0.99 * top, 2].sum() == 1.0
    # ... and the other cycles carry almost no damage
    assert np.sum(c[:, 2] * c[:, 0] ** 3) == pytest.approx(top**3, rel=1e-3)
    assert lift.static_range[0] == pytest.approx(static, rel=1e-12)


def test_damage_scales_as_gamma_times_range_to_the_m():
    """D ∝ (γ_mf Δσ / Δσ_c)^m: γ_mf x 1.2 gives 1.2^m, W / 2 gives 2^m, Δσ_c x 2 gives 2^-m."""
    base = _quiet(_case())
    d0 = [d["damage"] for d in base.details]
    det = [d.model_dump() for d in base.case.fatigue.detail]
    for change, factor in (
        ({"partial_factor": 1.2 * 1.15}, lambda m: 1.2**m),
        ({"section_modulus": 0.005}, lambda m: 2.0**m),
        ({"category": None}, lambda m: 2.0**-m),
    ):
        new = []
        for d in det:
            e = dict(d)
            for k, v in change.items():
                e[k] = 2 * d["category"] if k == "category" else v
            new.append({k: v for k, v in e.items() if v is not None})
        r = _quiet(_case(detail=new))
        for k, d in enumerate(r.details):
            assert d["damage"] == pytest.approx(d0[k] * factor(d["slope"]), rel=1e-9), change


def test_the_proof_is_consistent_with_the_damage():
    """D = (Δσ̂_Sd / Δσ_Rd)^m, the damage is the sum over lift types, and s_m = ν k_m."""
    r = _quiet(_case())
    for d in r.details:
        assert d["damage"] == pytest.approx(d["utilisation"] ** d["slope"], rel=1e-12)
        assert d["damage"] == pytest.approx(sum(d["damage_by_lift_type"]), rel=1e-12)
        assert d["s_m"] == pytest.approx(d["nu"] * d["k_m"], rel=1e-14)
        assert d["ok"] == (d["utilisation"] <= 1)


def test_a_detail_near_the_support_has_no_damage():
    """M = 0 at the supports: 1 um from one the moment is ~3e-7 of the quarter span's, so D (as M^3)
    is below 1e-18 of it, and the EN 13001-3-1 numbers stay finite."""
    r = _quiet(
        _case(
            detail=[
                {"name": "at the support", "position": 1e-6, "category": 71e6, "section_modulus": 0.01},
                {"name": "quarter span", "position": X, "category": 71e6, "section_modulus": 0.01},
            ]
        )
    )
    assert 0 <= r.details[0]["damage"] < 1e-18 * r.details[1]["damage"]
    assert r.details[0]["utilisation"] < 1e-6 and r.details[0]["limit_stress_range"] > 0


def test_more_damping_less_damage():
    """Rope dashpots of 5e3 ... 4e4 N s/m: the damage per lift falls, monotonically."""
    out = []
    for c in (5e3, 1e4, 2e4, 4e4):
        case = _case(spectrum=[{"mass": 1.0e4, "share": 1.0}])
        data = case.model_dump(exclude_none=True)
        for car in data["carriage"]:
            car["rope"]["damping"] = c
        out.append(_quiet(hd.case_from_dict(data)).details[0]["damage"])
    assert all(a > b for a, b in zip(out, out[1:])), out


def test_the_damage_of_a_lift_is_a_count_of_its_stored_moment(tmp_path):
    """The rainflow count of the moment at 4.875 m that ``hoistdyn run --out`` writes to results.nc
    (every 0.5 ms) gives the study's damage of that lift to 1 % (the stored samples cut the peaks a
    little)."""
    import xarray as xr

    case = _case(spectrum=[{"mass": 1.0e4, "share": 1.0}])
    r = _quiet(case)
    lift = r.lifts[0]
    text = (
        hd.builtin_case_text("paper-fatigue")
        .split("[fatigue]")[0]
        .replace("duration = 3.0", f"duration = {lift.followed:g}")
    )
    f = tmp_path / "lift.toml"
    f.write_text(text)
    subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "run", str(f), "--out", str(tmp_path / "o")],
        check=True,
        capture_output=True,
    )
    ds = xr.open_dataset(tmp_path / "o" / "results.nc", engine="scipy")
    M = ds["bending_moment"].sel(position=X, method="nearest").values
    assert float(ds["position"].sel(position=X, method="nearest")) == pytest.approx(X, abs=1e-9)
    cyc = rainflow.count_cycles(np.r_[0.0, M / 0.01, 0.0])
    stored = sum(n * rg**3 for rg, n in cyc)
    ours = float(np.sum(lift.cycles[0][:, 2] * lift.cycles[0][:, 0] ** 3))
    assert stored == pytest.approx(ours, rel=0.01)


def test_the_oscillation_is_followed_until_it_no_longer_adds_damage():
    """A lightly damped lift is followed past analysis.duration; following it twice as long again
    changes its damage by less than 1 % (the criterion's promise)."""
    case = _case(spectrum=[{"mass": 1.0e4, "share": 1.0}])
    data = case.model_dump(exclude_none=True)
    data["beam"]["damping_ratio"] = 0.005
    for car in data["carriage"]:
        car["rope"]["damping"] = 2.0e3
    case = hd.case_from_dict(data)
    r = _quiet(case)
    lift = r.lifts[0]
    assert lift.settled and lift.followed > case.analysis.duration
    longer = _quiet(case.replace(analysis={"duration": 2 * lift.followed}))
    assert longer.lifts[0].followed == 2 * lift.followed
    for a, b in zip(r.details, longer.details):
        assert a["damage"] == pytest.approx(b["damage"], rel=0.01)


def test_an_undamped_crane_says_so():
    case = _case(spectrum=[{"mass": 1.0e4, "share": 1.0}])
    data = case.model_dump(exclude_none=True)
    data["beam"]["damping_ratio"] = 0.0
    for car in data["carriage"]:
        car["rope"]["damping"] = 0.0
    with pytest.warns(hd.AssumptionWarning, match="nothing damps the hanging oscillation"):
        r = fatigue(hd.case_from_dict(data))
    assert not r.lifts[0].settled and r.lifts[0].followed == 3.0
    msg = r.warnings[-1]
    assert "beam.damping_ratio" in msg and "carriage[0].rope.damping" in msg


def test_the_codes_side_by_side():
    """The codes' range is φ2 Δσ_static with EN 13001-2's φ2 (HC2, HD1 by default: 1.10 + 0.34 v)."""
    r = _quiet(_case())
    v = r.case.hoist.speed
    for lr in r.lifts:
        assert lr.code_phi2 == pytest.approx(1.10 + 0.34 * v, rel=1e-14)
    d = r.details[0]
    code = d["code_damage"]["phi2"]
    phi = r.lifts[0].code_phi2
    assert code["stress_ranges"][0] == pytest.approx(phi * d["static_stress_range"][0], rel=1e-14)
    expected = (
        sum(lr.lifts * (1.15 * phi * s / 71e6) ** 3 for lr, s in zip(r.lifts, d["static_stress_range"])) / 2e6
    )
    assert code["damage"] == pytest.approx(expected, rel=1e-12)
    assert d["code_damage"]["phi_fat"]["stress_ranges"][0] == pytest.approx(
        (1 + phi) / 2 * d["static_stress_range"][0], rel=1e-14
    )
    # the bounces cost more than the codes' single range on this crane
    assert code["ratio"] > 1.2


def test_lift_types_change_what_they_say():
    case = _case(
        spectrum=[
            {"mass": 5.0e3, "share": 0.5, "centre": 3.5, "speed": 0.2},
            {"mass": 1.0e4, "share": 0.5, "drive_class": "HD3"},
        ]
    )
    (a, _), (b, text) = lift_cases(case)
    assert a.payload.mass == 5e3 and a.payload.rotary_inertia == pytest.approx(1.5e4)
    assert a.payload.centre == 3.5 and a.hoist.speed == 0.2
    # HD3 (A1/B1): the control keeps the creep speed (a tenth of the rated one, none given) until
    # lift-off; the drive keeps the speed it lifts off with (the design study's profile)
    assert b.hoist.speed == pytest.approx(0.1 * 0.133, rel=1e-12) and text.startswith("HD3: ")
    assert a.fatigue is None and a.design is None


# --- input ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "change, expected",
    [
        ({"spectrum": [{"mass": 1e4, "share": 0.5}, {"mass": 5e3, "share": 0.4}]}, "the shares sum to 0.9"),
        ({"lifts": -1.0}, "fatigue.lifts: Input should be greater than 0"),
        ({"lifts": None, "class": "U12"}, "fatigue.class"),
        ({"lifts": 1e5, "class": "U5"}, "give exactly one of fatigue.lifts"),
        (
            {"detail": [{"name": "d", "position": 25.0, "category": 71e6, "section_modulus": 0.01}]},
            "fatigue.detail[0].position = 25 m must lie strictly inside the span (0, 19.5)",
        ),
        (
            {"detail": [{"name": "d", "position": 5.0, "category": 71e6, "slope": 4}]},
            "fatigue.detail.0.slope",
        ),
        ({"detail": [{"name": "d", "position": 5.0, "category": 71e6}]}, "needs its section_modulus"),
        ({"spectrum": [{"mass": 1e4, "share": 1.0, "centre": 6.0}]}, "fatigue.spectrum[0].centre = 6 m"),
        (
            {"detail": [{"name": "d", "position": 5.0, "category": 71e6, "section_modulus": 0.01}] * 2},
            "the name 'd' is used twice",
        ),
        ({"spectrum": [{"mass": 1e4, "share": 1.0, "weight": 3}]}, "unknown key; allowed here: mass, share"),
    ],
)
def test_bad_fatigue_tables_name_the_key(change, expected):
    with pytest.raises(hd.CaseError) as e:
        _case(**change)
    assert expected.replace(".0.", "[0].") in str(e.value) or expected in str(e.value)


def test_unknown_key_lists_class_not_the_field_name():
    with pytest.raises(hd.CaseError, match="allowed here: lifts, class, spectrum, detail"):
        _case(cycles=3)


def test_a_category_in_mpa_warns():
    case = _case(detail=[{"name": "d", "position": X, "category": 71.0, "section_modulus": 0.01}])
    with pytest.warns(UserWarning, match=r"fatigue.detail\[0\].category = 71 Pa.*MPa entered"):
        fatigue(case)


def test_too_much_work_is_refused_before_it_starts():
    spec = [{"mass": 1e4, "share": 1e-4}] * 10_000
    with pytest.raises(hd.CaseError, match="lift types x 2 details would take"):
        fatigue(_case(spectrum=spec).replace(analysis={"duration": 60.0}))


def test_no_fatigue_table_is_a_clear_error():
    with pytest.raises(hd.CaseError, match=r"no \[fatigue\] table"):
        fatigue(hd.paper_case())


@settings(max_examples=8, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(500.0, 2.0e4), st.floats(2.3, 5.4), st.floats(0.02, 0.6)),
        min_size=1,
        max_size=3,
    ),
    st.floats(1.0, 1e7),
)
def test_any_reasonable_duty_gives_finite_numbers(types, lifts):
    spec = [{"mass": m, "share": 1.0 / len(types), "centre": x, "speed": v} for m, x, v in types]
    spec[-1]["share"] = 1.0 - sum(e["share"] for e in spec[:-1])
    r = _quiet(_case(spectrum=spec, lifts=lifts))
    for d in r.details:
        for key in ("s_m", "k_m", "nu", "max_stress_range", "utilisation", "damage"):
            assert np.isfinite(d[key]) and d[key] >= 0, key
        assert d["max_stress_range"] > 0


# --- the command and its note ---------------------------------------------------------------------


class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.tables = [], 0

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["alt"])
        if tag == "table":
            self.tables += 1


def test_cli_fatigue_json_and_note(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "fatigue", "--json", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
    )
    d = json.loads(p.stdout)
    assert d["case"] == "paper-fatigue" and d["lift_class"] == "U5" and d["total_lifts"] == 5e5
    keys = {
        "name",
        "position",
        "s_m",
        "k_m",
        "nu",
        "S_class",
        "max_stress_range",
        "limit_stress_range",
        "utilisation",
        "damage",
        "cycles_per_lift",
        "code_damage",
    }
    for x in d["details"]:
        assert keys <= set(x)
    assert "could not be checked" in d["unchecked"]
    for x in d["details"]:  # the rainflow matrix of the life holds every cycle counted
        life = sum(n * t["lifts"] for n, t in zip(x["cycles_per_lift"], d["lift_types"]))
        assert np.sum(x["rainflow_matrix"]["cycles"]) == pytest.approx(life, rel=1e-12)
    assert json.loads((tmp_path / "fatigue.json").read_text()) == d
    page = _Images()
    page.feed((tmp_path / "fatigue.html").read_text())
    assert page.tables >= 3
    assert set(page.images) == {
        "fatigue_damage.png",
        "fatigue_history_1.png",
        "fatigue_ranges_1.png",
        "fatigue_history_2.png",
        "fatigue_ranges_2.png",
    }


def test_cli_prints_each_warning_once(tmp_path):
    text = hd.builtin_case_text("paper-fatigue").replace("damping_ratio = 0.03 ", "damping_ratio = 0.0 ")
    f = tmp_path / "undamped.toml"
    f.write_text(text.replace("damping = 1.5e4", "damping = 0.0"))
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "fatigue", str(f)], capture_output=True, text=True
    )
    assert p.returncode == 0
    lines = [ln for ln in p.stderr.splitlines() if "nothing damps" in ln]
    assert len(lines) == 3 and len(set(lines)) == 3  # one per lift type


def test_cli_fatigue_without_a_table(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "fatigue", "paper"], capture_output=True, text=True
    )
    assert p.returncode == 2 and "no [fatigue] table" in p.stderr and "Traceback" not in p.stderr


def test_the_figures_show_the_counted_numbers():
    """The history figure draws the study's stress in MPa and the range figure's dashed line sits at
    Δσ̂ (MPa), as labelled."""
    import matplotlib.pyplot as plt

    from hoistdyn.outputs.fatigue_note import history_figure, range_figure

    r = _quiet(_case())
    fig = history_figure(r, 0)
    ax = fig.axes[0]
    assert "MPa" in ax.get_ylabel()
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
    for ln, lr in zip(lines, r.lifts):
        np.testing.assert_allclose(ln.get_ydata(), lr.display[1][:, 0] * 1e-6, rtol=1e-14)
    plt.close(fig)
    fig = range_figure(r, 0)
    ax = fig.axes[0]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"][0]
    assert dashed.get_xdata()[0] == pytest.approx(r.details[0]["max_stress_range"] * 1e-6, rel=1e-14)
    bars = sum(p.get_height() for p in ax.patches)
    life = sum(float(np.sum(lr.cycles[0][:, 2])) * lr.lifts for lr in r.lifts)
    plt.close(fig)
    assert bars == pytest.approx(life, rel=1e-12)


def test_the_fatigue_work_estimate_is_the_samplers():
    """The budget check of `hoistdyn fatigue` counts what the turning-point search samples: 24
    points per period of the fastest mode (results.reversals.SAMPLES_PER_PERIOD) over each lift,
    for every lift type and detail."""
    from hoistdyn.model.plausibility import fatigue_estimate, work_estimate
    from hoistdyn.results.reversals import SAMPLES_PER_PERIOD

    two = hd.builtin_case("paper-fatigue")  # three lift types, two details
    one = two.replace(fatigue={"detail": [two.fatigue.detail[0].model_dump(exclude_none=True)]})
    assert SAMPLES_PER_PERIOD == 24 and len(one.fatigue.detail) == 1 and len(one.fatigue.spectrum) == 3
    for case in (two, one):
        est = fatigue_estimate(case)
        types, details = len(case.fatigue.spectrum), len(case.fatigue.detail)
        assert est["lift_types"] == types and est["details"] == details
        expected = SAMPLES_PER_PERIOD * work_estimate(case)["cycles"] * types * details
        assert est["samples"] == pytest.approx(expected, rel=1e-12)


def test_the_fatigue_table_warnings_at_their_thresholds():
    """model.plausibility.fatigue_checks: a detail category below 1e6 Pa (MPa entered) or above
    1e9 Pa, a section modulus that puts the detail outside 0.01-5 m from the neutral axis (I / W;
    cm³ entered), more than 1e8 lifts: each fires just past its threshold, with its numbers and
    remedy, and is silent at it."""
    from hoistdyn.model.plausibility import fatigue_checks

    second = hd.builtin_case("paper-fatigue").beam.second_moment  # 9e-3 m^4

    def checks(category=71e6, modulus=0.01, **table):
        detail = {"name": "d", "position": X, "category": category, "section_modulus": modulus}
        return fatigue_checks(_case(detail=[detail], **table))

    assert checks() == []
    assert checks(category=1.0e6) == [] and checks(category=1.0e9) == []
    assert checks(modulus=second / 0.01) == [] and checks(modulus=second / 5.0) == []
    assert checks(lifts=1.0e8) == []
    assert checks(category=0.5e6) == [
        "fatigue.detail[0].category = 5e+05 Pa: a detail category is 36e6-180e6 Pa (MPa entered? "
        "5e+05 MPa is 5e+11 Pa)"
    ]
    assert checks(category=2.0e9) == [
        "fatigue.detail[0].category = 2e+09 Pa is above any steel's detail category (kPa or N/m² mixed up?)"
    ]
    assert checks(modulus=second / 0.009) == [
        "fatigue.detail[0].section_modulus = 1 m³ puts the detail at I / W = 0.009 m from the neutral "
        "axis; a girder's fibres lie within 0.01-5 m (cm³ entered? 1 cm³ = 1e-6 m³)"
    ]
    # a detail that takes the beam's section modulus (none of its own) has no fibre to check
    base = hd.builtin_case("paper-fatigue")
    data = base.model_dump(exclude_none=True)
    data["beam"]["section_modulus"] = 0.01
    data["fatigue"]["detail"] = [{"name": "d", "position": X, "category": 71e6}]
    assert fatigue_checks(hd.case_from_dict(data)) == []
    (far,) = checks(modulus=second / 5.5)
    assert "I / W = 5.5 m from the neutral axis" in far
    assert checks(lifts=1.1e8) == [
        "fatigue.lifts = 1.1e+08: more than 1e+08 lifts (3,000 a day for 90 years); the lifts are those of "
        "the whole design life"
    ]
