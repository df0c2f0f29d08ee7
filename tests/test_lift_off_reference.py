"""Acceptance: the lift-off physics against an independent implementation (tests/lift_off_reference.py).

Cases other than the paper's, each feature alone and combined: rigid supports with an accelerating
drive on a three-carriage girder; slack ropes with dashpots, a damped girder on a damped compliant
ground and a creep until lift-off (HD3); a fast hoist whose slack rope lets the payload come down
onto the ground again (plastic landing); the release model with a timed creep (HD2) and damping;
a grab that lets 65 % of its load go 0.6 s after lift-off (the phi3 event), so that a rope slackens;
the fast hoist's payload bouncing on the ground (restitution 0.6) and landing on a compliant ground;
a support that leaves the ground, comes down on it again and leaves it once more before lift-off, on
a compliant ground and on rigid supports (a plastic impact before t1).

Asked: frequencies 1e-6, every summary quantity 1e-4 relative. The reference's own resolution: its
Hermite FE girder (12 elements/m) errs by ~1e-8 on the frequencies; its peaks come from a sample at
2e-5 s, which misses a peak by at most (omega dt)^2 / 8 ~ 1e-5 at 60 Hz; its girder peak is read at
FE nodes 1/12 m apart and refined between them by the elements' Hermite shape (the peak is flat
in x: its position is compared to 1 cm); quantities that pass through zero, like velocity ranges,
are compared to 1e-4 of their width. Its bending moment is by force summation (the FE statics of the
rope, inertia and damping loads, M = EI w'' at the element ends), not by modes: it errs by ~1e-5 from
the averaged element-end curvature.
"""

import contextlib
import hashlib
import io
import json
import os
import pathlib
import pickle
import re
import warnings

import numpy as np
import pytest

import hoistdyn as hd
import shared
from hoistdyn.cli import main
from lift_off_reference import read_case, reference

CASES = {
    "supports_ramp_three_carriages": """name = "supports, ramp, three carriages"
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
[ground]
model = "supports"
supports = [9.6, 14.4]
[hoist]
speed = 0.2
acceleration = 0.25
[analysis]
modes = 4
duration = 2.0
""",
    "slack_dashpots_compliant_creep": """name = "slack, dashpots, compliant ground, HD3 creep"
[beam]
span = 16.0
mass = 7.0e3
elastic_modulus = 2.1e11
damping_ratio = 0.02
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
rope = { stiffness = 4.0e6, length = 10.0, damping = 5.0e3, slack = 0.01 }
[[carriage]]
position = 7.0
mass = 1.2e3
rope = { stiffness = 3.0e6, length = 10.0, damping = 4.0e3 }
[payload]
mass = 6.0e3
rotary_inertia = 9.0e3
centre = 5.2
[ground]
model = "supports"
supports = [4.5, 6.0]
stiffness = 4.0e8
damping = 1.0e5
[hoist]
speed = 0.15
acceleration = 0.4
creep_speed = 0.02
[analysis]
modes = 3
duration = 2.0
gravity = 9.80665
""",
    "fast_hoist_plastic_landing": """name = "fast hoist, slack rope, plastic landing"
[beam]
span = 19.5
mass = 1.0e4
elastic_modulus = 2.06e11
second_moment = 9.0e-3
[[carriage]]
position = 2.0
mass = 2.0e3
rope = { stiffness = 2.5e6, length = 14.25, slack = 0.03705362941672201 }
[[carriage]]
position = 5.7
mass = 2.0e3
rope = { stiffness = 1292327.639886518, length = 14.25 }
[payload]
mass = 1.0e4
rotary_inertia = 3858.147737660799
centre = 4.3
[ground]
model = "supports"
supports = [2.0, 5.7]
[hoist]
speed = 0.8030316469675963
[analysis]
modes = 3
duration = 1.0
""",
    "release_timed_creep_damped": """name = "release, HD2 creep, damped"
[beam]
span = 22.0
mass = 1.2e4
elastic_modulus = 2.06e11
second_moment = 1.1e-2
damping_ratio = 0.01
[[carriage]]
position = 6.0
mass = 2.2e3
rope = { stiffness = 3.0e6, length = 12.0, damping = 2.0e3 }
[[carriage]]
position = 10.5
mass = 1.8e3
rope = { stiffness = 2.2e6, length = 12.0 }
[payload]
mass = 9.0e3
rotary_inertia = 2.5e4
centre = 8.9
[hoist]
speed = 0.25
acceleration = 0.5
creep_speed = 0.05
creep = 0.3
[analysis]
modes = 3
duration = 2.0
""",
}

# the fast hoist's payload bounces on the ground (restitution 0.6, 21 landings) or lands on a
# compliant, damped ground (re-contacts of a spring-dashpot support)
CASES["fast_hoist_bouncing_landing"] = (
    CASES["fast_hoist_plastic_landing"]
    .replace("supports = [2.0, 5.7]", "supports = [2.0, 5.7]\nrestitution = 0.6")
    .replace("plastic landing", "bouncing landing")
)
CASES["fast_hoist_compliant_landings"] = (
    CASES["fast_hoist_plastic_landing"]
    .replace("supports = [2.0, 5.7]", "supports = [2.0, 5.7]\nstiffness = 1.0e8\ndamping = 1.0e3")
    .replace("plastic landing", "landings on a compliant ground")
)
# an off-centre load on a stiff compliant ground, its far rope slack: the near rope lifts support b
# off the ground, it comes down on it again and leaves it once more, all before lift-off
CASES["compliant_recontact_before_lift_off"] = (
    CASES["fast_hoist_plastic_landing"]
    .replace("slack = 0.03705362941672201", "slack = 0.11446927988160797")
    .replace("second_moment = 9.0e-3", "second_moment = 0.000736673718039978")
    .replace(
        "supports = [2.0, 5.7]",
        "supports = [2.2524770028561885, 5.341842789234926]\nstiffness = 1.0e8\ndamping = 1.0e3",
    )
    .replace("centre = 4.3", "centre = 4.207866034230503")
    .replace("speed = 0.8030316469675963", "speed = 0.588525499478157")
    .replace("duration = 1.0", "duration = 0.8")  # (the rope's length stays within 5 %)
    .replace("plastic landing", "re-contact before lift-off")
)
# the same on rigid supports, the near rope stiff: support b leaves the ground, lands on it again
# (a plastic impact) and leaves it once more before lift-off
CASES["rigid_recontact_before_lift_off"] = (
    CASES["fast_hoist_plastic_landing"]
    .replace("slack = 0.03705362941672201", "slack = 0.026894143012965565")
    .replace("stiffness = 1292327.639886518", "stiffness = 9223712.269766888")
    .replace("stiffness = 2.5e6", "stiffness = 1179906.2067377658")
    .replace("second_moment = 9.0e-3", "second_moment = 0.0017557598785853214")
    .replace("rotary_inertia = 3858.147737660799", "rotary_inertia = 3116.124360356354")
    .replace("supports = [2.0, 5.7]", "supports = [2.410018390374278, 6.734524530170503]")
    .replace("centre = 4.3", "centre = 3.825927231300714")
    .replace("speed = 0.8030316469675963", "speed = 0.17014252650594403")
    .replace("plastic landing", "re-contact before lift-off")
)
# the same with restitution 0.5: support b bounces off the ground while support a stands (an impact
# on one support with the other closed, before lift-off)
CASES["rigid_recontact_bounce_before_lift_off"] = (
    CASES["rigid_recontact_before_lift_off"]
    .replace(
        "supports = [2.410018390374278, 6.734524530170503]",
        "supports = [2.410018390374278, 6.734524530170503]\nrestitution = 0.5",
    )
    .replace("re-contact before lift-off", "a bounce before lift-off")
)
# the paper's crane with its linear ropes (no event after the release: the reference's path without
# events)
CASES["release_linear_ropes"] = hd.paper_case_text().replace(
    'formulation = "consistent"', 'formulation = "consistent"\nropes = "linear"'
)
# a light load off centre on rigid supports, hung from ropes with dashpots: at t = 0 the dashpots
# pull c v at once, more than the far support's share, which leaves the ground at t = 0; with slack
# in that rope it leaves at the instant the rope takes up its slack
_LIGHT = (
    hd.builtin_case_text("paper-on-ground")
    .replace(
        "mass = 1.0e4\nrotary_inertia = 3.0e4\ncentre = 4.3",
        "mass = 1.0e3\nrotary_inertia = 3.0e3\ncentre = 2.5",
    )
    .replace("damping = 0.0, slack = 0.0", "damping = 1.5e4, slack = 0.0")
    .replace("duration = 3.0", "duration = 1.0")
)
CASES["light_load_dashpot_pulls_support_off"] = _LIGHT


def _slack_in(text: str, rope: int, slack: str = "0.004") -> str:
    """The case text with ``slack`` in one rope (0: the left, at 2.0 m; 1: the right, at 5.7 m)."""
    at = [m.start() for m in re.finditer(r"slack = 0\.0\b", text)][rope]
    return text[:at] + f"slack = {slack}" + text[at + len("slack = 0.0") :]


CASES["light_load_dashpot_pulls_support_off_at_taut"] = _slack_in(_LIGHT, 1)
# its mirror: the slack in the left rope and the load near the right carriage, so that the rope
# that takes up its slack (and pulls support a off at that instant) is the first
CASES["light_load_dashpot_pulls_support_off_at_taut_left"] = _slack_in(_LIGHT, 0).replace(
    "centre = 2.5", "centre = 5.2"
)
# a timed creep (HD2) whose end steps the speed from 0.02 to 0.25 m/s: the step jumps the dashpots'
# pull by c dv at that instant, which takes the far support off the ground at once (a drive
# breakpoint that changes the regime)
CASES["timed_creep_step_pulls_support_off"] = _LIGHT.replace(
    "speed = 0.133", "speed = 0.25\ncreep_speed = 0.02\ncreep = 0.01"
)
# lighter still and faster: the dashpots' pull c v exceeds both supports' shares at t = 0 and the
# load leaves the ground at once (t1 = 0)
CASES["dashpots_lift_the_load_at_once"] = _LIGHT.replace(
    "mass = 1.0e3\nrotary_inertia = 3.0e3\ncentre = 2.5",
    "mass = 500.0\nrotary_inertia = 1500.0\ncentre = 3.0",
).replace("speed = 0.133", "speed = 0.25")
# a creep until lift-off (HD3) of a light load with a small rotary inertia, off centre: when the
# last support opens, the creep ends and the speed steps from 0.16 to 0.41 m/s; the dashpots' jump
# in pull turns the load about the rope nearer its centre and presses the support that has just
# opened back onto the ground (the load has not left it yet), and lift-off comes when it opens again
CASES["creep_end_presses_a_support_back"] = _LIGHT.replace(
    "mass = 1.0e3\nrotary_inertia = 3.0e3\ncentre = 2.5",
    "mass = 1645.0\nrotary_inertia = 586.0\ncentre = 4.26",
).replace("speed = 0.133", 'speed = 0.41\ncreep_speed = 0.16\ncreep = "until-lift-off"')
# its mirror: the load nearer the left rope, so that the support pressed back is a
CASES["creep_end_presses_a_support_back_left"] = CASES["creep_end_presses_a_support_back"].replace(
    "centre = 4.26", "centre = 3.44"
)
# a heavy load near support a with a small rotary inertia, hoisted fast after a creep until
# lift-off, lands with restitution 0.7: it rocks, one support landing while the other stands
CASES["rocking_bounces_one_support_standing"] = (
    CASES["fast_hoist_plastic_landing"]
    .replace(
        "mass = 1.0e4\nrotary_inertia = 3858.147737660799\ncentre = 4.3",
        "mass = 1.53e4\nrotary_inertia = 1324.0\ncentre = 2.59",
    )
    .replace("supports = [2.0, 5.7]", "supports = [2.0, 5.7]\nrestitution = 0.7")
    .replace(
        "speed = 0.8030316469675963",
        'speed = 0.42\nacceleration = 4.58\ncreep_speed = 0.211\ncreep = "until-lift-off"',
    )
    .replace("duration = 1.0", "duration = 0.5")
    .replace("plastic landing", "rocking bounces")
)
CASES["grab_release_slack"] = """name = "grab lets 65 % go after lift-off"
[beam]
span = 20.0
mass = 1.1e4
elastic_modulus = 2.06e11
second_moment = 9.0e-3
damping_ratio = 0.01
[[carriage]]
position = 7.5
mass = 2.0e3
rope = { stiffness = 3.0e6, length = 10.0 }
[[carriage]]
position = 12.0
mass = 2.4e3
rope = { stiffness = 2.2e6, length = 10.0, damping = 2.0e3 }
[payload]
mass = 1.2e4
rotary_inertia = 3.0e4
centre = 9.4
release = { mass = 7.8e3, at = 0.6 }
[ground]
model = "supports"
supports = [8.4, 11.0]
[hoist]
speed = 0.25
acceleration = 0.5
[analysis]
duration = 1.6
"""
# the same grab letting a fifth go: the hoist load falls, the ropes stay taut (phi3 well above 0,
# where the case above has it at 0: a slack rope's least force)
CASES["grab_release_partial"] = (
    CASES["grab_release_slack"]
    .replace('name = "grab lets 65 % go after lift-off"', 'name = "grab lets 20 % go after lift-off"')
    .replace("release = { mass = 7.8e3, at = 0.6 }", "release = { mass = 2.4e3, at = 0.6 }")
)

EXACT = [
    "lift_off_time",
    "max_beam_deflection",
    "total_max_beam_deflection",
    "max_rope_force_sum",
    "max_bending_moment",
    "total_max_bending_moment",
    "self_weight_bending_moment",
    "phi1",
    "phi2",
    "max_support_reaction",
    "payload_angle_mean_deg",
]
LISTS = ["support_lift_off_times", "max_carriage_displacement", "max_rope_force"]
RANGES = ["payload_velocity_range", "payload_angle_range_deg", "min_rope_force"]


@pytest.fixture(scope=shared.module, params=list(CASES))
def pair(request, tmp_path_factory):
    text = CASES[request.param]
    f = tmp_path_factory.mktemp("case") / "case.toml"
    f.write_text(text)
    # (the command run in this process, so that a mutant of the engine or the metrics is the code
    # it runs: a subprocess imports the package afresh)
    out = io.StringIO()
    with (
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(io.StringIO()),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("ignore")
        assert main(["run", str(f), "--json"]) == 0
    return request.param, json.loads(out.getvalue()), _reference(text)


def _reference(text: str) -> dict:
    """The reference's results; kept on disk under $HOISTDYN_REFERENCE_CACHE if it is set (by
    scripts/mutation.py: the reference shares nothing with hoistdyn, so a mutant cannot change it,
    and it takes some 15 s a case), keyed by the case and the reference's own source."""
    cache = os.environ.get("HOISTDYN_REFERENCE_CACHE")
    if not cache:
        return reference(read_case(text))
    here = pathlib.Path(__file__).parent
    key = hashlib.sha256(
        (text + "".join((here / f).read_text() for f in ("lift_off_reference.py", "fe_beam.py"))).encode()
    ).hexdigest()
    path = pathlib.Path(cache) / f"{key}.pickle"
    if path.is_file():
        return pickle.loads(path.read_bytes())
    ref = reference(read_case(text))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}")
    tmp.write_bytes(pickle.dumps(ref))
    tmp.replace(path)  # (atomic: mutmut's children may write the same key at once)
    return ref


def test_frequencies(pair):
    _, ours, ref = pair
    np.testing.assert_allclose(ours["frequencies_hz"], ref["frequencies_hz"], rtol=1e-6)


def test_every_summary_quantity(pair):
    name, ours, ref = pair
    for key in EXACT:
        assert ours[key] == pytest.approx(ref[key], rel=1e-4), key
    for key in LISTS:
        np.testing.assert_allclose(ours[key], ref[key], rtol=1e-4, err_msg=key)
    for key in RANGES:
        # (a slack rope's least force is 0: measured against the rope's largest force)
        width = np.max(ref["max_rope_force"]) if key == "min_rope_force" else np.max(np.abs(ref[key]))
        np.testing.assert_allclose(ours[key], ref[key], rtol=0, atol=1e-4 * width, err_msg=key)
    assert ours["max_beam_deflection_position"] == pytest.approx(
        ref["max_beam_deflection_position"], abs=0.01
    )
    for key in ("max_bending_moment_position", "total_max_bending_moment_position"):
        # the reference reads its moments at the FE nodes only, 1/12 m apart
        assert ours[key] == pytest.approx(ref[key], abs=1 / 12), key
    for key in ("landings", "slack_events", "rope_went_slack"):
        assert ours[key] == ref[key], key
    # the state at lift-off: the carriages' displacement and velocity, against the largest of each
    for key in ("carriage_displacement_at_lift_off", "carriage_velocity_at_lift_off"):
        scale = max(np.max(np.abs(ref[key])), 1e-12)
        np.testing.assert_allclose(ours[key], ref[key], rtol=0, atol=1e-4 * scale, err_msg=key)
    # the payload's lowest point after lift-off (0 at lift-off itself; below: through the ground)
    assert ours["min_payload_rise"] == pytest.approx(
        ref["min_payload_rise"], abs=1e-4 * abs(ref["rise_at_end"])
    )
    if "release_time" in ref:
        for key in ("release_time", "phi3"):
            assert ours[key] == pytest.approx(ref[key], rel=1e-4), key
        # the least hoist load may be 0 (a slack rope): measured against the largest
        assert ours["min_rope_force_sum_after_release"] == pytest.approx(
            ref["min_rope_force_sum_after_release"], abs=1e-4 * ref["max_rope_force_sum"]
        )
    else:
        assert ours["release_time"] is None and ours["phi3"] is None
    if ref["first_landing_time"] is None:
        assert ours["first_landing_time"] is None
    else:
        assert ours["first_landing_time"] == pytest.approx(ref["first_landing_time"], rel=1e-4)


def test_each_peak_occurs_when_the_reference_has_it(pair):
    """The ``*_time`` keys: the reference's sampled history, within two of its 2e-5 s steps of our
    instant, reaches our peak to 1e-4 (the samples miss a peak by (omega dt)^2 / 8 ~ 1e-5; a window,
    because a damped rope's force jumps at an impact, where an instant has two values). A peak
    reported at the wrong instant, even one regime's start off, finds a smaller value there."""
    name, ours, ref = pair
    h = ref["history"]
    T, after = h["time"], h["after_lift_off"]

    def near(t, y, pick=np.max, mask=True):
        return pick(y[(np.abs(T - t) <= 2 * 2e-5 + 1e-12) & mask])

    checks = [
        ("max_rope_force_sum", h["rope_force_sum"]),
        ("max_beam_deflection", h["deflection"]),
        ("max_bending_moment", h["moment"]),
        ("total_max_bending_moment", h["total_moment"]),
    ]
    for key, y in checks:
        assert near(ours[f"{key}_time"], y) == pytest.approx(ours[key], rel=1e-4), key
    top = np.max(h["rope_force"])
    for i in range(2):
        F = h["rope_force"][:, i]
        assert near(ours["max_rope_force_time"][i], F) == pytest.approx(ours["max_rope_force"][i], rel=1e-4)
        # the least force after lift-off (a slack rope's 0: the first instant it is slack)
        least = near(ours["min_rope_force_time"][i], F, np.min, after)
        assert least == pytest.approx(ours["min_rope_force"][i], abs=1e-4 * top), (name, i)


def test_the_cases_exercise_what_they_are_named_for(pair):
    """Each case really has the regimes it tests (so agreement is not vacuous)."""
    name, ours, _ = pair
    if name == "fast_hoist_plastic_landing":
        assert ours["landings"] >= 1 and ours["slack_events"] >= 1
    if name == "fast_hoist_bouncing_landing":
        assert ours["landings"] >= 10  # a sequence of bounces, not one plastic landing
    if name == "fast_hoist_compliant_landings":
        assert ours["landings"] >= 2
    if name == "slack_dashpots_compliant_creep":
        a, b = ours["support_lift_off_times"]
        assert a != b and ours["lift_off_time"] == pytest.approx(max(a, b))
    if name == "grab_release_partial":
        assert ours["slack_events"] == 0 and 0.3 < ours["phi3"] < 1.0
    if name == "grab_release_slack":
        # the release is what brings a rope to slack: phi3 well below the code's rapid release
        assert ours["slack_events"] >= 1 and ours["phi3"] < 1 - 0.65 * 1.5
    if name == "light_load_dashpot_pulls_support_off_at_taut_left":
        # support b leaves first; support a when the left rope takes up its slack, and with it the load
        b_off, a_off = ours["support_lift_off_times"][1], ours["support_lift_off_times"][0]
        assert b_off < a_off == ours["lift_off_time"]
    if name == "timed_creep_step_pulls_support_off":
        # support b leaves the ground at the creep's end, a itself later
        assert ours["support_lift_off_times"][1] == pytest.approx(0.01, abs=1e-12)
        assert ours["support_lift_off_times"][0] > 0.0101
    if name.startswith("creep_end_presses_a_support_back"):
        # the creep ended when the last support first opened, which the speed step undid: the hoist
        # runs at rated speed before lift-off, and that support's lift-off time is its second opening
        result = hd.simulate(hd.loads_case(CASES[name]))
        ended = result.trajectory.run.drive_switch[result.trajectory.index]
        assert 0.027 < ended < ours["lift_off_time"] - 1e-3
        pressed = 0 if name.endswith("_left") else 1  # (support a, or b)
        assert ours["support_lift_off_times"][pressed] == ours["lift_off_time"]
        assert ours["support_lift_off_times"][1 - pressed] < ended
        assert result.trajectory.hoist_speed(ended + 1e-6)[0] == pytest.approx(0.41, rel=1e-12)
        before = [
            r.contact[pressed] for start, _, r in result.trajectory.regimes if start < ours["lift_off_time"]
        ]
        assert all(before) and len(before) >= 3  # (closed across the creep's end)
    if name == "dashpots_lift_the_load_at_once":
        assert ours["lift_off_time"] == 0.0 and ours["support_lift_off_times"] == [0.0, 0.0]
    if name == "light_load_dashpot_pulls_support_off":
        assert ours["support_lift_off_times"][1] == 0.0  # the far support, at once
    if name == "light_load_dashpot_pulls_support_off_at_taut":
        # support b leaves the ground at the instant the right rope takes up its slack, after a
        a, b = ours["support_lift_off_times"]
        assert a < b == ours["lift_off_time"]
        regimes = hd.simulate(hd.loads_case(CASES[name])).trajectory.regimes
        taut = next(start for start, _, r in regimes if r.taut_2)
        assert taut == b and not any(r.contact_b for start, _, r in regimes if start >= b)
    if name in ("compliant_recontact_before_lift_off", "rigid_recontact_before_lift_off"):
        # support b opens, closes again and reopens before t1; the first opening is its lift-off
        # time, and a re-contact before t1 is not a landing (LIFT-OFF-PHYSICS.md)
        regimes = hd.simulate(hd.loads_case(CASES[name])).trajectory.regimes
        b = [r.contact_b for start, _, r in regimes if start < ours["lift_off_time"]]
        changes = [start for (start, _, r), was in zip(regimes[1:], b) if r.contact_b != was]
        assert [r.contact_b for start, _, r in regimes if start in changes][:3] == [False, True, False]
        assert changes[0] == ours["support_lift_off_times"][1] < changes[2] < ours["lift_off_time"]
        assert ours["landings"] == 0
    if name == "supports_ramp_three_carriages":
        a, b = ours["support_lift_off_times"]
        assert abs(a - b) > 0.1  # the supports leave the ground one after the other
