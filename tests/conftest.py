import numpy as np
import pytest

import hoistdyn as hd


@pytest.fixture(scope="session")
def paper():
    return hd.paper_case()


@pytest.fixture(scope="session")
def paper_result(paper):
    return hd.simulate(paper)


def edit(case, **sections):
    """A copy of ``case`` with nested keys replaced, e.g. edit(c, beam={"span": 20})."""
    data = case.model_dump(exclude_none=True)
    for key, value in sections.items():
        if isinstance(value, dict):
            data[key] = {**data[key], **value}
        else:
            data[key] = value
    return hd.case_from_dict(data)


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20261213)
