"""Issue 9, first step: no input of its table hangs or ends in a traceback; unit slips are caught.

Each bad input runs as a user would run it (a subprocess, with a timeout): a one-line message that
names the field, exit 2, within seconds; the plausibility warnings fire on the slips and on no
built-in case.
"""

import json
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hoistdyn as hd
from hoistdyn.model.plausibility import PlausibilityWarning, preflight, work_estimate

PAPER = hd.paper_case_text()


def _edit(pattern: str, new: str) -> str:
    text, n = re.subn(pattern, new, PAPER, count=1, flags=re.M)
    assert n == 1, pattern
    return text


def _payload_mass(v: str) -> str:
    head, tail = PAPER.split("[payload]")
    return head + "[payload]" + re.sub(r"^mass = .*$", f"mass = {v}", tail, count=1, flags=re.M)


def _cli(tmp_path, text, *args, timeout=30):
    f = tmp_path / "c.toml"
    f.write_text(text)
    return subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "run", str(f), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


REFUSED = [
    ("duration 1e6 s", _edit(r"^duration = .*$", "duration = 1e6"), "analysis: this run would follow"),
    ("I in mm^4", _edit(r"^second_moment = .*$", "second_moment = 9.0e9"), "beam.second_moment"),
    ("E = 1e300", _edit(r"^elastic_modulus = .*$", "elastic_modulus = 1e300"), "cycles of its fastest"),
    ("payload 1e9 kg", _payload_mass("1e9"), "to wind in the stretch"),
    ("speed 1.4e-17", _edit(r"^speed = .*$", "speed = 1.4e-17"), "hoist.speed = 1.4e-17 m/s"),
    ("E in MPa", _edit(r"^elastic_modulus = .*$", "elastic_modulus = 2.06e5"), "did you enter MPa?"),
    ("a string", _edit(r"^span = .*$", 'span = "19.5"'), "beam.span: Input should be a valid number"),
    ("J = 1e-6", _edit(r"^rotary_inertia = .*$", "rotary_inertia = 1e-6"), "payload.rotary_inertia"),
    ("span 1e6 m", _edit(r"^span = .*$", "span = 1e6"), "to wind in the stretch"),
    # 8e6 m of static sag on a 19.5 km span: meaningless, refused (it used to be only a warning,
    # from a point-load formula with the wrong branch for loads left of mid-span)
    ("span in mm", _edit(r"^span = .*$", "span = 19500"), "beam.span = 1.95e+04 m — did you enter mm?"),
]


@pytest.mark.parametrize("name, text, message", REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_at_once_with_the_field_named(tmp_path, name, text, message):
    p = _cli(tmp_path, text)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 2  # "invalid case:" and the one message


WARNED = [
    ("payload 10 kg", _payload_mass("10"), "payload.mass = 10 kg"),
    ("speed 1e300", _edit(r"^speed = .*$", "speed = 1e300"), "phi2 (eq. 33) = "),
]


@pytest.mark.parametrize("name, text, message", WARNED, ids=[r[0] for r in WARNED])
def test_unit_slips_warn_in_stderr_and_json(tmp_path, name, text, message):
    p = _cli(tmp_path, text, "--json", timeout=60)
    assert p.returncode == 0 and "Traceback" not in p.stderr
    assert message in p.stderr
    assert any(message in w for w in json.loads(p.stdout)["warnings"])


def test_numbers_in_messages_are_short(tmp_path):
    p = _cli(tmp_path, _edit(r"^speed = .*$", "speed = 1e300"))
    assert not re.search(r"\d{12,}", p.stderr)  # no 160-digit numbers


@pytest.mark.parametrize("name", list(hd.BUILTIN_CASES))
def test_no_warning_on_the_built_in_cases(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        hd.simulate(hd.builtin_case(name))


def test_the_work_estimate_of_the_paper_case():
    est = work_estimate(hd.paper_case())
    # bare-beam bound of mode 3 (9 x 6.9 Hz) plus the payload on its ropes; ~200 cycles in 3.2 s
    assert 60 < est["highest_frequency_hz"] < 120 and est["cycles"] < 1e3
    # (a sweep hands this bound on to the engine, which would compute it again otherwise)
    from hoistdyn.model.crane import lift_off_bound

    assert est["lift_off_bound"] == lift_off_bound(hd.paper_case())
    assert preflight(hd.paper_case()) == []


def test_output_histories_over_budget_are_thinned(tmp_path):
    """--out with an output step of 1e-7 s would store 3.9e7 instants: every k-th is kept instead."""
    p = _cli(
        tmp_path, _edit(r"^time_step = .*$", "time_step = 1e-7"), "--out", str(tmp_path / "o"), timeout=120
    )
    assert p.returncode == 0 and "keep every" in p.stderr
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "o" / "results.nc", engine="scipy")
    assert ds.sizes["time"] * 100 <= 2.5e7 * 1.01


def test_rk4_steps_over_budget_are_refused(tmp_path):
    text = _edit(r"^time_step = .*$", "time_step = 1e-8").replace('solver = "exact"', 'solver = "rk4"')
    p = _cli(tmp_path, text)
    assert p.returncode == 2 and "RK4 would take" in p.stderr and "analysis.time_step" in p.stderr


def test_validate_refuses_a_step_that_cannot_resolve(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "validate", "--step", "1"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert p.returncode == 2 and "--step 1:" in p.stderr and "use --step 0.00079 or smaller" in p.stderr


API_ERRORS = [
    (lambda c: hd.sweep(c, {"hoist.speed": []}), "sweep(vary['hoist.speed']): the list of values is empty"),
    (lambda c: hd.sweep(c, {"hoist.speed": ["0.1"]}), "not strings"),
    (lambda c: hd.sweep(c, {"hoist.speed": [[0.1, 0.2]]}), "flat list"),
    (lambda c: hd.sweep(c, {}), "sweep(vary)"),
    (lambda c: hd.sample(c, {"hoist.speed": ("uniform", 0.1, 0.2)}, 0), "sample(n)"),
    (lambda c: hd.sample(c, {}, 5), "sample(ranges)"),
    (lambda c: hd.sample(c, {"hoist.speed": ("uniform", 0.1)}, 5), "sample(ranges['hoist.speed'])"),
    (lambda c: hd.sensitivity(__import__("pandas").DataFrame(), ["hoist.speed"]), "sensitivity(df)"),
    (lambda c: hd.RK4("0.001"), "RK4.step"),
    (lambda c: hd.simulate(c, modes=True), "simulate(modes)"),
    (lambda c: hd.beam_modes(c, 2.7), "beam_modes(n)"),
]


@pytest.mark.parametrize("call, message", API_ERRORS, ids=[m for _, m in API_ERRORS])
def test_the_api_names_the_parameter(paper, call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call(paper)


def test_replace_merges_a_table(paper):
    c = paper.replace(beam={"span": 30})
    assert c.beam.span == 30 and c.beam.second_moment == paper.beam.second_moment


def test_validity_warnings_per_run_and_per_row(paper):
    fast = paper.replace(hoist={"speed": 0.6}, analysis={"ropes": "linear"})
    with pytest.warns(PlausibilityWarning, match=r"carriage\[0\].rope pushes the payload"):
        hd.simulate(fast)
    with pytest.warns(PlausibilityWarning, match="shorter than the slowest period"):
        hd.simulate(paper.replace(analysis={"duration": 0.1}))
    df = hd.sweep(paper.replace(analysis={"ropes": "linear"}), {"hoist.speed": [0.133, 0.6]})
    assert df["warnings"].iloc[0] == "" and "pushes the payload" in df["warnings"].iloc[1]


def test_a_girder_softer_than_the_ropes_lifts_off():
    """Issue 9's case: the ropes cannot take all the winding; the bound from the statics holds t1."""
    text = """
[beam]
span = 30.0
mass = 2.0e4
elastic_modulus = 2.06e11
second_moment = 0.01
[[carriage]]
position = 13.0
mass = 2000.0
rope = { stiffness = 5.0e7, length = 10.0 }
[[carriage]]
position = 17.0
mass = 2000.0
rope = { stiffness = 5.0e7, length = 10.0 }
[payload]
mass = 3.0e4
rotary_inertia = 1.0e5
centre = 15.0
[hoist]
speed = 0.01
"""
    s = hd.simulate(hd.loads_case(text)).summary
    # the independent reference (tests/lift_off_reference.py, DOP853 on a finite-element girder)
    # lifts off at 7.6010718 s, 1.7e-9 from hoistdyn; 1e-6 leaves room for platform roundoff
    assert s["lift_off_time"] == pytest.approx(7.6010718, rel=1e-6)


@pytest.mark.parametrize("gap", [1e-2, 1e-3, 2e-4, 1e-4, 1e-5, 1e-6])
def test_close_carriages_against_the_krylov_equation(gap):
    """A third carriage `gap` m beside one of the paper's: the first three roots equal the Krylov
    frequency equation (eq. 11, whose form has no short segment) to 1e-8, and approach the
    merged-mass limit in proportion to the gap (the issue: 0.2 mm gave f1 4.2 % off)."""
    from scipy.optimize import brentq

    from hoistdyn.model.beam import MassLoadedBeam
    from hoistdyn.model.krylov import frequency_determinant

    L, rho_al = 19.5, 1.0e4
    xi = np.array([2.0, 5.7, 5.7 + gap]) / L
    M = np.array([2000.0, 2000.0, 1000.0]) / rho_al
    ours = MassLoadedBeam.from_arrays(xi, M).roots(3)
    f = lambda b: frequency_determinant(b, xi, M)  # noqa: E731
    grid = np.linspace(0.5, 3.2 * np.pi, 3000)
    vals = [f(b) for b in grid]
    krylov = [
        brentq(f, a, b, xtol=1e-15) for a, b, fa, fb in zip(grid, grid[1:], vals, vals[1:]) if fa * fb < 0
    ]
    np.testing.assert_allclose(ours, krylov[:3], rtol=1e-8)
    merged = MassLoadedBeam.from_arrays([2.0 / L, 5.7 / L], [0.2, 0.3]).roots(3)
    assert np.all(np.abs(ours - merged) / merged < 1e-2 * gap)  # ~5e-3 x gap [m] on this girder


def test_the_issue_case_with_a_carriage_02_mm_away(paper):
    cars = [c.model_dump(exclude_none=True) for c in paper.carriage]
    case = paper.replace(carriage=[*cars, {"position": 5.7002, "mass": 1000.0}])
    assert hd.beam_modes(case).frequencies_hz[0] == pytest.approx(6.56022, abs=5e-6)
    near = paper.replace(carriage=[*cars, {"position": 1e-5, "mass": 1000.0}])  # 10 um from a support
    np.testing.assert_allclose(
        hd.beam_modes(near).frequencies_hz, hd.beam_modes(paper).frequencies_hz, rtol=1e-8
    )


def test_out_paths_are_checked_first(tmp_path):
    (tmp_path / "file").write_text("x")
    for out, msg in ((tmp_path / "file", "a file of that name exists"), ("/proc/nope", "cannot create")):
        p = _cli(tmp_path, PAPER, "--out", str(out), timeout=60)
        assert p.returncode == 2 and msg in p.stderr and "Traceback" not in p.stderr


def test_version_broken_pipe_and_modes_cap(tmp_path):
    p = subprocess.run([sys.executable, "-m", "hoistdyn.cli", "--version"], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.startswith("hoistdyn ")
    p = subprocess.run(
        f"{sys.executable} -m hoistdyn.cli run | head -1", shell=True, capture_output=True, text=True
    )
    assert "BrokenPipeError" not in p.stderr and "Traceback" not in p.stderr
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "modes", "-n", "1000"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 2 and "-n 1000: the number of modes must be 1..50" in p.stderr


def test_repeated_vary_is_an_error(tmp_path):
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "hoistdyn.cli",
            "sweep",
            "--vary",
            "hoist.speed=0.1,0.2",
            "--vary",
            "hoist.speed=0.3",
            "--out",
            str(tmp_path / "r.csv"),
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert p.returncode == 2 and "--vary hoist.speed is given more than once" in p.stderr


def test_a_sweep_point_over_budget_is_an_error_row():
    """A grid point far outside the budget is an error row, not a hang of the whole sweep."""
    df = hd.sweep(hd.paper_case(), {"analysis.duration": [3.0, 1e6]})
    assert df["error"].isna().iloc[0] and "this run would follow" in df["error"].iloc[1]


def test_design_runs_the_same_preflight(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(_edit(r"^elastic_modulus = .*$", "elastic_modulus = 2.06e5"))
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "design", str(f)], capture_output=True, text=True, timeout=30
    )
    assert p.returncode == 2 and "did you enter MPa?" in p.stderr


def _finite(v) -> bool:
    if v is None or isinstance(v, str | bool):
        return True
    if isinstance(v, list):
        return all(_finite(x) for x in v)
    return bool(np.isfinite(v))


@st.composite
def valid_cases(draw):
    """Realistic overhead cranes, wide: 5-40 m spans, 0.5-100 t loads, soft to stiff ropes, every
    ground model, drives with ramps and creep, damping; short lifting times keep the test quick."""
    span = draw(st.floats(5.0, 40.0))
    a, b = sorted(draw(st.lists(st.floats(0.05, 0.95), min_size=2, max_size=2, unique=True)))
    if b - a < 0.02:
        b = min(a + 0.05, 0.97)
    x1, x2 = a * span, b * span
    centre = x1 + draw(st.floats(0.2, 0.8)) * (x2 - x1)

    def rope():
        return {
            "stiffness": draw(st.floats(1e5, 5e7)),
            "length": draw(st.floats(2.0, 40.0)),
            "damping": draw(st.sampled_from([0.0, 0.0, draw(st.floats(0.0, 2e4))])),
            "slack": draw(st.sampled_from([0.0, 0.0, draw(st.floats(0.0, 0.05))])),
        }

    m = draw(st.floats(500.0, 1e5))
    data = {
        "name": "random",
        "beam": {
            "span": span,
            "mass": draw(st.floats(2e3, 6e4)),
            "elastic_modulus": 2.06e11,
            "second_moment": draw(st.floats(2e-4, 5e-2)),
            "damping_ratio": draw(st.sampled_from([0.0, 0.02])),
        },
        "carriage": [
            {"position": x1, "mass": draw(st.floats(200.0, 2e4)), "rope": rope()},
            {"position": x2, "mass": draw(st.floats(200.0, 2e4)), "rope": rope()},
        ],
        "payload": {"mass": m, "rotary_inertia": m * draw(st.floats(0.1, 3.0)) ** 2, "centre": centre},
        "hoist": {"speed": draw(st.floats(0.005, 1.0))},
        "analysis": {"duration": draw(st.floats(0.3, 1.5)), "modes": draw(st.integers(2, 5))},
    }
    if draw(st.booleans()):
        data["hoist"]["acceleration"] = draw(st.floats(0.1, 1.0))
    if draw(st.booleans()):
        d = min(centre - x1, x2 - centre) * draw(st.floats(0.1, 1.0))
        data["ground"] = {"model": "supports", "supports": [centre - d, centre + d]}
        if draw(st.booleans()):
            data["ground"]["stiffness"] = draw(st.floats(1e7, 1e10))
    return data


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(valid_cases())
def test_random_valid_cases_run_or_say_why(data):
    """No traceback, no hang, nothing non-finite: a valid case runs to the end with a finite summary,
    or is refused with a message (CaseError) or stopped with one (SimulationError)."""
    try:
        case = hd.case_from_dict(data)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = hd.simulate(case).summary
    except (hd.CaseError, hd.SimulationError) as exc:
        assert str(exc).strip()
        return
    bad = [k for k, v in s.items() if not _finite(v) and k != "max_bending_stress"]
    assert not bad, bad


def test_ctrl_c_outside_the_command_ends_with_status_130():
    """The CI failure of stop 20: a Ctrl-C that came once the sweep had returned (printing its
    warnings, winding down) escaped `main`'s handler and killed the program by SIGINT (status -2)
    with a traceback. It must end as any interrupt does."""
    code = "import hoistdyn.cli as c\ndef m():\n    raise KeyboardInterrupt\nc.main = m\nc.cli()\n"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 130, p.stderr
    assert p.stderr.strip() == "hoistdyn: interrupted"


def _sigint_state() -> str:
    """This process's SIGINT handler and its ignored and blocked signal masks (Linux /proc)."""
    import pathlib
    import signal

    status = pathlib.Path("/proc/self/status")
    masks = (
        [ln for ln in status.read_text().splitlines() if ln.startswith(("SigIgn", "SigBlk"))]
        if status.exists()
        else []
    )
    return f"SIGINT handler {signal.getsignal(signal.SIGINT)!r}; {'; '.join(masks)}"


@pytest.fixture(scope="module")
def long_sweep_case(tmp_path_factory):
    """The paper case over 30 s, its sweep's kernels compiled: a first, small sweep compiles them, so
    that no compiling falls into the timed part of the Ctrl-C test in a fresh install (once for its
    three forms)."""
    f = tmp_path_factory.mktemp("ctrl_c") / "c.toml"
    f.write_text(hd.paper_case_text().replace("duration = 3.0", "duration = 30.0"))
    warm = [sys.executable, "-m", "hoistdyn.cli", "sweep", str(f), "--vary", "hoist.speed=0.4,0.5"]
    subprocess.run([*warm, "--out", str(f.with_suffix(".csv"))], capture_output=True, timeout=600, check=True)
    return f


@pytest.mark.parametrize("how", ["ctrl_c", "ctrl_c_ignored_by_the_parent", "killed"])
def test_ctrl_c_stops_a_sweep_at_once(tmp_path, long_sweep_case, how):
    """The issue: the first Ctrl-C was ignored by the worker threads. A chunk of this sweep (500
    cases of 30 s with chattering ropes) takes about 25 s on this machine, so the sweep cannot end
    before the signal even on one several times faster (the test's first form, 250 cases of 8 s,
    took 6 s in all and once ended just as the signal came); after SIGINT the program must end with
    status 130 without waiting for the chunk (3 s allowed for the interpreter to wind down), and so
    must its worker processes. Killed outright (SIGKILL, as the out-of-memory killer does), the
    program cannot end them: they must end by themselves, not wait for work forever. Started with
    SIGINT ignored (inherited across exec, as from a parent that ignores it; Python then keeps it
    ignored), the program must take Ctrl-C all the same: the CI failure of this stop, where the
    program went on 20 s after SIGINT with its main thread waiting in the sweep's loop."""
    import os
    import signal
    import threading
    import time

    sweep = [sys.executable, "-m", "hoistdyn.cli", "sweep", str(long_sweep_case)]
    # PYTHONFAULTHANDLER: should the program not end, SIGABRT prints where each of its threads is
    parent = _sigint_state()  # (in the failure message: what the program inherited)

    def ignore_sigint():
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    p = subprocess.Popen(
        [*sweep, "--vary", "hoist.speed=0.4:1.0:1000", "--out", str(tmp_path / "r.csv")],
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONFAULTHANDLER": "1"},
        preexec_fn=ignore_sigint if how == "ctrl_c_ignored_by_the_parent" else None,
    )
    # stderr is read to its end on a thread, so the program can never block on a full pipe; the
    # test waits for the line that says the sweep starts (the import and any compiling come before
    # it; a fixed sleep flaked under load), then lets it enter its first chunk
    lines: list[str] = []
    started = threading.Event()

    def read():
        for line in p.stderr:
            lines.append(line)
            if line.startswith("hoistdyn sweep: 1,000 cases"):
                started.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    assert started.wait(timeout=120), "the sweep did not say that it started: " + "".join(lines)
    # on Linux the sweep runs a chunk in its own process and forks a worker for each other core
    # (1,000 cases: a chunk per core, up to 4) once it has loaded its table library; elsewhere the
    # other chunks run on threads
    cores = min(4, os.cpu_count() or 1)
    forked = cores - 1 if sys.platform.startswith("linux") else 0
    deadline = time.monotonic() + 60
    while len(_children(p.pid)) < forked and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.05)
    time.sleep(1.0)
    assert p.poll() is None, "".join(lines)
    workers = _children(p.pid)
    assert len(workers) == forked, workers
    sent = time.monotonic()
    if how == "killed":
        p.kill()
        p.wait(timeout=20)
        reader.join(timeout=5)
        while any(_running(w) for w in workers) and time.monotonic() - sent < 3.0:
            time.sleep(0.05)
        assert not [w for w in workers if _running(w)], workers
        return
    p.send_signal(signal.SIGINT)
    try:
        p.wait(timeout=20)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGABRT)
        p.wait(timeout=20)
        reader.join(timeout=5)
        pytest.fail(
            f"the sweep did not end 20 s after SIGINT (the test process: {parent}); its threads:\n"
            + "".join(lines)[-8000:]
        )
    finally:
        p.kill()
    waited = time.monotonic() - sent
    reader.join(timeout=5)
    assert p.returncode == 130 and "hoistdyn: interrupted" in "".join(lines), "".join(lines)
    assert waited < 3.0, waited
    assert not (tmp_path / "r.csv").exists()
    # the sweep's worker processes (Linux forks them) end with it, not after their chunk
    while any(_running(w) for w in workers) and time.monotonic() - sent < 3.0:
        time.sleep(0.05)
    assert not [w for w in workers if _running(w)], workers


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux /proc; none elsewhere)."""
    import pathlib

    found = []
    for stat in pathlib.Path("/proc").glob("[0-9]*/stat"):
        try:
            # (pid (comm) state ppid ...: comm may hold spaces, so split after its ')')
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _running(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie (an ended process its parent has not reaped)."""
    import pathlib

    try:
        return pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("formulation", ["consistent", "paper"])
def test_the_pushing_rope_warning_gives_a_remedy_the_case_accepts(paper, formulation):
    """`hoistdyn paper` advised analysis.ropes = "tension-only", which the paper formulation refuses."""
    fast = paper.replace(hoist={"speed": 0.6}, analysis={"ropes": "linear", "formulation": formulation})
    with pytest.warns(PlausibilityWarning, match=r"carriage\[0\].rope pushes the payload") as rec:
        hd.simulate(fast)
    msg = next(str(w.message) for w in rec if "pushes" in str(w.message))
    fix = {"ropes": "tension-only"}
    if formulation == "paper":
        assert 'formulation = "consistent"' in msg
        fix["formulation"] = "consistent"
    else:
        assert "formulation" not in msg
    fast.replace(analysis=fix)  # the advice, as given, is a valid case


def _error(argv, capsys) -> str:
    from hoistdyn.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


def test_messages_name_the_thing_that_is_wrong(tmp_path, capsys):
    """What a new user hit: each message named the wrong thing or nothing at all."""
    binary = tmp_path / "photo.toml"
    binary.write_bytes(bytes(range(128, 256)) * 3)
    err = _error(["run", str(binary)], capsys)
    assert "not a text file" in err and "codec" not in err
    err = _error(["run", "paper-on-grund"], capsys)
    assert "built-in cases are paper, paper-on-ground" in err
    err = _error(["run", ""], capsys)
    assert "no case file given" in err and "case file ." not in err
    err = _error(["validate", "--step", "-1"], capsys)
    assert "must be a number > 0" in err and "or smaller" not in err
    err = _error(
        ["sweep", "--vary", "hoist.speed=0.1,0.2", "--workers", "0", "--out", str(tmp_path / "s.csv")], capsys
    )
    assert "--workers 0" in err


def test_a_soft_ground_is_named_when_the_lift_would_take_forever():
    """A ground stiffness of 1 N/m was blamed on hoist.speed."""
    soft = hd.builtin_case("paper-on-ground").replace(ground={"stiffness": 1.0})
    with pytest.raises(hd.CaseError, match=r"100 % of that stretch comes from ground.stiffness"):
        preflight(soft)
    soft_rope = hd.loads_case(hd.paper_case_text().replace("stiffness = 2.5e6", "stiffness = 1.0"))
    with pytest.raises(hd.CaseError, match=r"comes from carriage\[i\].rope.stiffness"):
        preflight(soft_rope)


@pytest.mark.parametrize(
    "modulus, warns",
    [
        (1.4e4, True),
        (1.4e-2, False),
        (9.0e-3 / 0.0101, False),
        (9.0e-3 / 0.0099, True),
        (9.0e-3 / 4.99, False),
        (9.0e-3 / 5.01, True),
    ],
)
def test_a_section_modulus_in_the_wrong_unit_warns(paper, modulus, warns):
    """beam.section_modulus = 1.4e4 (cm³ as m³) gave sigma = 5e-5 MPa with no warning."""
    messages = preflight(paper.replace(beam={"section_modulus": modulus}))
    assert any("beam.section_modulus" in m for m in messages) == warns, messages


def _warned(case, text: str) -> bool:
    return any(text in m for m in preflight(case))


@pytest.mark.parametrize("side, factor", [("above", 1.0002), ("below", 0.9998)])
def test_a_girder_above_1_khz_warns_just_outside_and_not_just_inside(paper, side, factor):
    """The f1 > 1 kHz warning never fired in a test. f1 by Rayleigh (closed form): the mid-span
    flexibility L^3 / 48 EI carrying half the girder and the carriages."""
    moving = 0.5 * paper.beam.mass + sum(c.mass for c in paper.carriage)
    ei = (2 * np.pi * 1000.0 * factor) ** 2 * paper.beam.span**3 * moving / 48
    case = paper.replace(beam={"second_moment": ei / paper.beam.elastic_modulus})
    assert _warned(case, "above 1 kHz") == (side == "above")


@pytest.mark.parametrize("side, factor", [("below", 0.99), ("above", 1.01)])
def test_a_girder_below_0_1_hz_warns_just_outside_and_not_just_inside(paper, side, factor):
    """The f1 < 0.1 Hz warning (a span in mm) at its threshold, f1 by Rayleigh as above. A girder that
    slow hangs ~g / (2 pi f1)^2 = 25 m under its own weight, so only a span over ~250 m escapes the
    span/10 refusal first: 1,000 m here."""
    from hoistdyn.model.plausibility import crane_checks

    long = paper.replace(beam={"span": 1000.0})
    moving = 0.5 * long.beam.mass + sum(c.mass for c in long.carriage)
    f1 = 0.1 * factor
    ei = (2 * np.pi * f1) ** 2 * long.beam.span**3 * moving / 48
    case = long.replace(beam={"second_moment": ei / long.beam.elastic_modulus})
    warned = [m for m in crane_checks(case) if "below 0.1 Hz" in m]
    assert len(warned) == int(side == "below"), warned
    if warned:
        assert warned[0] == (
            f"beam: first natural frequency ~{f1:.4g} Hz is below 0.1 Hz; beam.span = 1000 m "
            "(mm entered?) or beam.second_moment"
        )


@pytest.mark.parametrize("ratio, warns", [(100.5, True), (99.5, False), (1.0e-3, True), (1.01e-3, False)])
def test_a_payload_far_from_the_girder_mass_warns(paper, ratio, warns):
    """payload.mass over 100 girder masses (tonnes as kg) or at most 1/1000 (kg as g)."""
    case = paper.replace(payload={"mass": ratio * paper.beam.mass})
    assert _warned(case, "times the girder's") == warns


@pytest.mark.parametrize("diameter, warns", [(0.201, True), (0.199, False)])
def test_a_rope_diameter_over_20_cm_warns(diameter, warns):
    rope = f"diameter = {diameter}, elastic_modulus = 1.0e11, wire_lay_angle = 15.0, strand_lay_angle = 15.0"
    text = hd.paper_case_text().replace("stiffness = 2.5e6", rope, 1)
    assert "diameter" in text
    assert _warned(hd.loads_case(text), "rope.diameter") == warns


def test_the_sweep_estimate_and_its_budget(paper):
    """A sweep is its cases times one run's cycles, at 3e5 cycles/s (the measured order of this
    machine's paper-on-ground sweeps), refused in-process above 3e8 cycles: exactly at the edge, the
    largest allowed sweep passes and one case more is refused, with the numbers in the message."""
    import math

    from hoistdyn.model.plausibility import sweep_estimate

    per = work_estimate(paper)["cycles"]
    est = sweep_estimate(paper, 1000)
    assert est["cases"] == 1000
    assert est["cycles"] == pytest.approx(1000 * per, rel=1e-12)
    assert est["seconds"] == pytest.approx(1000 * per / 3.0e5, rel=1e-12)
    most = math.floor(3.0e8 / per)
    assert sweep_estimate(paper, most)["cycles"] <= 3.0e8
    with pytest.raises(hd.CaseError) as err:
        sweep_estimate(paper, most + 1)
    msg = str(err.value)
    seconds = (most + 1) * per / 3.0e5
    assert f"a sweep of {most + 1:,} cases would follow ~{(most + 1) * per:.3g} cycles" in msg
    assert f"(~{seconds:.4g} s, {seconds / 3600:.4g} h on 2 cores)" in msg
    assert f"is 3e+08 (~{3.0e8 / per:,.0f} such cases)" in msg
    assert "Coarsen the grid" in msg and "Dask" in msg
    assert sweep_estimate(paper, most + 1, distributed=True)["cases"] == most + 1  # no cap on a cluster


def test_the_result_warnings_at_their_thresholds(paper):
    """model.plausibility.after_run: each warning on a run's summary fires just past its threshold and
    stays silent at it, with the number and the remedy in its words (a missing or NaN value is
    silent): phi1, phi2 above 5; a rope force below 0 after lift-off; a peak in the last 10 % of the
    simulated time (lift-off + analysis.duration); the payload more than 1 mm below its place."""
    from hoistdyn.model.plausibility import after_run

    t1, dur = 0.3, paper.analysis.duration  # the simulated time ends at 3.3 s; its last 10 % from 3.0 s
    edge = t1 + dur - 0.1 * dur
    quiet = {
        "phi1": 5.0,
        "phi2": 5.0,
        "min_rope_force": [0.0, 1.0],
        "lift_off_time": t1,
        "max_beam_deflection_time": edge,
        "max_bending_moment_time": edge,
        "max_rope_force_sum_time": edge,
        "min_payload_rise": -1e-3,
    }
    assert after_run(quiet, paper) == []
    assert after_run({k: float("nan") if k != "min_rope_force" else [np.nan] * 2 for k in quiet}, paper) == []
    assert after_run({}, paper) == []

    def one(**change):
        (msg,) = after_run({**quiet, **change}, paper)
        return msg

    assert one(phi1=5.001) == (
        "phi1 (eq. 32) = 5.001 is above 5: check hoist.speed and the rope stiffness (a dynamic factor "
        "of a crane lies near 1-2)"
    )
    assert one(phi2=5.001).startswith("phi2 (eq. 33) = 5.001 is above 5")
    assert one(min_rope_force=[0.0, -1500.0]) == (
        "carriage[1].rope pushes the payload (least force -1.5 kN after lift-off): a wire rope cannot; "
        'analysis.ropes = "tension-only" lets it go slack'
    )
    assert one(min_rope_force=[-1500.0, 0.0]).startswith("carriage[0].rope pushes")
    paper_form = paper.replace(analysis={"formulation": "paper", "ropes": "linear"})
    (msg,) = after_run({**quiet, "min_rope_force": [-1500.0, 0.0]}, paper_form)
    assert msg.endswith(
        'formulation = "consistent" with analysis.ropes = "tension-only" lets it go slack (the '
        "paper's printed equations have linear ropes only)"
    )
    late = edge + 1e-6
    for key, name in (
        ("max_beam_deflection_time", "D_girder (girder deflection)"),
        ("max_bending_moment_time", "M_max (girder bending moment)"),
        ("max_rope_force_sum_time", "F (hoist load)"),
    ):
        assert one(**{key: late}) == (
            f"the peak of {name} lies at {late:.4g} s, in the last 10 % of the simulated time (to "
            f"{t1 + dur:.4g} s): a longer analysis.duration may find a larger one"
        )
    assert one(min_payload_rise=-1.5e-3) == (
        "the payload sinks 0.0015 m below its place on the ground after lift-off; the release model "
        'has no ground under it: ground.model = "supports" keeps it up'
    )


def test_the_work_estimate_bounds_the_real_frequencies_and_counts_the_stored_values():
    """work_estimate's highest frequency is an upper bound of the lifted crane's highest natural
    frequency (FE girder with ropes and a free payload, tests/paper_reference.py) and not loose by
    more than half (measured 1.24-1.40 on three cranes); the values stored per instant are those of
    the dataset's time series (191 on the paper case; an upper bound, 202 for 194, with a carriage
    that has no rope); cycles, steps and samples follow."""
    from hoistdyn.model.plausibility import highest_frequency_hz, values_per_instant
    from lift_off_reference import read_case
    from paper_reference import lifted_frequencies_hz
    from test_lift_off_reference import CASES as LIFT_OFF
    from test_paper_reference import CASES as PAPER_FORM

    texts = [
        hd.paper_case_text(),
        PAPER_FORM["three_carriages"],
        LIFT_OFF["fast_hoist_plastic_landing"],
    ]
    for text in texts:
        real = lifted_frequencies_hz(read_case(text)).max()
        assert real <= highest_frequency_hz(hd.loads_case(text)) <= 1.5 * real
    for case in (hd.paper_case(), hd.loads_case(PAPER_FORM["three_carriages"])):
        ds = hd.simulate(case).to_xarray()
        stored = sum(v.size // ds.sizes["time"] for v in ds.data_vars.values() if "time" in v.dims)
        # (exact for two carriages, both roped; a carriage without a rope stores fewer than 8)
        if len(case.carriage) == 2:
            assert values_per_instant(case) == stored
        else:
            assert stored < values_per_instant(case) <= 1.05 * stored
        est = work_estimate(case)
        span = est["lift_off_bound"] / 10 + case.analysis.duration
        assert est["cycles"] == pytest.approx(est["highest_frequency_hz"] * span, rel=1e-12)
        assert est["steps"] == pytest.approx(span / case.analysis.time_step, rel=1e-12)
        assert est["output_samples"] == pytest.approx(est["steps"] * values_per_instant(case), rel=1e-12)
        assert est["memory_bytes"] == pytest.approx(8 * est["output_samples"], rel=1e-12)


def test_the_output_stride_keeps_the_histories_within_the_budget(paper):
    """--out keeps every k-th instant: the smallest k that brings the stored values within
    MAX_SAMPLES = 2.5e7 (k - 1 would not), and 1 when they fit anyway."""
    from hoistdyn.model.plausibility import output_stride

    assert output_stride(paper) == 1
    for step in (1e-6, 1e-7):
        fine = paper.replace(analysis={"time_step": step})
        k, samples = output_stride(fine), work_estimate(fine)["output_samples"]
        assert k > 1 and samples / k <= 2.5e7 < samples / (k - 1)


def _mid_span_deflection_by_hand(case) -> float:
    """The hanging crane's static mid-span deflection from the textbook closed forms of a simply
    supported span: 5 q L^4 / (384 EI) for its own weight, P a (3 L^2 - 4 a^2) / (48 EI) for a point
    load a from the nearer support; the carriages' weights and the payload's by the lever rule."""
    L, ei, g = case.beam.span, case.beam.bending_stiffness, case.analysis.gravity
    defl = 5 * case.beam.mass_per_length * g * L**4 / (384 * ei)
    (l1, l2), w = case.arms, case.payload.mass * g
    loads = [(c.position, c.mass * g) for c in case.carriage]
    loads += [
        (case.carriage[0].position, w * l2 / (l1 + l2)),
        (case.carriage[1].position, w * l1 / (l1 + l2)),
    ]
    for x, p in loads:
        a = min(x, L - x)
        defl += p * a * (3 * L**2 - 4 * a**2) / (48 * ei)
    return defl


@pytest.mark.parametrize("factor", [0.999, 1.001])
def test_the_static_deflection_checks_at_span_over_100_and_over_10(paper, factor):
    """model.plausibility.crane_checks: the girder's static mid-span deflection (own weight,
    carriages, hanging payload) warns above span/100 and refuses above span/10 (a unit slip in E, I or
    the span), with the deflection in the words; the second moment is set so that the textbook
    deflection is `factor` times each limit."""
    from hoistdyn.model.plausibility import crane_checks

    base = _mid_span_deflection_by_hand(paper)
    warn, refuse = paper.beam.span / 100, paper.beam.span / 10
    for limit in (warn, refuse):
        case = paper.replace(beam={"second_moment": paper.beam.second_moment * base / (factor * limit)})
        defl = factor * limit
        assert _mid_span_deflection_by_hand(case) == pytest.approx(defl, rel=1e-12)
        if limit == refuse and factor > 1:
            with pytest.raises(hd.CaseError, match="linear beam theory means nothing") as err:
                crane_checks(case)
            assert f"the static deflection would be {defl:.4g} m" in str(err.value)
            continue
        warned = [w for w in crane_checks(case) if "static mid-span deflection" in w]
        # past span/100 it warns (between the two limits too), and not below it
        assert len(warned) == int(limit == refuse or factor > 1), warned
        if warned:
            assert warned[0].startswith(
                f"beam: static mid-span deflection {defl:.4g} m exceeds span/100 = {warn:.4g} m;"
            )


def _slowest_period_by_hand(case) -> tuple[float, dict[str, float]]:
    """The longest period of the hanging payload, each from its textbook 1-DOF formula: bounce,
    2 pi sqrt(m (1/(k1 + k2) + L^3/(48 EI))); rocking, 2 pi sqrt(J / (k1 l1^2 + k2 l2^2)); the
    girder's first mode by Rayleigh, 2 pi sqrt((m_beam/2 + carriages) L^3/(48 EI))."""
    import math

    L, ei = case.beam.span, case.beam.bending_stiffness
    k1, k2 = (c.rope.spring_rate for c in case.carriage)
    (l1, l2), flex = case.arms, L**3 / (48 * ei)
    bounce = 2 * math.pi * math.sqrt(case.payload.mass * (1 / (k1 + k2) + flex))
    rock = 2 * math.pi * math.sqrt(case.payload.rotary_inertia / (k1 * l1**2 + k2 * l2**2))
    girder = 2 * math.pi * math.sqrt((case.beam.mass / 2 + sum(c.mass for c in case.carriage)) * flex)
    return max(bounce, rock, girder), {"bounce": bounce, "rocking": rock, "girder": girder}


@pytest.mark.parametrize("slowest", ["bounce", "rocking", "girder"])
def test_the_duration_warning_at_the_slowest_period(paper, slowest):
    """model.plausibility.crane_checks warns when analysis.duration is shorter than the slowest
    period of the lifting phase, by hand (each of the three made the slowest in turn): silent at 1.001
    times it, and firing at 0.999 times it with the period in the words."""
    from hoistdyn.model.plausibility import crane_checks

    crane = {
        "bounce": paper.replace(payload={"mass": 2.0e5}),
        "rocking": paper.replace(payload={"rotary_inertia": 2.0e7}),
        "girder": paper.replace(beam={"mass": paper.beam.mass * 40}),
    }[slowest]
    period, parts = _slowest_period_by_hand(crane)
    assert parts[slowest] == period > max(v for k, v in parts.items() if k != slowest)

    def warned(factor):
        case = crane.replace(analysis={"duration": factor * period})
        return [w for w in crane_checks(case) if w.startswith("analysis.duration")]

    assert warned(1.001) == []
    (msg,) = warned(0.999)
    assert f"shorter than the slowest period of the lifting phase (~{period:.4g} s)" in msg


@pytest.mark.parametrize("name", ["paper", "compliant"])
def test_the_highest_frequency_bound_is_its_terms_and_bounds_every_regime(name):
    """highest_frequency_hz (which sizes the work estimate): the bare beam's n-th mode plus the
    payload's bounce and rocking on its ropes and, on a compliant ground, on its supports, each by
    its closed form; and it lies above the highest natural frequency of every regime the lift can
    be in (the eigenvalues of M^-1 K on each regime's free coordinates), by less than 3 times."""
    import math

    from hoistdyn.model.crane import crane_model
    from hoistdyn.model.modes import beam_modes
    from hoistdyn.model.plausibility import highest_frequency_hz
    from hoistdyn.model.regimes import Regime
    from test_lift_off_reference import CASES

    case = hd.paper_case() if name == "paper" else hd.loads_case(CASES["fast_hoist_compliant_landings"])
    b, p = case.beam, case.payload
    n = case.analysis.modes
    f_beam = (n * math.pi) ** 2 * math.sqrt(
        b.elastic_modulus * b.second_moment / (b.mass / b.span * b.span**4)
    )
    k = [case.carriage[i].rope.spring_rate for i in case.roped_carriages]
    x = [case.carriage[i].position for i in case.roped_carriages]
    bounce = math.sqrt(sum(k) / p.mass)
    rocking = math.sqrt(sum(ki * (p.centre - xi) ** 2 for ki, xi in zip(k, x)) / p.rotary_inertia)
    ground = 0.0
    if name == "compliant":
        kg, arm = case.ground.stiffness, max(abs(p.centre - s) for s in x)
        ground = math.sqrt(2 * kg / p.mass) * (1 + math.sqrt(p.mass * arm**2 / p.rotary_inertia))
    bound = highest_frequency_hz(case)
    assert bound == pytest.approx((f_beam + bounce + rocking + ground) / (2 * math.pi), rel=1e-12)
    model = crane_model([case], beam_modes(case))
    drive = np.zeros((1, 3))
    regimes = [Regime(False, False, False, True, True)]
    regimes += [Regime(True, False, False, True, True)] if case.ground.model == "release" else []
    regimes += (
        [Regime(False, a, b_, True, True) for a in (False, True) for b_ in (False, True)]
        if name != "paper"
        else []
    )
    highest = 0.0
    for rg in regimes:
        Mr, _, Kr, _ = model.system(rg, drive).reduced
        w2 = np.linalg.eigvals(np.linalg.solve(Mr[0], Kr[0])).real
        highest = max(highest, math.sqrt(max(w2.max(), 0.0)) / (2 * math.pi))
    # (1.24 times for the paper's crane, 2.7 on the compliant ground, whose term takes the farther
    # rope's arm for the rocking on a support)
    assert highest < bound < 3.0 * highest


def test_a_girder_given_by_its_section_above_1_khz_names_the_section_s_second_moment(paper):
    """A [beam.section] has no beam.second_moment: the warning names the section's own (eq. 29)."""
    from hoistdyn.model.plausibility import crane_checks

    moving = 0.5 * paper.beam.mass + sum(c.mass for c in paper.carriage)  # (Rayleigh, as above)
    need = (2 * np.pi * 1100.0) ** 2 * paper.beam.span**3 * moving / 48 / paper.beam.elastic_modulus
    h, t = 2.0, 0.05  # a box 2 m deep with 5 cm plates, as wide as that I needs: b t h^2 / 2 ~ I
    section = {"h": h, "h1": t, "h2": t, "h3": t, "h4": t, "b": 2 * need / (t * h * h)}
    stiff = paper.replace(beam={"second_moment": None, "section": section})
    second = stiff.beam.section.second_moment
    (msg,) = [m for m in crane_checks(stiff) if "above 1 kHz" in m]
    assert msg.endswith(f"beam.second_moment = {second:.4g} m⁴ (mm⁴ entered?)")


def test_the_section_modulus_warning_names_the_unit_slip(paper):
    from hoistdyn.model.plausibility import crane_checks

    case = paper.replace(beam={"section_modulus": 1.4e4})
    (msg,) = [m for m in crane_checks(case) if "beam.section_modulus" in m]
    fibre = paper.beam.second_moment / 1.4e4
    assert msg == (
        f"beam.section_modulus = 1.4e+04 m³ puts the stressed fibre at I / W = {fibre:.4g} m from the "
        f"neutral axis (beam.second_moment = {paper.beam.second_moment:.4g} m⁴); a girder's lies within "
        "0.01-5 m (cm³ or mm³ entered? 1 cm³ = 1e-6 m³)"
    )


@pytest.mark.parametrize("rope", [0, 1])
@pytest.mark.parametrize("factor, warns", [(1.0002, True), (0.9998, False)])
def test_a_rope_stretched_over_5_percent_by_its_share_of_the_load_warns(paper, rope, factor, warns):
    """The hanging load's share of each rope by the lever rule (m g l2 / (l1 + l2) on the left rope,
    m g l1 / (l1 + l2) on the right), over its stiffness: above 5 % of the rope's length it warns,
    naming the stiffness (N/mm entered?) or, for a rope given by construction data, the diameter."""
    from hoistdyn.model.plausibility import crane_checks

    left, right = (paper.carriage[i] for i in paper.roped_carriages)
    xc, g, m = paper.payload.centre, paper.analysis.gravity, paper.payload.mass
    l1, l2 = xc - left.position, right.position - xc
    share = m * g * (l2 if rope == 0 else l1) / (l1 + l2)
    i = paper.roped_carriages[rope]
    length = paper.carriage[i].rope.length
    k = share / (0.05 * length * factor)
    text = paper_case_text_with_stiffness(rope, k)
    msgs = [msg for msg in crane_checks(hd.loads_case(text)) if "the hanging load stretches it" in msg]
    assert len(msgs) == int(warns), msgs
    if warns:
        assert msgs[0] == (
            f"carriage[{i}].rope: the hanging load stretches it by {share / k:.4g} m, over 5 % of its "
            f"{length:.4g} m length; check rope.stiffness (N/mm entered?)"
        )


def paper_case_text_with_stiffness(rope: int, k: float) -> str:
    """The paper case's text with the rope-th rope's stiffness k [N/m] (the left one first)."""
    import re

    text = hd.paper_case_text()
    spots = [m.start() for m in re.finditer(r"stiffness = [0-9.e+]+", text)]
    at = spots[rope]
    end = at + re.match(r"stiffness = [0-9.e+]+", text[at:]).end()
    return text[:at] + f"stiffness = {k!r}" + text[end:]


def test_the_longest_part_of_the_stretch_is_named_not_the_last_by_name():
    """A stiff compliant ground (1e9 N/m) under a rope of 1 N/m: the rope makes the stretch long,
    though "ground.stiffness" comes after "carriage[i].rope.stiffness" by name."""
    text = hd.builtin_case_text("paper-on-ground").replace("stiffness = 2.5e6", "stiffness = 1.0", 1)
    case = hd.loads_case(text).replace(ground={"stiffness": 1.0e9})
    with pytest.raises(hd.CaseError, match=r"% of that stretch comes from carriage\[i\].rope.stiffness"):
        preflight(case)


@pytest.mark.parametrize("ratio, names_the_hoist", [(10.5, True), (9.5, False)])
def test_a_lift_off_over_10_durations_away_is_named_as_such(ratio, names_the_hoist):
    """Over the cycle budget, the message blames the hoist's stretch when the lift-off alone would take
    more than 10 times analysis.duration, and the run's length otherwise."""
    soft = hd.loads_case(hd.paper_case_text().replace("stiffness = 2.5e6", "stiffness = 30.0"))
    t1 = work_estimate(soft)["lift_off_time_estimate"]
    case = soft.replace(analysis={"duration": t1 / ratio})
    from hoistdyn.model.plausibility import MAX_CYCLES

    assert work_estimate(case)["cycles"] > MAX_CYCLES  # (over the budget either way)
    with pytest.raises(hd.CaseError) as err:
        preflight(case)
    assert ("to wind in the stretch that lifts the load" in str(err.value)) == names_the_hoist


def test_a_rope_given_by_construction_data_that_stretches_over_5_percent_names_its_diameter():
    from hoistdyn.model.plausibility import crane_checks

    rope = "diameter = 0.002, elastic_modulus = 1.0e11, wire_lay_angle = 15.0, strand_lay_angle = 15.0"
    case = hd.loads_case(hd.paper_case_text().replace("stiffness = 2.5e6", rope, 1))
    (msg,) = [m for m in crane_checks(case) if "the hanging load stretches it" in m]
    assert msg.startswith("carriage[0].rope:") and msg.endswith("check rope.diameter (mm entered as m?)")
