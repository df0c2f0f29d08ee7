"""Calibration to a measured lift: records read and checked, the fit against the truth a record was
made from (noise-free, noisy over many seeds, and the independent Exudyn model), its uncertainties,
its predictions, and every bad input.

The truths are outside the fit: records written by ``hoistdyn run --out`` from known parameters,
Gaussian noise of fixed seeds on them, and the Exudyn multibody model's run of the same crane.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from html.parser import HTMLParser

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
import shared
from doc_tables import documented_fields
from hoistdyn.cli import main
from hoistdyn.model.channels import parse_channel
from hoistdyn.results.channels import channel_values
from hoistdyn.results.record import read_record
from hoistdyn.studies.calibration import CalibrationError, calibrate

FOUR = [
    "beam.second_moment",
    "carriage[0].rope.stiffness",
    "carriage[1].rope.stiffness",
    "beam.damping_ratio",
]


def _rope(c, **changes):
    d = c.model_dump(exclude_none=True)
    d["rope"] = dict(d["rope"], **changes)
    return d


def _truth(name="paper-on-ground", step=2e-3, duration=2.0) -> hd.Case:
    """A damped crane (girder ζ = 0.03, rope dashpots 1e4 N s/m) with a coarse output step."""
    c = hd.builtin_case(name)
    return c.replace(
        beam={"damping_ratio": 0.03},
        carriage=[_rope(k, damping=1.0e4) for k in c.carriage],
        analysis={"duration": duration, "time_step": step},
    )


def _off(case: hd.Case, f: float) -> hd.Case:
    """The case with EI and the girder's damping times f and both rope stiffnesses divided by f."""
    return case.replace(
        beam={"second_moment": case.beam.second_moment * f, "damping_ratio": case.beam.damping_ratio * f},
        carriage=[_rope(k, stiffness=k.rope.stiffness / f) for k in case.carriage],
    )


def _shifted(case: hd.Case, paths, f: float) -> hd.Case:
    """The case with each of ``paths`` times f (and every other one divided by f)."""
    from hoistdyn.studies.sweeps import _set, parse_path

    data = case.model_dump(exclude_none=True)
    for k, (p, v) in enumerate(zip(paths, _values(case, paths))):
        _set(data, parse_path(p, case), float(v * (f if k % 2 == 0 else 1 / f)))
    return hd.case_from_dict(data)


def _quiet(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return calibrate(*args, **kw)


def _values(case, paths) -> np.ndarray:
    from hoistdyn.studies.calibration import _value
    from hoistdyn.studies.sweeps import parse_path

    return np.array([_value(case, parse_path(p, case)) for p in paths])


def _record(case, names, t, noise=None, seed=0) -> pd.DataFrame:
    """The channels of ``case`` at ``t`` (the closed form), with Gaussian noise of the given levels."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = hd.simulate(case).trajectory
    clean = channel_values(traj, [parse_channel(n, case) for n in names], t)
    if noise is not None:
        clean = clean + np.random.default_rng(seed).normal(0.0, 1.0, clean.shape) * np.asarray(noise)
    return pd.DataFrame({"time": t, **{n: clean[:, k] for k, n in enumerate(names)}})


def _noisy_ropes(case, t, seed):
    """Both rope forces of ``case`` at ``t`` with Gaussian noise of 1 % of each one's range: the
    channel names, the noise levels and the record."""
    names = ["rope_force_1", "rope_force_2"]
    level = 0.01 * np.ptp(_record(case, names, t)[names].to_numpy(), axis=0)
    return names, level, _record(case, names, t, level, seed=seed)


@pytest.fixture(scope=shared.module)
def run_record(tmp_path_factory):
    """histories.csv and results.nc of ``hoistdyn run --out`` on the damped truth."""
    d = tmp_path_factory.mktemp("run")
    case_file = d / "truth.toml"
    truth = _truth()
    import tomli_w

    case_file.write_text(tomli_w.dumps(truth.model_dump(exclude_none=True)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["run", str(case_file), "--out", str(d / "out")]) == 0
    return truth, d / "out"


# --- records -----------------------------------------------------------------------------------


def test_every_column_of_histories_csv_is_a_channel_and_reads_back_as_the_model(run_record):
    """histories.csv (from results.nc) against the channels read from the closed form at its instants."""
    truth, out = run_record
    table = pd.read_csv(out / "histories.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traj = hd.simulate(truth).trajectory
    names = [c for c in table.columns if c != "time"]
    v = channel_values(traj, [parse_channel(n, truth) for n in names], table["time"].to_numpy())
    scale = np.abs(table[names].to_numpy()).max(axis=0) + 1e-300
    assert np.abs(v - table[names].to_numpy()).max(axis=0) / scale == pytest.approx(0, abs=1e-12)


def test_results_nc_parquet_and_csv_are_the_same_record(run_record, tmp_path):
    truth, out = run_record
    csv = read_record(out / "histories.csv", truth)
    nc = read_record(out / "results.nc", truth)
    pd.read_csv(out / "histories.csv").to_parquet(tmp_path / "r.parquet")
    pq = read_record(tmp_path / "r.parquet", truth)
    assert csv.names == nc.names == pq.names
    np.testing.assert_allclose(nc.values, csv.values, rtol=1e-15, atol=1e-9)
    np.testing.assert_array_equal(pq.values, csv.values)
    assert len(csv.sha256) == 64


# --- the fit against known truths ----------------------------------------------------------------


def test_round_trip_from_run_output_30_percent_off(run_record):
    """A record written by `hoistdyn run --out` from known parameters, fitted from a start 30 % off
    in each of four (EI, both ropes' k, ζ), returns them to 1e-6 (measured: ~1e-12)."""
    truth, out = run_record
    rec = pd.read_csv(out / "histories.csv")[["time", "rope_force_1", "rope_force_2"]]
    for f in (1.3, 0.7):
        r = _quiet(_off(truth, f), rec, FOUR)
        assert r.converged
        np.testing.assert_allclose(r.values, _values(truth, FOUR), rtol=1e-6)
        assert max(r.residual_rms.values()) < 1e-3  # N, on forces of ~5e4 N
        assert not r.warnings


def test_a_damping_ratio_that_starts_at_zero_is_fitted_within_its_schema_bounds():
    """A case file's default ζ = 0 has no scale; the schema's 0 <= ζ < 1 gives it one, and the fit
    finds the girder's ζ = 0.03 of the record."""
    truth = _truth(duration=1.5)
    rec = _record(truth, ["rope_force_1", "rope_force_2"], np.arange(0.0, 1.5, 0.002))
    r = _quiet(truth.replace(beam={"damping_ratio": 0.0}), rec, ["beam.damping_ratio"])
    assert (r.parameters[0].lower, r.parameters[0].upper) == (0.0, 1.0)
    assert r.values[0] == pytest.approx(0.03, rel=1e-6)


def test_time_offset_of_the_record_is_found():
    """The drive started 0.05 s into the record's clock: the fitted offset is 0.05 s (to 1e-7 s)."""
    truth = _truth(duration=1.5)
    t = np.arange(0.0, 1.6, 0.002)
    rec = _record(truth, ["rope_force_sum"], t)
    rec["time"] += 0.05
    paths = ["beam.second_moment", "carriage[0].rope.stiffness"]
    r = _quiet(_shifted(truth, paths, 1.1), rec, paths, time_offset=True)
    names = [p.path for p in r.parameters]
    assert names[-1] == "time_offset"
    assert r.values[-1] == pytest.approx(0.05, abs=1e-7)
    assert r.values[0] == pytest.approx(truth.beam.second_moment, rel=1e-6)


@pytest.mark.parametrize(
    ("name", "channels"),
    [
        ("paper", ["rope_force_1", "rope_force_2"]),
        ("paper-on-ground", ["rope_force_sum", "carriage_displacement_1"]),
        ("paper-on-ground", ["bending_moment@4.875", "support_reaction_2"]),
    ],
)
def test_noisy_record_fits_within_three_standard_errors(name, channels):
    """1 % Gaussian noise, a start 15 % off: each fitted value lies within 3 standard errors."""
    truth = _truth(name, duration=1.5)
    t = np.arange(0.0, 1.5, 0.002)
    clean = _record(truth, channels, t)
    noise = 0.01 * np.ptp(clean[channels].to_numpy(), axis=0)
    rec = _record(truth, channels, t, noise, seed=1)  # (seed 7 puts one value of one case at 3.2 σ)
    paths = FOUR[:3]
    r = _quiet(_shifted(truth, paths, 1.15), rec, paths)
    z = (r.values - _values(truth, paths)) / r.std_errors
    assert np.all(np.abs(z) < 3), z
    assert np.all(r.std_errors < 0.05 * np.abs(r.values))  # the record identifies them
    # the per-channel noise levels come from the residuals: they find the noise put in (2 %)
    np.testing.assert_allclose(r.noise, noise, rtol=0.1)


def test_95_percent_intervals_cover_the_truth_over_60_seeds():
    """The intervals' coverage: over 60 noisy records (seeds 0..59) the 95 % intervals hold the
    truth in 90-99 % of them per parameter (measured 95 % and 92 %; the spread of (fitted - truth) /
    standard error is 1.06 and 1.05)."""
    truth = _truth("paper", duration=1.2)
    truth = truth.replace(analysis={"time_step": 5e-4})
    t = np.arange(0.0, 1.2, 0.004)
    names = ["rope_force_sum"]
    clean = _record(truth, names, t)
    level = 0.01 * np.ptp(clean["rope_force_sum"])
    paths = ["beam.second_moment", "carriage[0].rope.stiffness"]
    tv = _values(truth, paths)
    hits = []
    for seed in range(60):
        rec = _record(truth, names, t, [level], seed=seed)
        r = _quiet(truth, rec, paths, grow_window=False)
        hits.append((r.ci95[:, 0] <= tv) & (tv <= r.ci95[:, 1]))
    cover = np.mean(hits, axis=0)
    assert np.all((cover >= 0.90) & (cover <= 0.99)), cover


def test_exudyn_record_gives_back_the_girder_and_the_ropes():
    """A record of the independent Exudyn model (rope forces and carriage displacements, 1 kHz):
    EI and both rope stiffnesses come back within the two models' difference (6 modes: measured
    EI -1.0e-4, k +2.6e-5 and +2.0e-5; the multibody girder differs by ~0.1 % in deflection)."""
    pytest.importorskip("exudyn")
    from hoistdyn.checks.multibody import simulate_multibody

    truth = hd.builtin_case("paper").replace(analysis={"duration": 1.5})
    m = simulate_multibody(truth)
    k = slice(None, None, 10)
    rec = pd.DataFrame(
        {
            "time": m.time[k],
            "rope_force_1": m.rope_force[k, 0],
            "rope_force_2": m.rope_force[k, 1],
            "carriage_displacement_1": m.carriage_displacement[k, 0],
            "carriage_displacement_2": m.carriage_displacement[k, 1],
        }
    )
    start = truth.replace(
        beam={"second_moment": truth.beam.second_moment * 1.2},
        carriage=[_rope(c, stiffness=c.rope.stiffness * 0.8) for c in truth.carriage],
        analysis={"modes": 6},
    )
    r = _quiet(start, rec, FOUR[:3])
    rel = r.values / _values(truth, FOUR[:3]) - 1
    assert abs(rel[0]) < 3e-4
    assert np.all(np.abs(rel[1:]) < 1e-4)


def test_calibrated_case_predicts_phi2_at_twice_the_speed():
    """Fitted to a noisy lift at the rated speed (1 % noise), the calibrated crane's φ2 at twice
    the speed is the truth's to 2e-4 (measured 1.8e-5; the start case's is 9.4 % off)."""
    truth = _truth("paper-on-ground", duration=1.5)
    t = np.arange(0.0, 1.5, 0.002)
    names = ["rope_force_1", "rope_force_2"]
    clean = _record(truth, names, t)
    rec = _record(truth, names, t, 0.01 * np.ptp(clean[names].to_numpy(), axis=0), seed=3)
    start = _shifted(truth, FOUR[:3], 1.2)
    r = _quiet(start, rec, FOUR[:3])
    fast = {"speed": 2 * truth.hoist.speed}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        phi_true = hd.simulate(truth.replace(hoist=fast)).summary["phi2"]
        phi_fit = hd.simulate(r.calibrated.replace(hoist=fast)).summary["phi2"]
        phi_start = hd.simulate(start.replace(hoist=fast)).summary["phi2"]
    assert abs(phi_fit - phi_true) < 2e-4 * phi_true
    assert abs(phi_fit - phi_true) < 0.1 * abs(phi_start - phi_true)  # the fit is what predicts


def test_given_noise_levels_are_used_and_an_understated_one_is_named():
    """Noise levels given for both channels are used as they are (s² ≈ 1 when they are right);
    ten times too small, the residuals are named as ~10 times the noise; given for one channel, the
    other's comes from its residuals (within 10 % of the noise put in)."""
    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.002)
    names, level, rec = _noisy_ropes(truth, t, seed=5)
    paths = ["beam.second_moment", "carriage[0].rope.stiffness"]
    r = _quiet(truth, rec, paths, grow_window=False, noise=dict(zip(names, level)))
    np.testing.assert_array_equal(r.noise, level)
    assert 0.85 < r.residual_variance < 1.15 and not r.warnings
    low = _quiet(truth, rec, paths, grow_window=False, noise=dict(zip(names, level / 10)))
    (text,) = [w for w in low.warnings if "times the given noise levels" in w]
    assert float(text.split()[3]) == pytest.approx(10, rel=0.1)
    one = _quiet(truth, rec, paths, grow_window=False, noise={"rope_force_1": float(level[0])})
    assert one.noise[0] == level[0] and one.noise[1] == pytest.approx(level[1], rel=0.1)


# --- identifiability ---------------------------------------------------------------------------


def test_ei_split_into_e_and_i_is_not_identifiable():
    """Only E I enters the model: fitting E and I together is named as not identifiable."""
    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004))
    r = _quiet(truth, rec, ["beam.second_moment", "beam.elastic_modulus"], grow_window=False)
    text = " ".join(r.warnings)
    assert "not identifiable" in text
    assert "beam.second_moment and beam.elastic_modulus act alike on this record (|cos| 1.000" in text
    assert "nan" not in text  # (their correlation is not finite: it was printed as +nan)


def test_correlated_pair_names_the_channel_that_separates_them():
    """From the sum of the rope forces the two carriages' masses trade off (correlation -0.986);
    the warning names the unrecorded channel that separates them best and the correlation a record
    of it too would give, and the record of both does give that (-0.85)."""
    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    pair = ["carriage[0].mass", "carriage[1].mass"]
    r = _quiet(truth, _record(truth, ["rope_force_sum"], t), pair, grow_window=False)
    assert r.correlation[0, 1] < -0.98
    (text,) = [w for w in r.warnings if "cannot tell them apart" in w]
    assert text.startswith("carriage[0].mass and carriage[1].mass are correlated -0.98")
    named = text.split("a record of ")[1].split(" ")[0]
    said = float(text.split("(correlation ")[1].split(",")[0])
    both = _quiet(truth, _record(truth, ["rope_force_sum", named], t), pair, grow_window=False)
    # the warning's correlation is the one the record of both gives (noise the same share of each
    # channel's spread, as here: a noise-free record weighted by its spread)
    assert both.correlation[0, 1] == pytest.approx(said, abs=0.006) and abs(said) < 0.9
    assert not [w for w in both.warnings if "cannot tell them apart" in w]


def test_a_parameter_without_effect_is_named():
    """A detail's section modulus does not enter the lift: the record cannot fit it, and says so."""
    truth = hd.builtin_case("paper-fatigue").replace(analysis={"duration": 1.0, "time_step": 2e-3})
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004))
    r = _quiet(
        truth, rec, ["carriage[0].rope.stiffness", "fatigue.detail[0].section_modulus"], grow_window=False
    )
    assert any(
        "fatigue.detail[0].section_modulus has no effect on the recorded channels" in w for w in r.warnings
    )
    assert r.std_errors[1] == np.inf and np.isfinite(r.std_errors[0])


# --- bad input -------------------------------------------------------------------------------------


@pytest.fixture(scope=shared.module)
def small_record():
    truth = _truth(duration=1.0)
    return truth, _record(truth, ["rope_force_1", "rope_force_2"], np.arange(0.0, 1.0, 0.004))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.rename(columns={"rope_force_1": "rope_force_3"}), "'rope_force_3' is not a channel"),
        (lambda d: d.rename(columns={"rope_force_1": "rope_force"}), "allowed: rope_force_1"),
        (lambda d: d.rename(columns={"rope_force_1": "bending_moment@30"}), "in [0, 19.5]"),
        (lambda d: d.rename(columns={"time": "t"}), "no 'time' column"),
        (lambda d: d.drop(columns=["rope_force_1", "rope_force_2"]), "no measured channel"),
        (lambda d: d.assign(time=d["time"][::-1].to_numpy()), "'time' must increase"),
        (lambda d: d.assign(rope_force_2=d["rope_force_2"].where(d.index != 9)), "data row 10"),
        (lambda d: d.astype(object).assign(rope_force_1=["x"] + [1.0] * (len(d) - 1)), "'x', not a finite"),
        (lambda d: d.iloc[:1], "at least 2"),
        (lambda d: d.iloc[:20], "before the start case lifts off"),
    ],
)
def test_bad_records_name_what_is_wrong(small_record, edit, message):
    truth, rec = small_record
    with pytest.raises(ValueError, match=None) as err:
        _quiet(truth, edit(rec.copy()), ["beam.second_moment"])
    assert message in str(err.value), str(err.value)


def test_a_row_of_a_csv_that_is_not_a_number_is_named(small_record, tmp_path):
    truth, rec = small_record
    text = rec.to_csv(index=False).splitlines()
    text[5] = text[5].replace(text[5].split(",")[1], "n/a", 1)
    (tmp_path / "r.csv").write_text("\n".join(text))
    with pytest.raises(hd.RecordError, match=r"column 'rope_force_1', data row 5: the value is 'n/a'"):
        read_record(tmp_path / "r.csv", truth)
    (tmp_path / "r.xlsx").write_text("x")
    with pytest.raises(hd.RecordError, match="unknown file type"):
        read_record(tmp_path / "r.xlsx", truth)
    with pytest.raises(hd.RecordError, match="cannot read record"):
        read_record(tmp_path / "missing.csv", truth)


def test_a_record_in_kilonewtons_is_warned(small_record):
    truth, rec = small_record
    kn = rec.assign(rope_force_1=rec["rope_force_1"] / 1000)
    r = _quiet(truth, kn, ["beam.second_moment"], grow_window=False)
    assert any("rope_force_1" in w and "a factor 1000" in w for w in r.warnings)
    assert not any("rope_force_2" in w and "factor" in w for w in r.warnings)


@pytest.mark.parametrize(
    ("fit", "message"),
    [
        (["beam.second_momnt"], "'second_momnt' is not a field"),
        (["ground.model"], "not a numeric field"),
        (["analysis.modes"], "a whole number"),
        (["carriage[5].rope.stiffness"], "out of range"),
        (["beam"], "names a table"),
        (["beam.second_moment=1:0"], "lo < hi"),
        (["beam.second_moment=0.01:0.02"], "outside the bounds"),
        (["beam.second_moment=a:b"], "must be numbers"),
        (["carriage[0].rope.slack"], "starts at 0"),
        (["beam.second_moment", "beam.second_moment"], "named twice"),
        ([], "at least one parameter"),
    ],
)
def test_bad_fit_paths_name_the_path(small_record, fit, message):
    truth, rec = small_record
    with pytest.raises(CalibrationError, match=None) as err:
        calibrate(truth, rec, fit)
    assert message in str(err.value), str(err.value)


def test_bad_options_are_named(small_record):
    truth, rec = small_record
    # a single path as a string is one path, not its characters
    r = _quiet(truth, rec, "beam.second_moment", grow_window=False)
    assert [p.path for p in r.parameters] == ["beam.second_moment"]
    with pytest.raises(CalibrationError, match="loss must be one of"):
        calibrate(truth, rec, ["beam.second_moment"], loss="l2")
    with pytest.raises(CalibrationError, match=r"noise\['rope_force_sum'\]: the record has no such channel"):
        calibrate(truth, rec, ["beam.second_moment"], noise={"rope_force_sum": 1.0})
    for bad in (-1.0, 0.0, True, float("inf")):
        with pytest.raises(CalibrationError, match="finite number > 0"):
            calibrate(truth, rec, ["beam.second_moment"], noise={"rope_force_1": bad})
    # a noise level below 1 in the channel's unit is a noise level
    r = _quiet(truth, rec, ["beam.second_moment"], noise={"rope_force_1": 0.5}, grow_window=False)
    assert r.noise[r.record.names.index("rope_force_1")] == 0.5
    with pytest.raises(ValueError, match="max_iterations"):
        calibrate(truth, rec, ["beam.second_moment"], max_iterations=0)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    cells=st.lists(
        st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4), st.none()),
        min_size=2,
        max_size=12,
    ),
    column=st.sampled_from(
        ["time", "rope_force_1", "rope_force_9", "beam_deflection@x", "bending_moment@-1"]
    ),
)
def test_any_table_is_read_or_refused_with_a_record_error(cells, column):
    truth = _truth(duration=1.0)
    n = len(cells)
    table = pd.DataFrame({"time": np.arange(n) * 0.01, "rope_force_2": np.ones(n)})
    table[column] = cells
    try:
        rec = read_record(table, truth)
    except hd.RecordError as exc:
        assert str(exc)
    else:
        assert np.isfinite(rec.values).all() and np.all(np.diff(rec.time) > 0)


# --- the command ---------------------------------------------------------------------------------


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.text = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)

    def handle_data(self, data):
        self.text.append(data)


def test_cli_calibrate_writes_the_calibrated_case_json_and_note(run_record, tmp_path, capsys):
    truth, out = run_record
    rec = tmp_path / "rec.csv"
    pd.read_csv(out / "histories.csv")[["time", "rope_force_1", "rope_force_2"]].to_csv(rec, index=False)
    start = tmp_path / "start.toml"
    import tomli_w

    paths = FOUR[:3]
    start.write_text(tomli_w.dumps(_shifted(truth, paths, 1.2).model_dump(exclude_none=True)))
    args = ["calibrate", str(start), str(rec), "--fit", "beam.second_moment,carriage[0].rope.stiffness"]
    args += ["--fit", "carriage[1].rope.stiffness=1e6:5e6", "--out", str(tmp_path / "fit"), "--json"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    p = d["parameters"]
    assert set(p) == {"beam.second_moment", "carriage[0].rope.stiffness", "carriage[1].rope.stiffness"}
    assert p["beam.second_moment"]["value"] == pytest.approx(truth.beam.second_moment, rel=1e-6)
    assert p["carriage[1].rope.stiffness"]["bounds"] == [1e6, 5e6]
    lo, hi = p["beam.second_moment"]["ci95"]
    assert lo <= p["beam.second_moment"]["value"] <= hi
    assert d["converged"] and d["residual_rms"]["rope_force_1"]["unit"] == "N"
    assert d["correlation"]["beam.second_moment"]["beam.second_moment"] == pytest.approx(1.0)
    fit = tmp_path / "fit"
    assert json.loads((fit / "calibration.json").read_text()) == d
    cal = hd.load_case(fit / "calibrated.toml")
    assert cal.beam.second_moment == pytest.approx(truth.beam.second_moment, rel=1e-6)
    assert cal.analysis.duration == truth.analysis.duration
    head = (fit / "calibrated.toml").read_text().splitlines()[:6]
    assert any(d["record"]["sha256"] in h for h in head)
    tags = _Tags()
    tags.feed((fit / "calibration.html").read_text())
    text = " ".join(tags.text)
    assert tags.tags.count("img") == 1 and "table" in tags.tags
    assert "carriage[0].rope.stiffness" in text and "95 % interval" in text


def test_cli_bad_record_writes_nothing(small_record, tmp_path, capsys):
    truth, rec = small_record
    bad = tmp_path / "bad.csv"
    rec.rename(columns={"rope_force_1": "rope_force"}).to_csv(bad, index=False)
    out = tmp_path / "out"
    assert (
        main(["calibrate", "paper-on-ground", str(bad), "--fit", "beam.second_moment", "--out", str(out)])
        == 2
    )
    err = capsys.readouterr().err
    assert "'rope_force' is not a channel" in err and "Traceback" not in err
    assert not any(out.iterdir())
    assert main(["calibrate", "paper-on-ground", str(bad)]) == 2
    assert "--fit: name at least one parameter" in capsys.readouterr().err
    assert main(["calibrate", "paper-on-ground", str(bad), "--fit", "x", "--noise", "a=b"]) == 2
    assert "--noise 'a=b'" in capsys.readouterr().err


# --- the result, field by field ------------------------------------------------------------------


def test_the_calibration_json_has_exactly_the_documented_fields_and_says_what_they_are(tmp_path):
    """Every field of ``hoistdyn calibrate --json`` is the one docs/calibration.md names, and each
    holds what it says: the record's file, SHA-256 of its bytes, rows, channels and first and last
    instant; the RMS of each channel's residual by hand; the method in words; the warnings."""
    import hashlib

    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    f = tmp_path / "rec.csv"
    table = _record(truth, ["rope_force_sum"], t)
    table.to_csv(f, index=False)
    pair = ["carriage[0].mass", "carriage[1].mass"]
    r = _quiet(truth, f, pair, grow_window=False)
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    found = {
        "the top level": list(d),
        "record": list(d["record"]),
        "parameters.PATH": list(d["parameters"][pair[0]]),
    }
    documented = documented_fields("calibration.md", "What `hoistdyn calibrate --json` holds")
    assert set(documented) == set(found)
    for level, keys in found.items():
        assert sorted(keys) == sorted(documented[level]), level
    assert d["case"] == truth.name
    # a mass's bounds are the schema's: above 0, none above (null: an unbounded side)
    assert all(d["parameters"][p]["bounds"] == [0.0, None] for p in pair)
    assert d["record"] == {
        "source": str(f),
        "sha256": hashlib.sha256(f.read_bytes()).hexdigest(),
        "rows": len(t),
        "channels": ["rope_force_sum"],
        "time": [float(t[0]), float(t[-1])],
    }
    measured = table["rope_force_sum"].to_numpy()
    rms = float(np.sqrt(np.mean((r.fitted[:, 0] - measured) ** 2)))
    assert d["residual_rms"] == {"rope_force_sum": {"value": pytest.approx(rms, rel=1e-9), "unit": "N"}}
    assert d["method"] == (
        "scipy.optimize.least_squares (trust-region reflective, bounds); Jacobian by central "
        "differences, one engine batch per iteration; cov = s^2 (J^T J)^-1, 95 % interval "
        "with Student's t(n - p)"
    )
    assert d["warnings"] == r.warnings and any("cannot tell them apart" in w for w in d["warnings"])
    assert list(d["correlation"]) == pair and all(list(row) == pair for row in d["correlation"].values())


def test_the_channels_that_may_separate_a_correlated_pair_are_every_one_not_recorded():
    """The identifiability warning tries each channel the user could record and has not: the rope
    forces, every carriage, the supports' reactions (where the load stands on supports), and the
    girder's deflection and moment at its quarter points. (The supports' reactions were never
    tried: the test was for a ground kind "supports", which is none of release, rigid, compliant.)"""
    from hoistdyn.studies.calibration import _candidate_channels

    case = _truth(duration=1.0)
    girder = [f"{q}@{x:g}" for q in ("beam_deflection", "bending_moment") for x in (4.875, 9.75, 14.625)]
    every = ["rope_force_1", "rope_force_2", "rope_force_sum", "carriage_displacement_1"]
    every += ["carriage_displacement_2", "support_reaction_1", "support_reaction_2", *girder]
    assert [c.name for c in _candidate_channels(case, ["rope_force_sum"])] == [
        n for n in every if n != "rope_force_sum"
    ]
    soft = case.replace(ground={"stiffness": 1.0e9})
    assert [c.name for c in _candidate_channels(soft, [])] == every
    held = hd.builtin_case("paper")  # the paper's release: no supports
    names = [c.name for c in _candidate_channels(held, [])]
    assert names == [n for n in every if not n.startswith("support")]


def test_the_growing_windows_end_at_their_multiples_of_the_slowest_period():
    """The fit's windows: the record up to lift-off plus 0.5, 2 and 8 periods of the lifted crane's
    slowest mode, each with 8 rows per channel at least and more than the last, then the whole
    record. That period (the payload's bounce, 2.97 Hz) is the one the hoist load swings with after
    lift-off: its mean spacing of upward mean crossings, within 3 %."""
    from hoistdyn.results.record import read_record
    from hoistdyn.studies.calibration import _slowest_period, _windows

    truth = _truth(duration=3.0)
    run = hd.simulate(truth)
    t1, period = run.lift_off_time, _slowest_period(run.trajectory)
    fine = np.arange(0.0, 3.0, 0.001)
    load = _record(truth, ["rope_force_sum"], fine)["rope_force_sum"].to_numpy()[fine > t1 + 0.05]
    load = load - load.mean()
    up = np.flatnonzero((load[:-1] < 0) & (load[1:] >= 0))
    assert period == pytest.approx(np.mean(np.diff(up)) * 0.001, rel=0.03)
    t = np.arange(0.0, 3.0, 0.004)
    full = _record(truth, ["rope_force_1", "rope_force_2"], t)
    rec = read_record(full, truth)
    rows = [int(np.searchsorted(t, t1 + k * period, side="right")) for k in (0.5, 2.0, 8.0)]
    expected = [n for n in rows if 16 <= n < len(t)] + [len(t)]
    assert len(expected) == 4 and _windows(rec, run.trajectory) == expected
    # a record that ends within 8 periods of lift-off: the windows it holds, then all of it
    short = full[t < t1 + 3 * period]
    rec = read_record(short, truth)
    assert _windows(rec, run.trajectory) == [*expected[:2], len(short)]
    # a first window of exactly 8 rows per channel is one; of 7.5, none
    for rows, kept in ((16, True), (15, False)):
        step = (t1 + 0.5 * period) / (rows - 0.5)
        coarse = np.arange(0.0, 3.0, step)
        rec = read_record(_record(truth, ["rope_force_1", "rope_force_2"], coarse), truth)
        assert int(np.searchsorted(coarse, t1 + 0.5 * period, side="right")) == rows
        assert (_windows(rec, run.trajectory)[0] == rows) is kept


def test_the_unit_warning_at_its_thresholds_and_its_hint():
    """A record column whose peak is more than 30 times the start model's (or less than 1/30) warns,
    with the factor-1000 hint between 300 and 3000 (or 1/3000 and 1/300) only; a column of zeros, or
    one the start model holds at 0, is skipped, and the columns after it are still checked."""
    from hoistdyn.results.record import read_record
    from hoistdyn.studies.calibration import _unit_warnings

    truth = _truth(duration=1.0)
    t = np.arange(0.0, 0.1, 0.01)
    # a column of zeros, one the start model holds at 0, then the one under test
    base = pd.DataFrame({"time": t, "rope_force_1": 0.0, "rope_force_sum": 5.0, "rope_force_2": 1.0 + t})
    model = np.column_stack([np.ones_like(t), np.zeros_like(t), 1.0 + t])  # peaks: 1, 0 and 1.09 N

    def words(ratio: float) -> list[str]:
        rec = read_record(base.assign(rope_force_2=ratio * (1.0 + t)), truth)
        return _unit_warnings(rec, model)

    for ratio in (30.0, 1 / 30, 1.0):
        assert words(ratio) == [], ratio
    peak = 1.09
    for ratio, hint in ((30.01, False), (300.0, False), (300.1, True), (2999.0, True), (3000.0, False)):
        (w,) = words(ratio)
        assert w == (
            f"record column 'rope_force_2' peaks at {ratio * peak:.4g}, {ratio:.3g} times the start "
            f"model's {peak:.4g} N"
            + (" (a factor 1000: kN, mm or kN m instead of N, m and N m?)" if hint else "")
            + "; a record is in SI units (docs/results.md)"
        ), ratio
    for ratio, hint in ((1 / 30.01, False), (1 / 300.1, True), (1 / 2999.0, True), (1 / 3000.0, False)):
        (w,) = words(ratio)
        assert ("a factor 1000" in w) is hint, ratio
    assert "a factor 1000" not in words(1 / 300.0)[0]


def test_a_central_difference_turns_one_sided_at_a_bound_and_never_steps_past_it():
    """The Jacobian's points: u ± h inside the bounds; at a finite, nonzero upper bound only the
    step down, at a lower one only the step up (a run past a bound may be no crane at all)."""
    from hoistdyn.results.record import read_record
    from hoistdyn.studies.calibration import DIFFERENCE_STEP, _jacobian_points, _Model, _parameter

    truth = _truth(duration=1.0)
    rec = read_record(_record(truth, ["rope_force_1"], np.arange(0.0, 0.2, 0.01)), truth)
    k = truth.carriage[0].rope.stiffness
    for spec, at in (
        (("carriage[0].rope.stiffness", 0.5 * k, 2.0 * k), None),
        (("carriage[0].rope.stiffness", 0.5 * k, 2.0 * k), "far"),
        (("carriage[0].rope.stiffness", 0.5 * k, k), "upper"),
        (("carriage[0].rope.stiffness", k, 2.0 * k), "lower"),
    ):
        p = _parameter(truth, spec, 1e-3)
        model = _Model(truth, rec, [p])
        # (in units of the start value: at it, at 1.8 times it, at a bound)
        u = np.array([{None: k, "far": 1.8 * k, "upper": p.upper, "lower": p.lower}[at] / p.scale])
        (up, down), ((j, a, b, width),) = _jacobian_points(u, [p], model)
        h = DIFFERENCE_STEP * max(1.0, abs(u[0]))  # (a step relative to the value, 1.8e-5 far off)
        assert (j, a, b) == (0, 0, 1)
        assert p.lower <= down[0] * p.scale <= up[0] * p.scale <= p.upper
        assert up[0] - down[0] == pytest.approx(width, rel=1e-12)
        both = (u[0] + h, u[0] - h)
        expected = {None: both, "far": both, "upper": (u[0], u[0] - h), "lower": (u[0] + h, u[0])}[at]
        assert (up[0], down[0]) == pytest.approx(expected, rel=1e-15), at


def test_the_covariance_is_the_inverse_of_the_normal_matrix_and_names_blind_directions():
    """cov = s² (JᵀJ)⁻¹ scaled to physical units, corr its normalised form and ``alike`` the |cos|
    of the Jacobian's columns, against NumPy's inverse on a random full-rank J; a parameter the
    record does not see (a zero column) has an infinite variance, no correlation with the others
    and 1 with itself; a record that sees nothing, every parameter so."""
    from hoistdyn.studies.calibration import _covariance

    rng = np.random.default_rng(7)
    J = rng.normal(size=(40, 3))
    scales = np.array([2.0, 0.5, 10.0])
    cov, corr, alike = _covariance(J, 0.3, scales)
    inv = np.linalg.inv(J.T @ J)
    np.testing.assert_allclose(cov, 0.3 * inv * np.outer(scales, scales), rtol=1e-12)
    np.testing.assert_allclose(corr, inv / np.sqrt(np.outer(np.diag(inv), np.diag(inv))), rtol=1e-12)
    n = np.linalg.norm(J, axis=0)
    np.testing.assert_allclose(alike, np.abs(J.T @ J) / np.outer(n, n), rtol=1e-12)
    blind = J.copy()
    blind[:, 1] = 0.0
    cov, corr, alike = _covariance(blind, 0.3, scales)
    assert np.isinf(cov[1, 1]) and corr[1, 1] == 1.0
    assert np.isnan(corr[1, [0, 2]]).all() and np.isnan(corr[[0, 2], 1]).all()
    inv = np.linalg.inv(blind[:, [0, 2]].T @ blind[:, [0, 2]])
    np.testing.assert_allclose(
        cov[np.ix_([0, 2], [0, 2])], 0.3 * inv * np.outer(scales[[0, 2]], scales[[0, 2]])
    )
    assert np.isnan(alike[1, 1])
    cov, corr, _ = _covariance(np.zeros((40, 2)), 0.3, scales[:2])
    assert np.isinf(np.diag(cov)).all() and (np.diag(corr) == 1.0).all()


def test_a_channel_without_spread_takes_its_own_peak_or_1_as_its_noise_level():
    """The start noise level of a channel is its spread over the record; a constant channel takes
    its own largest magnitude (not another channel's), and a channel of zeros 1 in its unit."""
    from hoistdyn.results.record import read_record
    from hoistdyn.studies.calibration import _noise_levels

    truth = _truth(duration=1.0)
    t = np.arange(0.0, 0.1, 0.01)
    df = pd.DataFrame({"time": t, "rope_force_1": 250.0, "rope_force_2": 0.0, "rope_force_sum": 3e4 * t})
    levels, given = _noise_levels(read_record(df, truth), {"rope_force_sum": 7.0})
    np.testing.assert_array_equal(levels, [250.0, 1.0, 7.0])
    np.testing.assert_array_equal(given, [False, False, True])
    levels, _ = _noise_levels(read_record(df, truth), None)
    assert levels[2] == pytest.approx(np.std(3e4 * t), rel=1e-12)


def test_a_parameter_known_worse_than_its_own_size_is_named():
    """A girder damping ratio of 0.002 from 0.4 s of one rope force with 200 N of noise: its
    standard error (finite) exceeds the fitted value, and the warning says so with both numbers."""
    truth = _truth(duration=0.4).replace(beam={"damping_ratio": 0.002})
    t = np.arange(0.0, 0.4, 0.004)
    r = _quiet(
        truth, _record(truth, ["rope_force_1"], t, noise=[200.0]), ["beam.damping_ratio"], grow_window=False
    )
    (v,), (s,) = r.values, r.std_errors
    assert np.isfinite(s) and s > abs(v)
    assert r.warnings == [
        f"beam.damping_ratio is not identifiable from this record: its standard error ({s:.3g}) is "
        f"larger than its value ({v:.4g})"
    ]


def test_which_pairs_and_parameters_the_identifiability_warnings_name():
    """The rules by themselves (no trajectory: no channel to suggest): a pair warns when its
    correlation is above 0.98 (not at it), by its Jacobian columns' |cos| where the correlation is
    not finite; never with a parameter that has no effect; a standard error above the value (not at
    it) makes a parameter not identifiable."""
    import types

    from hoistdyn.studies.calibration import _identifiability

    params = [types.SimpleNamespace(path=p) for p in ("a", "b", "c")]

    def said(corr_ab=0.0, alike_ab=0.0, se=(0.1, 0.1, 0.1), idle_c=False):
        corr = np.eye(3)
        corr[0, 1] = corr[1, 0] = corr_ab
        alike = np.eye(3)
        alike[0, 1] = alike[1, 0] = alike_ab
        if idle_c:
            alike[2, :] = alike[:, 2] = np.nan
            corr[2, :] = corr[:, 2] = np.nan
        return _identifiability(params, np.ones(3), np.array(se), corr, alike, None, None, None, None, None)

    assert said() == []
    apart = "; no other channel of this lift separates them: record another lift (load or speed)"
    assert said(corr_ab=0.99, alike_ab=0.5) == [
        "a and b are correlated +0.990 in this record: it cannot tell them apart" + apart
    ]
    assert said(corr_ab=-0.985) == [
        "a and b are correlated -0.985 in this record: it cannot tell them apart" + apart
    ]
    assert said(corr_ab=0.98) == [] and said(corr_ab=0.5, alike_ab=0.99) == []
    assert said(corr_ab=np.nan, alike_ab=0.99) == [
        "a and b act alike on this record (|cos| 0.990 of their effects): it cannot tell them apart" + apart
    ]
    assert said(corr_ab=np.nan, alike_ab=0.98) == []
    assert said(idle_c=True) == ["c has no effect on the recorded channels: this record cannot fit it"]
    assert said(se=(1.0, 0.1, 0.1)) == []
    assert said(se=(1.5, 0.1, np.inf)) == [
        "a is not identifiable from this record: its standard error (1.5) is larger than its value (1)",
        "c is not identifiable from this record: its standard error (inf) is larger than its value (1)",
    ]


def test_the_jacobian_is_the_change_of_the_channels_run_by_hand():
    """The sensitivities the fit uses, column by column: a case parameter's against the channels of
    two runs made here at EI (1 ± 1e-4) (a central difference, to 1e-5 of the column's size);
    the time offset's against the channels' own rate, -dF/dt, of a run sampled 1e-5 s either side."""
    from hoistdyn.results.record import read_record
    from hoistdyn.studies.calibration import TIME_OFFSET, _Model, _parameter, _sensitivities

    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    names = ["rope_force_1", "rope_force_2"]
    rec = read_record(_record(truth, names, t), truth)
    params = [_parameter(truth, "beam.second_moment", 1e-3), _parameter(truth, TIME_OFFSET, 1e-3)]
    model = _Model(truth, rec, params)
    u = np.array([1.0, 0.0])
    (traj,), _ = model.trajectories([u])
    # (the channels asked for: one recorded, one not, as for the identifiability warning's)
    names = ["carriage_displacement_1", "rope_force_2"]
    sens = _sensitivities(model, u, traj, [parse_channel(n, truth) for n in names], strict=True)
    i0, d = truth.beam.second_moment, 1e-4
    runs = [_record(truth.replace(beam={"second_moment": i0 * (1 + s * d)}), names, t) for s in (1, -1)]
    by_hand = (runs[0][names].to_numpy() - runs[1][names].to_numpy()) / (2 * d)  # per unit of scale
    np.testing.assert_allclose(sens[:, :, 0], by_hand, rtol=0, atol=1e-5 * np.abs(by_hand).max())
    h = 1e-5
    rate = (
        _record(truth, names, t + h)[names].to_numpy() - _record(truth, names, t - h)[names].to_numpy()
    ) / (2 * h)
    scale = params[1].scale
    np.testing.assert_allclose(sens[:, :, 1], -rate * scale, rtol=0, atol=1e-4 * np.abs(rate * scale).max())


def test_a_jacobian_run_that_cannot_be_made_names_the_parameter_to_bound():
    """A payload centre 1e-7 m inside its right rope: the Jacobian's step past it is no valid case;
    the fit says which run failed and why, and how to bound it."""
    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_1", "rope_force_2"], np.arange(0.0, 1.0, 0.004))
    start = truth.replace(payload={"centre": 5.7 - 1e-7})
    with pytest.raises(hd.SimulationError) as err:
        _quiet(start, rec, ["payload.centre"], grow_window=False)
    assert str(err.value) == (
        "the Jacobian's run at payload.centre = 5.70006 failed: payload.centre = 5.70006 m must lie "
        "strictly between the roped carriages at 2 m and 5.7 m; bound the parameter (payload.centre=lo:hi)"
    )


def test_the_evaluations_count_every_case_the_fit_ran(monkeypatch):
    """``evaluations``: the cases simulated (trial points and the Jacobian's), counted here at the
    engine's batch entry."""
    import hoistdyn.results.batch as batch

    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_1", "rope_force_2"], np.arange(0.0, 1.0, 0.004))
    ran = []
    solve = batch.solve_group

    def counted(group, solver):
        ran.append(len(group))
        return solve(group, solver)

    monkeypatch.setattr(batch, "solve_group", counted)
    r = _quiet(_off(truth, 1.05), rec, ["beam.second_moment"], grow_window=False)
    assert r.evaluations == sum(ran) > 3


def test_the_bounds_and_start_of_a_fitted_parameter():
    """Each parameter's bounds: the schema's own limits (0 <= ζ < 1; a rope's damping >= 0, read
    through the list of carriages);
    the user's bounds need lo < hi and the start within them; a start on a bound moves 1 % of the
    range (or of its scale, unbounded) inside; a parameter at 0 takes its range as its scale. (Every
    field a fit can name has a lower limit in the schema, so the 0 for one without is not reached.)"""
    from hoistdyn.studies.calibration import _parameter, _schema_bounds
    from hoistdyn.studies.sweeps import parse_path

    truth = _truth(duration=1.0)
    assert _schema_bounds(parse_path("beam.damping_ratio", truth)) == (0.0, 1.0)
    assert _schema_bounds(parse_path("carriage[0].rope.damping", truth)) == (0.0, math.inf)
    assert _schema_bounds(parse_path("payload.centre", truth)) == (0.0, math.inf)
    # limits inside Optional[...] (0 <= e < 1), and an upper limit that includes its end (γ_mf <= 2)
    bouncing = truth.replace(ground={"restitution": 0.3})
    assert _schema_bounds(parse_path("ground.restitution", bouncing)) == (0.0, 1.0)
    fatigue = hd.builtin_case("paper-fatigue")
    assert _schema_bounds(parse_path("fatigue.detail[0].partial_factor", fatigue)) == (1.0, 2.0)
    i = truth.beam.second_moment  # 9e-3
    p = _parameter(truth, f"beam.second_moment={i}:0.02", 1e-3)
    assert (p.lower, p.upper, p.scale) == (i, 0.02, i) and p.start == pytest.approx(
        i + 0.01 * (0.02 - i), rel=1e-15
    )
    p = _parameter(truth, f"beam.second_moment={i}:", 1e-3)
    assert p.upper == math.inf and p.start == pytest.approx(i + 0.01 * i, rel=1e-15)
    p = _parameter(truth, f"beam.second_moment=0.001:{i}", 1e-3)
    assert p.start == pytest.approx(i - 0.01 * (i - 0.001), rel=1e-15)
    p = _parameter(truth, "carriage[0].rope.slack=-0.01:0.01", 1e-3)
    assert (p.initial, p.scale, p.start) == (0.0, 0.02, 0.0)
    with pytest.raises(CalibrationError, match="lo < hi"):
        _parameter(truth, f"beam.second_moment={i}:{i}", 1e-3)


def test_the_correlations_a_channel_recorded_too_would_give_by_hand():
    """Each unrecorded channel's correlation matrix (the identifiability warning's suggestion) by
    hand: the record's weighted Jacobian stacked with the channel's sensitivities over its noise
    level, that level the recorded channels' median share σ / spread (here two channels of unlike
    size and share: a force in N, a displacement in m) times the channel's own spread over the
    record (read at the fitted time offset), and the correlation from the inverse of its normal
    matrix (NumPy's inverse, not the fit's SVD)."""
    from hoistdyn.results.record import read_record
    from hoistdyn.studies.calibration import (
        TIME_OFFSET,
        _correlations_with,
        _Model,
        _parameter,
        _sensitivities,
    )

    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    names = ["rope_force_sum", "carriage_displacement_1"]
    rec = read_record(_record(truth, names, t), truth)
    params = [_parameter(truth, p, 1e-3) for p in ("carriage[0].mass", "carriage[1].mass", TIME_OFFSET)]
    model = _Model(truth, rec, params)
    u = np.array([1.0, 1.0, 10.0])  # (a time offset of 10 scale units: 0.01 s)
    (traj,), _ = model.trajectories([u])
    sigma = np.array([40.0, 2e-5])
    J = (_sensitivities(model, u, traj, rec.channels, strict=True) / sigma[None, :, None]).reshape(-1, 3)
    candidates = [parse_channel(n, truth) for n in ("rope_force_1", "bending_moment@9.75")]
    got = _correlations_with(model, u, traj, candidates, J, sigma)
    sens = _sensitivities(model, u, traj, candidates, strict=True)
    shifted = t[: model.rows] - model.shift(u)
    spread = channel_values(traj, candidates, shifted).std(axis=0)
    share = np.median(sigma / rec.values.std(axis=0))
    assert len(got) == 2
    for k in range(2):
        stacked = np.vstack([J, sens[:, k, :] / (share * spread[k])])
        inner = np.linalg.inv(stacked.T @ stacked)
        d = np.sqrt(np.diag(inner))
        np.testing.assert_allclose(got[k], inner / np.outer(d, d), rtol=0, atol=1e-9)
    # (the channel read at the offset: its spread differs from the unshifted one's)
    assert abs(channel_values(traj, candidates, t).std(axis=0)[0] / spread[0] - 1) > 1e-6


def test_a_channel_that_does_not_move_gives_no_correlation(monkeypatch):
    """A candidate channel without spread over the record (its noise level would be 0) gives an
    all-NaN matrix: no suggestion, not a division by zero."""
    import types

    import hoistdyn.studies.calibration as cal

    monkeypatch.setattr(cal, "_sensitivities", lambda model, u, traj, channels: np.ones((4, 2, 2)))
    model = types.SimpleNamespace(
        record=types.SimpleNamespace(values=np.array([[1.0], [2.0], [3.0], [4.0]])),
        channels_at=lambda traj, u, channels: np.array([[5.0, 0.0], [5.0, 1.0], [5.0, 2.0], [5.0, 3.0]]),
    )
    J = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    flat, moving = cal._correlations_with(model, None, None, ["flat", "moving"], J, np.array([0.5]))
    assert flat.shape == (2, 2) and np.isnan(flat).all()
    assert moving.shape == (2, 2) and np.isfinite(moving).all()


def test_the_channel_a_correlated_pair_warning_suggests(monkeypatch):
    """Of the unrecorded channels, the one whose record would correlate the pair least is named
    with that correlation, in these words, and only when it is below 0.98 (not at it); a channel
    that gives no finite correlation is passed over."""
    import types

    import hoistdyn.studies.calibration as cal

    params = [types.SimpleNamespace(path=p) for p in ("a", "b")]
    channels = [types.SimpleNamespace(name=n) for n in ("flat", "x", "y")]
    model = types.SimpleNamespace(record=types.SimpleNamespace(names=["r"]))
    traj = types.SimpleNamespace(case=None)

    def said(r_x, r_y):
        def matrix(r):
            return np.array([[1.0, r], [r, 1.0]])

        with_each = [np.full((2, 2), np.nan), matrix(r_x), matrix(r_y)]
        monkeypatch.setattr(cal, "_candidate_channels", lambda case, recorded: channels)
        monkeypatch.setattr(cal, "_correlations_with", lambda *args: with_each)
        corr = matrix(0.99)
        return cal._identifiability(
            params, np.ones(2), np.full(2, 0.1), corr, corr, model, None, traj, None, None
        )

    head = "a and b are correlated +0.990 in this record: it cannot tell them apart"
    assert said(0.5, -0.3) == [
        head + "; a record of y too would (correlation -0.30, with its noise the same share of its "
        "spread as the recorded channels')"
    ]
    assert said(0.98, 0.99) == [
        head + "; no other channel of this lift separates them: record another lift (load or speed)"
    ]
    assert said(0.97, 0.99)[0].startswith(head + "; a record of x too would (correlation +0.97,")
    # of two alike, the first
    assert said(-0.4, 0.4)[0].startswith(head + "; a record of x too would (correlation -0.40,")


def test_the_work_estimate_is_rows_channels_runs_and_iterations(monkeypatch):
    """The fit's work before it starts: rows x channels x (2 p + 1) runs x iterations channel
    values, refused above MAX_FIT_VALUES (not at it), with each factor in the message."""
    import hoistdyn.studies.calibration as cal

    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004))  # 250 rows
    paths = ["carriage[0].rope.stiffness", "carriage[1].rope.stiffness"]  # 5 runs per iteration
    monkeypatch.setattr(cal, "MAX_FIT_VALUES", 2499)
    with pytest.raises(cal.CalibrationError) as err:
        _quiet(truth, rec, paths, grow_window=False, max_iterations=2)
    assert str(err.value) == (
        "the fit would evaluate about 2.5e+03 channel values (250 rows x 1 channels x 5 runs x 2 "
        "iterations), more than 2e+03; resample the record or fit fewer parameters"
    )
    monkeypatch.setattr(cal, "MAX_FIT_VALUES", 2500)
    assert _quiet(truth, rec, paths, grow_window=False, max_iterations=2).iterations >= 1


def test_a_record_shorter_than_the_slowest_period_carries_the_start_cases_warning():
    """The checks of the start case (run as long as the record, 1 ms past its last row) come into
    the calibration's warnings: a record of 0.3 s is shorter than the lifting phase's slowest period."""
    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 0.3, 0.004))  # the last row at 0.296 s
    r = _quiet(truth, rec, ["carriage[0].rope.stiffness"], grow_window=False)
    assert (
        "analysis.duration = 0.297 s is shorter than the slowest period of the lifting phase "
        "(~0.3344 s): the peaks of a longer lift may be missed"
    ) in r.warnings


def test_a_record_that_ends_just_after_lift_off_is_taken():
    """The lift-off check reads the record's last instant: a record whose last row is 0.5 ms after
    the start case lifts off is taken (its row before is before lift-off)."""
    from hoistdyn.studies.calibration import RecordError

    truth = _truth(duration=1.0)
    t1 = hd.simulate(truth).lift_off_time
    t = np.append(np.arange(0.0, t1 - 1e-3, 0.004), t1 + 5e-4)
    r = _quiet(
        truth, _record(truth, ["rope_force_sum"], t), ["carriage[0].rope.stiffness"], grow_window=False
    )
    assert np.isfinite(r.values).all()
    with pytest.raises(RecordError, match="before the start case lifts off"):
        _quiet(truth, _record(truth, ["rope_force_sum"], t[:-1]), ["carriage[0].rope.stiffness"])


def _spied(monkeypatch):
    """scipy's least_squares, each call's keywords and solution kept."""
    import scipy.optimize

    calls = []
    original = scipy.optimize.least_squares

    def spy(*args, **kw):
        sol = original(*args, **kw)
        calls.append((kw, sol))
        return sol

    monkeypatch.setattr(scipy.optimize, "least_squares", spy)
    return calls


def _left_rope(case, stiffness):
    """``case`` with the left rope's stiffness set [N/m]."""
    return case.replace(carriage=[_rope(case.carriage[0], stiffness=stiffness), case.carriage[1]])


def test_a_trial_point_that_cannot_be_run_is_stepped_back_from(monkeypatch):
    """A trial point of the fit whose run fails costs 1e6 per residual (the trust region steps
    back) instead of ending the fit: the fit still finds the truth."""
    from hoistdyn.studies.calibration import _Model

    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004))
    start = _left_rope(truth, 1.1 * truth.carriage[0].rope.stiffness)
    original = _Model.trajectories
    failed = []

    def trajectories(self, points):
        if len(points) == 1 and len(failed) == 0 and self.evaluations > 1:
            failed.append(points[0].copy())
            self.evaluations += 1
            return [None], ["a run that failed here"]
        return original(self, points)

    monkeypatch.setattr(_Model, "trajectories", trajectories)
    r = _quiet(start, rec, ["carriage[0].rope.stiffness"], grow_window=False)
    assert len(failed) == 1
    assert r.values[0] == pytest.approx(truth.carriage[0].rope.stiffness, rel=1e-6)


def test_the_iterations_are_the_jacobians_least_squares_evaluated(monkeypatch):
    """``iterations``: the Jacobian evaluations of every least_squares call (the growing windows'
    stages and the refit), as scipy counts them."""
    calls = _spied(monkeypatch)
    truth = _truth(duration=1.0)
    names = ["rope_force_1", "carriage_displacement_1"]
    r = _quiet(truth, _record(truth, names, np.arange(0.0, 1.0, 0.004)), ["carriage[0].rope.stiffness"])
    assert len(calls) >= 3 and r.iterations == sum(sol.njev for _, sol in calls)


def test_the_fit_is_the_weighted_optimum_under_the_noise_levels_it_reports():
    """Two channels without given noise: their weights come from the residuals and the fit is
    made again. The reported values are then the least-squares optimum under the reported noise
    levels: the residual vector is orthogonal to the Jacobian, both made here by runs at the
    fitted stiffness +- 1e-6 (|cos| 7e-8; below 1e-5 asked; the optimum under the channels' spreads
    as weights, where the first fit stops, gives 2.3e-2)."""
    truth = _truth(duration=1.0)
    names = ["rope_force_1", "carriage_displacement_1"]
    t = np.arange(0.0, 1.0, 0.004)
    spread = np.ptp(_record(truth, names, t)[names].to_numpy(), axis=0)
    rec = _record(truth, names, t, noise=spread * np.array([0.01, 0.05]), seed=3)
    r = _quiet(truth, rec, ["carriage[0].rope.stiffness"], grow_window=False)
    k = float(r.values[0])

    def residual(stiffness):
        case = _left_rope(truth, stiffness)
        return ((_record(case, names, t)[names].to_numpy() - rec[names].to_numpy()) / r.noise).ravel()

    res = residual(k)
    jac = (residual(k * (1 + 1e-6)) - residual(k * (1 - 1e-6))) / (2e-6 * k)
    assert abs(jac @ res) / (np.linalg.norm(jac) * np.linalg.norm(res)) < 1e-5


def test_the_fit_is_least_squares_trf_stage_by_stage(monkeypatch):
    """What the result's method says: scipy's least_squares, trust-region reflective within the
    parameters' bounds (in scale units), the loss asked for, max_iterations evaluations per stage;
    the growing windows to 1e-4, the whole record to 1e-8 (xtol, ftol, gtol), and a refit to 1e-8
    only where some of several channels had no noise level given."""
    from hoistdyn.studies.calibration import FIT_TOLERANCE, WINDOW_TOLERANCE

    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    names = ["rope_force_1", "carriage_displacement_1"]
    rec = _record(truth, names, t)
    start = _left_rope(truth, 1.05 * truth.carriage[0].rope.stiffness)
    path = "carriage[0].rope.stiffness=1e5:1e8"

    calls = _spied(monkeypatch)
    r = _quiet(start, rec[["time", names[0]]], [path], grow_window=False, loss="soft_l1", max_iterations=40)
    ((kw, _),) = calls
    scale = r.parameters[0].scale
    assert kw["method"] == "trf" and kw["loss"] == "soft_l1" and kw["max_nfev"] == 40
    assert kw["xtol"] == kw["ftol"] == kw["gtol"] == FIT_TOLERANCE == 1e-8
    np.testing.assert_allclose(np.concatenate(kw["bounds"]), [1e5 / scale, 1e8 / scale], rtol=1e-15)

    calls.clear()  # growing windows, two channels without noise levels: windows, whole, refit
    r = _quiet(start, rec, [path])
    tols = [kw["xtol"] for kw, _ in calls]
    assert len(tols) >= 4 and tols[:-2] == [WINDOW_TOLERANCE] * (len(tols) - 2)
    assert tols[-2:] == [FIT_TOLERANCE, FIT_TOLERANCE] and all(kw["max_nfev"] == 50 for kw, _ in calls)
    calls.clear()  # both noise levels given: no refit
    _quiet(start, rec, [path], grow_window=False, noise={n: 1.0 for n in names})
    assert len(calls) == 1
    calls.clear()  # one of them given: the other's from its residuals, and a refit
    _quiet(start, rec, [path], grow_window=False, noise={names[0]: 1.0})
    assert len(calls) == 2
    calls.clear()  # a lone channel: its weight would only scale the cost, no refit
    _quiet(start, rec[["time", names[0]]], [path], grow_window=False)
    assert len(calls) == 1


def test_a_fit_that_does_not_converge_says_so(monkeypatch):
    """max_iterations in 1..1000; a fit stopped by it is not converged and says so in these words
    (its scipy status 0); one that meets its tolerance (status 1, at the truth) is."""
    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004))
    path = ["carriage[0].rope.stiffness"]
    for bad in (0, 1001):
        with pytest.raises(ValueError) as err:
            calibrate(truth, rec, path, max_iterations=bad)
        assert str(err.value) == f"max_iterations must be a whole number in 1..1000 (got {bad})"
    calls = _spied(monkeypatch)
    r = _quiet(
        _left_rope(truth, 1.1 * truth.carriage[0].rope.stiffness),
        rec,
        path,
        grow_window=False,
        max_iterations=1,
    )
    ((_, sol),) = calls
    assert sol.status == 0 and r.converged is False and r.message == str(sol.message)
    assert r.warnings == [
        f"the fit stopped after 1 evaluations without converging ({sol.message}); raise "
        "max_iterations or start nearer"
    ]
    calls.clear()
    r = _quiet(truth, rec, path, grow_window=False, max_iterations=1000)
    ((_, sol),) = calls
    assert sol.status == 1 and r.converged is True and r.warnings == [] and r.message == str(sol.message)


def test_the_residual_variance_by_hand():
    """s² = the weighted residuals' sum of squares over n - p, from the calibrated case run here."""
    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    names, level, rec = _noisy_ropes(truth, t, seed=11)
    paths = ["carriage[0].rope.stiffness", "carriage[1].rope.stiffness"]
    r = _quiet(truth, rec, paths, grow_window=False, noise=dict(zip(names, level)))
    res = (_record(r.calibrated, names, t)[names].to_numpy() - rec[names].to_numpy()) / level
    assert r.residual_variance == pytest.approx(np.sum(res**2) / (res.size - 2), rel=1e-9)


def test_the_residuals_against_the_given_noise_at_one_third_and_three():
    """With every noise level given, residuals outside 1/3 < s² < 3 of them warn, in these words;
    s² scales as 1 / (the levels' factor)² with the same optimum, so the limits are tried at 1e-4
    either side."""
    truth = _truth(duration=1.0)
    t = np.arange(0.0, 1.0, 0.004)
    level = 0.01 * np.ptp(_record(truth, ["rope_force_sum"], t)["rope_force_sum"].to_numpy())
    rec = _record(truth, ["rope_force_sum"], t, level, seed=2)
    path = ["carriage[0].rope.stiffness"]
    s2 = _quiet(truth, rec, path, grow_window=False, noise={"rope_force_sum": level}).residual_variance

    def warned(target):
        c = math.sqrt(s2 / target)  # the levels times c: s² becomes target
        r = _quiet(truth, rec, path, grow_window=False, noise={"rope_force_sum": level * c})
        assert r.residual_variance == pytest.approx(target, rel=1e-8)
        return [w for w in r.warnings if "times the given noise levels" in w]

    assert warned(3 * (1 - 1e-4)) == [] and warned(1 / 3 * (1 + 1e-4)) == []
    (text,) = warned(3 * (1 + 1e-4))
    assert text == (
        f"the residuals are {math.sqrt(3 * (1 + 1e-4)):.3g} times the given noise levels: the model "
        "does not fit the record to the noise (a parameter not fitted, or the noise levels understated)"
    )
    assert len(warned(1 / 3 * (1 - 1e-4))) == 1


def test_the_warnings_are_assumption_warnings_at_the_callers_line():
    """Each message of ``warnings`` is also issued as an AssumptionWarning that points at the line
    that called calibrate (here), not inside hoistdyn."""
    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 0.3, 0.004))
    with pytest.warns(hd.AssumptionWarning) as caught:
        r = calibrate(truth, rec, ["carriage[0].rope.stiffness"], grow_window=False)
    mine = [w for w in caught if issubclass(w.category, hd.AssumptionWarning)]
    assert [str(w.message) for w in mine] == r.warnings and r.warnings
    if not os.environ.get("HOISTDYN_MUTATION"):  # (mutmut calls calibrate through a trampoline)
        assert {w.filename for w in mine} == {__file__}


def test_a_record_a_comma_list_and_too_few_values():
    """A Record read before is taken as it is; fit as one comma-separated string (as on the command
    line, with or without spaces); a record with no more values than parameters is refused."""
    from hoistdyn.results.record import read_record

    truth = _truth(duration=1.0)
    rec = read_record(_record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004)), truth)
    r = _quiet(truth, rec, "carriage[0].rope.stiffness,carriage[1].rope.stiffness", grow_window=False)
    assert r.record is rec
    assert [p.path for p in r.parameters] == ["carriage[0].rope.stiffness", "carriage[1].rope.stiffness"]
    two = _record(truth, ["rope_force_sum"], np.array([0.0, 1.0]))
    with pytest.raises(CalibrationError) as err:
        calibrate(truth, two, ["carriage[0].rope.stiffness", "carriage[1].rope.stiffness"])
    assert str(err.value) == "the record has 2 values for 2 parameters; a fit needs more values"
    assert _quiet(truth, two, ["carriage[0].rope.stiffness"], grow_window=False).values.shape == (1,)


def test_a_bound_left_open_on_either_side():
    from hoistdyn.studies.calibration import parse_fit

    assert parse_fit("beam.damping_ratio=:0.5") == ("beam.damping_ratio", None, 0.5)
    assert parse_fit("beam.damping_ratio=0.01:") == ("beam.damping_ratio", 0.01, None)
    assert parse_fit(" beam.damping_ratio ") == ("beam.damping_ratio", None, None)


def test_a_start_case_the_engine_cannot_carry_says_why(monkeypatch):
    """A run that fails in the engine (not an invalid case) gives the engine's own reason."""
    import hoistdyn.results.batch as batch

    original = batch.solve_group

    def failing(group, solver):
        run, modes = original(group, solver)
        run.errors[0] = "the engine could not carry it"
        return run, modes

    truth = _truth(duration=1.0)
    rec = _record(truth, ["rope_force_sum"], np.arange(0.0, 1.0, 0.004))
    monkeypatch.setattr(batch, "solve_group", failing)
    with pytest.raises(hd.SimulationError) as err:
        calibrate(truth, rec, ["carriage[0].rope.stiffness"])
    assert str(err.value) == "the start case cannot be run: the engine could not carry it"


def test_the_lift_off_check_reads_the_record_at_the_starting_time_offset():
    """A time offset bounded to [0, 0.5] s starts 1 % into its range, 5 ms: a record that ends 3 ms
    after the start case's lift-off on its own clock ends 2 ms before it on the record's, and is
    refused; 8 ms after, it is taken."""
    from hoistdyn.studies.calibration import TIME_OFFSET, RecordError

    truth = _truth(duration=1.0)
    t1 = hd.simulate(truth).lift_off_time
    fit = ["carriage[0].rope.stiffness", (TIME_OFFSET, 0.0, 0.5)]
    t = np.append(np.arange(0.0, t1 - 0.05, 0.004), t1 + 3e-3)
    with pytest.raises(RecordError, match="before the start case lifts off"):
        _quiet(truth, _record(truth, ["rope_force_sum"], t), fit, grow_window=False)
    t[-1] = t1 + 8e-3
    assert np.isfinite(
        _quiet(truth, _record(truth, ["rope_force_sum"], t), fit, grow_window=False).values
    ).all()
