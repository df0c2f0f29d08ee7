"""Design studies: sweep rows equal single runs, Dask equals in-process, errors are rows or clear messages."""

import os
import sys

import numpy as np
import pandas as pd
import pytest

import hoistdyn as hd
from conftest import edit, no_workers_left
from hoistdyn.cli import main
from hoistdyn.results.batch import summaries
from hoistdyn.studies.codes import en13001_phi2
from hoistdyn.studies.codes import hoisting_class_of as hoisting_class
from hoistdyn.studies.sweeps import ParameterPathError, parse_path, parse_vary, sample, sensitivity, sweep
from hoistdyn.studies.sweeps import run_combinations as _run_combinations


def _agree(batch, single):
    """Sweep rows and single runs go through the same engine and searches, each maximum certain to
    1e-9 of its function's scale: they agree to 1e-8 (asked). Quantities that can be ~0 while their
    function is not (the least rope force of a slack rope, a velocity, the mean angle) are compared
    to 1e-8 of that scale. Counts are equal."""
    for k, v in single.items():
        if k in ("case", "formulation", "solver", "error"):
            continue
        b = batch[k]
        if v is None or b is None:
            assert v is None and b is None, k
            continue
        a, r = np.asarray(b, float), np.asarray(v, float)
        scale = {
            "min_rope_force": np.max(single["max_rope_force"]),
            "payload_velocity_range": np.max(np.abs(single["payload_velocity_range"])),
            "payload_angle_range_deg": np.max(np.abs(single["payload_angle_range_deg"])),
            "payload_angle_mean_deg": np.max(np.abs(single["payload_angle_range_deg"])),
            "carriage_velocity_at_lift_off": np.max(np.abs(single["carriage_velocity_at_lift_off"])),
        }.get(k, 0.0)
        np.testing.assert_allclose(a, r, rtol=1e-8, atol=1e-8 * scale + 1e-14, err_msg=k)


def test_sweep_rows_equal_single_runs(paper):
    df = sweep(
        paper, {"hoist.speed": [0.08, 0.3], "payload.centre": [3.1, 4.9], "carriage[1].position": [5.7, 6.4]}
    )
    assert len(df) == 8 and df["error"].isna().all()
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


RAND3018 = """name = "rand3018"
[beam]
span = 22.66420136070333
mass = 23802.916295247207
elastic_modulus = 206000000000.0
second_moment = 0.0026768980678981294
[[carriage]]
position = 3.3074642604229534
mass = 3435.529678717921
rope = { stiffness = 172206.5606282555, length = 25.228950708138907 }
[[carriage]]
position = 10.020902289740189
mass = 2254.6209759709322
rope = { stiffness = 48653317.36073106, length = 31.19343754257583 }
[payload]
mass = 6068.338657338516
rotary_inertia = 80117.81232185532
centre = 6.342063131708794
[hoist]
speed = 0.637438262880101
[analysis]
modes = 2
duration = 3.0
time_step = 0.001
"""


def random_cases(rng, count, per_girder=10):
    """Valid random cases over wide ranges: soft ropes beside stiff ones, fast hoists, both
    formulations, every ground model, ramps, creep, damping and slack; ``per_girder`` of them share a
    girder and its carriages (so a sweep batches them)."""
    cases = []
    girder = None
    while len(cases) < count:
        if girder is None or len(cases) % per_girder == 0:
            span = float(rng.uniform(10, 35))
            x1 = float(rng.uniform(0.05, 0.6) * span)
            x2 = float(min(x1 + rng.uniform(0.1, 0.5) * span, 0.95 * span))
            girder = {
                "beam": {
                    "span": span,
                    "mass": float(rng.uniform(5e3, 4e4)),
                    "elastic_modulus": 2.06e11,
                    "second_moment": float(10 ** rng.uniform(-3, -1.3)),
                },
                "x": (x1, x2),
                "masses": (float(rng.uniform(500, 5e3)), float(rng.uniform(500, 5e3))),
                "modes": int(rng.integers(2, 6)),
            }
        x1, x2 = girder["x"]
        xc = float(rng.uniform(x1 + 0.1 * (x2 - x1), x2 - 0.1 * (x2 - x1)))
        paper = rng.uniform() < 0.15
        d = {
            "name": f"random{len(cases)}",
            "beam": dict(girder["beam"]),
            "carriage": [
                {
                    "position": x,
                    "mass": mc,
                    "rope": {
                        "stiffness": float(10 ** rng.uniform(5.2, 7.7)),
                        "length": float(rng.uniform(8, 30)),
                    },
                }
                for x, mc in zip(girder["x"], girder["masses"])
            ],
            "payload": {
                "mass": float(rng.uniform(2e3, 4e4)),
                "rotary_inertia": float(rng.uniform(3e3, 1.5e5)),
                "centre": xc,
            },
            "hoist": {"speed": float(rng.uniform(0.02, 0.8))},
            "analysis": {"modes": girder["modes"], "formulation": "paper" if paper else "consistent"},
        }
        if not paper:
            if rng.uniform() < 0.6:
                xa = float(rng.uniform(x1 - 0.2 * (xc - x1), xc - 0.05 * (xc - x1)))
                xb = float(rng.uniform(xc + 0.05 * (x2 - xc), x2 + 0.2 * (x2 - xc)))
                span = girder["beam"]["span"]
                d["ground"] = {"model": "supports", "supports": [max(xa, 0.01 * span), min(xb, 0.99 * span)]}
                if rng.uniform() < 0.3:
                    d["ground"].update(
                        stiffness=float(10 ** rng.uniform(7.5, 10)), damping=float(rng.uniform(0, 1e5))
                    )
            if rng.uniform() < 0.4:
                d["hoist"]["acceleration"] = float(rng.uniform(0.1, 1.0))
            if rng.uniform() < 0.2:
                d["hoist"]["creep_speed"] = d["hoist"]["speed"] * float(rng.uniform(0.05, 0.5))
            if rng.uniform() < 0.3:
                d["beam"]["damping_ratio"] = float(rng.uniform(0, 0.04))
            for c in d["carriage"]:
                if rng.uniform() < 0.2:
                    c["rope"]["slack"] = float(rng.uniform(0, 0.05))
                if rng.uniform() < 0.2:
                    c["rope"]["damping"] = float(rng.uniform(0, 2e4))
        try:
            cases.append(hd.case_from_dict(d))
        except hd.CaseError:
            continue
    return cases


def _single(case):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return hd.simulate(case).summary, None
        except hd.SimulationError as exc:
            return None, str(exc)


@pytest.mark.filterwarnings("ignore::hoistdyn.AssumptionWarning")
def test_batched_summaries_on_random_cases():
    """Sweep rows (cases batched by girder, regimes batched by round) equal single runs on 200 random
    cases at the default 3 s, the rand3018 case of the issue among them (its sweep used to give
    phi2 = 5.286026 where simulate and an independent model give 5.384670)."""
    from concurrent.futures import ProcessPoolExecutor

    rng = np.random.default_rng(20261213)
    cases = random_cases(rng, 199) + [hd.loads_case(RAND3018)]
    rows = summaries(cases)
    with ProcessPoolExecutor(max_workers=2) as pool:  # the single runs, on both cores
        singles = list(pool.map(_single, cases, chunksize=10))
    for b, (single, error) in zip(rows, singles):
        if error is not None:
            assert b["error"] == error
            continue
        assert b["error"] is None
        _agree(b, single)
    # tension-only ropes (the default) go slack in it; with the paper's linear ropes it is the issue's
    linear = hd.loads_case(RAND3018).replace(analysis={"ropes": "linear"})
    (row,) = summaries([linear])
    assert row["phi2"] == pytest.approx(5.384670, rel=1e-6)
    _agree(row, hd.simulate(linear).summary)
    assert rows[-1]["slack_events"] > 0 and rows[-1]["phi2"] < row["phi2"]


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
    assert list(df["error"].isna()) == [True, False, False]
    assert "must lie strictly inside the span" in df["error"][1]
    assert "payload.centre = 4.3 m must lie strictly between" in df["error"][2]
    assert np.isnan(df["phi2"][1]) and df["phi2"][0] > 1


def test_a_row_is_validated_as_its_case_alone(paper):
    """The sections no path touches enter each row as the base case's validated models: a row's
    error is still the one its case alone gets, for a swept field and for the cross-checks between
    a swept section and untouched ones (the payload's centre against the carriages and the ground
    supports)."""
    ground = paper.replace(ground={"model": "supports", "supports": [2.0, 5.7]})
    for base, vary in (
        (paper, {"hoist.speed": [0.1, -0.1, 0.0], "hoist.acceleration": [0.3, -1.0]}),
        (ground, {"payload.centre": [4.0, 1.9, 5.65, 30.0]}),
    ):
        df = sweep(base, vary)
        for _, row in df.iterrows():
            data = base.model_dump(exclude_none=True)
            for path in vary:
                section, leaf = path.split(".")
                data[section] = {**data.get(section, {}), leaf: float(row[path])}
            try:
                hd.case_from_dict(data)
            except hd.CaseError as exc:
                assert row["error"] == str(exc).replace("invalid case:\n  ", "").replace("\n  ", "; ")
                continue
            assert pd.isna(row["error"])
        assert df["error"].notna().sum() >= 2 and df["error"].isna().any()


def test_the_crane_checks_of_a_sweep_row_are_its_own(paper):
    """A sweep runs the crane's own checks (statics, unit slips) once per value of the paths they
    read: each row still gets exactly the error or warnings a single case of it gets."""
    from hoistdyn.model.plausibility import preflight

    vary = {"beam.second_moment": [9e-3, 9e-5, 9e-7], "hoist.speed": [0.1, 0.2], "payload.mass": [4e3, 5e5]}
    df = sweep(paper, vary)
    assert len(df) == 12
    for _, row in df.iterrows():
        case = paper.replace(
            beam={"second_moment": row["beam.second_moment"]},
            hoist={"speed": row["hoist.speed"]},
            payload={"mass": row["payload.mass"]},
        )
        try:
            notes = preflight(case)
        except hd.CaseError as exc:
            assert row["error"] == str(exc).replace("invalid case:\n  ", "").replace("\n  ", "; ")
            continue
        assert pd.isna(row["error"])
        assert all(n in row["warnings"] for n in notes)
    assert df["error"].notna().sum() >= 2 and df["warnings"].str.contains("deflection").sum() >= 2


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


def _pool_sweep(paper, monkeypatch, pool: str, workers: int = 2):
    import hoistdyn.studies.sweeps as sw

    monkeypatch.setattr(sw, "CHUNK", 60)
    monkeypatch.setattr(sw, "POOL", pool)
    monkeypatch.setattr(sw, "WORKERS", workers)
    return sweep(
        paper, {"hoist.speed": np.linspace(0.05, 0.4, 3), "payload.centre": np.linspace(2.6, 5.4, 70)}
    )


def test_worker_processes_threads_and_one_process_give_the_same_rows(paper, monkeypatch):
    """The chunk is the unit of work every way (4 chunks here, on 2 forked workers, on 2 threads and
    in this process one after the other): the tables are equal to the last bit, in the grid's order."""
    one = _pool_sweep(paper, monkeypatch, "processes", workers=1)
    assert len(one) == 210 and one["error"].isna().all()
    for pool in ("processes", "threads"):
        pd.testing.assert_frame_equal(_pool_sweep(paper, monkeypatch, pool), one, check_exact=True)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers: Linux only")
def test_a_sweeps_workers_are_ended_once_every_result_is_in(paper, monkeypatch):
    """The sweep does not wait for its idle workers to exit (Numba's teardown): it ends them. None
    is left behind, and the next sweep forks its own."""
    first = _pool_sweep(paper, monkeypatch, "processes")
    assert no_workers_left()
    pd.testing.assert_frame_equal(_pool_sweep(paper, monkeypatch, "processes"), first, check_exact=True)


def test_chunks_hold_every_nth_point_and_the_rows_come_back_in_the_grid_order(paper, monkeypatch):
    """Neighbouring grid points cost alike, so each chunk takes every n-th (the workers end together);
    the table is in the grid's order and its rows are those of one chunk (to roundoff: a batch's
    cases are computed as each alone)."""
    import hoistdyn.studies.sweeps as sw

    monkeypatch.setattr(sw, "CHUNK", 4)
    monkeypatch.setattr(sw, "MIN_CHUNK", 2)
    monkeypatch.setattr(sw, "CORES", 1)
    chunks, order = sw._chunks(list(range(10)))
    assert chunks == [[0, 3, 6, 9], [1, 4, 7], [2, 5, 8]]
    assert order.tolist() == [0, 3, 6, 9, 1, 4, 7, 2, 5, 8]
    # as many chunks as CHUNK needs, raised to a multiple of the cores; a small sweep one per core
    # while each keeps MIN_CHUNK cases
    monkeypatch.setattr(sw, "CORES", 2)
    assert [len(sw._chunks(list(range(n)))[0]) for n in (3, 4, 8, 9, 13, 1)] == [1, 2, 2, 4, 4, 1]
    monkeypatch.setattr(sw, "CORES", 4)
    assert [len(sw._chunks(list(range(n)))[0]) for n in (5, 6, 16, 17)] == [2, 3, 4, 8]
    none, no_order = sw._chunks([])
    assert none == [] and no_order.size == 0
    vary = {"hoist.speed": [0.1, 0.3], "payload.centre": np.linspace(2.6, 5.4, 9)}
    monkeypatch.setattr(sw, "WORKERS", 1)
    strided = sweep(paper, vary)
    monkeypatch.setattr(sw, "CHUNK", 500)
    monkeypatch.setattr(sw, "CORES", 1)
    whole = sweep(paper, vary)
    grid = [(v, c) for v in vary["hoist.speed"] for c in vary["payload.centre"]]
    assert list(zip(strided["hoist.speed"], strided["payload.centre"])) == grid
    pd.testing.assert_frame_equal(strided, whole, check_exact=False, rtol=1e-12, atol=0)


_FRESH_SCRIPT = """
import json, sys
import numpy as np
import hoistdyn as hd
import hoistdyn.studies.sweeps as sw
from hoistdyn import _compiled
from hoistdyn.engine import precompile
from hoistdyn.results import batch
sw.CHUNK, sw.WORKERS, sw.POOL = 60, 2, "processes"
run = sw.run_combinations
def loads():
    return sum(sum(d.stats.cache_hits.values()) + sum(d.stats.cache_misses.values())
               for d, _ in _compiled.KERNELS)
def counted(*args):  # (found by name in the forked workers: they share this __main__)
    before = loads()
    df = run(*args)
    df["loads"] = loads() - before
    return df
sw.run_combinations = counted
case = hd.paper_case()
df = sw.sweep(case, {"hoist.speed": [0.1, 0.2, 0.3], "payload.centre": np.linspace(2.6, 5.4, 70)})
print(json.dumps({"here": [precompile._loaded(i) for i in range(len(_compiled.KERNELS))],
                  "modes": batch.girder_modes(case) is batch._MODES_CACHE[next(iter(batch._MODES_CACHE))][1],
                  "loads": sorted(set(df["loads"].tolist())), "errors": int(df["error"].notna().sum())}))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers: Linux only")
def test_a_script_sweep_forks_its_workers_with_the_kernels_and_modes_loaded(tmp_path):
    """In a process that has run no case (a user's script), a sweep on forked workers loads every
    kernel and the base case's girder modes before it forks: the workers load no kernel themselves
    (from the cache, or by compiling), in this sweep or any later one. Before, each worker of each
    sweep loaded them all again: a script's sweeps ran at half the rate."""
    import json
    import subprocess

    out = subprocess.run([sys.executable, "-c", _FRESH_SCRIPT], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout.splitlines()[-1])
    assert got["errors"] == 0 and all(got["here"]) and got["modes"]
    assert got["loads"] == [0]


_FAILURE = {"how": "raises", "here": os.getpid()}  # (read in the forked worker, which inherits it)


def _second_chunk_fails(base, paths, keys, combos, quantities="all"):
    """run_combinations in which every chunk but the first fails (each holds every fourth point of
    the grid, and only the first starts at the grid's first centre, 2.6 m). A chunk dies in a
    forked worker only: in this process (which takes chunks too) it waits, so that the worker takes
    one, then runs."""
    import time

    if combos[0][1] > 2.6:
        if _FAILURE["how"] == "raises":
            raise ZeroDivisionError("a chunk failed")
        if os.getpid() != _FAILURE["here"]:
            os._exit(9)
        time.sleep(1.0)
    return _run_combinations(base, paths, keys, combos, quantities)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers: Linux only")
@pytest.mark.parametrize("failure", ["raises", "dies"])
def test_a_worker_that_fails_ends_the_sweep_with_a_clear_error(paper, monkeypatch, failure):
    """A chunk that raises passes its error on; a worker that dies (killed, out of memory) gives a
    message that says so and what to do, and the other workers are ended: no hang."""
    import hoistdyn.studies.sweeps as sw

    monkeypatch.setitem(_FAILURE, "how", failure)
    monkeypatch.setattr(sw, "run_combinations", _second_chunk_fails)
    expected = {"raises": (ZeroDivisionError, "a chunk failed"), "dies": (RuntimeError, "WORKERS = 1")}
    with pytest.raises(expected[failure][0], match=expected[failure][1]):
        _pool_sweep(paper, monkeypatch, "processes")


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


def test_an_undamped_case_batched_with_a_damped_one_is_computed_as_alone(paper):
    """A batch used the damped (state-space) closed form for every case as soon as one was damped:
    the same motion to roundoff, but a chattering case amplifies a last-digit difference (the random
    case 29 of the test above: its first event 1 ulp off, phi2 6e-8 off after 32 slack events). Now
    each case keeps its own form, so its row is its single run.

    Every value to 1e-13. Where a smooth peak lies (its position and time) its values fix only to
    ~sqrt(eps): a batch and a single run, whose grids differ, polish it to points 3e-11 apart, and
    y_s at that position (phi1's denominator) follows; those to 1e-9 (the issue asks 1e-8)."""
    from hoistdyn.results.batch import summaries

    fast = paper.replace(hoist={"speed": 0.6})  # slack ropes: 30-odd regime changes
    damped = fast.replace(beam={"damping_ratio": 0.02})
    row = summaries([fast, damped])[0]
    single = hd.simulate(fast).summary
    where = ("static_deflection", "phi1")
    for k, v in single.items():
        if isinstance(v, float):
            rel = 1e-9 if k.endswith(("_position", "_time")) or k in where else 1e-13
            assert row[k] == pytest.approx(v, rel=rel, abs=1e-300), k
    assert row["slack_events"] == single["slack_events"] > 10


@pytest.mark.parametrize("extra", [[], ["--vary", "payload.centre=3,4"]])
def test_a_sweep_whose_cases_are_all_invalid_is_an_error_and_draws_nothing(tmp_path, capsys, extra):
    """KeyError: 'phi2' in phi2_speed_figure; with a second path, exit 0 and an empty phi2 plot."""
    out = tmp_path / "x.csv"
    assert main(["sweep", "--vary", "hoist.speed=-1,-2", *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "every one of the" in err and "hoist.speed" in err
    assert not list(tmp_path.glob("*.png"))
    assert pd.read_csv(out)["error"].notna().all()


def test_a_sweep_beyond_the_budget_is_refused_before_any_work(paper, capsys):
    """--vary hoist.speed=0.05:0.5:10000000 ran with no estimate, no refusal and no progress."""
    assert main(["sweep", "--vary", "hoist.speed=0.05:0.5:10000000", "--out", "never.csv"]) == 2
    err = capsys.readouterr().err
    assert "10,000,000 cases" in err and "Dask" in err
    with pytest.raises(hd.CaseError, match="the budget of a sweep in this process"):
        hd.sweep(
            paper, {"hoist.speed": np.linspace(0.05, 0.5, 2000), "payload.centre": np.linspace(3, 5, 1000)}
        )
    with pytest.raises(hd.CaseError, match="the budget of a sweep in this process"):
        hd.sample(paper, {"hoist.speed": ("uniform", 0.1, 0.2)}, 5_000_000)


def test_a_sweep_says_its_size_and_estimate_when_it_starts(tmp_path, capsys):
    assert main(["sweep", "--vary", "hoist.speed=0.1,0.2", "--out", str(tmp_path / "s.csv")]) == 0
    assert "hoistdyn sweep: 2 cases, about" in capsys.readouterr().err


def test_paths_into_a_nested_list_read_that_list():
    """A path into a list inside a table (fatigue.detail[0].position) is found in that table; before,
    the index was looked up on the case itself (an AttributeError traceback)."""
    case = hd.builtin_case("paper-fatigue")
    assert parse_path("fatigue.detail[1].section_modulus", case) == [
        "fatigue",
        "detail",
        1,
        "section_modulus",
    ]
    with pytest.raises(ParameterPathError, match=r"index 2 out of range \(2 details\)"):
        parse_path("fatigue.detail[2].position", case)
    with pytest.raises(ParameterPathError, match=r"the case has no \[fatigue\] table"):
        parse_path("fatigue.detail[0].position", hd.builtin_case("paper"))
