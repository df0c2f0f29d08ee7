"""Issue 10, first step: per-rope loads, peak timing, provenance, and the sweep's error column."""

import hashlib
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import hoistdyn as hd
from hoistdyn.model.plausibility import PlausibilityWarning
from hoistdyn.model.statics import hanging_rope_forces
from test_lift_off_reference import CASES


def test_phi2_per_rope_is_each_rope_over_its_hanging_share(paper_result, paper):
    s = paper_result.summary
    share = hanging_rope_forces(paper)  # F1 = m g l2 / (l1 + l2), F2 = m g l1 / (l1 + l2)
    assert share.sum() == pytest.approx(paper.payload.mass * paper.analysis.gravity)
    np.testing.assert_allclose(s["phi2_per_rope"], np.asarray(s["max_rope_force"]) / share, rtol=1e-14)
    # the paper case: the left hoist sees more than the sum's phi2 says
    assert s["phi2_per_rope"][0] > s["phi2"] * 1.1
    t1, end = s["lift_off_time"], s["lift_off_time"] + paper.analysis.duration
    assert all(t1 <= t <= end for t in s["min_rope_force_time"])
    assert 0 < s["max_rope_force_sum_time"] <= end
    assert all(0 < t <= end for t in s["max_rope_force_time"])


def test_a_peak_at_the_end_of_the_simulated_time_warns(paper):
    """The issue: over 30 s of the undamped paper case D3 peaks at 29.6 s."""
    with pytest.warns(PlausibilityWarning, match="in the last 10 % of the simulated time"):
        s = hd.simulate(paper.replace(analysis={"duration": 30.0})).summary
    assert s["max_beam_deflection_time"] > s["lift_off_time"] + 27.0


def test_results_carry_provenance_and_derived_inputs(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(hd.paper_case_text())
    subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "run", str(f), "--out", str(tmp_path / "o")],
        check=True,
        capture_output=True,
    )
    ds = xr.open_dataset(tmp_path / "o" / "results.nc", engine="scipy")
    assert ds.attrs["input"] == str(f)
    assert ds.attrs["input_sha256"] == hashlib.sha256(f.read_bytes()).hexdigest()
    assert ds.attrs["hoistdyn_version"] == hd.__version__
    assert ds.attrs["bending_stiffness_EI"] == pytest.approx(2.06e11 * 9.0e-3)
    np.testing.assert_allclose(ds.attrs["rope_stiffness"], [2.5e6, 2.5e6])
    np.testing.assert_allclose([ds.attrs["arm_l1"], ds.attrs["arm_l2"]], [2.3, 1.4])
    assert hd.case_from_dict(json.loads(ds.attrs["case_json"])) == hd.paper_case()
    page = (tmp_path / "o" / "report.html").read_text()
    assert "Provenance" in page and ds.attrs["input_sha256"] in page


def test_error_is_missing_for_good_rows_in_every_output(paper, tmp_path):
    df = hd.sweep(paper, {"payload.centre": [3.7, 9.0]})
    assert df["error"].isna().tolist() == [True, False]
    df.to_csv(tmp_path / "r.csv", index=False)
    back = pd.read_csv(tmp_path / "r.csv")
    assert back["error"].notna().tolist() == [False, True]  # df.error.notna() marks the failed row only
    df.to_parquet(tmp_path / "r.parquet", index=False)
    assert pd.read_parquet(tmp_path / "r.parquet")["error"].isna().tolist() == [True, False]


def test_every_sweep_gives_a_summary_and_a_picture(tmp_path, capsys):
    from hoistdyn.cli import main
    from hoistdyn.studies.sweeps import sweep_summary

    out = tmp_path / "two.csv"
    argv = [
        "sweep",
        "--vary",
        "hoist.speed=0.1,0.3",
        "--vary",
        "payload.centre=3.5,3.9,9.0",
        "--out",
        str(out),
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "extremes over the valid cases" in text and (tmp_path / "two_map.png").stat().st_size > 10_000
    table = pd.read_csv(tmp_path / "two_summary.csv")
    df = pd.read_csv(out)
    ok = df[df["error"].isna()]
    top = table[(table.output == "phi2") & (table.extreme == "max")].iloc[0]
    assert top["value"] == ok["phi2"].max()
    assert ok.loc[ok["phi2"].idxmax(), "hoist.speed"] == top["hoist.speed"]
    assert len(sweep_summary(df, ["hoist.speed", "payload.centre"])) == len(table)
    assert main(["sweep", "--vary", "beam.damping_ratio=0,0.02", "--out", str(tmp_path / "one.csv")]) == 0
    assert (tmp_path / "one_lines.png").stat().st_size > 10_000


def test_slack_flags_per_rope(paper_result):
    import warnings

    assert paper_result.summary["rope_went_slack"] == [False, False]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fast = hd.simulate(hd.builtin_case("paper-on-ground").replace(hoist={"speed": 0.6})).summary
    assert fast["rope_went_slack"] == [True, True]
    assert fast["min_rope_force"] == [0.0, 0.0] and fast["slack_events"] >= 2


def test_the_report_lists_the_warnings(paper):
    """The end-of-time peak warning reaches the report too (not only stderr and --json)."""
    from hoistdyn.outputs.report import html_report

    with pytest.warns(PlausibilityWarning):
        r = hd.simulate(paper.replace(analysis={"duration": 30.0}))
    text = html_report(r, {"modes": (3, 6), "max_beam_deflection": (1, 1), "max_rope_force_sum": (1, 1)}, {})
    assert "<h2>Warnings</h2>" in text and "in the last 10 % of the simulated time" in text
    quiet = html_report(
        hd.simulate(paper), {"modes": (3, 6), "max_beam_deflection": (1, 1), "max_rope_force_sum": (1, 1)}, {}
    )
    assert "<h2>Warnings</h2>" not in quiet


# carriages listed right to left: 15.5 m (roped), 9 m (roped), 20 m (a lumped mass)
THREE = CASES["supports_ramp_three_carriages"]


def test_one_naming_scheme_everywhere(tmp_path, capsys):
    """Carriages 1, 2, 3 in case order with their positions (the first listed is on the right),
    ropes 1 left / 2 right, the girder's peak D_girder: in the CLI, the report, results.nc, validate."""
    from hoistdyn.cli import _print_validation, main
    from hoistdyn.outputs.report import html_report

    f = tmp_path / "three.toml"
    f.write_text(THREE)
    assert main(["run", str(f)]) == 0
    out = capsys.readouterr().out
    assert "max |carriage displacement| D1, D2, D3 (m)" in out and "carriages 1..3 at x (m)" in out
    assert "15.5, 9, 20" in out and "D_girder" in out and "D3 max" not in out
    case = hd.loads_case(THREE)
    r = hd.simulate(case)
    text = html_report(r, {"modes": (3, 6), "max_beam_deflection": (1, 1), "max_rope_force_sum": (1, 1)}, {})
    for i, x in enumerate((15.5, 9, 20)):
        assert f"D{i + 1}, max |carriage {i + 1} (x = {x:g} m) displacement|" in text
    assert "carriage 0" not in text and "D_girder, max |girder deflection|" in text
    ds = r.to_xarray()
    assert list(ds.carriage.values) == [1, 2, 3] and list(ds.carriage_position.values) == [15.5, 9.0, 20.0]
    # rope 1 is the left one: it hangs from carriage 2 (x = 9 m)
    assert list(ds.rope.values) == [1, 2] and list(ds.rope_carriage.values) == [2, 1]
    s = r.summary
    _print_validation(
        {
            "analytical": s,
            "multibody": {**s, "model": "the same, for the labels"},
            "relative_error_percent": {
                k: np.zeros_like(np.asarray(v, float)).tolist() if isinstance(v, list) else 0.0
                for k, v in s.items()
                if not isinstance(v, str | bool | type(None))
            },
        }
    )
    table = capsys.readouterr().out
    assert "D1 max |carriage 1 (x = 15.5 m)|" in table and "D3 max |carriage 3 (x = 20 m)|" in table
    assert "left carriage" not in table and "D_girder max |girder deflection|" in table


def test_run_out_prints_each_warning_once(tmp_path, capsys):
    """`run --out` re-ran the case for the report's modal convergence and printed its warnings again."""
    from hoistdyn.cli import main

    f = tmp_path / "fast.toml"
    f.write_text(hd.builtin_case_text("paper-on-ground").replace("speed = 0.133", "speed = 0.6"))
    assert main(["run", str(f), "--out", str(tmp_path / "o")]) == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("hoistdyn: warning:")]
    assert any("rope length changes by" in ln for ln in lines)
    assert len(lines) == len(set(lines)), lines
    page = (tmp_path / "o" / "report.html").read_text()
    assert page.count("rope length changes by") == 1


@pytest.mark.parametrize("name, modes", [("paper", 3), ("paper-on-ground", 6), ("three", 3)])
def test_the_output_budget_counts_the_values_the_dataset_stores(name, modes):
    """The thinning budget assumed 100 values per instant; the dataset holds about 190, so a long
    run wrote a results.nc of 307 MB where the budget is 200 MB."""
    from hoistdyn.model.plausibility import values_per_instant

    case = hd.loads_case(THREE) if name == "three" else hd.builtin_case(name)
    case = case.replace(analysis={"modes": modes})
    ds = hd.simulate(case).to_xarray()
    stored = sum(v.size for v in ds.data_vars.values() if "time" in v.dims) / ds.sizes["time"]
    # exact with two roped carriages; an unroped one has no rope series (counted: the estimate errs high)
    assert stored <= values_per_instant(case) <= 1.05 * stored


def test_linear_ropes_never_go_slack(paper):
    """The paper's linear ropes carry load (or push) in every regime; the engine does not track
    their taut flags, and the summary read them as 'slack' after lift-off: rope_went_slack was
    [True, True] and the dataset's regimes said "ropes 1 and 2 slack" for every linear-rope run
    (found by the independent reference's release_linear_ropes case)."""
    import warnings

    linear = paper.replace(analysis={"ropes": "linear"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlausibilityWarning)
        result = hd.simulate(linear)
    assert result.summary["rope_went_slack"] == [False, False]
    assert min(result.summary["min_rope_force"]) > 0  # (this lift's ropes stay in tension)
    ds = result.to_xarray()
    assert set(ds["regime"].values.tolist()) == {"held on the ground", "free"}
    assert ds["rope_taut"].values.all()
    # and a sweep's rows say the same
    row = hd.sweep(linear, {"hoist.speed": [linear.hoist.speed]}).iloc[0]
    flags = [k for k in row.index if k.startswith("rope_went_slack")]
    assert len(flags) == 2 and not row[flags].any()


def test_the_phi2_read_out_alone_equals_the_full_summary(paper):
    """``quantities="phi2"`` (the design check's Monte Carlo) reads F1 + F2 alone: the same read-out
    and peak search as the full summary, so lift_off_time, max_rope_force_sum and phi2 agree to
    roundoff; also for the paper formulation, whose eq. 33 counts the lifting phase only, and on
    supports, where the load is carried off the ground in several regimes."""
    import warnings

    from hoistdyn.results.batch import summary_columns
    from hoistdyn.results.metrics import PHI2_KEYS

    cases = [
        paper.replace(hoist={"speed": v}, analysis={"formulation": f})
        for v in (0.1, 0.4)
        for f in ("consistent", "paper")
    ] + [hd.builtin_case("paper-on-ground").replace(hoist={"speed": v}) for v in (0.1, 0.4)]
    # a load that leaves the ground at once (one regime only), and one that cannot within its bound
    cases += [hd.loads_case(CASES["dashpots_lift_the_load_at_once"]), paper]
    bounds = np.r_[np.full(len(cases) - 1, 60.0), 0.05]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full, _ = summary_columns(cases, bounds=bounds)
        alone, errors = summary_columns(cases, quantities="phi2", bounds=bounds)
        one = summary_columns(cases[-2:-1], quantities="phi2")[0]
    assert set(alone) == set(PHI2_KEYS) and errors[:-1] == [None] * (len(cases) - 1)
    assert "does not leave the ground within 0.05 s" in errors[-1]
    for key in PHI2_KEYS:
        assert alone[key].dtype == float and np.isnan(alone[key][-1]), key
        np.testing.assert_allclose(alone[key], full[key], rtol=1e-13, atol=0, err_msg=key)
        assert one[key] == pytest.approx(alone[key][-2], rel=1e-13)  # (alone in its batch)
    # the whole summary of a batch whose cases change regime at different instants, case by case as
    # each alone (the peaks are merged per case over the segments each case is in)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for b, case in enumerate(cases[:-1]):
            single = summary_columns([case])[0]
            for key, v in full.items():
                np.testing.assert_allclose(v[b], single[key][0], rtol=1e-9, atol=1e-12, err_msg=key)
    # (phi2 = max (F1 + F2) / (m g), eq. 33)
    weight = np.array([c.payload.mass * c.analysis.gravity for c in cases])
    np.testing.assert_allclose(alone["phi2"], alone["max_rope_force_sum"] / weight, rtol=1e-14)


def test_a_summary_row_has_the_types_of_the_json():
    """``column_row``: counts are ints, flags bools, an absent value None, per-carriage lists keep
    a failed case's NaN, and a sweep's frequencies (padded with NaN to the batch's largest mode
    count) lose the padding; a failed case's flag is None, not True (bool(nan) is True)."""
    from hoistdyn.results.metrics import column_row

    cols = {
        "modes": np.array([3.0, np.nan]),
        "landings": np.array([2.0, np.nan]),
        "rope_went_slack": np.array([[0.0, 1.0], [np.nan, np.nan]]),
        "frequencies_hz": np.array([[1.5, 4.0, np.nan], [np.nan, np.nan, np.nan]]),
        "max_rope_force": np.array([[1.0, 2.0], [np.nan, np.nan]]),
        "phi3": np.array([np.nan, np.nan]),
        "phi2": np.array([1.25, np.nan]),
    }
    row = column_row(cols, 0)
    assert row == {
        "modes": 3,
        "landings": 2,
        "rope_went_slack": [False, True],
        "frequencies_hz": [1.5, 4.0],
        "max_rope_force": [1.0, 2.0],
        "phi3": None,
        "phi2": 1.25,
    }
    assert [type(row[k]) for k in ("modes", "landings", "phi2")] == [int, int, float]
    assert all(type(e) is bool for e in row["rope_went_slack"])
    failed = column_row(cols, 1)
    assert failed["modes"] is None and failed["landings"] is None and failed["phi3"] is None
    assert failed["rope_went_slack"] == [None, None] and failed["frequencies_hz"] == []
    assert np.isnan(failed["phi2"]) and len(failed["max_rope_force"]) == 2
    assert all(np.isnan(failed["max_rope_force"]))  # (a carriage's entry stays, as NaN)


def test_the_summary_s_stress_rope_length_change_and_modes_by_hand():
    """max_bending_stress = the total moment's peak over W (beam.section_modulus); rope_length_change
    = the rope wound in by the end over the shortest rope, the drive's creep until lift-off at
    creep_speed and then the rated speed (jumps: no ramp); modes = analysis.modes."""
    import warnings

    case = hd.builtin_case("paper-on-ground").replace(
        beam={"section_modulus": 0.02}, hoist={"creep_speed": 0.05, "creep": "until-lift-off"}
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = hd.simulate(case).summary
    assert s["max_bending_stress"] == pytest.approx(s["total_max_bending_moment"] / 0.02, rel=1e-12)
    t1, end = s["lift_off_time"], s["lift_off_time"] + case.analysis.duration
    wound = 0.05 * t1 + case.hoist.speed * (end - t1)
    shortest = min(case.carriage[i].rope.length for i in case.roped_carriages)
    assert s["rope_length_change"] == pytest.approx(wound / shortest, rel=1e-12)
    assert s["modes"] == case.analysis.modes and isinstance(s["modes"], int)


def test_a_slack_rope_s_least_force_is_timed_at_its_first_slack_instant_after_lift_off():
    """A slack rope's least force, 0, lasts an interval: min_rope_force_time is its start, the first
    regime after lift-off in which the rope is slack (the fast hoist's ropes go slack and land)."""
    import warnings

    from test_lift_off_reference import CASES

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = hd.simulate(hd.loads_case(CASES["fast_hoist_plastic_landing"]))
    s, t1 = result.summary, result.lift_off_time
    regimes = result.trajectory.regimes
    slack = 0
    for i in range(2):
        starts = [start for start, _, r in regimes if start >= t1 and not r.taut[i]]
        if starts:
            slack += 1
            assert s["min_rope_force"][i] == 0.0
            assert s["min_rope_force_time"][i] == starts[0]
    assert slack >= 1
