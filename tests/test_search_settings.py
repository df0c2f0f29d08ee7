"""The peak searches' settings set their cost, not the crane's numbers.

Every grid and count the searches use (the 1-D and field time grids, the finest step, the field's
x lines, the Newton steps before a peak box, the level at which boxes are built) only decides how
many points are evaluated: the bounds prove what a coarse grid skips. So each, moved well to
either side of its value, must give every summary value of real lifts (the paper case, whose
off-centre load slackens a rope nine times, and paper-on-ground, whose supports leave the ground
one after the other) to the searches' certified tolerance.
``bench/search_settings.py`` measures what the same settings cost.
"""

import warnings

import numpy as np
import pytest

import hoistdyn as hd
import hoistdyn.engine.expoly as expoly
import hoistdyn.engine.search as search
import hoistdyn.results.metrics as metrics
from hoistdyn.results.batch import summary_columns

#: (module, setting, values): each value several times off the module's own
SETTINGS = [
    (search, "PEAK_EPS", (2e-3, 1e-1)),
    (search, "FIELD_EPS", (1e-3, 5e-2)),
    (expoly, "GRID_PER_PERIOD", (3, 24)),
    (metrics, "FIELD_LINES", (5, 41)),
    (search, "NEWTON_STEPS", (1, 8)),
    (search, "BOX_LEVEL", (1, 10)),
]
#: a value: within the searches' certified tolerance (search.PEAK_RTOL = 1e-9, then Newton's
#: polish to roundoff) of its column's largest value
VALUE_RTOL = 1e-11
#: the time of a peak: Newton stops on a flat top within ~sqrt(eps) of its width (~1e-9 s seen)
TIME_ATOL = 1e-7


def _lifts():
    paper = hd.builtin_case("paper")
    ground = hd.builtin_case("paper-on-ground")
    cases = [paper.replace(hoist={"speed": v}, payload={"centre": c}) for v, c in ((0.1, 3.0), (0.4, 5.2))]
    cases += [ground.replace(hoist={"speed": v, "acceleration": a}) for v, a in ((0.05, 0.2), (0.5, 1.0))]
    return cases


@pytest.fixture(scope="module")
def reference():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hd.AssumptionWarning)
        return [summary_columns([c])[0] for c in _lifts()]


@pytest.mark.parametrize(
    ("module", "name", "value"),
    [(m, n, v) for m, n, values in SETTINGS for v in values],
    ids=[f"{n}={v:g}" for _, n, values in SETTINGS for v in values],
)
def test_a_search_setting_changes_no_summary_value(reference, module, name, value, monkeypatch):
    assert getattr(module, name) != value  # (a setting that is the default tests nothing)
    monkeypatch.setattr(module, name, value)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hd.AssumptionWarning)
        moved = [summary_columns([c])[0] for c in _lifts()]
    for ref, got in zip(reference, moved):
        for key, want in ref.items():
            want, have = np.asarray(want, float), np.asarray(got[key], float)
            np.testing.assert_array_equal(np.isnan(have), np.isnan(want), err_msg=key)
            if key.endswith("_time") or key.endswith("_times"):
                np.testing.assert_allclose(have, want, rtol=0, atol=TIME_ATOL, err_msg=key)
            else:
                scale = np.nanmax(np.abs(want), initial=0.0)
                np.testing.assert_allclose(have, want, rtol=0, atol=VALUE_RTOL * scale, err_msg=key)
