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

import pytest

import hoistdyn as hd
from hoistdyn.plausibility import PlausibilityWarning, preflight, work_estimate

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
    ("payload 1e9 kg", _payload_mass("1e9"), "to lift-off"),
    ("E in MPa", _edit(r"^elastic_modulus = .*$", "elastic_modulus = 2.06e5"), "did you enter MPa?"),
    ("a string", _edit(r"^span = .*$", 'span = "19.5"'), "beam.span: Input should be a valid number"),
    ("J = 1e-6", _edit(r"^rotary_inertia = .*$", "rotary_inertia = 1e-6"), "payload.rotary_inertia"),
    ("span 1e6 m", _edit(r"^span = .*$", "span = 1e6"), "analysis: this run would follow"),
]


@pytest.mark.parametrize("name, text, message", REFUSED, ids=[r[0] for r in REFUSED])
def test_refused_at_once_with_the_field_named(tmp_path, name, text, message):
    p = _cli(tmp_path, text)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 2  # "invalid case:" and the one message


WARNED = [
    ("payload 10 kg", _payload_mass("10"), "payload.mass = 10 kg"),
    ("span in mm", _edit(r"^span = .*$", "span = 19500"), "beam.span = 1.95e+04 m (mm entered?)"),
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
    assert preflight(hd.paper_case(), output=True) == []


def test_output_histories_over_budget_are_refused_before_the_work(tmp_path):
    p = _cli(tmp_path, _edit(r"^time_step = .*$", "time_step = 1e-9"), "--out", str(tmp_path / "o"))
    assert p.returncode == 2 and "analysis.time_step" in p.stderr and "GiB" in p.stderr


def test_out_paths_are_checked_first(tmp_path):
    (tmp_path / "file").write_text("x")
    for out, msg in ((tmp_path / "file", "a file of that name exists"), ("/proc/nope", "cannot create")):
        p = _cli(tmp_path, PAPER, "--out", str(out), timeout=10)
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
        timeout=10,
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
    assert df["error"].iloc[0] == "" and "this run would follow" in df["error"].iloc[1]


def test_design_runs_the_same_preflight(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(_edit(r"^elastic_modulus = .*$", "elastic_modulus = 2.06e5"))
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "design", str(f)], capture_output=True, text=True, timeout=30
    )
    assert p.returncode == 2 and "did you enter MPa?" in p.stderr
