"""The fatigue study's result, field by field (docs/fatigue.md "What hoistdyn fatigue --json
holds"), the time it follows each lift, and its words.

Checked against things outside the study: the documented table of fields, the EN 13001-3-1
formulas worked by hand from the counted cycles, the statics of a payload hanging from two ropes on
a simply supported girder, each lift simulated alone, and a rainflow count by the ``rainflow``
package of the moment sampled densely from the simulated lift.
"""

from __future__ import annotations

import json
import types
import warnings

import numpy as np
import pytest
import rainflow

import hoistdyn as hd
import shared
from doc_tables import documented_fields
from hoistdyn.studies import codes
from hoistdyn.studies import fatigue_codes as fc
from hoistdyn.studies.fatigue import count_cycles, fatigue, lift_cases
from test_fatigue import X, _case, _quiet

G = 9.81


def _with(case: hd.Case, beam=None, rope_damping=None, design=None) -> hd.Case:
    data = case.model_dump(exclude_none=True)
    data["beam"].update(beam or {})
    for car in data["carriage"]:
        if rope_damping is not None and "rope" in car:
            car["rope"]["damping"] = rope_damping
    if design is not None:
        data["design"] = design
    return hd.case_from_dict(data)


def _alone(case: hd.Case, duration: float):
    """The lift simulated alone for ``duration`` after lift-off (its rope-stretch warning is the
    study's own, tested there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hd.AssumptionWarning)
        return hd.simulate(case.replace(analysis={"duration": duration}))


def _hanging_moment(case: hd.Case, x: float) -> float:
    """The hanging payload's moment at x by statics: the two rope forces from the payload's
    balance of moments, each a point load on a simply supported girder [N m]."""
    a, b = (case.carriage[i].position for i in case.roped_carriages)
    m, c, span = case.payload.mass, case.payload.centre, case.beam.span
    f_a, f_b = m * G * (b - c) / (b - a), m * G * (c - a) / (b - a)
    return sum(f * (x * (span - p) if x <= p else p * (span - x)) / span for f, p in ((f_a, a), (f_b, b)))


@pytest.fixture(scope=shared.module)
def study():
    """Two lift types (one off-centre and faster), a detail with its own W and one with the
    beam's, the classes given in [design] (HC3, HD3 with a creep speed)."""
    data = _case(
        spectrum=[
            {"mass": 1.0e4, "share": 0.25, "centre": 3.5, "speed": 0.2},
            {"mass": 6.0e3, "share": 0.75, "drive_class": "HD1"},
        ]
    ).model_dump(exclude_none=True)
    data["fatigue"]["detail"] = [
        {"name": "weld", "position": X, "category": 71e6, "slope": 3, "section_modulus": 0.01},
        {"name": "plate", "position": 9.75, "category": 140e6, "slope": 5, "partial_factor": 1.25},
    ]
    data["beam"]["section_modulus"] = 0.02
    data["design"] = {"hoisting_class": "HC3", "drive_class": "HD3", "creep_speed": 0.02}
    case = hd.case_from_dict(data)
    return case, _quiet(case)


def test_the_fatigue_json_has_exactly_the_documented_fields(study):
    """Every field of ``hoistdyn fatigue --json`` at every level is the one docs/fatigue.md names
    and explains, and no other; the JSON is strict (no NaN), flags are booleans."""
    _, r = study
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    det = d["details"][0]
    found = {
        "the top level": list(d),
        "lift_types[]": list(d["lift_types"][0]),
        "details[]": list(det),
        "details[].code_damage.phi2, details[].code_damage.phi_fat": list(det["code_damage"]["phi2"]),
        "details[].rainflow_matrix": list(det["rainflow_matrix"]),
    }
    documented = documented_fields("fatigue.md", "What `hoistdyn fatigue --json` holds")
    assert set(documented) == set(found)
    for level, keys in found.items():
        assert sorted(keys) == sorted(documented[level]), level
    assert all(list(e["code_damage"]) == ["phi2", "phi_fat"] for e in d["details"])
    assert all(list(e["code_damage"]["phi_fat"]) == found[list(found)[3]] for e in d["details"])
    assert d["code_classes"] == {"hoisting_class": "HC3", "drive_class": "HD3"}
    assert all(type(e["settled"]) is bool for e in d["lift_types"])
    assert all(type(e["ok"]) is bool for e in d["details"])
    assert d["units"] == {"stress": "Pa", "time": "s", "position": "m", "mass": "kg"}
    assert d["clauses"] == fc.CLAUSES and d["unchecked"] == fc.UNCHECKED


def test_the_lift_types_are_the_spectrum_each_simulated_alone(study):
    """Each lift type's numbers: its inputs as given (or the case's), lifts = total x share, its
    lift-off time that of the lift simulated alone, and the codes' φ2 for the classes of [design]
    (HC3; HD3 at its creep speed, or the lift type's own drive class at the rated speed)."""
    case, r = study
    d = r.to_dict()
    assert d["case"] == case.name and d["total_lifts"] == 5.0e5 and d["lift_class"] == "U5"
    given = [(1.0e4, 0.25, 3.5, 0.2), (6.0e3, 0.75, case.payload.centre, case.hoist.speed)]
    for lt, lr, (mass, share, centre, speed) in zip(d["lift_types"], r.lifts, given):
        assert (lt["mass"], lt["share"], lt["centre"], lt["speed"]) == (mass, share, centre, speed)
        assert lt["lifts"] == 5.0e5 * share
        alone = _alone(lr.case, 0.5)
        assert lt["lift_off_time"] == pytest.approx(alone.lift_off_time, rel=1e-12)
        assert lt["followed"] == lr.followed and lt["settled"] == lr.settled
        # (a lift of the duty is a plain run: no fatigue or design table of its own)
        assert lr.case.fatigue is None and lr.case.design is None
    assert d["lift_types"][0]["lift_off_time"] != pytest.approx(d["lift_types"][1]["lift_off_time"], rel=1e-3)
    # the first keeps the case's [hoist] (the case's drive class HD3 for its code's speed) ...
    assert d["lift_types"][0]["drive"] == "the case's [hoist]"
    hd3 = codes.en13001_phi2(0.02, "HC3", "HD3")  # HD3 in A1/B1: v_h = v_h,cs
    assert d["lift_types"][0]["code_phi2"] == pytest.approx(hd3, rel=1e-14)
    # ... the second follows HD1's profile, at the rated speed
    assert d["lift_types"][1]["drive"].startswith("HD1: ")
    hd1 = codes.en13001_phi2(case.hoist.speed, "HC3", "HD1")
    assert d["lift_types"][1]["code_phi2"] == pytest.approx(hd1, rel=1e-14)
    assert abs(hd3 - hd1) > 0.05 and abs(hd3 - codes.en13001_phi2(0.02, "HC3", "HD1")) > 0.01


def test_each_detail_is_the_en13001_3_1_proof_by_hand(study):
    """From each lift type's counted cycles, by hand: N_t, ν = N_t / 2e6, k_m = Σ n (Δσ / Δσ̂)^m / N_t,
    s_m = ν k_m, Δσ_Rd = Δσ_c / (γ_mf s_m^(1/m)), D = Σ n (γ_mf Δσ / Δσ_c)^m / 2e6; W the detail's
    own or the beam's; the static range the hanging payload's moment by statics over W; the codes'
    ranges φ Δσ_static with their clauses."""
    case, r = study
    d = r.to_dict()
    for k, (e, w, gamma) in enumerate(zip(d["details"], (0.01, 0.02), (1.15, 1.25))):
        det = case.fatigue.detail[k]
        assert (e["name"], e["position"], e["category"], e["slope"]) == (
            det.name,
            det.position,
            det.category,
            det.slope,
        )
        assert e["section_modulus"] == w and e["partial_factor"] == gamma
        m, c = e["slope"], e["category"]
        cyc = [np.asarray(x) for x in e["cycles_by_lift_type"]]
        for x, lr in zip(cyc, r.lifts):
            np.testing.assert_array_equal(x, lr.cycles[k])
        n_life = [x[:, 2] * lt["lifts"] for x, lt in zip(cyc, d["lift_types"])]
        ranges, counts = np.concatenate([x[:, 0] for x in cyc]), np.concatenate(n_life)
        total = counts.sum()
        top = ranges.max()
        assert e["cycles_per_lift"] == [float(x[:, 2].sum()) for x in cyc]
        assert e["total_cycles"] == pytest.approx(total, rel=1e-14)
        assert e["nu"] == pytest.approx(total / 2e6, rel=1e-14)
        assert e["k_m"] == pytest.approx(np.sum(counts * (ranges / top) ** m) / total, rel=1e-12)
        assert e["s_m"] == pytest.approx(e["nu"] * e["k_m"], rel=1e-14)
        assert e["max_stress_range"] == top
        assert e["limit_stress_range"] == pytest.approx(c / (gamma * e["s_m"] ** (1 / m)), rel=1e-12)
        assert e["utilisation"] == pytest.approx(top / e["limit_stress_range"], rel=1e-12)
        assert e["ok"] is (e["utilisation"] <= 1.0)
        assert e["S_class"] == fc.s_class(e["s_m"])
        by_type = [np.sum(n * (gamma * x[:, 0] / c) ** m) / 2e6 for n, x in zip(n_life, cyc)]
        np.testing.assert_allclose(e["damage_by_lift_type"], by_type, rtol=1e-12)
        assert e["damage"] == pytest.approx(sum(by_type), rel=1e-12)
        static = [_hanging_moment(lr.case, det.position) / w for lr in r.lifts]
        np.testing.assert_allclose(e["static_stress_range"], static, rtol=1e-12)
        for name, phi, clause in (
            ("phi2", lambda p: p, "EN 13001-2:2014 4.2.2.2"),
            ("phi_fat", lambda p: (1 + p) / 2, "EN 1991-3:2006 2.12.1"),
        ):
            code = e["code_damage"][name]
            expected = [phi(lt["code_phi2"]) * s for lt, s in zip(d["lift_types"], static)]
            np.testing.assert_allclose(code["stress_ranges"], expected, rtol=1e-12)
            life = [lt["lifts"] for lt in d["lift_types"]]
            dmg = sum(n * (gamma * s / c) ** m for n, s in zip(life, expected)) / 2e6
            assert code["damage"] == pytest.approx(dmg, rel=1e-12)
            assert code["ratio"] == pytest.approx(e["damage"] / dmg, rel=1e-12)
            assert code["clause"].startswith(clause), (name, code["clause"])


def test_a_proof_that_fails_says_so():
    """A detail of a sixth of the category: utilisation between 1 and 2 fails the proof."""
    r = _quiet(_case(detail=[{"name": "d", "position": X, "category": 71e6 / 6, "section_modulus": 0.01}]))
    (e,) = r.details
    assert 1.0 < e["utilisation"] < 2.0 and e["ok"] is False


def test_the_rainflow_matrix_bins_each_cycle_of_the_life(study):
    """20 x 20 bins, the range from 0 to the largest, the mean from the least to the largest; each
    cycle, weighted by its lift type's lifts, in the bin its range and mean fall in (found here by
    search, the last bin closed), nothing lost."""
    _, r = study
    for k, e in enumerate(r.details):
        mat = e["rainflow_matrix"]
        cyc = np.concatenate([np.c_[lr.cycles[k][:, :2], lr.cycles[k][:, 2] * lr.lifts] for lr in r.lifts])
        re_, me = np.asarray(mat["range_edges"]), np.asarray(mat["mean_edges"])
        assert len(re_) == len(me) == 21
        np.testing.assert_allclose(re_, np.linspace(0, cyc[:, 0].max(), 21), rtol=1e-15)
        np.testing.assert_allclose(me, np.linspace(cyc[:, 1].min(), cyc[:, 1].max(), 21), rtol=1e-15)
        expected = np.zeros((20, 20))
        for rng, mean, n in cyc:
            i = min(int(np.searchsorted(re_, rng, side="right")) - 1, 19)
            j = min(int(np.searchsorted(me, mean, side="right")) - 1, 19)
            expected[i, j] += n
        np.testing.assert_allclose(mat["cycles"], expected, rtol=1e-12)
        assert np.sum(mat["cycles"]) == pytest.approx(cyc[:, 2].sum(), rel=1e-12)


def test_the_rainflow_matrix_of_a_single_mean_and_of_no_cycles():
    """Cycles that all share one mean are binned in ± 0.5 Pa about it; no cycles, no bins."""
    from hoistdyn.studies.fatigue import _matrix

    one = types.SimpleNamespace(cycles=[np.array([[2.0e6, 5.0e5, 1.0], [1.0e6, 5.0e5, 0.5]])], lifts=10.0)
    mat = _matrix([one], 0)
    np.testing.assert_allclose(mat["mean_edges"], 5.0e5 + np.linspace(-0.5, 0.5, 21), rtol=1e-15)
    cells = np.asarray(mat["cycles"])
    assert cells[19, 10] == 10.0 and cells[10, 10] == 5.0 and cells.sum() == 15.0
    none = types.SimpleNamespace(cycles=[np.zeros((0, 3))], lifts=10.0)
    assert _matrix([none], 0) == {"range_edges": [], "mean_edges": [], "cycles": []}


def test_the_gate_is_a_fraction_of_the_largest_range_not_of_the_mean():
    """count_cycles drops cycles below 1e-6 of the largest range (here 2A, a swing from +A to -A,
    whose cycles' means reach only A/2): a small cycle of 1e-6 A goes, one of 3e-6 A stays."""
    amp = 1.0e8
    for small, kept in ((1e-6 * amp, False), (3e-6 * amp, True)):
        s = np.array([amp, -amp, -amp + small, -amp, 0.0])
        full = [c[:3] for c in rainflow.extract_cycles(np.r_[0.0, s, 0.0])]
        assert max(c[0] for c in full) == 2 * amp and max(c[1] for c in full) == amp / 2
        ranges = count_cycles(s)[:, 0]
        assert (np.abs(ranges - small) < 1e-9 * amp).any() == kept
        assert len(ranges) == len(full) - (not kept)


def test_a_detail_a_hair_from_the_support_has_finite_numbers():
    """1e-200 m from the support the codes' damage underflows to 0: its ratio is null, not a
    division by zero, and every other number is finite."""
    r = _quiet(
        _case(
            detail=[{"name": "at the support", "position": 1e-200, "category": 71e6, "section_modulus": 0.01}]
        )
    )
    (e,) = r.details
    assert e["code_damage"]["phi2"]["damage"] == 0.0 and e["code_damage"]["phi2"]["ratio"] is None
    assert e["code_damage"]["phi_fat"]["ratio"] is None
    json.dumps(r.to_dict(), allow_nan=False)


def test_the_oscillation_is_followed_for_the_first_doubling_that_settles():
    """The lightly damped lift of test_fatigue: counted here by the ``rainflow`` package on the
    moment sampled every 0.2 ms from the lift simulated alone, the second half of ``followed`` adds
    less than 1 % of the lift's damage at both details, and the second half of ``followed / 2`` more
    than 1 % at one (so the doubling before did not settle); followed is analysis.duration x 2^k."""
    case = _with(
        _case(spectrum=[{"mass": 1.0e4, "share": 1.0}]), beam={"damping_ratio": 0.005}, rope_damping=2.0e3
    )
    r = _quiet(case)
    (lift,) = r.lifts
    T = lift.followed
    k = np.log2(T / case.analysis.duration)
    assert k >= 1 and k == round(k) and lift.settled
    tr = _alone(lift.case, T).trajectory
    xs = [d.position for d in case.fatigue.detail]
    t = np.arange(0.0, tr.lift_off_time + T + 1e-4, 2e-4)
    stress = tr.bending_moment(xs, t) / 0.01

    def damage(end, k, m):
        s = stress[t <= end, k]
        return sum(n * rg**m for rg, n in rainflow.count_cycles(np.r_[0.0, s, 0.0]))

    def tail(span, k, m):
        whole, half = (damage(tr.lift_off_time + s, k, m) for s in (span, span / 2))
        return (whole - half) / whole

    slopes = [d.slope for d in case.fatigue.detail]
    assert all(tail(T, k, m) < 0.01 for k, m in enumerate(slopes))
    assert any(tail(T / 2, k, m) > 0.01 for k, m in enumerate(slopes))


def test_the_followed_time_stops_at_its_cap_and_says_so():
    """A lift damped only by its ropes' 1 N s/m (or only by a girder damping ratio of 1e-4) never
    settles: from 15 s it is followed to 30, 60 and 120 s (the cap) and no further, and the warning
    says it is a lower bound, with its numbers; a crane damped by either is not 'undamped'."""
    base = _case(spectrum=[{"mass": 1.0e4, "share": 1.0}]).replace(analysis={"duration": 15.0})
    for case in (
        _with(base, beam={"damping_ratio": 0.0}, rope_damping=1.0),
        _with(base, beam={"damping_ratio": 1e-4}, rope_damping=0.0),
    ):
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            r = fatigue(case)
        (lift,) = r.lifts
        assert lift.followed == 120.0 and lift.settled is False
        expected = (
            "fatigue.spectrum[0] (10000 kg): the hanging oscillation still adds more than 1 % of the "
            "lift's damage after 120 s (the cap); the damage is a lower bound. More damping "
            "(beam.damping_ratio, rope.damping) ends it sooner"
        )
        assert r.warnings[-1] == expected
        assert [str(w.message) for w in seen if w.category is hd.AssumptionWarning] == [expected]


def test_an_undamped_crane_warns_for_each_lift_that_does_not_settle():
    """Undamped, a quasi-static lift (1 mm/s) settles (its bounces carry no damage) and a lift at the
    rated speed does not: the warning names that one, with the inputs to give and the time counted."""
    case = _with(
        _case(spectrum=[{"mass": 1.0e4, "share": 0.5, "speed": 0.001}, {"mass": 6.0e3, "share": 0.5}]),
        beam={"damping_ratio": 0.0},
        rope_damping=0.0,
    )
    r = _quiet(case)
    assert [(lr.followed, lr.settled) for lr in r.lifts] == [(3.0, True), (3.0, False)]
    assert r.warnings == [
        "fatigue.spectrum[1] (6000 kg): nothing damps the hanging oscillation (beam.damping_ratio and "
        "carriage[0].rope.damping, carriage[1].rope.damping are 0), so its cycles never end and the damage "
        "grows with the time followed; counted over 3 s after lift-off (analysis.duration). Give the damping "
        "inputs"
    ]


def test_the_display_history_is_the_stress_at_evenly_spaced_samples(study):
    """The figure's samples: at most 3000, from t = 0 to the end of the lift followed, the moment at
    each detail over its W at those instants (the lift simulated alone)."""
    case, r = study
    for lr in r.lifts:
        t, s = lr.display
        # (the turning-point search samples more than 3000 instants: the figure keeps 3000)
        assert len(t) == 3000 and t[0] == 0.0
        assert t[-1] == pytest.approx(lr.lift_off_time + lr.followed, rel=1e-12)
        tr = _alone(lr.case, lr.followed).trajectory
        xs = [d.position for d in case.fatigue.detail]
        expected = tr.bending_moment(xs, t) / np.array([0.01, 0.02])
        np.testing.assert_allclose(s, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
        # (evenly spaced among the search's samples, which are near-uniform in time: no gap over
        # twice the mean one)
        assert np.diff(t).max() < 2.02 * t[-1] / (len(t) - 1)


def test_the_assumptions_say_what_the_study_takes():
    """The assumptions carry the study's constants in words (1 %, 120 s, 1e-06, the curve's
    standard and N_ref), the classes assumed only where [design] names none, and γ_mf only for
    a detail that gives no partial_factor."""
    case = _case(
        detail=[
            {
                "name": "given",
                "position": X,
                "category": 71e6,
                "section_modulus": 0.01,
                "partial_factor": 1.25,
            },
            {"name": "taken", "position": 9.75, "category": 140e6, "section_modulus": 0.01},
        ]
    )
    a = _quiet(case).assumptions
    assert a[:8] == [
        "each lift is counted from the unloaded girder (ropes unstretched) through pre-tensing, lift-off "
        "and the hanging oscillation, closed by the unloaded state: the load is set down quasi-statically "
        "(lowering is not simulated)",
        "no cycles from travel, traverse or other motions: the hoisting of each lift alone",
        "each lift's oscillation is followed from analysis.duration after lift-off, doubled until its "
        "second half adds less than 1 % of the lift's damage (at most 120 s)",
        "the drive keeps its speed while the oscillation is followed; the ropes' stiffness stays that of "
        "the case (assumption 4)",
        "the self-weight's constant moment drops out of every range",
        "cycles below 1e-06 of a lift's largest range are not counted",
        "the one-slope S-N curve of EN 13001-3-1:2012+A2:2018 (no knee, no cut-off), N_ref = 2e+06",
        "stress ranges with partial load factor 1 (fatigue), γ_mf on the resistance",
    ]
    assert a[8:] == [
        "the codes' φ2: no [design] hoisting_class/drive_class given, HC2 and HD1 assumed",
        "detail 'taken': γ_mf = 1.15 (EN 13001-3-1:2012+A2:2018 5.2, Table 3 (γ_mf): accessible detail, "
        "not fail-safe, failure endangers persons; give partial_factor for another)",
    ]
    given = _with(case, design={"hoisting_class": "HC2", "drive_class": "HD1"})
    assert not any("φ2: no [design]" in s for s in _quiet(given).assumptions)
    half = _with(case, design={"hoisting_class": "HC3"})
    assert (
        "the codes' φ2: no [design] hoisting_class/drive_class given, HC3 and HD1 assumed"
        in _quiet(half).assumptions
    )


def test_a_lift_type_leaves_the_release_out():
    """A payload release of the case is not part of a fatigue lift; a lift type without a drive
    class keeps the case's [hoist], and says so."""
    case = _case(spectrum=[{"mass": 1.0e4, "share": 1.0}])
    data = case.model_dump(exclude_none=True)
    data["payload"]["release"] = {"mass": 2000.0, "at": 0.5}
    with_release = hd.case_from_dict(data)
    assert with_release.payload.release is not None
    ((lift, text),) = lift_cases(with_release)
    assert lift.payload.release is None and text == "the case's [hoist]"
