"""Run mutants of the engine's event loop on random lifts, against the unmutated loop (docs/checks.md).

    python scripts/mutation.py --module loop           # first: mutmut's copy of the tree
    python scripts/mutation_diff.py NAME ...           # each mutant on the same random lifts

A survivor of mutmut passes every test; this looks for a lift that tells it apart: 40 random lifts of
each of three cranes (a light load on ropes with dashpots, a fast hoist landing on rigid supports with
restitution, one landing on a compliant ground), as one batch and seven of them alone. It prints, per
mutant, the first summary quantities that differ (rtol 1e-9), "same" where none does, or "no result"
where the run crashed or outran its time. A lift found so is to become a test; "same" is evidence,
not proof, that the mutant changes nothing a user sees.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import pickle
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
MUTANTS = ROOT / "build" / "mutation" / "loop" / "mutants"
FAMILIES = (
    "light_load_dashpot_pulls_support_off",
    "fast_hoist_plastic_landing",
    "fast_hoist_compliant_landings",
)


def _runs(out: pathlib.Path) -> None:
    """(In mutmut's copy, the mutant switched on) the summaries of every family, pickled to ``out``."""
    import warnings

    sys.path.insert(0, str(MUTANTS / "tests"))
    warnings.simplefilter("ignore")
    import hoistdyn as hd
    from hoistdyn.results.batch import summary_columns
    from test_contact import _random_lifts
    from test_lift_off_reference import CASES

    res = {}
    for family in FAMILIES:
        rng = np.random.default_rng(7)
        cases = _random_lifts(hd.loads_case(CASES[family]), rng, 40, family == "fast_hoist_plastic_landing")
        for key, some in [(family, cases)] + [((family, i), [cases[i]]) for i in range(0, 40, 6)]:
            try:
                res[key] = summary_columns(some)
            except Exception as exc:  # (a mutant may raise anything: that is a difference too)
                res[key] = repr(exc)
    out.write_bytes(pickle.dumps(res))


def _differences(base: dict, mutant: dict) -> list:
    found = []
    for key, b in base.items():
        m = mutant[key]
        if isinstance(b, str) or isinstance(m, str):
            if b != m:
                found.append((key, "raised", str(m)[:80]))
            continue
        (cb, eb), (cm, em) = b, m
        if eb != em:
            found.append((key, "errors", [i for i, (x, y) in enumerate(zip(eb, em)) if x != y][:5]))
            continue
        for k in cb:
            x, y = np.asarray(cb[k], float), np.asarray(cm[k], float)
            bad = ~np.isclose(x, y, rtol=1e-9, atol=0, equal_nan=True).reshape(len(x), -1).all(axis=1)
            if bad.any():
                found.append((key, k, np.flatnonzero(bad)[:5].tolist()))
    return found


def _run(name: str, out: pathlib.Path, timeout: float) -> bool:
    env = {k: v for k, v in os.environ.items() if k != "MUTANT_UNDER_TEST"}
    env |= {"PYTHONPATH": str(MUTANTS / "src"), "HOISTDYN_MUTATION": "1"}
    try:
        done = subprocess.run(
            [sys.executable, __file__, "--child", name or "-", str(out)],
            cwd=MUTANTS,
            env=env,
            capture_output=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return False
    return done.returncode == 0 and out.is_file()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("names", nargs="+", metavar="NAME", help="mutants as `mutmut results` names them")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per mutant's runs")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)  # (NAME OUT: one mutant's runs)
    args = p.parse_args()
    if args.child:
        from mutmut.mutation.trampoline import set_mutant_under_test

        name, out = args.names
        set_mutant_under_test("" if name == "-" else name)
        _runs(pathlib.Path(out))
        return 0
    if not MUTANTS.is_dir():
        sys.exit(f"no {MUTANTS}: run `python scripts/mutation.py --module loop` first")
    with tempfile.TemporaryDirectory() as tmp:
        base_file = pathlib.Path(tmp) / "base.pickle"
        if not _run("", base_file, args.timeout):
            sys.exit("the unmutated runs failed")
        base = pickle.loads(base_file.read_bytes())
        for name in args.names:
            out = pathlib.Path(tmp) / f"{name}.pickle"
            if not _run(name, out, args.timeout):
                print(f"{name}: no result (crashed or outran {args.timeout:g} s)", flush=True)
                continue
            found = _differences(base, pickle.loads(out.read_bytes()))
            print(f"{name}: " + (f"differs: {found[:3]}" if found else "same"), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
