"""The command line: exit codes, JSON contract, files written."""

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from hoistdyn.cli import main

KEYS = [
    "frequencies_hz",
    "lift_off_time",
    "carriage_displacement_at_lift_off",
    "carriage_velocity_at_lift_off",
    "max_carriage_displacement",
    "max_beam_deflection",
    "max_beam_deflection_position",
    "max_rope_force_sum",
    "phi1",
    "phi2",
    "payload_velocity_range",
    "payload_angle_range_deg",
    "payload_angle_mean_deg",
]


def test_run_json_has_the_contract_keys(capsys, paper_result):
    assert main(["run", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for k in KEYS:
        assert k in s
    assert len(s["carriage_displacement_at_lift_off"]) == 2 and len(s["payload_angle_range_deg"]) == 2
    assert s.pop("warnings") == []  # the paper case is plausible
    assert s == json.loads(json.dumps(paper_result.summary))  # same computation, bit for bit


def test_run_table_and_out(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "phi2" in out and "lift-off time" in out
    s = json.loads((tmp_path / "summary.json").read_text())
    ds = xr.open_dataset(tmp_path / "results.nc", engine="scipy")
    assert ds.attrs["lift_off_time"] == pytest.approx(s["lift_off_time"])
    assert float(ds.rope_force_sum.max()) <= s["max_rope_force_sum"] * (1 + 1e-12)
    assert ds.beam_deflection.dims == ("time", "position")
    # histories.csv: the same histories as a flat table, full precision, the channels by name
    import pandas as pd

    h = pd.read_csv(tmp_path / "histories.csv")
    np.testing.assert_array_equal(h["time"].to_numpy(), ds["time"].values)
    np.testing.assert_array_equal(h["rope_force_2"].to_numpy(), ds["rope_force"].sel(rope=2).values)
    np.testing.assert_array_equal(h["rope_force_sum"].to_numpy(), ds["rope_force_sum"].values)
    np.testing.assert_array_equal(
        h["carriage_displacement_1"].to_numpy(), ds["carriage_displacement"].sel(carriage=1).values
    )
    np.testing.assert_array_equal(
        h["support_reaction_2"].to_numpy(), ds["support_reaction"].sel(support="b").values
    )
    # the carriages at 2.0 and 5.7 m and the quarter, mid and three-quarter span of 19.5 m
    for x in ("2", "4.875", "5.7", "9.75", "14.625"):
        np.testing.assert_array_equal(
            h[f"bending_moment@{x}"].to_numpy(), ds["bending_moment"].sel(position=float(x)).values
        )
        assert f"beam_deflection@{x}" in h
    assert len(h.columns) == 1 + 3 + 2 + 2 + 2 * 5


def test_bad_file_exits_2_with_one_message(tmp_path):
    f = tmp_path / "c.toml"
    text = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "case", "paper"], capture_output=True, text=True, check=True
    ).stdout
    f.write_text(text.replace("span = 19.5", "span = -19.5"))
    p = subprocess.run([sys.executable, "-m", "hoistdyn.cli", "run", str(f)], capture_output=True, text=True)
    assert p.returncode == 2
    assert "beam.span: Input should be greater than 0" in p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""


def test_typo_exits_2(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text("[beam]\nspan = 1\nmas = 2\n")
    assert main(["run", str(f)]) == 2
    err = capsys.readouterr().err
    assert "beam.mas: unknown key" in err and "payload: required value is missing" in err


def test_modes_and_case(capsys):
    assert main(["modes", "-n", "4", "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert len(m["frequencies_hz"]) == 4
    assert main(["case", "paper"]) == 0
    assert 'formulation = "consistent"' in capsys.readouterr().out
    assert main(["modes", "-n", "0"]) == 2


def test_the_first_run_says_it_compiles(tmp_path, monkeypatch, capsys):
    """The first run after installing compiled for ~25 s and printed nothing; now it says so and
    compiles the kernels ahead, on every core."""
    import hoistdyn.cli as cli

    assert not cli._kernels_cached(tmp_path)
    (tmp_path / "kernels._point-37.py311.nbi").write_bytes(b"")
    assert cli._kernels_cached(tmp_path)
    monkeypatch.setattr(cli, "_kernels_cached", lambda directory=None: False)
    compiled = []
    monkeypatch.setattr("hoistdyn.engine.precompile.compile_kernels", lambda: compiled.append(True))
    assert cli.main(["modes", "-n", "2"]) == 0
    assert "compiling the numerical kernels for this machine, on every core" in capsys.readouterr().err
    assert compiled == [True]  # (side by side on the cores, before the command)
    assert cli.main(["case", "paper"]) == 0
    assert "compiling" not in capsys.readouterr().err


def test_a_ctrl_c_inside_compiled_code_ends_as_an_interruption(monkeypatch, capsys):
    """A Ctrl-C that lands while compiled code calls back into Python leaves the compiled call as a
    SystemError caused by the KeyboardInterrupt; a clean-clone CI run's sweep printed it as a
    traceback and ended with 1, not with "interrupted" and 130. Another SystemError still raises."""
    import hoistdyn.cli as cli

    def interrupted_command(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise SystemError(
                "CPUDispatcher(<function _readouts>) returned a result with an exception set"
            ) from ki

    monkeypatch.setattr(cli, "_cmd_modes", interrupted_command)
    assert cli.main(["modes", "-n", "2"]) == 130
    err = capsys.readouterr().err
    assert "hoistdyn: interrupted" in err and "Traceback" not in err

    def broken_command(args):
        raise SystemError("a kernel's own fault")

    monkeypatch.setattr(cli, "_cmd_modes", broken_command)
    with pytest.raises(SystemError, match="own fault"):
        cli.main(["modes", "-n", "2"])
