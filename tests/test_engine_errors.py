"""Every way the engine can give up on a case ends that case with a message in words, at once, and
leaves the other cases of its batch as a single run would compute them (engine/loop.py, exact.py).

* no lift-off by the statics' bound (`lift_off_bound`): "does not leave the ground within ... s";
  unless the regime the case is in by then no longer holds (a support kept on the ground with a
  pulling reaction): then it is the engine that lost the case, and it says so;
* the chattering guard: more than MAX_SEGMENTS regimes (or MAX_ZERO_SEGMENTS of zero length in a row);
* a solver that fails on a regime (a critically damped mode, where the closed form degenerates):
  `simulate` raises SimulationError with the solver's words, a sweep puts them in the row's `error`.

The guards' limits are lowered in the tests (5 regimes instead of 5,000) so that ordinary cases reach
them; the critically damped mode is a one-degree-of-freedom system with c = 2 sqrt(k m), whose
state-space eigenvalues coincide (-1, -1: no eigenvector basis).
"""

from __future__ import annotations

import numpy as np
import pytest

import hoistdyn as hd
from hoistdyn.engine import exact, loop
from hoistdyn.results.batch import solve_group
from hoistdyn.results.simulate import solver_for
from test_lift_off_reference import CASES

BOUNCING = hd.loads_case(CASES["fast_hoist_bouncing_landing"])  # 34 regimes
ON_GROUND = hd.builtin_case("paper-on-ground")  # 3 regimes


def _run(cases, bounds=None):
    run, _ = solve_group(cases, solver_for(cases[0]), bounds=bounds)
    return run


def test_no_lift_off_within_the_bound():
    """The paper case lifts off at 0.17 s: a bound of 0.05 s ends it with the no-lift-off words."""
    run = _run([hd.paper_case(), hd.paper_case()], bounds=np.array([0.05, 10.0]))
    assert run.errors[0] == loop.no_lift_off_message(0.05)
    # the words a user reads: what happened, and the two usual causes
    for words in (
        "the payload does not leave the ground within 0.05 s: the ropes cannot lift it",
        "the paper formulation's eq. 21 with ropes stiffer than the girder never reaches the payload weight",
        "or the hoist creeps too slowly",
    ):
        assert words in run.errors[0]
    assert run.errors[1] is None and run.lift_off_time[1] == pytest.approx(
        hd.simulate(hd.paper_case()).lift_off_time
    )


def test_a_lost_regime_is_the_engines_failure_not_the_ropes(monkeypatch):
    """With the stiff-girder defect put back (a root's roundoff read as a value: ROOT_RTOL as tight
    as TIE_RTOL), support b stays on the ground after it opens and pulls the load down until the
    bound. The words name the engine and the regime it kept, not ropes that cannot lift; the other
    cases of the batch are as a single run gives them."""
    import warnings

    from hoistdyn.studies import sweeps

    monkeypatch.setattr(loop, "ROOT_RTOL", loop.TIE_RTOL)
    monkeypatch.setattr(sweeps, "WORKERS", 1)  # (the patch reaches this process only)
    ei = np.logspace(-3, 3.5, 600)[540:]  # (test_loop's stiff girders: each EI its own modes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        df = sweeps.sweep(ON_GROUND, {"beam.second_moment": ei})
    lost = df["error"].notna().to_numpy()
    assert lost.sum() >= 5  # (the defect is back: else this test tests nothing)
    for words in df["error"][lost]:
        assert words.startswith("the engine lost this case: from t = ")
        assert "with the payload on support b, although that regime's constraints no longer held" in words
        assert "cannot lift" not in words
    kept = int(np.flatnonzero(~lost)[0])
    case = ON_GROUND.replace(beam={"second_moment": float(ei[kept])})
    assert df["lift_off_time"][kept] == pytest.approx(hd.simulate(case).lift_off_time, rel=1e-12)


def test_the_chattering_guard_ends_the_case_and_spares_the_batch(monkeypatch):
    monkeypatch.setattr(loop, "MAX_SEGMENTS", 5)
    run = _run([BOUNCING, ON_GROUND])
    assert "switches regime more than 5 times" in run.errors[0] and "chattering" in run.errors[0]
    assert run.errors[1] is None
    with pytest.raises(hd.SimulationError, match="more than 5 times"):
        hd.simulate(BOUNCING)
    monkeypatch.undo()
    alone = hd.simulate(ON_GROUND).lift_off_time
    assert run.lift_off_time[1] == alone  # the case beside the failing one, as a single run computes it


def test_the_chattering_guard_counts_each_regime_once(monkeypatch):
    """The bouncing lift has 34 regimes, so it switches regime 33 times: it passes with
    MAX_SEGMENTS = 33 and fails with 32 (a guard that counts a regime twice, or fires at its limit,
    would stop lifts that are within it)."""
    assert len(hd.simulate(BOUNCING).trajectory.regimes) == 34
    monkeypatch.setattr(loop, "MAX_SEGMENTS", 33)
    assert hd.simulate(BOUNCING).summary["landings"] >= 10
    monkeypatch.setattr(loop, "MAX_SEGMENTS", 32)
    with pytest.raises(hd.SimulationError, match="more than 32 times"):
        hd.simulate(BOUNCING)


def test_the_guard_on_regimes_of_zero_length(monkeypatch):
    """nzero counts the regimes in a row that end where they start; -1 makes any regime count, so
    the case ends with the first (support a opens at 0.1215 s)."""
    monkeypatch.setattr(loop, "MAX_ZERO_SEGMENTS", -1)
    with pytest.raises(hd.SimulationError, match="keeps switching at t = 0.121496 s"):
        hd.simulate(ON_GROUND)


def test_a_critically_damped_mode_is_named():
    """c = 2 sqrt(k m) on one degree of freedom: eigenvalues -1, -1 without two eigenvectors."""
    one = np.ones((1, 1, 1))
    with pytest.raises(exact.DampingError, match="critically damped"):
        exact._state_modes(one, 2.0 * one, np.ones((1, 1)))
    # just off critical the closed form holds: eigenvalues -0.95 +- 0.312 i
    A, lam, V = exact._state_modes(one, 1.9 * one, np.ones((1, 1)))
    np.testing.assert_allclose(np.sort_complex(lam[0]), -0.95 + np.array([-1, 1]) * 1j * np.sqrt(1 - 0.95**2))
    np.testing.assert_allclose(A[0] @ V[0], V[0] * lam[0], atol=1e-14)


def test_a_solver_failure_reaches_the_user_in_words(monkeypatch):
    """A regime the closed form cannot solve: simulate raises SimulationError with the solver's
    message (not a traceback), and a sweep keeps going with the words in the row's error."""
    message = "a mode is (nearly) critically damped, where the closed form degenerates"

    def critical(*args, **kwargs):
        raise exact.DampingError(message)

    monkeypatch.setattr(exact, "_damped", critical)
    damped = hd.loads_case(CASES["release_timed_creep_damped"])
    with pytest.raises(hd.SimulationError, match="critically damped"):
        hd.simulate(damped)
    table = hd.sweep(damped, {"hoist.speed": [0.2, 0.25]})
    assert list(table["error"]) == [message, message]
