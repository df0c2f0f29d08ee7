"""The event loop's helpers on their own: the regime settled after an event, and the time scale
of its tie checks (``hoistdyn.engine.loop``).

``settle`` is checked against a brute force over every candidate regime of each case alone; its
rule is the docstring's: candidates change only the tied elements (the release hold never
re-engages), the consistent candidate nearest the natural one wins, and of equally good ones the
first in the order natural, then the tied elements' values counted up (False before True, the
lower element first)."""

from __future__ import annotations

import itertools
import types

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hoistdyn as hd
from hoistdyn.engine import loop
from hoistdyn.model.crane import crane_model
from hoistdyn.model.modes import beam_modes
from hoistdyn.model.regimes import Regime
from test_lift_off_reference import CASES


def _system(mass, K, C):
    return types.SimpleNamespace(mass=np.asarray(mass, float), K=np.asarray(K, float), C=np.asarray(C, float))


def test_the_time_scale_of_one_oscillator_is_one_over_its_rates():
    # m x'' + c x' + k x = 0: the rates are sqrt(k/m) and c/m (Gershgorin is exact for one degree)
    m, k, c = 3.0, 2.7e3, 12.0
    tau = loop.time_scale(_system([[m]], [[[k]]], [[[c]]]))
    assert tau.shape == (1,)
    assert tau[0] == pytest.approx(1.0 / (np.sqrt(k / m) + c / m), rel=1e-15)


def test_the_time_scale_is_per_case_and_bounds_the_fastest_eigenvalue():
    # two cases of two masses on springs: each case's own scale, at most 1 / max |lambda| of its
    # first-order system (Gershgorin's circles contain every eigenvalue of M^-1 K and M^-1 C)
    mass = np.array([[2.0, 0.5], [40.0, 7.0]])
    K = np.array([[[300.0, -100.0], [-100.0, 100.0]], [[0.08, -0.03], [-0.03, 0.05]]])
    C = np.array([[[0.4, -0.1], [-0.1, 0.1]], [[2e-3, 0.0], [0.0, 1e-3]]])
    tau = loop.time_scale(_system(mass, K, C))
    assert tau.shape == (2,)
    for b in range(2):
        w2 = max(abs(K[b, i]).sum() / mass[b, i] for i in range(2))
        c = max(abs(C[b, i]).sum() / mass[b, i] for i in range(2))
        assert tau[b] == pytest.approx(1.0 / (np.sqrt(w2) + c), rel=1e-15)
        Minv = np.diag(1.0 / mass[b])
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K[b], -Minv @ C[b]]])
        fastest = np.abs(np.linalg.eigvals(A)).max()
        # (0.82 of it here: the row sums over-estimate the coupled rate, the largest |lambda|)
        assert 0.8 / fastest < tau[b] <= 1.0 / fastest
    # the second case is slow (its rates are below 1 rad/s): its scale is above 1 s
    assert tau[1] > 1.0


def _model(name: str, rows: int):
    if name == "paper formulation":
        case = hd.paper_case().replace(analysis={"formulation": "paper", "ropes": "linear"})
    else:
        case = hd.loads_case(CASES[name])
    return crane_model([case] * rows, beam_modes(case))


#: a ground model of each kind, and the paper formulation (whose lifting equations read ``lifted``)
_MODELS = [
    "fast_hoist_plastic_landing",  # rigid supports
    "compliant_recontact_before_lift_off",
    "release_timed_creep_damped",
    "paper formulation",
]


def _by_hand(model, b, reg, z, zd, D, lifted, tied):
    """The regime settle() must choose for case b alone, by trying every candidate."""
    one = model[np.array([b])]
    cur = reg[b]
    natural = cur ^ tied[b]
    natural[0] &= cur[0]  # (the hold never re-engages)
    elements = np.flatnonzero(tied[b])
    order = [natural]
    for bits in itertools.product((False, True), repeat=len(elements)):
        cand = cur.copy()
        cand[elements] = bits
        cand[0] &= cur[0]
        order.append(cand)
    best, best_score = None, np.inf
    for cand in order:
        sys = one.system(Regime(*cand), D[[b]], lifted[[b]])
        score = 16.0 * loop.violations(sys, z[[b]], zd[[b]])[0] + np.sum(cand != natural)
        if score < best_score:
            best, best_score = cand, score
    return best


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    name=st.sampled_from(_MODELS),
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(2, 6),
    scale=st.sampled_from([1e-6, 1e-4, 1e-2]),
)
def test_settle_chooses_for_each_case_of_a_batch_what_a_brute_force_does_alone(name, seed, rows, scale):
    """Random states, regimes and tied sets: every case of the batch as settle() of that case alone
    by brute force would, whatever the other cases are (their own sub-models, scores and natural
    candidates)."""
    rng = np.random.default_rng(seed)
    model = _model(name, rows)
    nz = model.nz
    z = rng.normal(0.0, scale, (rows, nz))
    zd = rng.normal(0.0, 10 * scale, (rows, nz))
    D = rng.normal(0.0, scale, (rows, 3))
    reg = rng.random((rows, 5)) < 0.5
    if model.ground == "release":
        reg[:, 1:3] = False  # (the release model has no supports)
    else:
        reg[:, 0] = False  # (and the supports' model no hold)
    tied = rng.random((rows, 5)) < 0.6
    lifted = rng.random(rows) < 0.5
    # settle on a subset of the rows, in a scrambled order (as the engine calls it for the cases
    # that meet an event at once)
    sub = rng.permutation(rows)[: max(2, rows - 1)]
    chosen = loop.settle(model, sub, reg, z, zd, D[sub], lifted, tied[sub])  # (D, tied: per row)
    assert chosen.shape == (len(sub), 5)
    for i, b in enumerate(sub):
        tb = np.zeros((rows, 5), bool)
        tb[b] = tied[sub][i]
        expected = _by_hand(model, b, reg, z, zd, D, lifted, tb)
        np.testing.assert_array_equal(chosen[i], expected, err_msg=f"case {b} of {sub}")
        # untied elements are kept, and the hold never comes back
        keep = ~tb[b]
        np.testing.assert_array_equal(chosen[i][keep], reg[b][keep])
        assert not (chosen[i][0] and not reg[b][0])


def _rope_at_its_root(model):
    """The state of :func:`test_a_ropes_tension_at_its_located_root_counts_as_zero_and_elsewhere_as_a_value`
    (rope 2's tension 1e-7 of its terms and falling): z, z', D, regime, tied (each (1, ...))."""
    rng = np.random.default_rng(3)
    z = rng.normal(0.0, 1e-4, (1, model.nz))
    zd = rng.normal(0.0, 1e-3, (1, model.nz))
    z[0, model.n :] = [1e-2, 0.0]  # the payload 1 cm up, level: both supports clear of the ground
    zd[0, model.n :] = [1e-3, 0.0]
    S2 = model.stretch_rows[0, 1]  # rope 2 (no slack): s = S2 . z + u
    u0 = -S2 @ z[0] + 1e-7 * np.abs(S2 * z[0]).sum()  # the tension 1e-7 of its terms
    u1 = -S2 @ zd[0] - 1e-2 * np.abs(S2 * zd[0]).sum()  # the stretch falling
    reg = np.array([[False, False, False, False, True]])  # in the air, rope 1 slack, rope 2 taut
    return z, zd, np.array([[u0, u1, 0.0]]), reg, reg.copy()


def test_settle_of_a_batch_with_alike_cases_chooses_for_each_what_it_would_alone():
    """Cases alike in every input are settled once (a sweep of the hoist's speed starts them all
    alike), and each still gets what it would alone. The batch: a case whose rope goes slack at the
    root just located, and for each input (the crane, z, z', the drive, the regime, the tied set,
    at_root) a case that differs from it in that input alone, and settles otherwise; each twice, in
    a scrambled order."""
    model1 = _model("fast_hoist_plastic_landing", 1)
    z, zd, D, reg, tied = _rope_at_its_root(model1)
    S2 = model1.stretch_rows[0, 1]
    terms = np.abs(S2 * z[0]).sum()
    other = model1[np.array([0])]
    other.slack[:, 1] -= 1e-3 * terms  # a rope 1e-3 of the stretch shorter: taut by its value
    rate = S2 @ zd[0] + D[0, 1]
    variants = {
        "crane": {},
        "z": {"z": z + 1e-3 * terms * S2 / (S2 @ S2)},  # stretched: taut by its value
        "zd": {"zd": zd - 2 * rate * S2 / (S2 @ S2)},  # the stretch rising: taut at the root
        "D": {"D": D + [[1e-3 * terms, 0.0, 0.0]]},  # wound in: taut by its value
        "reg": {"reg": reg | [[False, False, False, True, False]]},  # rope 1 taut (not tied: kept)
        "tied": {"tied": np.zeros_like(tied)},  # nothing tied: the regime kept
        "at_root": {"at_root": np.zeros_like(tied)},  # no root located: the tension is a value
    }
    base = {"z": z, "zd": zd, "D": D, "reg": reg, "tied": tied, "at_root": tied}
    rows = [base, base] + [{**base, **v} for v in variants.values() for _ in range(2)]
    crane = np.array([name == "crane" for name in ["", ""] + [n for n in variants for _ in range(2)]])
    model = model1[np.zeros(len(rows), int)]
    for field in model.__dataclass_fields__:
        v = getattr(model, field)
        if isinstance(v, np.ndarray) and field != "root_rows":
            v[crane] = getattr(other, field)[0]
    Z, ZD, DD, REG, TIE, ROOT = (
        np.concatenate([r[k] for r in rows]) for k in ("z", "zd", "D", "reg", "tied", "at_root")
    )
    lifted = np.ones(len(rows), bool)
    sub = np.random.default_rng(0).permutation(len(rows))
    chosen = loop.settle(model, sub, REG, Z, ZD, DD[sub], lifted, TIE[sub], ROOT[sub])
    alone = [
        loop._settle(model, sub[[i]], REG, Z, ZD, DD[sub][[i]], lifted, TIE[sub][[i]], ROOT[sub][[i]])[0]
        for i in range(len(sub))
    ]
    np.testing.assert_array_equal(chosen, np.array(alone))
    # the base case's rope goes slack, and every variant settles otherwise
    by_row = dict(zip(sub.tolist(), chosen.tolist()))
    assert by_row[0] == by_row[1] == [False] * 5
    for k in range(len(variants)):
        assert by_row[2 + 2 * k] == by_row[3 + 2 * k] != [False] * 5, list(variants)[k]


def test_distinct_rows_are_the_first_of_each_set_of_equal_rows():
    """Against a dictionary of the rows' values: the first row of each set, in order, and each
    row's set; the arrays side by side (a row is alike only if it is in every array)."""
    rng = np.random.default_rng(3)
    x = rng.integers(0, 3, (200, 2)).astype(float)
    flag = rng.random((200, 1)) < 0.5
    first, inverse = loop.distinct_rows(x, flag)
    seen: dict = {}
    for i, row in enumerate(zip(map(tuple, x), map(tuple, flag))):
        seen.setdefault(row, i)
    assert first.tolist() == sorted(seen.values())
    for i, row in enumerate(zip(map(tuple, x), map(tuple, flag))):
        assert first[inverse[i]] == seen[row]
    # -0.0 and 0.0 are different bytes: kept apart (settled twice, never merged wrongly)
    assert len(loop.distinct_rows(np.array([[0.0], [-0.0]]))[0]) == 2
    # no rows: none (and settle of no cases is no regime, as before)
    assert [len(a) for a in loop.distinct_rows(np.zeros((0, 3)), np.zeros((0, 5), bool))] == [0, 0]
    model = _model("fast_hoist_plastic_landing", 2)
    assert [len(a) for a in loop.distinct_rows(*model.case_arrays(np.arange(0)))] == [0, 0]
    none = np.arange(0)
    z = np.zeros((2, model.nz))
    reg = np.zeros((2, 5), bool)
    assert loop.settle(model, none, reg, z, z, np.zeros((0, 3)), np.zeros(2, bool), reg[none]).shape == (0, 5)


@pytest.mark.parametrize("name", _MODELS)
def test_a_models_case_arrays_tell_cases_apart_by_any_of_their_data(name):
    """Two rows of one case are equal; a change in any one number of any of the model's per-case
    arrays makes them differ (a field left out would merge cases that settle apart)."""
    model = _model(name, 2)
    rows = np.arange(2)
    assert len(loop.distinct_rows(*model.case_arrays(rows))[0]) == 1
    fields = [f for f in model.__dataclass_fields__ if isinstance(getattr(model, f), np.ndarray)]
    assert {"M", "K", "omega", "rope_modes"} <= set(fields)
    for f in fields:
        if f == "root_rows":
            continue
        for j in range(getattr(model, f)[1].size):
            changed = model[rows]
            flat = getattr(changed, f).reshape(2, -1)  # (a view: the copy is contiguous)
            old = flat[1, j]
            flat[1, j] = (
                ~old
                if flat.dtype == bool
                else np.nextafter(old, np.inf)
                if flat.dtype.kind == "f"
                else old + 1
            )
            assert len(loop.distinct_rows(*changed.case_arrays(rows))[0]) == 2, (f, j)
    # every other field is one value for the whole batch (a string, a flag, the memo)
    for f in model.__dataclass_fields__:
        v = getattr(model, f)
        assert isinstance(v, (np.ndarray, str, bool, type(None), loop.CaseMemo)), f


def test_a_case_memo_computes_each_missing_row_once_and_again_after_forget():
    from hoistdyn.model.regimes import CaseMemo

    memo, asked = CaseMemo(6), []

    def compute(rows):
        def at(sel):
            asked.append(rows[sel].tolist())
            return (rows[sel] * 10.0, np.stack([rows[sel], -rows[sel]], axis=1))

        return at

    for rows in ([1, 3], [3, 4, 1], [4, 3]):
        rows = np.array(rows)
        a, b = memo.get("k", rows, compute(rows))
        np.testing.assert_array_equal(a, rows * 10.0)
        np.testing.assert_array_equal(b, np.stack([rows, -rows], axis=1))
    assert asked == [[1, 3], [4]]
    memo.forget([3])
    rows = np.array([1, 3])
    memo.get("k", rows, compute(rows))
    memo.get("other", rows, compute(rows))  # another key keeps its own rows
    assert asked == [[1, 3], [4], [3], [1, 3]]


def test_a_runs_modes_are_solved_once_per_case_and_regime_and_again_after_a_release(monkeypatch):
    """A chattering rope re-enters the same regimes: each case's reduced matrices, their inverse
    mass and modes (a damped case's state-space modes too) in a regime are formed once per run
    (kept in the run's memo), and again where the payload lets part go (the mass changes them).
    The summaries equal those of a run that forms them at every segment to the last bit, with and
    without a release or damping in the batch; the run handed back keeps no memo."""
    from hoistdyn.engine import exact
    from hoistdyn.model.regimes import CaseMemo
    from hoistdyn.results.batch import summary_columns

    base = hd.paper_case()
    cases = [
        base.replace(hoist={"speed": v}, payload={"centre": c})
        for v, c in [(0.5, 5.4), (0.05, 2.6), (0.3, 4.0), (0.4, 5.0)]
    ]
    cases.append(cases[0].replace(payload={"release": {"mass": 4000.0, "at": 0.4}}))
    cases += [c.replace(beam={"damping_ratio": 0.02}) for c in cases[:2]]  # (their state-space modes)
    from hoistdyn.model.regimes import CraneModel

    solved, counted = [], []
    modes = exact._modes
    monkeypatch.setattr(exact, "_modes", lambda Mr, Kr: solved.append(len(Mr)) or modes(Mr, Kr))
    rigid = CraneModel._rigid_modes  # (and the rigid-body motions' count, by an SVD per case)
    monkeypatch.setattr(
        CraneModel, "_rigid_modes", lambda self, *a: counted.append(self.B) or rigid(self, *a)
    )
    kept, _ = summary_columns(cases)
    memo_rows, memo_counts = sum(solved), sum(counted)
    from hoistdyn.results.batch import solve_group

    assert solve_group(cases[:1], exact.ExactSolver())[0].model.memo is None
    solved.clear()
    counted.clear()
    monkeypatch.setattr(CaseMemo, "get", lambda self, key, rows, compute: compute(np.arange(len(rows))))
    every, _ = summary_columns(cases)
    assert memo_rows < sum(solved) / 3  # (17 and 22 segments for the first two cases)
    assert memo_counts < sum(counted) / 3
    for name in every:
        np.testing.assert_array_equal(kept[name], every[name], err_msg=name)


def test_a_stiff_girder_lifts_the_load_off_when_its_support_opens():
    """A girder 1e5 times stiffer than the paper's (EI 900-3,200 m^4: its modes at 1e5 rad/s) leaves
    roundoff of 1e-9 of the terms in a support reaction whose root the search has just located. That
    roundoff, taken for a value, kept the support that had just lifted on the ground, pulling the load
    down, and 11 of these 60 cranes failed with "the payload does not leave the ground". Each lifts
    off, at the time the series springs' limit gives: t = t_inf + a / EI (the girder's flexibility
    adds to the ropes'), to 1e-8 s."""
    import warnings

    from hoistdyn.studies.sweeps import sweep

    ei = np.logspace(-3, 3.5, 600)[540:]  # (the grid on which the 11 failed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        df = sweep(hd.builtin_case("paper-on-ground"), {"beam.second_moment": ei})
    assert df["error"].isna().all(), df.loc[df["error"].notna(), "beam.second_moment"].tolist()
    t = df["lift_off_time"].to_numpy()
    A = np.stack([np.ones_like(ei), 1 / ei], axis=1)
    fit = A @ np.linalg.lstsq(A, t, rcond=None)[0]
    assert np.abs(t - fit).max() < 1e-8
    assert np.all(np.diff(t) < 0)  # (stiffer, sooner)


def test_a_stiff_damped_girder_in_a_calibration_lifts_off():
    """The calibration benchmark's crane (damped ropes and girder) at the EI its optimiser reached,
    1017.89 m^4, failed to lift off while 1016.87 did; both lift off now, within 1e-6 s."""
    import warnings

    case = hd.builtin_case("paper-on-ground")
    ropes = [
        {
            **c.model_dump(exclude_none=True),
            "rope": {**c.rope.model_dump(exclude_none=True), "stiffness": 2.5e6 / 1.3, "damping": 1.0e4},
        }
        for c in case.carriage
    ]
    times = []
    for ei in (1016.87, 1017.88687):
        c = case.replace(beam={"second_moment": ei, "damping_ratio": 0.039}, carriage=ropes)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            times.append(hd.simulate(c).summary["lift_off_time"])
    assert abs(times[1] - times[0]) < 1e-6


def test_a_ropes_tension_at_its_located_root_counts_as_zero_and_elsewhere_as_a_value():
    """A taut rope without a dashpot, its tension 1e-7 of its terms and falling, tied at this
    instant. Tied at a drive breakpoint (no root located) that tension is real: the rope stays taut.
    At the root the search has just located (at_root), it is the closed form's roundoff: the falling
    stretch decides, and the rope goes slack; both the taut rope's tension and the slack rope's
    stretch, the function that takes over, count as zero there."""
    model = _model("fast_hoist_plastic_landing", 1)  # (no dashpots: tension k s)
    z, zd, D, reg, tied = _rope_at_its_root(model)  # (rope 2 tied)
    lifted = np.array([True])
    kept = loop.settle(model, np.array([0]), reg, z, zd, D, lifted, tied)
    assert kept[0].tolist() == [False, False, False, False, True]
    slack = loop.settle(model, np.array([0]), reg, z, zd, D, lifted, tied, at_root=tied)
    assert slack[0].tolist() == [False, False, False, False, False]
    # both by consistency, not by the fewest violations: taut is consistent as a value, and slack
    # as a root (its stretch falling), and neither the other way
    taut = model.system(Regime(*reg[0]), D, lifted)
    loose = model.system(Regime(False, False, False, False, False), D, lifted)
    assert loop.violations(taut, z, zd)[0] == 0 and loop.violations(loose, z, zd)[0] == 1
    assert loop.violations(taut, z, zd, tied)[0] == 1 and loop.violations(loose, z, zd, tied)[0] == 0
