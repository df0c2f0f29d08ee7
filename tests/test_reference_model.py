"""Acceptance: `hoistdyn run --json` on cases other than the paper's agrees with an independent
implementation of the same model (tests/reference_model.py).

The issue asks for 1e-5 on frequencies and 0.5 % on responses; the agreement is far tighter, so the
tolerances here are what the reference model itself can resolve: its Hermite FE girder (12 elements/m)
has a frequency error of order (beta h)^4 ~ 1e-8, and its peaks are read off a sample at 1e-4 s,
which can miss a peak by (omega dt)^2 / 8 ~ 5e-5 at 100 Hz; D3 is read at FE nodes 1/12 m apart.
Measured: frequencies within 3e-8, responses within 2e-5."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from reference_model import reference_summary

CASES = {
    "three_carriages_eq31_rope": (
        """name = "three carriages"
[beam]
span = 24.0
mass = 1.4e4
elastic_modulus = 2.06e11
second_moment = 1.6e-2
[[carriage]]
position = 15.5
mass = 2.5e3
rope = { diameter = 0.02, elastic_modulus = 1.9e11, wire_lay_angle = 15, strand_lay_angle = 17, length = 12.0 }
[[carriage]]
position = 9.0
mass = 3.0e3
rope = { stiffness = 2.0e6, length = 12.0 }
[[carriage]]
position = 20.0
mass = 800.0
[payload]
mass = 1.6e4
rotary_inertia = 6.0e4
centre = 11.8
[hoist]
speed = 0.2
[analysis]
modes = 4
duration = 2.0
""",
        {
            "beam": {"span": 24.0, "mass": 1.4e4, "EI": 2.06e11 * 1.6e-2},
            "carriage": [
                {
                    "position": 15.5,
                    "mass": 2.5e3,
                    "k": math.pi
                    * 0.02**2
                    * 1.9e11
                    * math.cos(math.radians(15)) ** 4
                    * math.cos(math.radians(17)) ** 4
                    / (4 * 12.0),
                },
                {"position": 9.0, "mass": 3.0e3, "k": 2.0e6},
                {"position": 20.0, "mass": 800.0},
            ],
            "payload": {"mass": 1.6e4, "J": 6.0e4, "centre": 11.8},
            "v0": 0.2,
            "g": 9.81,
            "T": 2.0,
            "modes": 4,
        },
    ),
    "box_section_stiff_ropes": (
        """name = "box girder"
[beam]
span = 16.0
mass = 7.0e3
elastic_modulus = 2.1e11
[beam.section]
h = 0.9
h1 = 0.008
h2 = 0.008
h3 = 0.014
h4 = 0.012
b = 0.45
[[carriage]]
position = 4.0
mass = 1.5e3
rope = { stiffness = 4.0e6, length = 10.0 }
[[carriage]]
position = 7.0
mass = 1.2e3
rope = { stiffness = 3.0e6, length = 10.0 }
[payload]
mass = 6.0e3
rotary_inertia = 9.0e3
centre = 5.2
[hoist]
speed = 0.1
[analysis]
modes = 3
duration = 2.5
gravity = 9.80665
""",
        {
            "beam": {
                "span": 16.0,
                "mass": 7.0e3,
                "EI": 2.1e11
                * (((0.016) * 0.9**3 + (0.014**3 + 0.012**3) * 0.45) / 12 + 0.45 * 0.026 * 0.45**2),
            },
            "carriage": [
                {"position": 4.0, "mass": 1.5e3, "k": 4.0e6},
                {"position": 7.0, "mass": 1.2e3, "k": 3.0e6},
            ],
            "payload": {"mass": 6.0e3, "J": 9.0e3, "centre": 5.2},
            "v0": 0.1,
            "g": 9.80665,
            "T": 2.5,
            "modes": 3,
        },
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_cli_agrees_with_independent_model(tmp_path, name):
    text, data = CASES[name]
    f = tmp_path / "case.toml"
    f.write_text(text)
    p = subprocess.run(
        [sys.executable, "-m", "hoistdyn.cli", "run", str(f), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    ours = json.loads(p.stdout)
    ref = reference_summary(data, data["modes"])
    np.testing.assert_allclose(ours["frequencies_hz"], ref["frequencies_hz"], rtol=1e-6)
    for key in ("lift_off_time", "max_beam_deflection", "max_rope_force_sum", "phi1", "phi2"):
        assert ours[key] == pytest.approx(ref[key], rel=2e-4), key
    for key in ("max_carriage_displacement", "carriage_displacement_at_lift_off"):
        np.testing.assert_allclose(ours[key], ref[key], rtol=2e-4, err_msg=key)
    assert ours["max_beam_deflection_position"] == pytest.approx(
        ref["max_beam_deflection_position"], abs=0.09
    )
    for key in ("payload_velocity_range", "payload_angle_range_deg"):
        width = ref[key][1] - ref[key][0]
        np.testing.assert_allclose(ours[key], ref[key], atol=2e-4 * width, err_msg=key)
