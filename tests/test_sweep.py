"""Design studies: sweep rows equal single runs, Dask equals in-process, errors are rows or clear messages."""

import numpy as np
import pandas as pd
import pytest

import hoistdyn as hd
from conftest import edit
from hoistdyn.batch import summaries
from hoistdyn.cli import main
from hoistdyn.sweeps import (
    ParameterPathError,
    en13001_phi2,
    hoisting_class,
    parse_path,
    parse_vary,
    sample,
    sensitivity,
    sweep,
)

PEAKS = [
    "lift_off_time",
    "max_beam_deflection",
    "max_rope_force_sum",
    "phi2",
    "max_carriage_displacement",
    "payload_velocity_range",
    "carriage_displacement_at_lift_off",
    "carriage_velocity_at_lift_off",
]


def _agree(batch, single):
    """Batch peaks come from Newton on the closed form, single runs from Brent on a fine grid: both are
    converged, so they agree to ~1e-12; 1e-8 is asked. The position of D3, and y_s and
    phi1 = D3 / y_s which are read there: 1e-6 (the peak is flat in x, so its position is only
    defined to that). The time-mean angle: 1e-5 of the angle range (the single run uses the
    trapezoid rule, the batch the closed-form integral; the mean itself can be near zero)."""
    for k in PEAKS:
        np.testing.assert_allclose(batch[k], single[k], rtol=1e-8, atol=1e-14, err_msg=k)
    for k in ("max_beam_deflection_position", "static_deflection", "phi1"):
        assert batch[k] == pytest.approx(single[k], rel=1e-6), k
    span = np.ptp(single["payload_angle_range_deg"])
    np.testing.assert_allclose(
        batch["payload_angle_range_deg"], single["payload_angle_range_deg"], atol=1e-8 * span
    )
    assert batch["payload_angle_mean_deg"] == pytest.approx(single["payload_angle_mean_deg"], abs=1e-5 * span)


@pytest.mark.filterwarnings("ignore::hoistdyn.AssumptionWarning")
def test_sweep_rows_equal_single_runs(paper):
    df = sweep(
        paper, {"hoist.speed": [0.08, 0.3], "payload.centre": [3.1, 4.9], "carriage[1].position": [5.7, 6.4]}
    )
    assert len(df) == 8 and (df["error"] == "").all()
    assert list(df.columns[:3]) == ["hoist.speed", "payload.centre", "carriage[1].position"]
    assert {"phi2", "max_carriage_displacement_1", "payload_angle_range_deg_2", "frequencies_hz_3"} <= set(
        df.columns
    )
    for _, row in df.iterrows():
        case = edit(paper, hoist={"speed": row["hoist.speed"]}, payload={"centre": row["payload.centre"]})
        data = case.model_dump(exclude_none=True)
        data["carriage"][1]["position"] = row["carriage[1].position"]
        s = hd.simulate(hd.case_from_dict(data)).summary
        assert row["phi2"] == pytest.approx(s["phi2"], rel=1e-8)
        assert row["max_carriage_displacement_2"] == pytest.approx(
            s["max_carriage_displacement"][1], rel=1e-8
        )
        assert row["payload_angle_range_deg_1"] == pytest.approx(s["payload_angle_range_deg"][0], rel=1e-6)


def test_batched_summaries_on_random_cases(paper):
    """The coarse grid (T/4) plus Newton finds the same peaks as the single-run search on 60 random cases."""
    rng = np.random.default_rng(20261213)
    cases = []
    for _ in range(60):
        data = paper.model_dump(exclude_none=True)
        data["hoist"]["speed"] = float(rng.uniform(0.02, 0.6))
        data["payload"].update(
            centre=float(rng.uniform(2.2, 5.5)),
            mass=float(rng.uniform(2e3, 3e4)),
            rotary_inertia=float(rng.uniform(5e3, 1e5)),
        )
        for c in data["carriage"]:
            c["rope"]["stiffness"] = float(rng.uniform(5e5, 1e7))
        data["analysis"]["formulation"] = str(rng.choice(["consistent", "paper"]))
        cases.append(hd.case_from_dict(data))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hd.AssumptionWarning)
        for b, c in zip(summaries(cases), cases):
            _agree(b, hd.simulate(c).summary)


def test_peak_at_the_end_of_the_simulated_time(paper):
    """A case whose largest girder deflection is still growing at the end: the batch must refine x there."""
    data = paper.model_dump(exclude_none=True)
    data["hoist"]["speed"] = 0.54509495
    data["payload"].update(mass=10212.3075, rotary_inertia=29853.2955, centre=4.52894597)
    data["carriage"][0]["rope"]["stiffness"] = 6046492.76
    data["carriage"][1]["rope"]["stiffness"] = 4886330.10
    data["analysis"]["formulation"] = "paper"
    case = hd.case_from_dict(data)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hd.AssumptionWarning)
        single = hd.simulate(case).summary
    (batch,) = summaries([case])
    assert single["max_beam_deflection_time"] == pytest.approx(single["lift_off_time"] + 3.0)  # at the end
    _agree(batch, single)


def test_invalid_combinations_become_error_rows(paper):
    df = sweep(paper, {"carriage[1].position": [5.7, 25.0, 4.0]})
    assert list(df["error"] == "") == [True, False, False]
    assert "must lie strictly inside the span" in df["error"][1]
    assert "payload.centre = 4.3 m must lie strictly between" in df["error"][2]
    assert np.isnan(df["phi2"][1]) and df["phi2"][0] > 1


@pytest.mark.parametrize(
    "path, message",
    [
        ("hoist.sped", "'sped' is not a field here; allowed: speed"),
        ("carriage[5].position", "index 5 out of range (2 carriages)"),
        ("carriage.position", "needs an index"),
        ("analysis.formulation", "not a numeric field"),
        ("payload", "names a table"),
        ("beam.span[0]", "is not a list"),
    ],
)
def test_parameter_path_errors_name_the_path(paper, path, message):
    with pytest.raises(ParameterPathError) as exc:
        sweep(paper, {path: [1.0]})
    assert f"'{path}'" in str(exc.value) and message in str(exc.value)


def test_rk4_case_is_refused_once(paper):
    with pytest.raises(hd.CaseError, match="analysis.solver: sweeps run the batched exact solver"):
        sweep(edit(paper, analysis={"solver": "rk4"}), {"hoist.speed": [0.1, 0.2]})


def test_optional_fields_can_be_varied(paper):
    assert parse_path("carriage[0].rope.mass_per_length", paper) == ["carriage", 0, "rope", "mass_per_length"]
    df = sweep(paper, {"analysis.modes": [2, 4]})
    assert list(df["modes"]) == [2, 4] and "frequencies_hz_4" in df


def test_dask_local_cluster_equals_in_process(paper):
    from dask.distributed import Client, LocalCluster

    vary = {"hoist.speed": np.linspace(0.05, 0.4, 4), "payload.centre": np.linspace(3, 5, 140)}
    local = sweep(paper, vary)
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl,
        Client(cl) as client,
    ):
        dist = sweep(paper, vary, scheduler=client)
    assert len(local) == 560
    pd.testing.assert_frame_equal(local, dist, check_exact=True)


def test_sample_and_sensitivity(paper):
    ranges = {
        "hoist.speed": ("uniform", 0.05, 0.5),
        "payload.centre": ("uniform", 3.0, 5.0),
        "payload.rotary_inertia": ("normal", 3e4, 3e3),
    }
    df = sample(paper, ranges, 300, seed=7)
    again = sample(paper, ranges, 300, seed=7)
    pd.testing.assert_frame_equal(df, again, check_exact=True)
    assert len(df) == 300 and df["hoist.speed"].between(0.05, 0.5).all()
    sens = sensitivity(df, list(ranges))
    assert sens["input"][0] == "hoist.speed"  # the hoisting speed drives phi2 most
    assert sens.set_index("input").loc["hoist.speed", "phi2"] > 0.8
    with pytest.raises(ValueError, match="distribution must be"):
        sample(paper, {"hoist.speed": ("beta", 1, 2)}, 3)


def test_en13001_classes():
    assert en13001_phi2(0.5, "HC2") == pytest.approx(1.10 + 0.34 * 0.5)
    assert hoisting_class(1.05, 0.0) == "HC1"
    assert hoisting_class(1.10 + 0.34 * 0.2 - 1e-9, 0.2) == "HC2"
    assert hoisting_class(1.9, 0.2) == "above HC4"


def test_parse_vary():
    p, v = parse_vary("hoist.speed=0.05:0.5:10")
    assert p == "hoist.speed" and len(v) == 10 and v[-1] == pytest.approx(0.5)
    assert list(parse_vary("payload.centre=3,4.5")[1]) == [3.0, 4.5]
    with pytest.raises(ValueError, match="start:stop:num"):
        parse_vary("hoist.speed=1:2")


def test_sweep_cli(tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert (
        main(["sweep", "--vary", "hoist.speed=0.1:0.3:3", "--vary", "payload.centre=3,4", "--out", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert "6 cases (0 invalid)" in text and "EN 13001-2" in text
    df = pd.read_csv(out)
    assert len(df) == 6 and (tmp_path / "r_phi2.png").stat().st_size > 10_000
    assert main(["sweep", "--vary", "hoist.sped=1:2:2", "--out", str(tmp_path / "x.parquet")]) == 2
    assert "'hoist.sped'" in capsys.readouterr().err
    assert main(["sweep", "--vary", "hoist.speed=0.1:0.2:2", "--out", str(tmp_path / "x.xlsx")]) == 2
