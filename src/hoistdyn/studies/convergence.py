"""Modal convergence: the case's peaks with its number of girder modes and with twice as many."""

from __future__ import annotations

import warnings

from ..results.simulate import SimulationResult, simulate


def modal_convergence(result: SimulationResult) -> dict:
    """D_girder and F with the case's mode count n and with 2 n modes (at most 50).

    Returns {"modes": (n, 2 n), key: (value with n, value with 2 n)} for ``max_beam_deflection`` and
    ``max_rope_force_sum``. The second run is the same case: its warnings are those the first run
    gave already, so they are not issued again.
    """
    n = result.modes.n
    n2 = min(2 * n, 50)
    s1 = result.summary
    if n2 > n:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s2 = simulate(result.case, modes=n2).summary
    else:
        s2 = s1
    return {
        "modes": (n, n2),
        "max_beam_deflection": (s1["max_beam_deflection"], s2["max_beam_deflection"]),
        "max_rope_force_sum": (s1["max_rope_force_sum"], s2["max_rope_force_sum"]),
    }
