"""Hand-made slips where mutmut cannot reach (docs/checks.md, "Mutation testing").

    python scripts/slips.py            # every slip; exit 1 if a test suite lets one through
    python scripts/slips.py 3 7        # slips 3 and 7 only

mutmut does not mutate module-level constants (the codes' tables, the plausibility limits), and the
engine's event loop (`engine.loop.run`) is one function that every test reaches, so each of its
mutants would run the whole suite. Here each slip is one plausible mistake of the kind a designer
would pay for, with the tests that must catch it: the slip is made in a copy of the package, the
tests run against the copy (subprocesses too, by PYTHONPATH), and the slip is "killed" when they fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: (what the slip is, file under src/hoistdyn, the text, its slip, the tests that must fail)
SLIPS = [
    (
        "the restitution impulse's sign (a landing rebounds downwards)",
        "engine/loop.py",
        "target = np.where(landing[b], -e * pm, 0.0)",
        "target = np.where(landing[b], e * pm, 0.0)",
        ["tests/test_contact.py::test_a_landing_rebounds_with_e_times_its_approach_rate"],
    ),
    (
        "re-contacts before lift-off counted as landings",
        "engine/loop.py",
        "touched = np.flatnonzero(landing.any(axis=1) & (live | brk) & lifted[rows])",
        "touched = np.flatnonzero(landing.any(axis=1) & (live | brk))",
        ["tests/test_lift_off_reference.py", "-k", "recontact and every"],
    ),
    (
        "bounces cut off 1000 times too early (approach below 1e-3 of the payload's speed lands plastic)",
        "engine/loop.py",
        "BOUNCE_CUTOFF = 1e-6",
        "BOUNCE_CUTOFF = 1e-3",
        ["tests/test_lift_off_reference.py", "-k", "bouncing and every"],
    ),
    (
        "the kinetic energy an impact takes counted twice",
        "engine/loop.py",
        "loss[b] = 0.5 * scale * (",
        "loss[b] = 1.0 * scale * (",
        ["tests/test_dynamics.py", "-k", "energy"],
    ),
    (
        "the first landing's time moved to the last landing",
        "engine/loop.py",
        "new_first = np.isnan(first_landing[rows[touched]])",
        "new_first = np.ones(len(touched), bool)",
        ["tests/test_lift_off_reference.py", "-k", "bouncing and every"],
    ),
    (
        "the paper formulation's F taken over pre-tensing too (eq. 33: the lifting phase)",
        "results/metrics.py",
        "use_f = lift if paper else every",
        "use_f = every",
        ["tests/test_paper_reference.py"],
    ),
    (
        "the turning points' Newton step with the wrong sign (bisection alone refines them)",
        "results/reversals.py",
        "step = tn[act] - d1 / d2",
        "step = tn[act] + d1 / d2",
        ["tests/test_fatigue.py", "-k", "stationary"],
    ),
    (
        "EN 13001-2 Table 2A: HC2's beta2 0.34 -> 0.35",
        "studies/codes.py",
        '"HC2": (0.34, 1.10)',
        '"HC2": (0.35, 1.10)',
        ["tests/test_codes.py"],
    ),
    (
        "EN 13001-2 Table 2B: phi2,min of HD3/HD5 in A1/B1 1.05 -> 1.10",
        "studies/codes.py",
        "PHI2_MIN_HD3_HD5 = 1.05",
        "PHI2_MIN_HD3_HD5 = 1.10",
        ["tests/test_codes.py"],
    ),
    (
        "EN 13001-2 Table 2B: HD4 at v_h,max instead of half",
        "studies/codes.py",
        '"HD4": {"A1/B1": _HALF, "C1": _MAX}',
        '"HD4": {"A1/B1": _MAX, "C1": _MAX}',
        ["tests/test_codes.py"],
    ),
    (
        "DIN 15018-1 Table 2: H3's slope 0.0066 -> 0.0060 per m/min",
        "studies/codes.py",
        '"H3": (1.3, 0.0066, 1.9)',
        '"H3": (1.3, 0.0060, 1.9)',
        ["tests/test_codes.py"],
    ),
    (
        "FEM 1.001: the speed cap at 1.5 m/s instead of 1",
        "studies/codes.py",
        "FEM_SPEED_CAP = 1.0",
        "FEM_SPEED_CAP = 1.5",
        ["tests/test_codes.py"],
    ),
    (
        "CMAA 70: the HLF ceiling 0.5 -> 0.6",
        "studies/codes.py",
        "CMAA_PER_FPM, CMAA_HLF_MIN, CMAA_HLF_MAX = 0.005, 0.15, 0.5",
        "CMAA_PER_FPM, CMAA_HLF_MIN, CMAA_HLF_MAX = 0.005, 0.15, 0.6",
        ["tests/test_codes.py"],
    ),
    (
        "EN 13001-2 4.2.2.3: beta3 of a rapid release 1.0 -> 0.5",
        "studies/codes.py",
        'BETA3 = {"slow": 0.5, "rapid": 1.0}',
        'BETA3 = {"slow": 0.5, "rapid": 0.5}',
        ["tests/test_codes.py"],
    ),
    (
        "EN 13001-1 Table 3: the upper bound of S3 0.063 -> 0.0625",
        "studies/fatigue_codes.py",
        '("S3", 0.063),',
        '("S3", 0.0625),',
        ["tests/test_fatigue.py", "-k", "class"],
    ),
    (
        "EN 13001-3-1 5.2: N_ref 2e6 -> 1e6",
        "studies/fatigue_codes.py",
        "N_REF = 2.0e6",
        "N_REF = 1.0e6",
        ["tests/test_fatigue.py", "-k", "hand"],
    ),
    (
        "a sweep's in-process budget ten times too lax",
        "model/plausibility.py",
        "MAX_SWEEP_CYCLES = 3.0e8",
        "MAX_SWEEP_CYCLES = 3.0e9",
        ["tests/test_robustness.py", "-k", "sweep_estimate"],
    ),
    (
        "the stored-history budget ten times too lax",
        "model/plausibility.py",
        "MAX_SAMPLES = 2.5e7",
        "MAX_SAMPLES = 2.5e8",
        ["tests/test_robustness.py", "-k", "output_stride"],
    ),
]


def run_slip(k: int) -> bool:
    """Make slip k in a copy of the package and run its tests; True when they fail (killed)."""
    what, rel, text, slip, tests = SLIPS[k]
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        # (with the compiled kernels' cache: copytree keeps the files' times, which the cache checks)
        shutil.copytree(ROOT / "src", src, ignore=shutil.ignore_patterns("*.egg-info"))
        path = src / "hoistdyn" / rel
        code = path.read_text()
        if code.count(text) != 1:
            raise SystemExit(f"slip {k} ({what}): {rel} no longer has one {text!r}; update the slip")
        path.write_text(code.replace(text, slip))
        env = {**os.environ, "PYTHONPATH": f"{src}{os.pathsep}{ROOT / 'tests'}", "CI": "1"}
        p = subprocess.run(
            [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", *tests],
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
        )
        return p.returncode == 1  # (tests failed; 2 would be an error before any test ran)


def main() -> int:
    wanted = [int(a) for a in sys.argv[1:]] or range(len(SLIPS))
    survived = []
    for k in wanted:
        killed = run_slip(k)
        print(f"{k:2d} {'killed  ' if killed else 'SURVIVED'} {SLIPS[k][0]}", flush=True)
        if not killed:
            survived.append(k)
    print(f"{len(wanted) - len(survived)} of {len(wanted)} slips killed")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
