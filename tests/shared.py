"""Fixture scopes: a fixture's result shared by the tests of a module (or a session), or made for
each test under mutation testing.

mutmut runs, for each mutant, only the tests that reached the mutated function in its first run,
and it credits the work of a shared fixture to the first test that used it: the tests after it,
whose assertions check that work, would never run against a mutant. Under scripts/mutation.py
(HOISTDYN_MUTATION set) each test therefore makes its own.
"""

import os


def _mutation() -> bool:
    return bool(os.environ.get("HOISTDYN_MUTATION"))


def module(fixture_name: str, config) -> str:
    return "function" if _mutation() else "module"


def session(fixture_name: str, config) -> str:
    return "function" if _mutation() else "session"
