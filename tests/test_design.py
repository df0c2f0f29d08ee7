"""hoistdyn design: the codes' formulas by hand, the simulation's limits, the Monte Carlo, bad input."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
import shared
from doc_tables import documented_fields
from hoistdyn.cli import main
from hoistdyn.studies import codes
from hoistdyn.studies.design import design, design_inputs, drive_profile, profile_case

V_MAX, V_CS = 8 / 60, 0.8 / 60  # 8 m/min and 0.8 m/min in m/s


@pytest.mark.parametrize(
    "drive_class, expected", [("HD1", 1.145), ("HD2", 1.105), ("HD3", 1.055), ("HD4", 1.123), ("HD5", 1.05)]
)
def test_en13001_phi2_by_hand(drive_class, expected):
    """HC2, A1/B1: phi2,min + beta2 v_h with v_h of Table 2B (issue 11's hand calculation, 3 decimals)."""
    vh = codes.CHARACTERISTIC_SPEED[drive_class]["A1/B1"].speed(V_MAX, V_CS)
    assert round(float(codes.en13001_phi2(vh, "HC2", drive_class, "A1/B1")), 3) == expected


def test_other_codes_by_hand():
    assert float(codes.din_psi(V_MAX, "H2")) == pytest.approx(1.2 + 0.0044 * 8, abs=1e-12)  # 1.2352
    assert float(codes.din_psi(2.0, "H2")) == 1.6  # 120 m/min: the cap above 90 m/min
    assert float(codes.fem_psi(V_MAX)) == 1.15  # 1 + 0.6 x 0.133 = 1.08: the floor
    assert float(codes.fem_psi(0.5)) == pytest.approx(1.3)
    assert float(codes.fem_psi(3.0)) == pytest.approx(1.6)  # capped at 1 m/s
    assert float(codes.cmaa_factor(V_MAX)) == 1.15  # 26.2 ft/min x 0.005 = 0.131: the floor
    assert float(codes.cmaa_factor(60 * 0.3048 / 60)) == pytest.approx(1.3)  # 60 ft/min: 0.3
    assert float(codes.cmaa_factor(5.0)) == 1.5  # the 0.5 cap
    assert codes.en13001_phi3(2000, 10000, "rapid") == pytest.approx(0.6)
    assert codes.en13001_phi3(2000, 10000, "slow") == pytest.approx(0.7)
    assert codes.hoisting_class_of(1.0284, V_CS, "HD3", "A1/B1") == "HC1"
    assert codes.hoisting_class_of(1.30, V_MAX) == "above HC4"


@pytest.fixture(scope=shared.module)
def ground():
    return hd.builtin_case("paper-on-ground").replace(hoist={"acceleration": 0.3})


@pytest.fixture(scope=shared.module)
def all_classes(ground):
    return design(ground.replace(design={"creep_speed": 0.0133}))


def test_every_class_and_combination_runs(all_classes):
    r = all_classes
    assert [(lc.drive_class, lc.combination) for lc in r.load_cases] == [
        (d, c) for d in codes.DRIVE_CLASSES for c in ("A1/B1", "C1")
    ]
    assert not r.errors and all(np.isfinite(lc.phi2) for lc in r.load_cases)
    assert r.checks == []  # no class assumed: a table, no verdicts


def test_hd3_is_the_single_run_at_creep_speed(ground, all_classes):
    """HD3 A1/B1 creeps until lift-off and keeps that speed: the single run at the creep speed."""
    hd3 = all_classes.of_class("HD3")[0]
    single = hd.simulate(ground.replace(hoist={"speed": 0.0133})).summary
    assert hd3.phi2 == pytest.approx(single["phi2"], rel=1e-12)
    assert hd3.characteristic_speed == 0.0133


def test_hd5_picks_up_with_phi2_near_one(all_classes):
    """HD5 A1/B1 (v_h = 0): a load standing on its supports picked up at 1 % of the rated speed."""
    hd5 = all_classes.of_class("HD5")[0]
    assert 1.0 < hd5.phi2 < 1.01
    assert hd5.reached_class == "HC1"


def test_c1_is_the_full_speed_start(all_classes):
    """C1 of HD2, HD3 and HD4 is the lift-off at v_h,max: equal to HD1, and above each class's A1/B1."""
    hd1 = all_classes.of_class("HD1")[0].phi2
    for dc in ("HD2", "HD3", "HD4"):
        a1, c1 = all_classes.of_class(dc)
        assert c1.phi2 == pytest.approx(hd1, rel=1e-12)
        assert a1.phi2 < c1.phi2


def test_phi2_grows_with_the_characteristic_speed(all_classes):
    """Across the classes' A1/B1 profiles, a faster lift-off never gives a lower phi2."""
    a1 = sorted(
        (lc.characteristic_speed, lc.phi2) for lc in all_classes.load_cases if lc.combination == "A1/B1"
    )
    assert all(b[1] >= a[1] - 1e-9 for a, b in zip(a1, a1[1:]))


def test_checks_against_the_assumed_class(ground):
    r = design(ground.replace(design={"drive_class": "HD3", "hoisting_class": "HC2", "creep_speed": 0.0133}))
    by = {c["check"]: c for c in r.checks}
    a1 = by["HD3 A1/B1: simulated phi2 <= HC2 phi2 at v_h,cs"]
    assert a1["ok"] and a1["limit"] == pytest.approx(1.05 + 0.34 * 0.0133)
    c1 = by["HD3 C1: simulated phi2 <= HC2 phi2 at v_h,max"]
    assert not c1["ok"] and c1["limit"] == pytest.approx(1.10 + 0.34 * 0.133)
    for c in r.checks:
        assert c["ok"] == (c["simulated"] <= c["limit"]) and c["clause"].startswith("EN 13001-2:2014")
    # the moment check's limit: max_x [M_self-weight + phi2 M_payload], on a dense grid of closed forms
    from hoistdyn.model.statics import hanging_rope_forces, point_load_moment

    m = by["HD3 C1: girder bending moment with self-weight <= self-weight + HC2 phi2 x payload (static)"]
    case, g, L = ground, ground.analysis.gravity, ground.beam.span
    x = np.union1d(np.linspace(0, L, 200001), [c.position for c in case.carriage])
    M = point_load_moment(L, [c.position for c in case.carriage], [c.mass * g for c in case.carriage], x)[0]
    M += case.beam.mass_per_length * g * x * (L - x) / 2
    pos = [case.carriage[i].position for i in case.roped_carriages]
    M += (1.10 + 0.34 * 0.133) * point_load_moment(L, pos, hanging_rope_forces(case), x)[0]
    assert m["limit"] == pytest.approx(M.max(), rel=1e-9)
    lc = next(lc for lc in r.load_cases if lc.combination == "C1")
    assert m["simulated"] == lc.summary["total_max_bending_moment"]
    # the deflection check's limit: max_x |w_self-weight + phi2 w_payload| from the textbook forms,
    # q x (L^3 - 2 L x^2 + x^3) / 24 EI and P b x (L^2 - b^2 - x^2) / 6 L EI (x left of the load; the
    # span mirrored for the right), the payload's weight split by the lever rule. hoistdyn takes the
    # largest on 2,001 points and the carriages: 1e-6 covers a peak between two of them
    d = by["HD3 C1: girder deflection with self-weight <= self-weight + HC2 phi2 x payload (static)"]
    ei = case.beam.bending_stiffness

    def point(a, p):
        left = x <= a
        u, b = np.where(left, x, L - x), np.where(left, L - a, a)
        return p * b * u * (L**2 - b**2 - u**2) / (6 * L * ei)

    w = case.beam.mass_per_length * g * x * (L**3 - 2 * L * x**2 + x**3) / (24 * ei)
    w += sum(point(c.position, c.mass * g) for c in case.carriage)
    (l1, l2), weight = case.arms, case.payload.mass * g
    shares = (weight * l2 / (l1 + l2), weight * l1 / (l1 + l2))
    w += (1.10 + 0.34 * 0.133) * sum(
        point(case.carriage[i].position, f) for i, f in zip(case.roped_carriages, shares)
    )
    assert d["limit"] == pytest.approx(w.max(), rel=1e-6) and d["unit"] == "m"
    assert d["simulated"] == lc.summary["total_max_beam_deflection"]


def test_monte_carlo_is_reproducible_by_seed(ground):
    spec = {
        "drive_class": "HD4",
        "uncertain": {
            "carriage[0].rope.slack": ["uniform", 0.0, 0.05],
            "beam.damping_ratio": ["uniform", 0.005, 0.03],
        },
        "samples": 40,
    }
    a = design(ground.replace(design=spec)).of_class("HD4")[0].monte_carlo
    b = design(ground.replace(design=spec)).of_class("HD4")[0].monte_carlo
    c = design(ground.replace(design={**spec, "seed": 1, "percentile": 90.0})).of_class("HD4")[0].monte_carlo
    np.testing.assert_array_equal(a["samples"], b["samples"])
    assert not np.array_equal(a["samples"], c["samples"])
    assert a["valid"] == 40 and a["failed"] == 0 and a["requested"] == 40 and a["seed"] == 0

    def by_hand(samples, p):
        """The p-th percentile, linear between the order statistics at rank p/100 (n - 1)."""
        v = sorted(samples)
        r = p / 100 * (len(v) - 1)
        lo = int(r)
        return v[lo] + (r - lo) * (v[min(lo + 1, len(v) - 1)] - v[lo])

    assert design(ground.replace(design={**spec, "percentile": 90.0})).percentile == 90.0  # (the note's)
    for mc, design_percentile in ((a, 95.0), (c, 90.0)):
        v = list(mc["samples"])
        assert mc["mean"] == pytest.approx(sum(v) / len(v), rel=1e-14)
        assert mc["max"] == max(v)
        assert mc["p95"] == pytest.approx(by_hand(v, 95), rel=1e-14)
        assert mc["p99"] == pytest.approx(by_hand(v, 99), rel=1e-14)
        assert mc["percentile"] == design_percentile
        assert mc["design_value"] == pytest.approx(by_hand(v, design_percentile), rel=1e-14)
    assert a["mean"] < a["p95"] < a["p99"] < a["max"]  # (40 distinct samples: every rank differs)


def test_monte_carlo_samples_are_single_runs(ground):
    """Each Monte Carlo phi2 is the full single run of that sampled case (the same engine)."""
    spec = {"drive_class": "HD1", "uncertain": {"beam.damping_ratio": ["uniform", 0.0, 0.04]}, "samples": 3}
    r = design(ground.replace(design=spec))
    lc = r.of_class("HD1")[0]
    rng = np.random.default_rng(0)
    for zeta, phi2 in zip(rng.uniform(0.0, 0.04, 3), lc.monte_carlo["samples"]):
        single = hd.simulate(
            profile_case(ground, drive_profile(design_inputs(ground), "HD1", "A1/B1")[0]).replace(
                beam={"damping_ratio": zeta}
            )
        )
        assert phi2 == pytest.approx(single.summary["phi2"], rel=1e-9)


def test_phi3_release(ground):
    r = design(ground.replace(design={"drive_class": "HD1", "release": {"mass": 2000.0, "at": 1.0}}))
    p3 = r.phi3
    assert p3["en13001_phi3"] == pytest.approx(0.6)
    # a lighter load oscillating from its old equilibrium: below the rigid 1 - 2 dm/m = 0.6 by the
    # pre-release swing. The independent reference (tests/lift_off_reference.py on this profile case
    # with the release) gives 0.55465558, 2.8e-9 from hoistdyn; 1e-6 leaves room for roundoff
    assert p3["simulated"] == pytest.approx(0.55465558, rel=1e-6)
    assert p3["release_time"] == pytest.approx(r.of_class("HD1")[0].summary["lift_off_time"] + 1.0)
    assert r.checks[-1]["clause"] == "EN 13001-2:2014 4.2.2.3"


def test_phi3_without_a_drive_class_releases_the_hd1_profile_slowly(ground):
    """No drive class assumed: the release is simulated on HD1's A1/B1 profile; a slow release takes
    beta3 = 0.5, so EN 13001-2:2014 4.2.2.3 gives 1 - (2000/10000)(1 + 0.5) = 0.7. The simulated value
    is the same lift as HD1's above (the rate only changes the code's formula); the check passes when
    the least hoist load is at least the code's."""
    release = {"mass": 2000.0, "at": 1.0}
    hd1 = design(ground.replace(design={"drive_class": "HD1", "release": release})).phi3
    r = design(ground.replace(design={"release": release, "release_rate": "slow", "hoisting_class": "HC2"}))
    p3 = r.phi3
    assert p3["drive_class"] == "HD1" and p3["drive"] == hd1["drive"]
    assert (p3["released_mass"], p3["after_lift_off"], p3["release_rate"]) == (2000.0, 1.0, "slow")
    assert p3["beta3"] == 0.5 and p3["en13001_phi3"] == pytest.approx(0.7, abs=1e-15)
    assert p3["simulated"] == pytest.approx(hd1["simulated"], rel=1e-12) and p3["error"] is None
    weight = ground.payload.mass * ground.analysis.gravity
    assert p3["min_rope_force_sum_after_release"] == pytest.approx(p3["simulated"] * weight, rel=1e-12)
    assert r.checks[-1] == {
        "check": "least hoist load after the release >= EN 13001-2 phi3 x m g",
        "simulated": p3["simulated"],
        "limit": 0.7,
        "unit": "1",
        "ok": p3["simulated"] >= 0.7,
        "clause": "EN 13001-2:2014 4.2.2.3",
    }
    assert r.checks[-1]["ok"] is False  # 0.555 < 0.7: a slow release of this grab does not pass
    # (no drive class assumed: no phi2 checks; with a class, the release's check comes after them)
    assert len(r.checks) == 1
    r = design(ground.replace(design={"release": release, "drive_class": "HD1", "hoisting_class": "HC2"}))
    heads = [c["check"].split(":")[0] for c in r.checks[:8]]
    assert len(r.checks) == 2 * 4 + 1 and heads == ["HD1 A1/B1"] * 4 + ["HD1 C1"] * 4


def test_cli_design_json_and_note(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text(
        hd.builtin_case_text("paper-on-ground")
        + '\n[design]\ndrive_class = "HD2"\nhoisting_class = "HC2"\ncreep_speed = 0.0133\n'
        'uncertain = { "beam.damping_ratio" = ["uniform", 0.0, 0.03] }\nsamples = 8\n'
    )
    assert main(["design", str(f), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["drive_class"] == "HD2" and len(d["load_cases"]) == 10
    assert d["load_cases"][0]["monte_carlo"]["valid"] == 8
    # the sampled distributions and the seed are recorded (the envelope can be reproduced)
    mc = d["load_cases"][0]["monte_carlo"]
    assert mc["distributions"] == {"beam.damping_ratio": ["uniform", 0.0, 0.03]} and mc["seed"] == 0
    assert d["other_codes_at_rated_speed"]["FEM 1.001 psi"] == 1.15
    assert main(["design", str(f), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "HD2  A1/B1" in out and "checks" in out
    page = (tmp_path / "o" / "design.html").read_text()
    assert page.count("data:image/png;base64,") == 2 and "Provenance" in page and "input_sha256" in page
    assert "http" not in page  # self-contained
    assert "beam.damping_ratio" in page and "seed 0" in page


@pytest.mark.parametrize(
    "table, message",
    [
        ('drive_class = "HD6"', "design.drive_class"),
        ('drive_class = "HD1"\nuncertain = { "beam.spam" = ["uniform", 0, 1] }', "design.uncertain"),
        ('uncertain = { "beam.damping_ratio" = ["uniform", 0, 0.1] }', "needs design.drive_class"),
        ('drive_class = "HD1"\nuncertain = { "beam.damping_ratio" = ["uniform", 0.1, 0] }', "low < high"),
        ('drive_class = "HD1"\nuncertain = { "beam.damping_ratio" = ["beta", 0, 1] }', "design.uncertain"),
        ("creep_speed = 0.2", "design.creep_speed = 0.2 m/s must be below"),
        ('drive_class = "HD3"\ncreep_time = 2.0', "design.creep_time applies to HD2"),
        ("release = { mass = 2.0e4, at = 1.0 }", "design.release.mass"),
        ("release = { mass = 2.0e3, at = 9.0 }", "design.release.at"),
        ("samples = 0", "design.samples"),
        ("percentile = 120", "design.percentile"),
        ("rated_speed = -1", "design.rated_speed"),
        ("colour = 1", "design.colour: unknown key"),
    ],
)
def test_bad_design_tables_are_one_line_errors(tmp_path, capsys, table, message):
    f = tmp_path / "c.toml"
    f.write_text(hd.builtin_case_text("paper-on-ground") + "\n[design]\n" + table + "\n")
    assert main(["design", str(f)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@settings(max_examples=200, deadline=None)
@given(
    st.fixed_dictionaries(
        {},
        optional={
            "drive_class": st.sampled_from(["HD1", "HD2", "HD3", "HD4", "HD5", "HD0", ""]),
            "hoisting_class": st.sampled_from(["HC1", "HC4", "HC9"]),
            "rated_speed": st.floats(-1, 5) | st.just(float("nan")),
            "creep_speed": st.floats(-1, 5) | st.just(float("nan")),
            "acceleration": st.floats(-1, 5),
            "creep_time": st.floats(-1, 50),
            "samples": st.integers(-5, 10**7),
            "percentile": st.floats(-10, 200) | st.just(float("inf")),
            "release": st.fixed_dictionaries({"mass": st.floats(-1, 1e6), "at": st.floats(-1, 10)}),
        },
    )
)
def test_any_design_table_is_valid_or_a_case_error(table):
    case = hd.builtin_case("paper-on-ground")
    try:
        c = case.replace(design=table)
    except hd.CaseError as exc:
        assert "design" in str(exc)
        return
    inputs = design_inputs(c)
    assert 0 < inputs.creep_speed < inputs.rated_speed
    for dc in codes.DRIVE_CLASSES:
        for comb in ("A1/B1", "C1"):
            profile_case(c, drive_profile(inputs, dc, comb)[0])  # every profile is a valid case


@pytest.mark.parametrize(
    "uncertain, says",
    [
        ({"hoist.speed": ["uniform", -1.0, -0.5]}, "hoist.speed"),
        ({"analysis.modes": ["uniform", 1.0, 6.0]}, "analysis.modes"),
    ],
)
def test_a_monte_carlo_whose_samples_are_all_invalid_is_an_error(uncertain, says):
    """KeyError: 'phi2' in design.py when every sample was an invalid case."""
    case = hd.builtin_case("paper-on-ground").replace(
        design={"drive_class": "HD2", "uncertain": uncertain, "samples": 8}
    )
    with pytest.raises(hd.CaseError, match="all 8 Monte Carlo samples") as exc:
        design(case)
    assert says in str(exc.value)


def test_design_check_exits_1_when_a_check_fails(tmp_path, capsys):
    """`hoistdyn design --check` exited 0 whatever the verdicts (scripts and CI could not see a failure)."""
    base = hd.builtin_case_text("paper-on-ground")
    failing = tmp_path / "hc1.toml"
    failing.write_text(base + '\n[design]\ndrive_class = "HD2"\nhoisting_class = "HC1"\n')
    assert main(["design", str(failing), "--json"]) == 0  # without --check: the note, status 0
    capsys.readouterr()
    assert main(["design", str(failing), "--json", "--check"]) == 1
    assert "check(s) fail" in capsys.readouterr().err
    passing = tmp_path / "hc4.toml"
    slow = base.replace("speed = 0.133", "speed = 0.05").replace(
        "damping_ratio = 0.0 ", "damping_ratio = 0.03"
    )
    passing.write_text(slow + '\n[design]\ndrive_class = "HD2"\nhoisting_class = "HC4"\n')
    assert main(["design", str(passing), "--json", "--check"]) == 0
    assert all(c["ok"] for c in json.loads(capsys.readouterr().out)["checks"])


def test_the_whole_drive_profile_peak_beside_phi2(tmp_path, capsys):
    """The paper's crane on the ground with a 0.3 m/s² drive: the whole HD3 profile (creep until
    lift-off, then the ramp to rated speed) peaks at 1.0697 (an independent regime-switching model),
    above EN 13001-2's HC2 value 1.0545, while phi2 with the creep held is 1.0284."""
    f = tmp_path / "hd3.toml"
    f.write_text(
        hd.builtin_case_text("paper-on-ground").replace("# acceleration = 0.3", "acceleration = 0.3")
        + '\n[design]\ndrive_class = "HD3"\nhoisting_class = "HC2"\ncreep_speed = 0.0133\n'
    )
    assert main(["design", str(f), "--json", "--out", str(tmp_path / "o")]) == 0
    d = json.loads(capsys.readouterr().out)
    hd3 = next(
        lc for lc in d["load_cases"] if (lc["drive_class"], lc["load_combination"]) == ("HD3", "A1/B1")
    )
    assert hd3["design_phi2"] == pytest.approx(1.0284, abs=5e-5)
    assert hd3["en13001_phi2"]["HC2"] == pytest.approx(1.0545, abs=5e-5)
    assert hd3["profile_phi2"] == pytest.approx(1.0697, abs=5e-5)
    assert "until lift-off, then ramps to 0.133 m/s" in hd3["profile"]
    assert "HD3 A1/B1" in d["profile_exceeds_class"]  # the designer sees it in the JSON too
    # a profile that lifts off at the rated speed: its phi2 is the whole profile's peak
    hd1 = next(lc for lc in d["load_cases"] if lc["drive_class"] == "HD1")
    assert hd1["profile_phi2"] == hd1["simulated"]["phi2"]
    page = (tmp_path / "o" / "design.html").read_text()
    assert "φ5 (EN 13001-2:2014 4.2.3.1)" in page and "whole profile peaks at 1.0697" in page


def test_without_an_acceleration_the_note_says_why_there_is_no_profile_value():
    case = hd.builtin_case("paper-on-ground").replace(
        design={"drive_class": "HD3", "hoisting_class": "HC2", "creep_speed": 0.0133}
    )
    hd3 = next(lc for lc in design(case).load_cases if lc.drive_class == "HD3")
    assert hd3.profile_phi2 is None and "give hoist.acceleration" in hd3.profile


def test_the_design_figure_footnote_clears_the_axis_label_and_the_checked_class_is_on_top():
    """The footnote overlapped the x-axis label; the checked class's marker hid under another's."""
    import matplotlib.pyplot as plt

    from hoistdyn.outputs.design_note import phi2_classes_figure

    case = hd.builtin_case("paper-on-ground").replace(
        design={"drive_class": "HD3", "hoisting_class": "HC2", "creep_speed": 0.0133}
    )
    fig = phi2_classes_figure(design(case))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    label = ax.xaxis.label.get_window_extent(renderer)
    notes = [t.get_window_extent(renderer) for t in fig.texts]
    assert notes and not any(label.overlaps(n) for n in notes)
    assert all(n.y1 < label.y0 for n in notes)  # below it
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    top = max(ln.get_zorder() for ln in ax.get_lines())
    assert lines["HD3 A1/B1 (simulated, checked)"].get_zorder() == top
    assert (
        lines["HD3 A1/B1 (simulated, checked)"].get_markersize()
        > lines["HD2 A1/B1 (simulated)"].get_markersize()
    )
    plt.close(fig)


def test_the_checks_carry_their_units():
    """The checks table had no units: a deflection in m and a moment in N m beside factors."""
    case = hd.builtin_case("paper-on-ground").replace(design={"drive_class": "HD2", "hoisting_class": "HC2"})
    checks = design(case).to_dict()["checks"]
    units = {c["check"].split(": ", 1)[1].split(" <=")[0]: c["unit"] for c in checks}
    assert units["simulated phi2"] == "1" and units["girder deflection with self-weight"] == "m"
    assert units["girder bending moment with self-weight"] == "N m"


def test_the_design_json_has_exactly_the_documented_fields(ground):
    """Every field of ``hoistdyn design --json`` at every level is the one the user's reference
    (docs/design.md) names and explains, and no other: a renamed or dropped key fails here."""
    case = ground.replace(
        design={
            "drive_class": "HD2",
            "hoisting_class": "HC2",
            "creep_speed": 0.0133,
            "release": {"mass": 2000.0, "at": 1.0},
            "uncertain": {"beam.damping_ratio": ["uniform", 0.0, 0.03]},
            "samples": 4,
        }
    )
    d = design(case).to_dict()
    sampled = next(lc for lc in d["load_cases"] if lc["monte_carlo"])
    found = {
        "the top level": list(d),
        "load_cases[]": list(d["load_cases"][0]),
        "load_cases[].simulated": list(d["load_cases"][0]["simulated"]),
        "load_cases[].monte_carlo": list(sampled["monte_carlo"]),
        "checks[]": list(d["checks"][0]),
        "phi3": list(d["phi3"]),
    }
    documented = documented_fields("design.md", "What `hoistdyn design --json` holds")
    assert set(documented) == set(found)
    for level, keys in found.items():
        assert sorted(keys) == sorted(documented[level]), level
    assert all(list(c) == found["checks[]"] for c in d["checks"])  # the phi3 check's too
    assert all(list(lc) == found["load_cases[]"] for lc in d["load_cases"])


def test_the_whole_drive_profile_of_each_kind_of_load_case(ground):
    """studies.design.whole_profile, branch by branch, with its exact words: the lift-off speed
    (the creep) until lift-off, then the ramp to the rated speed; none for a profile that already
    lifts off at the rated speed (HD2 in C1: v_h,max exactly), for HD2's operator creep time, or
    without an acceleration."""
    from hoistdyn.studies.design import NO_PROFILE_WITHOUT_RAMP, whole_profile

    inputs = design_inputs(ground.replace(design={"creep_speed": 0.0133}))
    ramp = {"speed": 0.133, "acceleration": 0.3, "creep_speed": 0.0133, "creep": "until-lift-off"}
    words = "0.0133 m/s until lift-off, then ramps to 0.133 m/s at 0.3 m/s²"
    hd3 = drive_profile(inputs, "HD3", "A1/B1")[0]
    assert whole_profile(inputs, hd3) == (ramp, words)
    # a [hoist] table that creeps until lift-off already: the creep is its lift-off speed
    assert whole_profile(inputs, dict(ramp)) == (ramp, words)
    rated = "the drive lifts off at the rated speed: phi2 is the peak of the whole profile"
    assert drive_profile(inputs, "HD2", "C1")[0]["speed"] == inputs.rated_speed
    assert whole_profile(inputs, drive_profile(inputs, "HD2", "C1")[0]) == (None, rated)
    timed = design_inputs(ground.replace(design={"creep_speed": 0.0133, "creep_time": 2.0}))
    assert whole_profile(timed, drive_profile(timed, "HD2", "A1/B1")[0]) == (
        None,
        "the profile switches to the rated speed at the operator's time: phi2 is its peak",
    )
    jump = design_inputs(ground.replace(hoist={"acceleration": None}, design={"creep_speed": 0.0133}))
    assert whole_profile(jump, drive_profile(jump, "HD3", "A1/B1")[0]) == (None, NO_PROFILE_WITHOUT_RAMP)


def test_a_load_case_that_fails_leaves_the_checks_of_the_others(ground, monkeypatch):
    """A load case whose run ends in an error is named in ``errors`` and has no checks; the checks of
    the class's other load case are all there (one failure does not end the list)."""
    from hoistdyn.results import batch

    real = batch.summaries

    def first_fails(cases, *args, **kwargs):
        rows = real(cases, *args, **kwargs)
        rows[0] = {**rows[0], "error": "a failed run"}
        return rows

    monkeypatch.setattr(batch, "summaries", first_fails)
    r = design(ground.replace(design={"drive_class": "HD3", "hoisting_class": "HC2", "creep_speed": 0.0133}))
    assert r.errors == ["HD3 A1/B1: a failed run"]
    names = [c["check"] for c in r.checks]
    assert not any(n.startswith("HD3 A1/B1") for n in names)
    assert sum(n.startswith("HD3 C1") for n in names) == 4, names
    failed = r.load_cases[0]
    assert failed.reached_class == ""  # (its whole-profile run is a run of its own)
    assert failed.drive == drive_profile(design_inputs(r.case), "HD3", "A1/B1")[1]


def test_a_whole_profile_run_that_fails_says_why_in_the_profile(ground, monkeypatch):
    """The whole-profile runs come after the load cases' runs in one batch; one that ends in an
    error leaves no profile_phi2, and its words say why. Each such run lasts the ramp to the rated
    speed, (v_h,max - v_lift-off) / a, beyond the case's own analysis.duration."""
    from hoistdyn.results import batch

    real, seen = batch.summaries, []

    def profiles_fail(cases, *args, **kwargs):
        seen.append(list(cases))
        rows = real(cases, *args, **kwargs)
        return rows[:10] + [{**row, "error": "a failed run"} for row in rows[10:]]

    monkeypatch.setattr(batch, "summaries", profiles_fail)
    r = design(ground.replace(design={"creep_speed": 0.0133}))
    (cases,) = seen
    profiles = [lc for lc in r.load_cases if lc.profile.endswith(": a failed run")]
    assert len(cases) == 10 + len(profiles) and profiles
    v, a, duration = 0.133, 0.3, ground.analysis.duration
    for lc, run in zip(profiles, cases[10:]):
        lift = run.hoist.creep_speed
        assert lc.profile_phi2 is None and run.hoist.speed == v and lift < v
        assert (
            lc.profile == f"{lift:.4g} m/s until lift-off, then ramps to 0.133 m/s at 0.3 m/s²: a failed run"
        )
        assert run.analysis.duration == pytest.approx(duration + (v - lift) / a, rel=1e-12)


@pytest.mark.parametrize("drive_class, speed", [("HD3", "1e-07"), ("HD5", "2e-06")])
def test_the_first_profile_is_within_the_budget_too(ground, drive_class, speed):
    """Every profile is checked against the work budget before any run, the first as well: a creep
    of 1e-7 m/s would take days of simulated time to wind in the stretch that lifts the load. HD5
    assumed and a rated speed of 0.2 mm/s: its own A1/B1 pick-up (0.01 v_h,max = 2e-6 m/s, the first
    profile) is the only one over the budget (~1.8e6 cycles; the creep, 0.1 v_h,max, is ten times
    faster)."""
    spec = {"drive_class": drive_class}
    spec |= {"creep_speed": 1e-7} if drive_class == "HD3" else {"rated_speed": 2e-4}
    with pytest.raises(hd.CaseError, match=f"hoist.speed = {speed} m/s"):
        design(ground.replace(design=spec))


def test_the_monte_carlo_reports_progress_and_runs_on_dask_alike(ground):
    """design(progress=...) counts every sample; with a Dask scheduler the samples run as tasks and
    give the same envelope to the last bit."""
    from dask.distributed import Client, LocalCluster, get_task_stream

    spec = {"drive_class": "HD1", "uncertain": {"beam.damping_ratio": ["uniform", 0.0, 0.04]}, "samples": 6}
    case = ground.replace(design=spec)
    done = []
    local = design(case, progress=done.append).of_class("HD1")
    # (two load cases of the assumed class are sampled, A1/B1 and C1)
    assert sum(done) == 2 * 6
    with (
        LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cl,
        Client(cl) as client,
    ):
        with get_task_stream(client) as tasks:
            dist = design(case, scheduler=client).of_class("HD1")
    assert len(tasks.data) >= 2  # the samples ran on the cluster (a task per chunk and load case)
    for a, b in zip(local, dist):
        np.testing.assert_array_equal(a.monte_carlo["samples"], b.monte_carlo["samples"])


def test_the_drive_of_every_load_case_in_words_and_as_a_hoist_table(ground):
    """studies.design.drive_profile against docs/design.md's table of how each class is run (EN
    13001-2:2014 Table 2B), v_h,max = 0.133, v_h,cs = 0.0133 m/s, a = 0.3 m/s²: the [hoist] table and
    the words the note prints; without an acceleration the drive starts at its speed."""
    inputs = design_inputs(ground.replace(design={"creep_speed": 0.0133}))
    c1 = " (C1: lift-off at the speed the class allows in exceptional use)"
    expected = {
        ("HD1", "A1/B1"): (0.133, ""),
        ("HD1", "C1"): (0.133, ""),
        ("HD2", "A1/B1"): (0.0133, " (operator's creep until lift-off)"),
        ("HD2", "C1"): (0.133, c1),
        ("HD3", "A1/B1"): (0.0133, " (creep until lift-off, by the control)"),
        ("HD3", "C1"): (0.133, c1),
        ("HD4", "A1/B1"): (0.0665, " (half the rated speed, stepless)"),
        ("HD4", "C1"): (0.133, c1),
        ("HD5", "A1/B1"): (0.00133, " (automatic pick-up)"),
        ("HD5", "C1"): (0.0665, c1),
    }
    for (dc, comb), (speed, why) in expected.items():
        hoist, words = drive_profile(inputs, dc, comb)
        assert hoist == {"speed": pytest.approx(speed, rel=1e-12), "acceleration": 0.3}, (dc, comb)
        assert words == f"ramps to {speed:.4g} m/s at 0.3 m/s²{why}", (dc, comb)
    step = design_inputs(ground.replace(hoist={"acceleration": None}, design={"creep_speed": 0.0133}))
    assert drive_profile(step, "HD4", "A1/B1") == (
        {"speed": pytest.approx(0.0665, rel=1e-12)},
        "starts at 0.0665 m/s (half the rated speed, stepless)",
    )
    timed = design_inputs(ground.replace(design={"creep_speed": 0.0133, "creep_time": 2.0}))
    assert drive_profile(timed, "HD2", "A1/B1") == (
        {"speed": 0.133, "acceleration": 0.3, "creep_speed": 0.0133, "creep": 2.0},
        "creeps at 0.0133 m/s for 2 s (operator), then ramps to 0.133 m/s at 0.3 m/s²",
    )


def test_the_class_reached_is_the_lowest_whose_phi2_covers_the_design_value(ground):
    """At a creep of 0.05 m/s HD3's A1/B1 lift-off (phi2 ~1.1) is above HC4 by HD3's own phi2,min
    (1.05 + 0.68 x 0.05 = 1.084), though HD1's rule would put it in HC2: the class reached must be read
    with each load case's own class and combination (EN 13001-2:2014 Tables 2A/2B), for every case."""
    r = design(ground.replace(design={"creep_speed": 0.05}))
    for lc in r.load_cases:
        covered = [hc for hc in ("HC1", "HC2", "HC3", "HC4") if lc.phi2 <= lc.en_phi2[hc]]
        assert lc.reached_class == (covered[0] if covered else "above HC4"), (lc.drive_class, lc.combination)
    hd3 = r.of_class("HD3")
    assert hd3[0].en_phi2["HC4"] == pytest.approx(1.05 + 0.68 * 0.05, rel=1e-12)
    assert hd3[0].phi2 > 1.084 and hd3[0].reached_class == "above HC4"
    assert hd3[1].reached_class == "HC4"  # C1 at v_h,max: 1.2735 <= 1.20 + 0.68 x 0.133


def test_the_design_inputs_and_what_was_assumed_for_each_left_out(ground):
    """studies.design.design_inputs: each speed from [design], else [hoist], else the stated default
    (v_h,cs = 0.1 v_h,max), and each assumption in the note's words only where it applies (the
    creep's for HD2/HD3 or all classes, HD5's pick-up, the paper's released load)."""
    rated = "rated speed v_h,max = hoist.speed = 0.133 m/s"
    creep = "no creep speed given: v_h,cs = 0.1 v_h,max = 0.0133 m/s"
    step = "no drive acceleration given: the drive starts at its speed (the paper's start)"
    phi5 = (
        "after lift-off the drive keeps its speed: accelerating the hanging load is EN 13001-2's phi5 "
        "(4.2.3.1), which phi2 does not contain"
    )
    hd5 = (
        "HD5 in A1/B1 (v_h = 0): the load is picked up creeping at 0.01 v_h,max = 0.00133 m/s "
        "(a speed is needed to lift at all)"
    )
    released = (
        'ground.model = "release" (the paper): the payload is let go with unbalanced rope forces, which '
        'adds to phi2 at any speed; a standing load needs ground.model = "supports"'
    )
    every = design_inputs(ground)
    assert (every.rated_speed, every.acceleration) == (0.133, 0.3)
    assert every.creep_speed == pytest.approx(0.0133, rel=1e-12)
    assert every.assumptions == (rated, creep, phi5, hd5)
    given = design_inputs(
        ground.replace(
            hoist={"acceleration": None},
            design={"drive_class": "HD4", "rated_speed": 0.2, "creep_speed": 0.02},
        )
    )
    assert (given.rated_speed, given.creep_speed, given.acceleration) == (0.2, 0.02, None)
    assert given.assumptions == (step, phi5)
    paper = design_inputs(hd.paper_case().replace(design={"drive_class": "HD2"}))
    assert paper.assumptions == (rated, creep, step, phi5, released)
    # (HD3 too takes the creep: its default is stated; HD5 alone states its pick-up)
    assert creep in design_inputs(ground.replace(design={"drive_class": "HD3"})).assumptions
    assert design_inputs(
        ground.replace(design={"drive_class": "HD5", "creep_speed": 0.0133})
    ).assumptions == (
        rated,
        phi5,
        hd5,
    )
    own = design_inputs(
        ground.replace(hoist={"creep_speed": 0.01, "creep": "until-lift-off"}, design={"drive_class": "HD3"})
    )
    assert own.creep_speed == 0.01 and own.assumptions == (rated, phi5)


def test_a_release_after_the_bounce_has_died_down_passes_the_phi3_check(ground):
    """With 20 % girder damping and the release 2.5 s after lift-off, the bounce of the lift-off has
    died down and the release's own undershoot is damped: the least hoist load stays above the
    undamped rigid 1 - 2 dm/m = 0.6, which EN 13001-2:2014 4.2.2.3 gives for a rapid release, and the
    check passes (undamped, as in test_phi3_release, it fails)."""
    damped = ground.replace(beam={"damping_ratio": 0.2}, analysis={"duration": 6.0})
    r = design(damped.replace(design={"drive_class": "HD1", "release": {"mass": 2000.0, "at": 2.5}}))
    assert r.phi3["en13001_phi3"] == pytest.approx(0.6, abs=1e-15)
    assert r.phi3["simulated"] > 0.61 and r.checks[-1]["ok"] is True
