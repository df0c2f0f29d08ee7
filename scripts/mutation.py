"""Mutation testing of the modules that decide the numbers a designer uses (docs/checks.md).

    pip install -e ".[mutation]"
    python scripts/mutation.py                     # every module of MODULES, then the score per module
    python scripts/mutation.py --module metrics    # one module (repeat the flag for more)
    python scripts/mutation.py --again             # only what the last run left alive (after new tests)
    python scripts/mutation.py --again --reached   # the same, leaving what it did not reach for later
    python scripts/mutation.py --verify            # only rerun mutmut's timeouts, one at a time
    python scripts/mutation.py --module metrics --check NAME ...   # rerun these alone, today's tests
    python scripts/mutation.py --report            # the score of the last runs only

mutmut (configured in pyproject.toml, ``[tool.mutmut]``) makes one small change at a time in a copy
of the modules — an operator, a constant, a comparison, an argument — and runs the tests that reach
the changed function; a change no test notices "survives". Not part of CI: it takes about an hour
on two cores per module. Run it before a stop that changes those modules, kill each survivor with a
test, or add it below with the reason it changes nothing a user can see.

Each module runs in its own copy of the tree (``build/mutation/<module>``) with the tests that check
it (:data:`MODULES`): mutmut runs, for each mutant, the selected tests that reach the changed function,
and a module that every lift passes through (the engine, the metrics) would otherwise reach the whole
suite. The other mutmut settings are ``[tool.mutmut]`` of pyproject.toml.

The score is detected / (mutants - equivalent). A mutant is detected when a test fails, or when it
makes a test hang: mutmut's time limit is set from the unmutated tests' durations and is unreliable
on a loaded machine (on design.py 16 of 20 of its timeouts were survivors), so each mutant that
mutmut timed out is rerun alone afterwards, with the tests that reach its function and a limit of
ten times those tests' usual time plus a minute (``build/mutation/<module>/verified.json``); only one
that still runs past it counts as detected ("hangs"), and a timeout not yet verified counts as not
detected.
mutmut cannot see a mutant through a subprocess (the CLI tests run ``python -m hoistdyn.cli``,
which imports the unmutated package) nor mutate module-level constants (the codes' tables, pinned
by hand in tests/test_codes.py and made to slip by scripts/slips.py instead).
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parents[1]
WORK = ROOT / "build" / "mutation"

#: module -> (its source file, the tests that check it: the fastest that an error in it must fail)
MODULES: dict[str, tuple[str, list[str]]] = {
    "codes": ("studies/codes.py", ["tests/test_codes.py", "tests/test_design.py"]),
    "fatigue_codes": ("studies/fatigue_codes.py", ["tests/test_fatigue.py", "tests/test_codes.py"]),
    "plausibility": (
        "model/plausibility.py",
        ["tests/test_robustness.py", "tests/test_case.py", "tests/test_fatigue.py", "tests/test_design.py"],
    ),
    "reversals": ("results/reversals.py", ["tests/test_fatigue.py"]),
    "loop": (
        "engine/loop.py",
        [
            "tests/test_engine_errors.py",
            "tests/test_loop.py",  # (settle() against a brute force, the tie checks' time scale)
            "tests/test_contact.py",
            "tests/test_lift_off_reference.py",
            "tests/test_paper_reference.py",  # (the paper formulation's restart at lift-off)
            "tests/test_dynamics.py::test_energy_balance_with_landings",  # (the impacts' loss)
            # (a batch whose cases change regime at different instants, case by case against each alone)
            "tests/test_results.py::test_the_phi2_read_out_alone_equals_the_full_summary",
        ],
    ),
    "metrics": (
        "results/metrics.py",
        ["tests/test_results.py", "tests/test_paper_reference.py", "tests/test_lift_off_reference.py"],
    ),
    "design": ("studies/design.py", ["tests/test_design.py"]),
    "fatigue": ("studies/fatigue.py", ["tests/test_fatigue.py", "tests/test_fatigue_result.py"]),
    "calibration": ("studies/calibration.py", ["tests/test_calibration.py"]),
}

#: mutmut of this interpreter's environment (the script works without the venv activated)
MUTMUT = [sys.executable, "-m", "mutmut"]

#: the wall-clock limit of a timed-out mutant's rerun alone: this many times its tests' usual time
#: (mutmut's own measure, from its stats run) plus VERIFY_SLACK seconds; past it, the mutant hangs
VERIFY_FACTOR, VERIFY_SLACK = 10.0, 60.0

#: mutants that change nothing observable, with why (names as ``mutmut results`` prints them)
_DTYPE = "np.asarray(speed, float) -> np.asarray(speed[, None]): a float multiply follows"
_L = "hoistdyn.engine.loop.x_"  # (the engine loop's mutants)
_F = "hoistdyn.studies.fatigue.x_"  # (the fatigue study's)
_C = "hoistdyn.studies.calibration.x_"  # (the calibration's)
_STACKLEVEL = (
    "the stack level of a warning: only the source line it is attributed to, not its words or category"
)
_NONE_DUMP = "the case dumped with its None fields: validated again, a None is the field's default"
EQUIVALENT: dict[str, str] = {
    "hoistdyn.studies.codes.x_hoisting_class_of__mutmut_1": "default 'HD1' renamed: every class but "
    "HD3/HD5 takes Table 2A's phi2,min, so an unknown name acts as HD1",
    "hoistdyn.studies.codes.x_hoisting_class_of__mutmut_2": "as _1 ('hd1')",
    "hoistdyn.studies.codes.x_fem_psi__mutmut_7": _DTYPE,
    "hoistdyn.studies.codes.x_fem_psi__mutmut_9": _DTYPE,
    "hoistdyn.studies.codes.x_din_psi__mutmut_5": _DTYPE,
    "hoistdyn.studies.codes.x_din_psi__mutmut_7": _DTYPE,
    "hoistdyn.studies.codes.x_cmaa_factor__mutmut_5": _DTYPE,
    "hoistdyn.studies.codes.x_cmaa_factor__mutmut_7": _DTYPE,
    **{
        f"hoistdyn.studies.fatigue_codes.x_{f}__mutmut_{k}": _DTYPE.replace("speed", "ranges")
        for f in ("stress_history", "miner_damage")
        for k in (3, 5, 8, 10)
    },
    "hoistdyn.studies.fatigue_codes.x_stress_history__mutmut_13": "keep n > 0 -> n >= 0: a range "
    "counted 0 times adds 0 to N_t and to k_m's sum",
    "hoistdyn.model.plausibility.x_after_run__mutmut_24": _DTYPE.replace("speed", "min_rope_force"),
    "hoistdyn.model.plausibility.x_after_run__mutmut_26": _DTYPE.replace("speed", "min_rope_force"),
    "hoistdyn.studies.fatigue_codes.x_limit_stress_range__mutmut_5": 'float("inf") -> float("INF"): '
    "the same number",
    **{
        f"hoistdyn.model.plausibility.x_fatigue_estimate__mutmut_{k}": "the 'no [fatigue] table' branch: "
        "only fatigue_checks calls it, and only with a table"
        for k in (11, 13, 16, 18)
    },
    "hoistdyn.results.reversals.x_sample_times__mutmut_13": "the sampling 25/24 coarser: still 23 "
    "samples per shortest period, so every turning point is bracketed and Newton refines it to the "
    "same roundoff",
    **{
        f"hoistdyn.results.reversals.x_sample_times__mutmut_{k}": "the grid 2 points finer or coarser "
        "(or never under 4 points): each turning point is still bracketed and refined to roundoff"
        for k in (22, 30)
    },
    "hoistdyn.results.reversals.x_sample_times__mutmut_33": "regime changes before 1 s left out of the "
    "grid: a kink inside a sample interval is still bracketed (dM/dt changes sign) and the "
    "safeguarded Newton bisects onto it",
    "hoistdyn.results.reversals.x_sample_times__mutmut_35": "a regime change at the end itself: the "
    "end is a grid point already",
    **{
        f"hoistdyn.results.reversals.x_moment_turning_points__mutmut_{k}": _DTYPE.replace("speed", "x")
        for k in (4, 6)
    },
    **{
        f"hoistdyn.results.reversals.x_moment_turning_points__mutmut_{k}": "the guard for a moment with "
        "fewer than two nonzero slopes: empty slices give the same empty brackets, and no detail inside "
        "the span has a moment that flat"
        for k in (29, 35, 36, 37, 38, 39, 40, 41)
    },
    "hoistdyn.results.reversals.x_sample_times__mutmut_31": "the grid one point finer",
    "hoistdyn.results.reversals.x_sample_times__mutmut_34": "a regime change at t = 0: 0 is a grid "
    "point already",
    "hoistdyn.results.reversals.x_moment_turning_points__mutmut_46": "s[ia] > 0 -> >= 0: ia indexes "
    "nonzero slopes only",
    "hoistdyn.results.reversals.x_moment_turning_points__mutmut_65": "is_max as floats 0/1: compared "
    "with booleans the same",
    "hoistdyn.results.reversals.x_moment_turning_points__mutmut_90": "d1 > 0 -> >= 0: d1 = 0 is the "
    "root itself, where either half is right",
    "hoistdyn.model.plausibility.x_sweep_estimate__mutmut_12": "cycles > budget -> >=: differs only "
    "at exactly 3e8 cycles, a float product no sweep hits",
    **{
        f"hoistdyn.results.reversals.x_moment_turning_points__mutmut_{k}": "np.errstate: it only "
        "silences a warning for d2 = 0 (an exact inflection at a Newton iterate), which no lift hits"
        for k in (106, 107, 108, 109)
    },
    **{
        f"hoistdyn.results.reversals.x_moment_turning_points__mutmut_{k}": "the guard for a moment "
        "without a single turning point between its ends (no lift's is that flat)"
        for k in (149, 154, 155)
    },
    "hoistdyn.model.plausibility.x_fatigue_checks__mutmut_7": "samples > budget -> >=: differs only "
    "at exactly 1e8 samples, a float product no study hits",
    "hoistdyn.model.plausibility.x_fatigue_checks__mutmut_17": "1e6 -> 1000001 in a message that "
    "shows 4 significant digits",
    "hoistdyn.model.plausibility.x_fatigue_checks__mutmut_19": "the upper category limit 1 Pa higher",
    "hoistdyn.studies.codes.x_en13001_phi2__mutmut_1": "default 'HD1' renamed: as hoisting_class_of's",
    "hoistdyn.studies.codes.x_en13001_phi2__mutmut_2": "default 'HD1' renamed: as hoisting_class_of's",
    "hoistdyn.studies.codes.x_en13001_phi2__mutmut_16": _DTYPE,
    "hoistdyn.studies.codes.x_en13001_phi2__mutmut_18": _DTYPE,
    **{
        f"hoistdyn.results.reversals.x_moment_turning_points__mutmut_{k}": "the stop of the Newton "
        "steps once a step is at roundoff: changed (never stop, >=, 1e-15 / scale, a floor of 2), "
        "the steps go on to NEWTON_STEPS and move the root by roundoff only"
        for k in (135, 136, 137, 144)
    },
    **{
        f"hoistdyn.model.plausibility.x_crane_checks__mutmut_{k}": f"{what} -> inclusive: differs only "
        "at exactly the limit, a float quotient or period no case hits (the tests sit 0.1 % and 1 % "
        "either side)"
        for k, what in (
            (6, "deflection > span/10"),
            (9, "deflection > span/100"),
            (21, "duration < slowest period"),
            (29, "f1 < 0.1 Hz"),
        )
    },
    **{f"hoistdyn.model.plausibility.x_warn__mutmut_{k}": _STACKLEVEL for k in (6, 7)},
    **{
        f"hoistdyn.model.plausibility.x_budget_checks__mutmut_{k}": f"{what} -> inclusive: differs only "
        "at exactly the limit, a float product no case hits"
        for k, what in (
            (11, "cycles > MAX_CYCLES"),
            (14, "lift-off estimate > 10 durations"),
            (33, "RK4 steps > budget"),
        )
    },
    **{
        f"hoistdyn.model.plausibility.x_crane_checks__mutmut_{k}": f"{what} -> inclusive: differs only "
        "at exactly the limit, a float no case hits (the tests sit 0.02 % to 1 % either side)"
        for k, what in (
            (36, "f1 > 1 kHz"),
            (51, "MIN_FIBRE <= fibre"),
            (52, "fibre <= MAX_FIBRE"),
            (64, "payload over 100 girder masses"),
            (89, "rope diameter > 0.2 m"),
            (95, "rope stretch > 5 % of its length"),
        )
    },
    **{
        f"hoistdyn.results.reversals.x_moment_turning_points__mutmut_{k}": "'if sel.any() else []' "
        "-> always the selection: an empty mask selects an empty array, the same as []"
        for k in (186, 192)
    },
    **{
        f"hoistdyn.studies.design.x_{f}__mutmut_{k}": f"{what} -> strict: differs only when the simulated "
        "value equals its limit exactly, a float no case hits"
        for f, k, what in (("_check", 13, "simulated <= limit"), ("_phi3_checks", 24, "phi3 >= the code's"))
    },
    "hoistdyn.studies.design.x_design__mutmut_207": "the checks' placeholder [] -> None: _checks(result) "
    "replaces it on the next line",
    "hoistdyn.studies.design.x_design__mutmut_33": "the budget check of cases[1] skipped: it is the first "
    "class's C1 profile, which lifts off at v_h,max, no later than cases[0] (the same class's A1/B1 at a "
    "speed no higher), so it cannot exceed the budget alone",
    **{
        f"hoistdyn.studies.design.x_design__mutmut_{k}": "the Monte Carlo's read-out selection 'phi2' "
        "changed or dropped: every read-out is computed instead, the same phi2 (the two paths agree to "
        "4e-16), only slower"
        for k in (154, 161, 162, 163)
    },
    "hoistdyn.studies.design.x_design__mutmut_171": _DTYPE.replace("speed", "phi2"),
    **{
        f"hoistdyn.studies.design.x_whole_profile__mutmut_{k}": "the lift-off speed's fallback when a "
        "[hoist] table has a creep but no creep_speed: drive_profile, which makes every table here, "
        "gives a creep_speed with every creep (a dead default, to go when design.py next changes)"
        for k in (4, 6, 8)
    },
    "hoistdyn.studies.design.x_profile_case__mutmut_3": "model_dump(exclude_none=False): the None fields "
    "validate back to None, the same case",
    **{
        f"hoistdyn.studies.design.x__design_deflection__mutmut_{k}": f"the deflection grid {what}: the same "
        "peak to 3e-7 (the test allows 1e-6 for a peak between grid points)"
        for k, what in ((13, "from 1 m instead of 0"), (14, "one point finer"))
    },
    "hoistdyn.results.metrics.xǁ_Peakǁ__init____mutmut_10": "a peak's time array of None: every "
    "summary column is made float at the end, which turns a None into the same NaN",
    "hoistdyn.results.metrics.xǁ_Peakǁmerge__mutmut_2": "value > best -> >=: a tie takes the later "
    "segment's instant, which ties only where two segments meet (the same instant) or at -inf (a "
    "read-out that does not count, whose time is not reported)",
    **{
        f"hoistdyn.results.metrics.x__field_x__mutmut_{k}": "the girder field search's first x lines "
        "a few more or fewer: it bounds and refines every interval between its lines, so the peak is "
        "the same to its tolerance"
        for k in (10, 11, 16, 17, 18, 19, 20)
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "the default 'all' renamed: every "
        "value but 'phi2' reads the whole summary"
        for k in (1, 2)
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "moment_field without the girder's "
        "mode shapes: it computes the same shapes itself (they are passed to save that)"
        for k in (139, 142)
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "the branch for a run without "
        "release times: engine/loop.py, which makes every run, always gives them (NaN: no release); "
        "a dead branch, to go when metrics.py next changes"
        for k in (149, 151, 152, 153, 154)
    },
    "hoistdyn.results.metrics.x_summary_columns__mutmut_190": "coordinate(n + 1, 0, 1.0) -> without "
    "the 1.0: its default scale",
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "the all-regimes mask as float ones "
        "instead of booleans: used only as a truth value"
        for k in (197, 199)
    },
    "hoistdyn.results.metrics.x_summary_columns__mutmut_204": "F1 + F2 searched in the lifting regimes "
    "only in the consistent form too: before lift-off the hoist load stays below m g, after it it "
    "reaches m g at least, so the peak is the same",
    "hoistdyn.results.metrics.x_summary_columns__mutmut_269": "the mark of a read-out left out, -1 -> "
    "-2: the search leaves out every negative group",
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "the girder field searches without "
        "their groups: each segment is certified on its own, the same maxima with more work"
        for k in (277, 285, 297, 305)
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": f"the instant of {what}: the summary "
        "reports no such time"
        for k, what in (
            *((k, "a carriage's largest displacement") for k in (330, 331, 332, 333, 337, 344)),
            (395, "a support's largest reaction"),
            (406, "a support's largest reaction"),
            (420, "the payload's extreme rate or angle"),
            (427, "the payload's extreme rate or angle"),
            (428, "the payload's extreme rate or angle"),
            (429, "the payload's extreme rate or angle"),
            (446, "the least hoist load after a release"),
            (454, "the least hoist load after a release"),
            (455, "the least hoist load after a release"),
            (458, "the payload's lowest place after lift-off"),
            (466, "the payload's lowest place after lift-off"),
        )
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "the instant or place of the largest "
        "deflection with the self-weight: the summary reports only its value"
        for k in (485, 486, 489, 490, 494)
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": f"{what}: a rope that went slack "
        "after lift-off (first_slack finite) has its least force floored to exactly 0"
        for k, what in (
            (717, "tension_only & rope_min <= 0 | slack for &"),
            (720, "rope_min <= 1 N for <= 0"),
        )
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "astype(None) for astype(float): "
        "NumPy's default dtype is float64"
        for k in (726, 770, 775)
    },
    "hoistdyn.results.metrics.x_summary_columns__mutmut_806": "None for NaN into a float array: NumPy "
    "stores NaN",
    "hoistdyn.results.metrics.x_summary_columns__mutmut_436": "a rope's first slack instant reset to "
    "NaN in the segments before lift-off: it is NaN there anyway (only lifting segments set it, and "
    "they all come after a case's segments on the ground)",
    "hoistdyn.results.metrics.x__phi2_columns__mutmut_68": "a failed case's None instead of NaN: the "
    "batch makes every column float as it assembles them (results/batch.py), None becoming NaN",
    "hoistdyn.results.metrics.x__phi2_columns__mutmut_25": "the mark of a regime left out, -1 -> -2: "
    "the search leaves out every negative group",
    **{
        f"hoistdyn.results.metrics.x__phi2_columns__mutmut_{k}": "the phi2 peak's instant: the phi2 "
        "read-out reports no time"
        for k in (45, 50)
    },
    **{
        f"hoistdyn.results.metrics.x__phi2_columns__mutmut_{k}": "np.asarray(v, float) -> "
        "np.asarray(v[, None]): the three columns are float arrays already"
        for k in (73, 75)
    },
    # -- engine/loop.py ---------------------------------------------------------------------------
    **{
        f"{_L}initial_regime__mutmut_{k}": "the ropes' state at t = 0 changed, or a sixth column: the "
        "ropes are tied at t = 0, and settle() chooses their state from their event functions (one "
        "candidate is consistent at a state at rest)"
        for k in (18, 19, 20, 21)
    },
    f"{_L}initial_regime__mutmut_16": "r[:, 1:4] = True: column 3 is set True on the next line anyway",
    **{
        f"{_L}run__mutmut_{k}": "releases[:, 1] (the mass after the release) for releases[:, 0] (its "
        "delay): both are NaN or both are set (results/batch.py _releases)"
        for k in (16, 167)
    },
    **{
        f"{_L}run__mutmut_{k}": "np.zeros(B, int) / np.asarray(x, float) without its dtype: "
        "float counters and float inputs give the same numbers (the JSON row makes counts int)"
        for k in (19, 21, 59, 61, 69, 71, 86, 88, 91, 93, 97, 99, 102, 104, 262, 264)
    },
    f"{_L}initial_regime__mutmut_20": "r[:, 3:6]: the regime has five columns",
    f"{_L}run__mutmut_153": "supports tied at t = 0 on every ground: a compliant support at t = 0 is "
    "compressed by its share (delta0 > 0), so settle() keeps it closed; the release model has none",
    **{
        f"{_L}run__mutmut_{k}": "reg[:, 2:3] for reg[:, 1:3] at t = 0: both supports are closed then"
        for k in (154, 184)
    },
    f"{_L}run__mutmut_218": "a drive without a creep until lift-off given a creep end at t = 0: its "
    "pieces and speed do not depend on it (model/drive.py)",
    **{
        f"{_L}run__mutmut_{k}": "the ropes not re-tied after the dashpots lift the load at t = 0: the "
        "ropes that lifted it are taut, and the drive's next speed (the end of a creep) is faster, "
        "so they stay taut (test_a_creep_until_lift_off_ends_at_once_when_the_dashpots_lift_the_load_at_t_0)"
        for k in (235, 236, 238)
    },
    f"{_L}impact_velocities__mutmut_22": "inv = 2 / m: W doubles, the impulses halve, the rates change "
    "by the same M^-1 G^T lambda",
    f"{_L}impact_velocities__mutmut_40": "a standing support's target 1 instead of 0: its rate is 0 to "
    "roundoff, below the plastic cut-off, which sets the target to 0 on the next line",
    **{
        f"{_L}impact_velocities__mutmut_{k}": "a comparison made strict, or not, at an exact float"
        for k in (49, 84, 93, 95, 115)
    },
    f"{_L}impact_velocities__mutmut_61": "2 << n subsets for 1 << n: the larger k repeat the same "
    "subsets after the solution is found",
    **{
        f"{_L}impact_velocities__mutmut_{k}": "negative impulses accepted: with two supports the "
        "subsets are tried smallest first, and a single landing support's impulse is > 0, a standing "
        "one's 0; a pair is tried last, only when no single one solves the law, so its impulses are >= 0"
        for k in (85, 87)
    },
    **{
        f"{_L}impact_velocities__mutmut_{k}": "the fallback when no set of supports solves the law: "
        "unreachable (the law's complementarity problem with W positive definite always has a solution)"
        for k in (108, 109, 110)
    },
    **{
        f"{_L}run__mutmut_{k}": "break for continue in the round over the regime groups: the groups left "
        "are taken through the same regime in the next round (their state has not moved)"
        for k in (340, 465, 566)
    },
    **{
        f"{_L}run__mutmut_{k}": "a slice 3:6 for 3:5: the regime has five columns"
        for k in (148, 237, 480, 492, 549, 551, 597, 600, 653, 680, 683)
    },
    f"{_L}run__mutmut_702": "None for NaN into a float array (a support's opening time): NumPy stores NaN",
    f"{_L}run__mutmut_738": "the end time of every case its time at the loop's end: a lifted case's "
    "loop ends at its t_end",
    f"{_L}settle__mutmut_45": "a violation weighted 17 for 16: any weight above 5 (the most elements a "
    "candidate can differ in) ranks a violation above every distance",
    f"{_L}settle__mutmut_65": "rows whose natural candidate is consistent (score 0) scored again: no "
    "candidate scores below 0, and a tie keeps the first",
    f"{_L}settle__mutmut_66": "score > 1 for > 0: the natural candidate's score is 16 times its "
    "violations (its distance is 0), so never 1",
    **{
        f"{_L}violations__mutmut_{k}": "the violation counts as floats (no dtype): they compare and "
        "weigh the same"
        for k in (5, 7, 33, 35)
    },
    f"{_L}violations__mutmut_18": "one Taylor order more in the series than the signs read: unused",
    **{
        f"{_L}settle__mutmut_{k}": "the candidates' systems without ``lifted``: it selects the paper "
        "formulation's lifting equations, whose release model after lift-off has no event left to check "
        "(linear ropes, the hold gone; the formulation has no supports)"
        for k in (31, 34)
    },
    f"{_L}settle__mutmut_101": "candidates that share an element with the natural one (== for !=): "
    "it leaves out only one that differs from it in all five elements, i.e. every element tied and "
    "none switched, which no ground model ties (the supports' models have no hold, the release "
    "model no supports)",
    f"{_L}run__mutmut_452": "a group's any() for the case's own in live: live is read only as live | "
    "brk, and a case not done that no event ended is a breakpoint (brk) anyway",
    f"{_L}run__mutmut_450": "~done | fired for ~done & fired: a case not done that no event ended is a "
    "drive breakpoint or a release (brk) anyway, and a done case's new regime is never used",
    f"{_L}run__mutmut_474": "= for |= over the events: each element has one event function in a regime",
    f"{_L}run__mutmut_286": "the damped and undamped groups' labels swapped: the label only keeps them "
    "apart, each is still solved as its own group",
    **{f"{_L}run__mutmut_{k}": "a comparison made strict, or not, at an exact float" for k in (397, 406)},
    # the fatigue study (studies/fatigue.py)
    **{
        f"{_F}{f}__mutmut_{k}": _DTYPE.replace("speed", what)
        for f, k, what in (
            ("count_cycles", 10, "cycles"),
            ("count_cycles", 12, "cycles"),
            ("_histories", 8, "moduli"),
            ("_histories", 10, "moduli"),
        )
    },
    f"{_F}count_cycles__mutmut_16": "reshape(-2, 3) for reshape(-1, 3): NumPy takes any negative "
    "size as the one to infer",
    f"{_F}lift_cases__mutmut_5": _NONE_DUMP,
    f"{_F}_lift_damage__mutmut_2": "the sum over no cycles taken anyway: an empty sum is 0.0",
    f"{_F}_truncated__mutmut_3": "a turning point exactly at the cut kept: the history then repeats "
    "its value there, which adds no cycle",
    f"{_F}_follow__mutmut_78": "the tail share compared with >= at exactly 1 %: a float no lift hits",
    **{
        f"{_F}_follow__mutmut_{k}": "the number of threads that count the lifts: the counts are "
        "independent, the same with any number"
        for k in (83, 88, 89)
    },
    **{f"{_F}fatigue__mutmut_{k}": _STACKLEVEL for k in (166, 167)},
    # the calibration (studies/calibration.py)
    f"{_C}_windows__mutmut_12": "searchsorted's side left for right: differs only where a window's end "
    "is exactly a record instant, a float sum no record hits",
    f"{_C}_windows__mutmut_24": "a window as long as the last kept again: the same rows fitted twice, "
    "the second from the first's optimum",
    f"{_C}_slowest_period__mutmut_4": "the frequencies of every case of the segment, not its row: the "
    "calibration reads it off a run of one case",
    **{
        f"{_C}_covariance__mutmut_{k}": what
        for k, what in (
            (5, "svd(full_matrices=None): falsy, as False"),
            (7, "svd(J) with full_matrices=True: the same S and Vt for J with more rows than columns"),
            (8, "as _7"),
            (11, "the guard for an empty or zero J taken always: a zero J's S <= 0 is all True anyway"),
            (12, "S < S[0] 1e-10 for <=: differs only at exactly the limit"),
            (15, "as _11"),
            (17, "as _11"),
            (31, "the guard of blind directions taken always: Vt[all False] selects nothing, any() is False"),
            (34, "|Vt| >= 1e-6 for >: differs only at exactly the limit"),
            (41, "None for NaN into a float array: NumPy stores NaN"),
            (47, "np.errstate(invalid=None): only a warning, not a number"),
            (72, "as _47"),
            (73, "as _47"),
            (74, "as _47"),
            (75, "as _47"),
            (42, "as _41"),
            (43, "as _41"),
        )
    },
    **{
        f"hoistdyn.studies.calibration.xǁ_Modelǁtrajectories__mutmut_{k}": "the run's duration after "
        "lift-off changed by its margin (shorter by 1e-3 s or a row, or longer): it is the record's span "
        "after lift-off, so the run "
        "outlasts the record by the lift-off time (0.1-0.3 s) anyway"
        for k in (8, 11, 18, 19, 24, 25, 26)
    },
    "hoistdyn.studies.calibration.xǁ_Modelǁ__init____mutmut_4": _NONE_DUMP,
    **{
        f"{_C}_jacobian_points__mutmut_{k}": "a step that lands exactly on a bound taken as past it (or "
        "not): a float sum no fit hits"
        for k in (18, 20)
    },
    f"{_C}_schema_bounds__mutmut_29": "the limits inside Optional[...] replacing the field's own instead "
    "of adding to them: no field of the schema has limits in both places",
    f"{_C}_parameter__mutmut_55": "isfinite(upper + lower) for (upper - lower): infinite either way "
    "where a side is (inf - inf is NaN, not finite, as well)",
    f"{_C}_sensitivities__mutmut_21": "a Jacobian column of width 1 skipped: the width is two difference "
    "steps of 1e-5 or one",
    f"{_C}_identifiability__mutmut_31": "a pair with one parameter of no effect kept: its |cos| is NaN "
    "(a zero column), which is never above the limit",
    f"{_C}_correlations_with__mutmut_53": "_covariance's s2 = 2 for 1: the correlation comes from "
    "(J^T J)^-1 alone, s2 scales only the covariance, not used here",
    f"{_C}parse_fit__mutmut_9": "rpartition for partition: they split a bound with one colon alike, "
    "and one with two colons fails to be read as numbers either way",
    f"{_C}calibrate__mutmut_101": "a record that ends exactly at the start case's lift-off refused: "
    "a float equality no record hits",
    **{
        f"{_C}calibrate__mutmut_{k}": "1/3 <= s2 or s2 <= 3 for <: differs only at exactly the limit "
        "(tested 1e-4 either side)"
        for k in (298, 299)
    },
    f"{_C}calibrate__mutmut_327": "not success and status == 0 for or: trf's status is 0 (the "
    "evaluations spent, not success) or 1-4 (success); the -1 of bad input is MINPACK's (method lm)",
    **{
        f"{_C}calibrate__mutmut_{k}": _STACKLEVEL
        + " (tested outside mutmut, which calls through a trampoline)"
        for k in (339, 340)
    },
    f"{_C}calibrate__mutmut_138": "a failed trial point's residuals 1000001 for 1e6: a cost the trust "
    "region steps back from either way",
    f"{_C}calibrate__mutmut_161": "reshape(-2, p) for (-1, p): NumPy takes any negative size as the "
    "one to infer",
    **{
        f"{_F}_matrix__mutmut_{k}": "the single mean's test (or its edges) read at another index: "
        "the 21 edges of linspace(a, a) are all a, and a spread mean's first and last differ anyway"
        for k in (36, 37, 39, 42)
    },
    f"{_F}_detail__mutmut_151": "the proof's Δσ̂ <= Δσ_Rd made strict: differs only at a utilisation of "
    "exactly 1",
}
#: not killed, and not equivalent: each weakens a safeguard that no test needs (the bisection's
#: side and bracket are tested by test_a_turn_sharper_than_a_sample_is_found_by_the_safeguard)
SAFEGUARDS: dict[str, str] = {
    "hoistdyn.results.metrics.x_summary_columns__mutmut_565": "the floor of a rope's largest force "
    "against roundoff below 0 raised to 1 N: differs only for a rope that never carries 1 N in a lift",
    **{
        f"{_L}run__mutmut_{k}": "the count of regimes of zero length in a row: no tested lift has one "
        "(settle() decides a tie by the next derivative); the guard itself is tested at its limit -1 "
        "(test_the_guard_on_regimes_of_zero_length)"
        for k in (361, 362, 367, 368, 374, 375, 376, 377, 442)
    },
    **{
        f"{_L}run__mutmut_{k}": "the tolerance within which two events fire at once, looser or tighter: "
        "an event fired too early is undone by settle() (its function is not at 0)"
        for k in (387, 388, 389, 394)
    },
    **{
        f"{_L}run__mutmut_{k}": "the tolerance of the end of the simulated time, 1e-12 of it: the last "
        "regime ends there to roundoff"
        for k in (408, 414)
    },
    "hoistdyn.results.reversals.x_moment_turning_points__mutmut_44": "a bracket one sample wider",
    **{
        f"hoistdyn.results.metrics.x__field_x__mutmut_{k}": f"the girder field search's first x lines "
        f"over {what} only (with the carriages): a peak in the part left out would be missed; the "
        "deflection and the moment peak between the loads or near mid-span, inside on every tested girder"
        for k, what in ((8, "[17 m, span]"), (9, "[0, 17 m]"))
    },
    **{
        f"hoistdyn.results.metrics.x_summary_columns__mutmut_{k}": "the girder field searches without "
        "the carriages as kinks: their interval bounds take the field as smooth there, where its "
        "x-derivative jumps; no tested girder's peak is missed for it"
        for k in (146, 278, 286, 298, 306)
    },
    **{
        f"{_F}lift_cases__mutmut_{k}": "the spectrum entry named in the error of a lift type that is "
        "not a valid case: unreachable, the [fatigue] table's validation refuses every such entry first"
        for k in (62, 63, 64, 65, 66, 67)
    },
    **{
        f"{_C}_parameter__mutmut_{k}": "the lower bound 0 of a size the schema leaves unbounded: every "
        "field a fit can name has a lower limit in the schema (0), so the branch is not reached"
        for k in (26, 27, 29, 30, 31, 32)
    },
    "hoistdyn.studies.calibration.xǁ_Modelǁtrajectories__mutmut_59": "why a run the engine could not "
    "carry through, dropped: a start's validation and work budget refuse every such case first (the "
    "invalid case's why is tested)",
    f"{_C}_parameter__mutmut_73": "a start on its upper bound without a lower one: no field a fit can "
    "name lacks a lower limit, and the time offset has no upper one",
    **{
        f"{_C}_sensitivities__mutmut_{k}": f"{what}: only a run of the Jacobian that fails, or a "
        "parameter whose bounds lie closer than two difference steps, reaches it (the fit's own "
        "failure is tested, test_a_jacobian_run_that_cannot_be_made_names_the_parameter_to_bound)"
        for k, what in (
            (1, "the candidate channels' sensitivities strict (a failed run raises)"),
            (19, "a column of width 0 divided by"),
            (22, "the columns after a failed or zero-width one left zero"),
        )
    },
    **{
        f"{_C}_slowest_period__mutmut_{k}": f"{what}: no tested lift has a regime whose lowest mode is "
        "at rest or below 1 rad/s (the fit's windows are a route to the optimum, not the optimum)"
        for k, what in (
            (6, "a zero frequency (a payload in free flight on slack ropes) kept"),
            (7, "frequencies below 1 rad/s left out"),
            (9, "the fallback for a lift whose every regime has no frequency taken never"),
            (14, "as _9, with no fallback"),
        )
    },
    f"{_F}_lift_damage__mutmut_9": "a lift without cycles at a detail given a damage of 1: no detail "
    "strictly inside the span has one (the moment is not 0 there)",
    f"{_F}_detail__mutmut_144": "the limit range of a detail without cycles (infinite) kept: as "
    "_lift_damage_9, no detail inside the span has none",
    f"{_F}_follow__mutmut_45": "the stress at the cut of the half-length history 1e4 times too small: "
    "the cut is followed by the set-down to 0, so the count differs by one small reversal at most, "
    "far from the 1 % the criterion tests (0.3 % and 2.5 % in the tested lift)",
}

#: not killed, and not equivalent: the engine loop's mutants that no test lift tells apart, nor any of
#: the 120 random lifts of scripts/mutation_diff.py (as a batch and alone), with what each changes and
#: the lift that would show it; the score counts them as not detected
_RETIED = (
    "an element tied although its own event did not fire ({}): settle() re-decides it from the state "
    "and keeps its regime wherever the switched one violates, which fails only for an element whose "
    "switched regime is consistent too (a slack rope with a dashpot within c s'/k of its slack length, "
    "ks < 0 < ks + cs', at another element's event)"
)
_NOT_RETIED = (
    "an element not tied where its rate jumps ({}): it keeps its regime, which differs only where it "
    "must switch at that very instant (a slack damped rope that the jump makes taut at once, a taut "
    "one it makes slack)"
)
UNSEEN: dict[str, str] = {
    f"{_L}run__mutmut_456": _RETIED.format("the ropes of every case of the round, and done cases moved"),
    f"{_L}run__mutmut_457": _RETIED.format("the ropes of every case of the round"),
    f"{_L}run__mutmut_522": _RETIED.format("every moving case treated as hit by an impact"),
    f"{_L}run__mutmut_523": _RETIED.format("every case of a group with an impact treated as hit"),
    f"{_L}run__mutmut_546": _RETIED.format("after an impact, the ropes as their regime says"),
    f"{_L}run__mutmut_645": _RETIED.format("at a creep's end, the supports that did not open now"),
    f"{_L}run__mutmut_479": _NOT_RETIED.format("rope 1 at a drive breakpoint"),
    f"{_L}run__mutmut_544": _NOT_RETIED.format("a closed support a after an impact, tied by b's state"),
    f"{_L}run__mutmut_547": _NOT_RETIED.format("the taut ropes after an impact"),
    f"{_L}run__mutmut_550": _NOT_RETIED.format("rope 1 after an impact, tied by rope 2's state"),
    f"{_L}run__mutmut_651": _NOT_RETIED.format("the ropes at a creep's end (None)"),
    f"{_L}run__mutmut_652": _NOT_RETIED.format("rope 1 at a creep's end"),
    f"{_L}run__mutmut_654": _NOT_RETIED.format("the ropes at a creep's end"),
    f"{_L}run__mutmut_649": _NOT_RETIED.format("at a creep's end, support a tied by b's new state"),
    **{
        f"{_L}run__mutmut_{k}": "the count of ropes that go slack when a creep until lift-off ends: a "
        "step up to the rated speed (the case requires creep_speed < speed) only adds pull, so none goes "
        "slack there in any lift seen; it counts wrong only for a rope slackened by the step"
        for k in (673, 675, 677, 679, 682)
    },
    f"{_L}run__mutmut_672": "the slack events counted when a creep until lift-off ends replacing the "
    "count so far: differs only for such a lift whose ropes went slack before lift-off, none seen",
    f"{_L}violations__mutmut_46": "an element whose event function is 0 to every order the tie check "
    "reads counted as a violation: no lift's state has one (the drive moves from t = 0, so every tie "
    "has a derivative of some order that is not 0)",
    f"{_L}run__mutmut_556": "a standing support that the impulse does not pull off opened and one it "
    "pulls off kept closed: settle() closes the first again (it is tied), and the second differs only "
    "where an impulse pulls a standing support off, none seen",
    f"{_L}run__mutmut_557": _RETIED.format("after an impact, every support that does not part, open ones"),
}


def _environment() -> dict[str, str]:
    """The tests' environment: the hypothesis tests draw the same examples for every mutant (CI=1),
    every test makes its own fixtures (tests/shared.py: mutmut credits a shared fixture's work to
    the first test that uses it, and would run no other against a mutant), and the independent
    lift-off reference, which no mutant can change, is computed once."""
    cache = str(WORK / "reference-cache")
    return {**os.environ, "CI": "1", "HOISTDYN_MUTATION": "1", "HOISTDYN_REFERENCE_CACHE": cache}


def prepare(module: str) -> pathlib.Path:
    """The module's copy of the tree, its pyproject.toml saying what to mutate and which tests to run."""
    source, tests = MODULES[module]
    work = WORK / module
    work.mkdir(parents=True, exist_ok=True)
    skip = shutil.ignore_patterns("__pycache__", ".hypothesis", "*.egg-info")
    for tree in ("src", "tests", "docs"):  # (tests read the docs' tables)
        # (copy2 keeps the times: mutmut keeps the results of a file that did not change)
        shutil.copytree(ROOT / tree, work / tree, ignore=skip, dirs_exist_ok=True, copy_function=shutil.copy2)
    text = (ROOT / "pyproject.toml").read_text()
    config = tomllib.loads(text)["tool"]["mutmut"]
    config |= {
        "only_mutate": [f"src/hoistdyn/{source}"],
        "pytest_add_cli_args_test_selection": tests,
        "also_copy": ["docs"],
    }
    # (JSON's strings and arrays are TOML's)
    section = "[tool.mutmut]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in config.items())
    text = re.sub(r"^\[tool\.mutmut\]\n(?:(?!^\[).*\n?)*", lambda _: section, text, flags=re.M)
    (work / "pyproject.toml").write_text(text)
    return work


def statuses(module: str) -> dict[str, str]:
    """Each mutant's status: ``mutmut results --all true`` in the module's copy, its timeouts as rerun."""
    work = WORK / module
    if not (work / "mutants").is_dir():
        return {}
    out = subprocess.run(
        [*MUTMUT, "results", "--all", "true"], capture_output=True, text=True, check=True, cwd=work
    ).stdout
    mine = module_of_file(module)
    found = dict(re.findall(r"^\s*(\S+__mutmut_\d+): (.+)$", out, flags=re.M))
    # mutmut run with names forgets the results of every other mutant of the file (mutmut 3.10):
    # the ledger keeps each result while its function's source is the same
    meta = json.loads((work / "mutants" / "src" / "hoistdyn" / f"{MODULES[module][0]}.meta").read_text())
    hashes = meta["hash_by_function_name"]
    path = work / "ledger.json"
    ledger = json.loads(path.read_text()) if path.is_file() else {}
    for name, s in found.items():
        source = hashes.get(name.rsplit(".", 1)[-1].rsplit("__mutmut_", 1)[0])
        kept = ledger.get(name)
        if s != "not checked" or kept is None or kept[1] != source:
            ledger[name] = [s, source]
    path.write_text(json.dumps(ledger, indent=1, sort_keys=True))
    found = {name: ledger[name][0] for name in found}
    verified = _verified(module)
    return {
        name: verified.get(name, s) if s in ("timeout", "survived", "not checked") else s
        for name, s in found.items()
        if module_of(name) == mine
    }


def _verified(module: str) -> dict[str, str]:
    path = WORK / module / "verified.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def verify(module: str, children: int, names: list[str] | None = None, part: list[str] | None = None) -> None:
    """Rerun each of mutmut's timeouts (or ``names``, with today's tests) alone with the tests that
    reach its function (VERIFY_FACTOR); a survivor killed so keeps that while its function's source
    is unchanged (the tests only ever get stricter). ``part``: the names' tests, a part of the
    module's selection (one that passes them is not recorded: only the whole selection can pass it)."""
    work = WORK / module
    if names is None:
        todo = [k for k, s in statuses(module).items() if s == "timeout" and k not in EQUIVALENT]
    else:
        todo = names
    if not todo:
        return
    if names is not None:  # (today's tests, and the docs' tables they read, in the copy mutmut made)
        skip = shutil.ignore_patterns("__pycache__", ".hypothesis")
        for tree in ("tests", "docs"):
            shutil.copytree(ROOT / tree, work / "mutants" / tree, ignore=skip, dirs_exist_ok=True)
    stats = json.loads((work / "mutants" / "mutmut-stats.json").read_text())
    reach, usual = stats["tests_by_mangled_function_name"], stats["duration_by_test"]
    args = tomllib.loads((work / "pyproject.toml").read_text())["tool"]["mutmut"]["pytest_add_cli_args"]
    env = {**_environment(), "PYTHONPATH": "src"}

    def rerun(name: str) -> str:
        # (named: the module's whole selection, for mutmut's map of the tests that reach a
        # function knows only the tests of its own run)
        tests = (
            (part or MODULES[module][1])
            if names is not None
            else sorted(reach.get(name.rsplit("__mutmut_", 1)[0], ()))
        )
        run = [sys.executable, "-m", "pytest", "-x", "-q", *args, *tests]
        # (a test's id, or every test of a file)
        usual_time = sum(v for t, v in usual.items() if t in tests or t.split("::")[0] in tests)
        limit = VERIFY_SLACK + VERIFY_FACTOR * usual_time
        try:
            done = subprocess.run(
                run,
                cwd=work / "mutants",
                env={**env, "MUTANT_UNDER_TEST": name},
                capture_output=True,
                timeout=limit,
            )
        except subprocess.TimeoutExpired:
            return "hangs"
        # (-9: the kernel's out-of-memory killer stopped it, as on a lift case whose payload has
        # 1e-8 of its rotary inertia: its samples outgrow 24 GB)
        return {0: "survived", 1: "killed", -9: "crashes"}.get(
            done.returncode, f"pytest exit {done.returncode}"
        )

    verified = _verified(module)
    with concurrent.futures.ThreadPoolExecutor(children) as pool:
        for name, s in zip(todo, pool.map(rerun, todo)):
            print(f"  {name}: rerun alone: {s}" + (" (by a part of the tests)" if part else ""), flush=True)
            if part and s == "survived":
                continue
            verified[name] = s
            # (after each: a run stopped early keeps what it verified)
            (work / "verified.json").write_text(json.dumps(verified, indent=1, sort_keys=True))


def module_of_file(module: str) -> str:
    return "hoistdyn." + MODULES[module][0].removesuffix(".py").replace("/", ".")


def module_of(name: str) -> str:
    return re.sub(r"\.x[_ǁ].*$", "", name)


_DETECTED = ("killed", "hangs", "crashes")


def _score(c: collections.Counter) -> float:
    """Detected over the mutants checked and not equivalent (a run stopped early scores what it reached)."""
    return sum(c[k] for k in _DETECTED) / max(sum(c.values()) - c["equivalent"] - c["not checked"], 1)


def report(status: dict[str, str]) -> int:
    """Print the table per module and the survivors; return the number of unexplained survivors."""
    per = collections.defaultdict(collections.Counter)
    for name, s in status.items():
        per[module_of(name)]["equivalent" if name in EQUIVALENT else s] += 1
    cols = ["killed", "hangs", "crashes", "timeout", "survived", "no tests", "equivalent", "not checked"]
    print(f"{'module':32s} {'mutants':>7s} " + " ".join(f"{c:>11s}" for c in cols) + "   score")
    total = collections.Counter()
    for mod in sorted(per):
        c = per[mod]
        total.update(c)
        print(
            f"{mod:32s} {sum(c.values()):7d} "
            + " ".join(f"{c[k]:11d}" for k in cols)
            + f"   {_score(c):6.1%}"
        )
    print(f"{'all':32s} {sum(total.values()):7d} " + " ".join(f"{total[k]:11d}" for k in cols), end="")
    print(f"   {_score(total):6.1%}")
    # (a timeout not yet rerun alone is not a detection: --verify decides it)
    left = [
        k
        for k, s in status.items()
        if s not in _DETECTED + ("not checked",) and k not in EQUIVALENT | SAFEGUARDS | UNSEEN
    ]
    for why, listed in (
        ("safeguards no tested lift needs", SAFEGUARDS),
        ("no test lift nor random lift tells them apart", UNSEEN),
    ):
        alive = [k for k in listed if status.get(k) not in (None, *_DETECTED)]
        if alive:
            print(f"\nnot killed, explained ({why}):")
            for k in alive:
                print(f"  {k}: {listed[k]}")
    if left:
        print("\nnot killed and not explained (mutmut show NAME):")
        for k in left:
            print(f"  {k}: {status[k]}")
    return len(left)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--report", action="store_true", help="only the score of the last runs")
    p.add_argument("--module", action="append", choices=sorted(MODULES), help="(default: all)")
    p.add_argument(
        "--again",
        action="store_true",
        help="run only the mutants the last run left alive or did not reach (after new tests)",
    )
    p.add_argument(
        "--reached",
        action="store_true",
        help="with --again: only the mutants the last run reached and left alive, not those it did not reach",
    )
    p.add_argument("--verify", action="store_true", help="only rerun the timeouts of the last runs alone")
    p.add_argument("--check", nargs="+", metavar="NAME", help="rerun these mutants alone with today's tests")
    p.add_argument(
        "--tests", nargs="+", metavar="PATH", help="with --check: only these of the module's tests"
    )
    p.add_argument("--max-children", type=int, default=os.cpu_count() or 1)
    args = p.parse_args()
    modules = args.module or list(MODULES)
    if args.check:
        for module in modules:
            mine = [k for k in args.check if module_of(k) == module_of_file(module)]
            verify(module, args.max_children, mine, args.tests)
    for module in [] if args.report or args.check else modules:
        if not args.verify:
            # (mutmut re-tests every mutant whose function or tests changed, killed or not: --again
            # names the ones left alive, so that the killed ones are not run again)
            skip = _DETECTED + (("not checked",) if args.reached else ())
            left = [k for k, s in statuses(module).items() if s not in skip and k not in EQUIVALENT]
            work = prepare(module)
            if args.again and not left:
                continue
            # (what mutmut runs again has new tests, so a rerun alone of its old timeout is stale)
            verified = {k: s for k, s in _verified(module).items() if args.again and k not in left}
            (work / "verified.json").write_text(json.dumps(verified, indent=1, sort_keys=True))
            run = [*MUTMUT, "run", "--max-children", str(args.max_children), *(left if args.again else [])]
            subprocess.run(run, env=_environment(), cwd=work)
        verify(module, args.max_children)
    status = {}
    for module in modules:
        status |= statuses(module)
    return 1 if report(status) else 0


if __name__ == "__main__":
    sys.exit(main())
