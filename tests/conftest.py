import os

import numpy as np
import pytest
from hypothesis import Phase, settings

import hoistdyn as hd
import shared

# CI draws the same examples on every run (a failure there is reproducible); a local run explores
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
# mutation testing (scripts/mutation.py) needs only whether a test fails: no shrinking of a failure
settings.register_profile("mutation", derandomize=True, phases=[Phase.explicit, Phase.reuse, Phase.generate])
if os.environ.get("HOISTDYN_MUTATION"):
    settings.load_profile("mutation")
else:
    settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_configure(config):
    """A fresh checkout compiles the kernels once, on every core, before the test workers start
    (each would otherwise compile them all at once, side by side)."""
    from hoistdyn.cli import _kernels_cached

    if not hasattr(config, "workerinput") and not _kernels_cached():
        hd.compile_kernels()


@pytest.fixture(scope=shared.session)
def paper():
    return hd.paper_case()


@pytest.fixture(scope=shared.session)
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


@pytest.fixture(scope=shared.session)
def rng():
    return np.random.default_rng(20261213)


def no_workers_left(timeout: float = 10.0) -> bool:
    """No child process of this one is left running, waited for up to ``timeout`` s (a worker that
    has been ended still takes a moment to exit)."""
    import multiprocessing
    import time

    end = time.monotonic() + timeout
    while multiprocessing.active_children() and time.monotonic() < end:
        time.sleep(0.01)
    return multiprocessing.active_children() == []


def compiled_functions() -> dict:
    """Every Numba-compiled function the package defines (the kernels Python calls and those only
    kernels call), by name -> its Python source function."""
    from numba.core.registry import CPUDispatcher

    from hoistdyn import _compiled
    from hoistdyn.engine import kernels, peaks, rise, taylor
    from hoistdyn.model import beam

    out = {}
    for module in (_compiled, kernels, peaks, rise, taylor, beam):
        for name, f in vars(module).items():
            if isinstance(f, CPUDispatcher) and f.py_func.__module__ == module.__name__:
                out[name] = f.py_func
    return out
