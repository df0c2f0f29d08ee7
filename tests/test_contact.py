"""Landings and contact against closed forms and limits (issue: what an independent model disagreed with).

* Newton's restitution: a payload that comes down on one support while the other is open leaves it
  with -e times its approach rate; between bounces it flies freely, so each approach is e times the
  last (bounce heights fall as e^2); every touch-down after lift-off is a landing.
* A compliant ground counts its re-contacts as landings too (they were never counted).
* A drive that jumps at lift-off (creep until lift-off, no ramp) never pushes a support into the
  ground, and phi2 converges with the number of girder modes as any case does.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
from test_lift_off_reference import CASES

FAST = CASES["fast_hoist_plastic_landing"]  # a fast hoist whose slack rope lets the payload come down


def _with(text: str, extra: str) -> hd.Case:
    return hd.loads_case(text.replace("supports = [2.0, 5.7]", "supports = [2.0, 5.7]\n" + extra))


def _point_rates(rates, centre, supports):
    """Upward rates of the payload's support points from its rates (y', theta'): y' + (x_c - x) theta'."""
    return np.array([rates[0] + (centre - x) * rates[1] for x in supports])


def _support_rates(result, t):
    """Upward rates [m/s] of the payload's two support points at times t (p = y + (x_c - x) theta)."""
    case, tr = result.case, result.trajectory
    _, v, _, w = tr.payload_motion(np.asarray(t, float))
    return _point_rates((v, w), case.payload.centre, case.ground.supports)


def _touch_downs(result):
    """Start times of the regimes that follow a support's touch-down after lift-off, from the regime
    sequence (a support closing, or its rate turning from down to up at a segment start)."""
    t1 = result.summary["lift_off_time"]
    starts = [a for a, _, _ in result.trajectory.regimes if a > t1]
    eps = 1e-9
    out = []
    for a in starts:
        before, after = _support_rates(result, [a - eps, a + eps]).T
        if np.any((before < 0) & (after >= -1e-12)):
            out.append(a)
    return out


@pytest.mark.parametrize("e", [0.3, 0.6, 0.9])
def test_a_landing_rebounds_with_e_times_its_approach_rate(e):
    """The rebound was thrown away: e = 0, 0.1, ..., 0.9 gave identical results."""
    r = hd.simulate(_with(FAST, f"restitution = {e}"))
    tl = r.summary["first_landing_time"]
    (_, before_b), (_, after_b) = _support_rates(r, [tl - 1e-9, tl + 1e-9]).T
    assert before_b < -1e-3  # support b comes down at some mm/s
    # (gravity and the ropes act over 2e-9 s: ~2e-8 m/s)
    assert after_b == pytest.approx(-e * before_b, abs=1e-7)


def test_bounces_fall_as_e_and_each_is_a_landing():
    e = 0.6
    r = hd.simulate(_with(FAST, f"restitution = {e}"))
    downs = _touch_downs(r)
    assert r.summary["landings"] == len(downs) >= 10
    approach = np.array([-_support_rates(r, [t - 1e-9])[1, 0] for t in downs])
    # (rates read 1e-9 s off the instant, ~1e-8 m/s off: only approaches of 1e-4 m/s and more)
    big = approach > 1e-4
    ratios = approach[1:][big[1:]] / approach[:-1][big[1:]]
    # free flight between bounces: each approach e times the last, exactly so as the flights get
    # short (the ropes' and the girder's forces change over the longer first ones); the heights
    # w^2 / 2a then fall as e^2
    assert len(ratios) >= 6 and np.all(np.diff(np.abs(ratios - e)) <= 0)  # tends to e
    assert ratios[-1] == pytest.approx(e, rel=2e-3)
    plastic = hd.simulate(_with(FAST, "restitution = 0.0")).summary
    assert plastic["landings"] == 1


def test_the_bounce_sequence_ends_in_a_plastic_landing_and_no_support_sinks():
    r = hd.simulate(_with(FAST, "restitution = 0.9"))
    t = np.linspace(0.0, r.trajectory.end_time, 200001)
    assert _lowest_support(r, t) >= -1e-9


def _lowest_support(result, t):
    case, tr = result.case, result.trajectory
    y, _, th, _ = tr.payload_motion(t)
    return min((y + (case.payload.centre - x) * th).min() for x in case.ground.supports)


def test_landings_on_a_compliant_ground_are_counted():
    """On a compliant ground `landings` stayed 0 while the regimes showed the re-contacts."""
    r = hd.simulate(_with(FAST, "stiffness = 1.0e8\ndamping = 1.0e3"))
    t1 = r.summary["lift_off_time"]
    closings = 0
    regimes = r.trajectory.regimes
    for (_, _, a), (start, _, b) in zip(regimes, regimes[1:]):
        if start > t1:
            closings += (not a.contact_a and b.contact_a) + (not a.contact_b and b.contact_b)
    assert r.summary["landings"] == closings >= 2
    assert r.summary["first_landing_time"] > t1


def _creep_case(centre, rotary_inertia, k2, speed, creep_share, e, modes):
    d = hd.builtin_case("paper-on-ground").model_dump(exclude_none=True)
    d["payload"].update(centre=centre, rotary_inertia=rotary_inertia)
    d["carriage"][1]["rope"]["stiffness"] = k2
    d["hoist"] = {"speed": speed, "creep_speed": creep_share * speed, "creep": "until-lift-off"}
    d["ground"]["restitution"] = e
    d["analysis"]["modes"] = modes
    return hd.case_from_dict(d)


def test_a_drive_jump_at_lift_off_keeps_the_pivot_on_the_ground():
    """The jump to rated speed at t1 pressed the pivot support back down: the engine missed it (the
    support sank 1.6 mm) or counted a landing nanoseconds after t1, and phi2 changed with the modes
    (1.6037, 1.5765, 1.6038 with 3, 6 and 12 modes)."""
    args = dict(centre=4.913425370959263, rotary_inertia=6525.275316293648, k2=918463.9669800275,
                speed=0.4834317725328807, creep_share=0.23094, e=0.6)  # fmt: skip
    phi2 = []
    for n in (3, 6, 12):
        r = hd.simulate(_creep_case(**args, modes=n))
        t = np.linspace(0.0, r.trajectory.end_time, 100001)
        assert _lowest_support(r, t) >= -1e-9
        assert r.summary["landings"] == 0
        phi2.append(r.summary["phi2"])
    assert max(phi2) - min(phi2) < 1e-4


@settings(max_examples=12, deadline=None, derandomize=True)
@given(
    centre=st.floats(2.6, 5.4),
    rotary_inertia=st.floats(3e3, 6e4),
    k2=st.floats(0.5e6, 5e6),
    speed=st.floats(0.05, 0.5),
    creep_share=st.floats(0.02, 0.3),
    e=st.sampled_from([0.0, 0.3, 0.6]),
)
def test_no_support_goes_below_the_ground_and_phi2_converges_with_the_modes(
    centre, rotary_inertia, k2, speed, creep_share, e
):
    """Random cranes with creep jumps and restitution: gap >= -1e-9 m; phi2 with 3 and 6 modes
    within the modes' own convergence (<= 2e-3 on these cranes; the missed contact gave 3e-2)."""
    phi2 = []
    for n in (3, 6):
        r = hd.simulate(_creep_case(centre, rotary_inertia, k2, speed, creep_share, e, n))
        t = np.linspace(0.0, r.trajectory.end_time, 40001)
        assert _lowest_support(r, t) >= -1e-9
        phi2.append(r.summary["phi2"])
    assert abs(phi2[1] - phi2[0]) < 5e-3


# -- the impact law alone (engine.loop.impact_velocities), against Newton's law of impact -----------


def _impact(m, inertia, centre, supports, e, rates, landing, closed):
    """The engine's impact of the FAST crane's girder with this payload: (post rates (2,) of the
    payload [m/s, rad/s], support impulses [N s] (2,), energy lost [J], parting (2,))."""
    from hoistdyn.engine.loop import impact_velocities
    from hoistdyn.model.crane import crane_model
    from hoistdyn.model.modes import beam_modes

    case = hd.loads_case(FAST).replace(
        payload={"mass": m, "rotary_inertia": inertia, "centre": centre},
        ground={"supports": list(supports), "restitution": e},
    )
    model = crane_model([case], beam_modes(case))
    n, lb = model.n, case.beam.span
    zd = np.zeros((1, model.nz))
    zd[0, :n] = np.linspace(0.1, 0.3, n)  # girder rates: an impact must leave them as they are
    zd[0, n:] = rates[0] / lb, rates[1]  # eta = y / l_b; theta in rad
    out, loss, parting = impact_velocities(model, zd, np.array([closed]), np.array([landing]))
    np.testing.assert_array_equal(out[0, :n], zd[0, :n])
    post = np.array([out[0, n] * lb, out[0, n + 1]])
    # the impulse from the change of momentum [N s]: m dy' = P_a + P_b, I dtheta' = sum (x_c - x_s) P_s
    arms = centre - np.asarray(supports)
    impulse = np.linalg.solve(
        np.array([[1.0, 1.0], arms]), [m * (post[0] - rates[0]), inertia * (post[1] - rates[1])]
    )
    return post, impulse, loss[0], parting[0]


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    m=st.floats(2e3, 5e4),
    radius=st.floats(0.3, 2.0),
    centre=st.floats(3.0, 5.0),
    a=st.floats(-1.5, -0.2),
    b=st.floats(0.2, 1.5),
    e=st.sampled_from([0.0, 0.3, 0.6, 0.95]),
    down=st.floats(0.01, 1.0),
    spin=st.floats(-0.5, 0.5),
    pattern=st.sampled_from(
        ["a lands, b open", "b lands, a open", "both land", "a lands, b stands", "b lands, a stands"]
    ),
    scale=st.sampled_from([1e-7, 1.0, 1e3]),
)
def test_an_impact_obeys_newtons_law_at_every_support(m, radius, centre, a, b, e, down, spin, pattern, scale):
    """Newton's impact law with unilateral supports (LIFT-OFF-PHYSICS "Ground"), checked from the
    post-impact rates alone: each support's impulse is >= 0 and acts only where it touches; a landing
    support leaves at >= -e times its approach rate, and at exactly that where it is pushed; a support
    that stands stays on the ground (rate >= 0), and at rest where it is pushed; the momentum balance
    gives the impulses; the energy lost is the kinetic energy's fall [J] (by hand from m and I); and
    the law is the same at every speed (homogeneous of degree 1, the loss of degree 2)."""
    supports = (centre + a, centre + b)
    inertia = m * radius**2
    landing = [
        pattern.startswith("a") or pattern == "both land",
        pattern.startswith("b") or pattern == "both land",
    ]
    closed = [pattern == "b lands, a stands", pattern == "a lands, b stands"]
    # rates that bring every landing support down and leave a standing one at rest
    # (y' + (x_c - x_s) w at each support point; solved for the pattern)
    if all(landing):
        rates = np.array([-down, spin * down])
    else:
        s = supports[0] if closed[0] else supports[1] if closed[1] else None
        w = spin if s is None else down  # about the standing support: y' = -(x_c - x_s) w
        y = -down if s is None else -(centre - s) * w
        rates = np.array([y, w])
        p = _point_rates(rates, centre, supports)
        if s is not None and p[landing.index(True)] >= 0:
            rates = -rates  # (turn the rotation so that the landing support comes down)
    p0 = _point_rates(rates, centre, supports)
    for i in range(2):
        if landing[i] and p0[i] >= 0:
            return  # (a spin that lifts the landing support: not a landing)
    rates = rates * scale
    post, impulse, loss, parting = _impact(m, inertia, centre, supports, e, rates, landing, closed)
    p0, p1 = _point_rates(rates, centre, supports), _point_rates(post, centre, supports)
    unit = m * np.abs(rates).max() * (1 + radius)  # a momentum scale [N s]
    tol, vtol = 1e-9 * unit, 1e-9 * np.abs(p0).max()
    involved = np.array(landing) | np.array(closed)
    for i in range(2):
        assert impulse[i] >= -tol
        if not involved[i]:
            assert abs(impulse[i]) <= tol
            continue
        least = -e * p0[i] if landing[i] else 0.0
        assert p1[i] >= least - vtol
        if impulse[i] > tol:  # pushed: exactly the law's rate (complementarity)
            assert p1[i] == pytest.approx(least, abs=vtol)
        # parting: the support leaves the ground after the impulse
        assert parting[i] == (p1[i] > 1e-6 * np.abs(p0).max())
    # the energy lost [J]: the kinetic energy's fall, by hand
    ke = lambda r: 0.5 * m * r[0] ** 2 + 0.5 * inertia * r[1] ** 2  # noqa: E731
    assert loss == pytest.approx(ke(rates) - ke(post), rel=1e-9, abs=1e-12 * ke(rates))
    assert loss >= -1e-12 * ke(rates)
    # the same impact at another speed: rates in proportion, loss as the square
    k = 1e-5
    post_k, _, loss_k, parting_k = _impact(m, inertia, centre, supports, e, k * rates, landing, closed)
    np.testing.assert_allclose(post_k, k * post, rtol=1e-9, atol=1e-12 * k * np.abs(rates).max())
    assert loss_k == pytest.approx(k * k * loss, rel=1e-7, abs=1e-12 * ke(rates) * k * k)
    np.testing.assert_array_equal(parting_k, parting)


def test_a_single_support_landing_has_the_closed_form():
    """One support lands, the other is off the ground: the impulse P = (1 + e) m_eff v_approach with
    the effective mass 1 / m_eff = 1/m + (x_c - x_s)^2 / I, and the energy lost (1 - e^2) m_eff v^2 / 2."""
    m, inertia, centre, supports = 1.0e4, 3858.147737660799, 4.3, (2.0, 5.7)
    for e in (0.0, 0.6):
        rates = np.array([-0.2, 0.05])  # support b: -0.2 + (4.3 - 5.7) 0.05 = -0.27 m/s
        v = -0.27
        post, impulse, loss, parting = _impact(
            m, inertia, centre, supports, e, rates, [False, True], [False, False]
        )
        m_eff = 1.0 / (1.0 / m + (centre - supports[1]) ** 2 / inertia)
        assert impulse[1] == pytest.approx(-(1 + e) * m_eff * v, rel=1e-12)
        assert impulse[0] == pytest.approx(0.0, abs=1e-9)
        assert loss == pytest.approx(0.5 * (1 - e * e) * m_eff * v * v, rel=1e-12)
        assert list(parting) == [False, e > 0]


def test_a_creep_until_lift_off_ends_at_once_when_the_dashpots_lift_the_load_at_t_0():
    """The rope dashpots' pull c v takes a light load off both supports at t = 0, even at the creep
    speed (0.24 of 0.25 m/s): lift-off is at once, so the creep until lift-off ends there (EN 13001-2 HD3: the creep
    lasts until the load is lifted) and the lift is the same lift as at full speed from t = 0, to
    roundoff (every summary quantity); the hoist runs at rated speed from t = 0 on."""
    at_once = CASES["dashpots_lift_the_load_at_once"]
    rated = hd.simulate(hd.loads_case(at_once))
    creep = hd.simulate(
        hd.loads_case(
            at_once.replace("speed = 0.25", 'speed = 0.25\ncreep_speed = 0.24\ncreep = "until-lift-off"')
        )
    )
    assert creep.case.hoist.creep_speed == 0.24 and creep.lift_off_time == 0.0
    t = np.linspace(0.0, creep.trajectory.end_time, 7)[1:]
    np.testing.assert_allclose(creep.trajectory.hoist_speed(t), 0.25, rtol=1e-12)
    compared = 0
    for key, value in rated.summary.items():
        if isinstance(value, float) or (isinstance(value, list) and isinstance(value[0], float)):
            np.testing.assert_allclose(creep.summary[key], value, rtol=1e-12, atol=1e-12, err_msg=key)
            compared += 1
    assert compared >= 30


def _batch_is_each_alone(cases: list[hd.Case]) -> tuple[dict, list]:
    """The cases' summary columns and errors as one engine batch, after checking that each case's
    row and error are those of the case run alone (every quantity to 1e-12)."""
    import warnings

    from hoistdyn.results.batch import summary_columns

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        batch, errors = summary_columns(cases)
        alone = [summary_columns([c]) for c in cases]
    assert errors == [e for _, (e,) in alone]
    for i, (one, _) in enumerate(alone):
        for key, v in one.items():
            np.testing.assert_allclose(
                batch[key][i], v[0], rtol=1e-12, atol=0, equal_nan=True, err_msg=f"{key} of case {i}"
            )
    return batch, errors


def test_a_batch_whose_cases_land_bounce_and_go_slack_at_different_instants_is_each_alone():
    """One engine batch of lifts that land and bounce (restitution 0 to 0.9), on a compliant ground,
    with their ropes going slack, with creep and without, at different speeds: every summary
    quantity of each case as the case run alone, to 1e-12. The batch's rounds hold cases whose
    events differ (an impact in one, a rope or a drive breakpoint in another): a slip that reads
    one case's events for the whole group passed every single-case test."""
    cases = [_with(FAST, f"restitution = {e}") for e in (0.0, 0.3, 0.6, 0.9)]
    cases += [_with(FAST, "stiffness = 1.0e8\ndamping = 1.0e3")]
    cases += [c.replace(hoist={"speed": v}) for c in cases[1:3] for v in (0.3, 0.6)]
    cases += [cases[2].replace(hoist={"creep_speed": 0.05, "creep": "until-lift-off"})]
    cases += [cases[1].replace(hoist={"creep_speed": 0.05, "creep": 0.2})]
    batch, errors = _batch_is_each_alone(cases)
    assert errors == [None] * len(cases)
    assert (batch["landings"] >= 1).sum() >= 8 and (batch["slack_events"] >= 1).sum() >= 8


def test_a_batch_of_light_loads_that_the_dashpots_and_speed_steps_take_off_is_each_alone():
    """One engine batch of light loads on rigid supports hung from ropes with dashpots: a support
    pulled off at t = 0, at the instant a rope takes up its slack, at a timed creep's speed step (a
    drive breakpoint that changes the regime), a load lifted at once, and a creep until lift-off
    whose end presses a support back: every summary quantity of each case as the case run alone,
    to 1e-12. A round of the batch holds a case at a drive breakpoint beside cases at an event."""
    names = [
        "light_load_dashpot_pulls_support_off",
        "light_load_dashpot_pulls_support_off_at_taut",
        "light_load_dashpot_pulls_support_off_at_taut_left",
        "timed_creep_step_pulls_support_off",
        "dashpots_lift_the_load_at_once",
        "creep_end_presses_a_support_back",
    ]
    cases = [hd.loads_case(CASES[n]) for n in names]
    step, back = cases[3], cases[5]
    cases += [step.replace(hoist={"creep": t}) for t in (0.004, 0.0101, 0.02)]
    cases += [back.replace(payload={"centre": x}) for x in (3.44, 4.1, 4.4)]  # (3.44: a pressed back)
    cases += [back.replace(hoist={"creep_speed": v}) for v in (0.1, 0.2)]
    _, errors = _batch_is_each_alone(cases)
    assert errors == [None] * len(cases)


def _random_lifts(base: hd.Case, rng, n: int, restitution: bool) -> list[hd.Case]:
    """n lifts of ``base``'s crane: the payload's mass, rotary inertia and centre, the speed, a creep
    (none, until lift-off or timed), a ramp, and the restitution drawn."""
    p, cases = base.payload, []
    for _ in range(n):
        m = p.mass * rng.uniform(0.2, 3.0)
        hoist = {"speed": base.hoist.speed * rng.uniform(0.3, 2.0)}
        creep = rng.integers(0, 3)
        if creep:
            hoist["creep_speed"] = hoist["speed"] * rng.uniform(0.05, 0.7)
            hoist["creep"] = "until-lift-off" if creep == 1 else float(rng.uniform(0.003, 0.08))
        if rng.random() < 0.3:
            hoist["acceleration"] = float(rng.uniform(0.5, 5.0))
        extra = {"ground": {"restitution": float(rng.choice([0.0, 0.3, 0.7]))}} if restitution else {}
        payload = {
            "mass": m,
            "rotary_inertia": m * p.rotary_inertia / p.mass * rng.uniform(0.02, 2.0),
            "centre": float(rng.uniform(2.3, 5.4)),
        }
        cases.append(base.replace(payload=payload, hoist=hoist, analysis={"duration": 0.5}, **extra))
    return cases


@pytest.mark.parametrize(
    "family",
    ["light_load_dashpot_pulls_support_off", "fast_hoist_plastic_landing", "fast_hoist_compliant_landings"],
)
def test_random_batches_of_lifts_are_each_alone(family):
    """40 random lifts of one crane (a light load on ropes with dashpots, a fast hoist landing on
    rigid supports with restitution, one on a compliant ground) as one engine batch: every summary
    quantity of each as the lift run alone, to 1e-12. Slips that read one case's events, landings
    or pressed-back supports for its whole group, or skip a breakpoint's re-settling when another
    case of the group meets an event, passed every test of single lifts."""
    rng = np.random.default_rng(7)
    cases = _random_lifts(
        hd.loads_case(CASES[family]), rng, 40, restitution=family == "fast_hoist_plastic_landing"
    )
    batch, _ = _batch_is_each_alone(cases)
    assert (batch["landings"] > 0).sum() + (batch["slack_events"] > 0).sum() >= 5  # (not all alike)
