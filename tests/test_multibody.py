"""The independent Exudyn model (issue: multibody cross-check) against the analytical model.

The issue asks for 0.5 % on the frequencies and 2 % on t1, D1, D2, D3, F, phi1, phi2. The
measured agreement is far tighter, so the tolerances below are set from what separates the two
models: the ANCF girder's discretisation error on frequencies (~(beta h)^4, below 1e-6 with 49
elements), the 3-mode truncation of the analytical girder on displacements (D2 differs by 0.17 %,
and moves towards the multibody value with more modes), and the 1e-4 s sampling and the in-step
release of the multibody run on t1 and F (~1e-5).
"""

import json

import numpy as np
import pytest

import hoistdyn as hd
from conftest import edit
from hoistdyn.checks.multibody import (
    MultibodyOptions,
    girder_mesh,
    multibody_frequencies,
    simulate_multibody,
)
from hoistdyn.checks.validate import validate
from hoistdyn.cli import main


@pytest.fixture(scope="module")
def paper_validation(paper):
    return validate(paper)


def test_paper_frequencies(paper_validation):
    e = paper_validation.relative_error_percent["frequencies_hz"]
    assert max(e) < 1e-3  # percent, i.e. 1e-5 relative (issue: 0.5 %)


def test_paper_responses(paper_validation):
    e = paper_validation.relative_error_percent
    for key in ("lift_off_time", "max_rope_force_sum", "phi2"):
        assert e[key] < 0.01, (key, e[key])  # percent (issue: 2 %)
    for key in ("max_beam_deflection", "phi1"):
        assert e[key] < 0.2, (key, e[key])
    # the girder's bending moment: Exudyn's ANCF elements' own curvature (measured 0.07 %)
    assert e["max_bending_moment"] < 0.3 and e["max_bending_moment_position"] == 0.0
    assert max(e["max_carriage_displacement"]) < 0.3
    assert e["payload_velocity_range"][1] < 0.05 and e["payload_angle_range_deg"][1] < 0.5


def test_modal_truncation_explains_the_d2_difference(paper, paper_validation):
    """With 12 analytical modes D2 moves to within 0.05 % of the multibody girder (3 modes: 0.17 %)."""
    mb = paper_validation.multibody.summary["max_carriage_displacement"][1]
    d3 = paper_validation.analytical.summary["max_carriage_displacement"][1]
    d12 = hd.simulate(paper, modes=12).summary["max_carriage_displacement"][1]
    assert abs(d12 / mb - 1) < 5e-4 < abs(d3 / mb - 1)


def test_independent_model_on_three_carriages(paper):
    data = paper.model_dump(exclude_none=True)
    data["carriage"].append({"position": 14.0, "mass": 900.0})
    case = hd.case_from_dict(data)
    f, skipped = multibody_frequencies(case, 4)
    np.testing.assert_allclose(f, hd.beam_modes(case, 4).frequencies_hz, rtol=1e-5)
    assert skipped >= 1  # the axial mode near 63 Hz was recognised by its shape


def test_mesh_puts_every_carriage_on_a_node(paper):
    x = girder_mesh(paper, 40)
    assert len(x) - 1 >= 40
    for c in paper.carriage:
        assert np.min(np.abs(x - c.position)) < 1e-12


def test_segmented_ropes_agree_within_two_percent(paper):
    """Section 7.1 ropes: 20 cm ANCF segments, 1 kg/m. The rope's own mass and axial waves shift F by ~1 %."""
    case = edit(paper, analysis={"duration": 0.6})
    a = hd.simulate(case).summary
    m = simulate_multibody(case, MultibodyOptions(rope="segments")).summary
    for key in ("lift_off_time", "max_rope_force_sum", "phi2", "max_beam_deflection"):
        assert m[key] == pytest.approx(a[key], rel=0.02), key


def test_options_are_checked():
    with pytest.raises(ValueError, match="elements must be at least 40"):
        MultibodyOptions(elements=10)
    with pytest.raises(ValueError, match="rope must be"):
        MultibodyOptions(rope="chain")


def test_validate_cli_json(capsys, tmp_path):
    assert main(["validate", "--json", "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d) == {"analytical", "multibody", "relative_error_percent"}
    assert d["multibody"]["phi2"] == pytest.approx(d["analytical"]["phi2"], rel=1e-3)
    assert (tmp_path / "overlay_rope_force_sum.png").stat().st_size > 10_000


DAMPED_SLACK = """name = "damped slack ropes on the ground"
[beam]
span = 19.5
mass = 1.0e4
elastic_modulus = 2.06e11
second_moment = 9.0e-3
damping_ratio = 0.01
[[carriage]]
position = 2.0
mass = 2.0e3
rope = { stiffness = 2.5e6, length = 14.25, damping = 2.0e4, slack = 0.01 }
[[carriage]]
position = 5.7
mass = 2.0e3
rope = { stiffness = 2.5e6, length = 14.25, damping = 2.0e4 }
[payload]
mass = 1.0e4
rotary_inertia = 3.0e4
centre = 4.3
[ground]
model = "supports"
supports = [2.4, 5.4]
[hoist]
speed = 0.2
acceleration = 0.5
[analysis]
duration = 2.0
"""


@pytest.mark.parametrize("name", ["paper-on-ground", "damped-slack"])
def test_lift_off_physics_in_the_multibody_model(name):
    """The Exudyn model with ground contact at the two supports (compression-only penalty springs,
    held horizontally), tension-only ropes with slack and dashpots switched in their force law, the
    drive profile and the girder's damping. Measured: the times within 0.085 % (t1 0.074 % and
    0.061 %), the responses within 0.24 % (D1 of damped-slack; the 3-mode girder's own difference
    from the finite elements, 0.16 % on D2 of the paper case, is of that size); the limits are about
    twice that: 0.2 % and 0.5 % (the issue asked 0.5 % and 2 %)."""
    case = hd.builtin_case("paper-on-ground") if name == "paper-on-ground" else hd.loads_case(DAMPED_SLACK)
    v = validate(case)
    e = v.relative_error_percent
    assert e["lift_off_time"] < 0.2
    assert max(e["support_lift_off_times"]) < 0.2
    for key in ("max_beam_deflection", "max_bending_moment", "max_rope_force_sum", "phi1", "phi2"):
        assert e[key] < 0.5, (key, e[key])
    assert max(e["max_carriage_displacement"]) < 0.5
    a, m = v.analytical.summary, v.multibody.summary
    assert a["support_lift_off_times"][0] != a["support_lift_off_times"][1]  # one side first
    assert m["slack_events"] == a["slack_events"] and m["landings"] == a["landings"]
