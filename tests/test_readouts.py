"""The regimes' linear read-outs (``Functional``): one packed array, its operations those of its four
parts, and the read-outs that every regime of one model and drive shares."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
from hoistdyn.model.crane import crane_model
from hoistdyn.model.modes import beam_modes
from hoistdyn.model.regimes import Functional, Regime

PARTS = ("E0", "E1", "E2", "D")


def _random(rng, B, F, nz) -> tuple[Functional, list[np.ndarray]]:
    parts = [rng.normal(size=(B, F, nz)) for _ in range(3)] + [rng.normal(size=(B, F, 3))]
    return Functional(*parts), parts


@settings(max_examples=40, deadline=None)
@given(B=st.integers(1, 5), F=st.integers(1, 4), nz=st.integers(3, 9), seed=st.integers(0, 2**32 - 1))
def test_each_operation_on_read_outs_is_that_of_their_four_parts(B, F, nz, seed):
    """Stacking, picking, scaling, summing, adding and negating the packed array give, part by part,
    what the same NumPy operation on E0, E1, E2 and D alone gives, to the bit."""
    rng = np.random.default_rng(seed)
    a, pa = _random(rng, B, F, nz)
    b, pb = _random(rng, B, F, nz)
    for got, part in zip((a.E0, a.E1, a.E2, a.D), pa):
        np.testing.assert_array_equal(got, part)
    assert a.F == F and a.nz == nz
    per_case, per_readout = rng.normal(size=B), rng.normal(size=(B, F))
    rows = rng.integers(0, B, 3)
    pick = sorted(set(rng.integers(0, F, 2).tolist()))
    expected = {
        "stack": (Functional.stack([a, b]), [np.concatenate((x, y), axis=1) for x, y in zip(pa, pb)]),
        "item": (a[pick[0]], [x[:, [pick[0]]] for x in pa]),
        "items": (a[pick], [x[:, pick] for x in pa]),
        "rows": (a.rows(rows), [x[rows] for x in pa]),
        "scalar": (a.scaled(2.5), [x * 2.5 for x in pa]),
        "per case": (a.scaled(per_case[:, None, None]), [x * per_case[:, None, None] for x in pa]),
        "per read-out": (a.scaled(per_readout), [x * per_readout[:, :, None] for x in pa]),
        "sum": (a.summed(), [x.sum(axis=1, keepdims=True) for x in pa]),
        "add": (a + b, [x + y for x, y in zip(pa, pb)]),
        "neg": (-a, [x * -1.0 for x in pa]),
    }
    for name, (got, parts) in expected.items():
        for k, part in zip(PARTS, parts):
            np.testing.assert_array_equal(getattr(got, k), part, err_msg=f"{name}: {k}")
    # a read-out's parts are views of its one array: a write to a part is a write to the read-out
    c = Functional.zeros(B, 1, nz)
    c.D[:, 0, 0] = 3.0
    assert c.packed[:, 0, 3 * nz].tolist() == [3.0] * B


def test_a_factor_that_varies_along_the_coordinates_is_refused():
    """A factor per coordinate would scale E and D differently along the packed axis: an error."""
    a, _ = _random(np.random.default_rng(0), 2, 2, 4)
    with pytest.raises(ValueError, match="varies along the coordinates"):
        a.scaled(np.ones((2, 2, 4)))


def _model(rows: int):
    case = hd.builtin_case("paper-on-ground")
    return crane_model([case] * rows, beam_modes(case))


def _rope_potential_by_hand(model, drive):
    """k_i s_i + c_i s_i' with s_i = S_i z + u / l_b - slack_i (eq. 25), from the model's arrays."""
    S = np.concatenate([model.rope_modes, -model.payload_arms], axis=2)
    fs, K, C = model.force[:, None, None], model.K[:, :, None], model.C[:, :, None]
    s0 = np.repeat(drive[:, None, :], 2, axis=1)
    s0[:, :, 0] -= model.slack
    s1 = np.zeros_like(s0)
    s1[:, :, 0], s1[:, :, 1] = drive[:, None, 1], 2 * drive[:, None, 2]
    return [fs * K * S, fs * C * S, np.zeros_like(S), fs * (K * s0 + C * s1)]


def test_the_regimes_of_one_drive_share_their_rope_read_outs_and_another_drive_has_its_own():
    """Two regimes of one model and drive share k s + c s' (one array, read-only); the same model
    under another drive gets its own, each equal to eq. 25 by hand."""
    model = _model(3)
    rng = np.random.default_rng(1)
    d1, d2 = rng.normal(0, 1e-3, (3, 3)), rng.normal(0, 1e-3, (3, 3))
    taut = model.system(Regime(False, True, True, True, True), d1)
    slack = model.system(Regime(False, False, True, False, True), d1)
    other = model.system(Regime(False, True, True, True, True), d2)
    assert taut.rope_potential_force() is slack.rope_potential_force()
    assert other.rope_potential_force() is not taut.rope_potential_force()
    for sys, d in ((taut, d1), (other, d2)):
        pot = sys.rope_potential_force()
        for k, part in zip(PARTS, _rope_potential_by_hand(model, d)):
            np.testing.assert_allclose(getattr(pot, k), part, rtol=1e-15, atol=0, err_msg=k)
    with pytest.raises(ValueError, match="read-only"):
        taut.rope_potential_force().packed[0, 0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        taut.support_gap().packed[0, 0, 0] = 1.0


#: a ground model of each kind, damped ropes among them (tests/test_lift_off_reference.py)
_GROUNDS = ["fast_hoist_plastic_landing", "compliant_recontact_before_lift_off", "release_timed_creep_damped"]


def _reference_model(name: str, rows: int):
    from test_lift_off_reference import CASES

    case = hd.loads_case(CASES[name])
    return crane_model([case] * rows, beam_modes(case))


@pytest.mark.parametrize("name", _GROUNDS)
def test_a_regimes_equations_and_events_are_the_same_after_other_regimes_of_its_model_and_drive(name):
    """A regime formed after every other regime of the same model and drive (which share what
    none of them changes) has the equations, event functions and read-outs of the regime formed
    alone on a fresh model, to the bit: rigid, compliant and release ground."""
    rng = np.random.default_rng(2)
    drive = rng.normal(0, 1e-3, (2, 3))
    shared = _reference_model(name, 2)
    flags = (False, True)
    if shared.ground == "release":
        regimes = [Regime(h, False, False, t1, t2) for h in flags for t1 in flags for t2 in flags]
    else:
        regimes = [Regime(False, a, b, t1, t2) for a in flags for b in flags for t1 in flags for t2 in flags]
    for rg in regimes:
        shared.system(rg, drive).events()
    for rg in regimes:
        alone = _reference_model(name, 2).system(rg, drive)
        again = shared.system(rg, drive)
        for k in ("mass", "K", "C", "f", "T"):
            np.testing.assert_array_equal(getattr(again, k), getattr(alone, k), err_msg=f"{rg} {k}")
        for read in ("rope_force", "support_reaction", "rope_potential_force"):
            np.testing.assert_array_equal(
                getattr(again, read)().packed, getattr(alone, read)().packed, err_msg=f"{rg} {read}"
            )
        assert [e.element for e in again.events()] == [e.element for e in alone.events()]
        for e, f in zip(again.events(), alone.events()):
            np.testing.assert_array_equal(e.parts.packed, f.parts.packed, err_msg=f"{rg} {e.element}")
