"""Acceptance: the paper formulation (`formulation = "paper"`) against its second derivation
(tests/paper_reference.py: the printed eq. 21, 22, 27-28 on a finite-element girder, in closed form
before lift-off and by the matrix exponential after; nothing shared with hoistdyn).

Measured (the paper's crane; three carriages with four modes): frequencies 9e-9 and 2.5e-8, t1 2.6e-9
and 2.8e-8, F and phi2 7e-9 and 1.5e-8, the rope forces 1.3e-9 and 3.9e-8, D1, D2, D3 and phi1 up to
7e-8 and 1.0e-7 (the FE girder's own error, 12 elements per metre), the position of D3 8e-7 m and
2e-7 m. Asked: 1e-6 relative (1e-5 m for the position), ten times the largest.
"""

import numpy as np
import pytest

import hoistdyn as hd
import shared
from lift_off_reference import read_case
from paper_reference import paper_reference
from test_lift_off_reference import CASES as LIFT_OFF

CASES = {
    "paper": hd.paper_case_text().replace(
        'formulation = "consistent"', 'formulation = "paper"\nropes = "linear"'
    ),
    # three carriages (one without a rope), a rope from its wires' lay angles, four modes: the
    # lift-off reference's crane, its load lifted straight off (no supports, no ramp)
    "three_carriages": LIFT_OFF["supports_ramp_three_carriages"]
    .replace('[ground]\nmodel = "supports"\nsupports = [9.6, 14.4]\n', "")
    .replace("acceleration = 0.25\n", "")
    .replace("[analysis]\n", '[analysis]\nformulation = "paper"\nropes = "linear"\n'),
}
SCALARS = ["lift_off_time", "max_rope_force_sum", "phi2", "max_beam_deflection", "phi1"]
LISTS = ["frequencies_hz", "max_rope_force", "max_carriage_displacement"]


@pytest.fixture(scope=shared.module, params=list(CASES))
def pair(request):
    text = CASES[request.param]
    return hd.simulate(hd.loads_case(text)).summary, paper_reference(read_case(text))


def test_the_paper_formulation_by_a_second_derivation(pair):
    ours, ref = pair
    for key in SCALARS:
        assert ours[key] == pytest.approx(ref[key], rel=1e-6), key
    for key in LISTS:
        np.testing.assert_allclose(ours[key], ref[key], rtol=1e-6, err_msg=key)
    assert ours["max_beam_deflection_position"] == pytest.approx(
        ref["max_beam_deflection_position"], abs=1e-5
    )


def test_the_lifting_starts_in_compression(pair):
    """What makes the paper form differ: the ropes start the lifting phase with y(x_i, t1) < 0 of
    stretch alone, so the hoist load falls short of the weight (phi2 well below 1)."""
    ours, ref = pair
    assert ref["phi2"] < 1 and ours["phi2"] < 1
