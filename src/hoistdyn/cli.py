"""Command-line interface: ``hoistdyn run | modes | case`` (the only module that knows about the CLI)."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import warnings
from pathlib import Path

import numpy as np

from .model.case import (
    BUILTIN_CASES,
    Case,
    CaseError,
    builtin_case,
    builtin_case_text,
    load_case,
    paper_case,
)
from .results.simulate import SimulationError


def _case(path: str | None) -> Case:
    """A case file, or a built-in case by name (default: the paper case)."""
    if path is None:
        return paper_case()
    if path in BUILTIN_CASES and not Path(path).exists():
        return builtin_case(path)
    if not path.strip():
        raise CaseError(
            f"no case file given (got {path!r}); give a TOML file or one of the built-in cases: "
            f"{', '.join(BUILTIN_CASES)}"
        )
    if not Path(path).exists() and Path(path).suffix != ".toml":  # a built-in name mistyped?
        raise CaseError(
            f"{path}: no such case file and no built-in case of that name; the built-in cases are "
            f"{', '.join(BUILTIN_CASES)} (hoistdyn case NAME prints one to edit)"
        )
    return load_case(path)


def _writable_dir(directory: Path, given: Path) -> None:
    """Make ``directory`` (for ``--out given``) and check that it can be written, before any work."""
    if directory.exists() and not directory.is_dir():
        raise CaseError(f"--out {given}: a file of that name exists; give a directory")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CaseError(f"--out {given}: cannot create the directory {directory} ({exc.strerror})") from None
    if not os.access(directory, os.W_OK):
        raise CaseError(f"--out {given}: the directory {directory} is not writable")


def _out_dir(path: str | None) -> Path | None:
    """``--out DIR`` checked (and made) before any computation."""
    if path is None:
        return None
    out = Path(path)
    _writable_dir(out, out)
    return out


def _fmt_pair(v) -> str:
    return ", ".join(f"{x:.4g}" for x in v)


def _print_summary(s: dict) -> None:
    from .model import labels

    pos = s["carriage_positions"]
    names = ", ".join(labels.carriage_peak(i) for i in range(len(pos)))
    at = ", ".join(f"{x:.4g}" for x in pos)
    stress = s["max_bending_stress"]
    rows = [
        ("formulation / solver", f"{s['formulation']} / {s['solver']}, {s['modes']} modes"),
        ("natural frequencies (Hz)", _fmt_pair(s["frequencies_hz"])),
        ("lift-off time t1 (s)", f"{s['lift_off_time']:.5g}"),
        (f"carriages 1..{len(pos)} at x (m)", at),
        ("carriage displacement at t1 (m)", _fmt_pair(s["carriage_displacement_at_lift_off"])),
        ("carriage velocity at t1 (m/s)", _fmt_pair(s["carriage_velocity_at_lift_off"])),
        (f"max |carriage displacement| {names} (m)", _fmt_pair(s["max_carriage_displacement"])),
        (
            f"max |girder deflection| {labels.GIRDER} (m)",
            f"{s['max_beam_deflection']:.4g} at x = {s['max_beam_deflection_position']:.4g} m, "
            f"t = {s['max_beam_deflection_time']:.4g} s",
        ),
        ("static deflection y_s there (m)", f"{s['static_deflection']:.4g}"),
        ("max |deflection| with self-weight (m)", f"{s['total_max_beam_deflection']:.4g}"),
        (
            f"max bending moment {labels.MOMENT}, ropes (kN m)",
            f"{s['max_bending_moment'] / 1e3:.5g} at x = {s['max_bending_moment_position']:.4g} m, "
            f"t = {s['max_bending_moment_time']:.4g} s",
        ),
        (
            "  hanging at rest / self-weight (kN m)",
            f"{s['static_bending_moment'] / 1e3:.5g} / {s['self_weight_bending_moment'] / 1e3:.5g}",
        ),
        (
            "  with self-weight (kN m)",
            f"{s['total_max_bending_moment'] / 1e3:.5g} at x = "
            f"{s['total_max_bending_moment_position']:.4g} m",
        ),
        (
            "max bending stress with self-weight (MPa)",
            f"{stress / 1e6:.4g}"
            if stress is not None
            else "— (give beam.section_modulus or [beam.section])",
        ),
        (
            "max rope force sum F (kN)",
            f"{s['max_rope_force_sum'] / 1e3:.5g} at t = {s['max_rope_force_sum_time']:.4g} s",
        ),
        (f"phi1 = {labels.GIRDER} / y_s (eq. 32)", f"{s['phi1']:.4f}"),
        ("phi2 = F / (m g) (eq. 33)", f"{s['phi2']:.4f}"),
        ("max rope force F1, F2 (kN; left, right)", _fmt_pair(np.asarray(s["max_rope_force"]) / 1e3)),
        ("phi2 per rope: max F_i / hanging share", _fmt_pair(s["phi2_per_rope"])),
        (
            "min rope force after lift-off (kN), at (s)",
            f"{_fmt_pair(np.asarray(s['min_rope_force']) / 1e3)}; {_fmt_pair(s['min_rope_force_time'])}",
        ),
        ("supports a, b leave the ground at (s)", _fmt_pair(s["support_lift_off_times"])),
        ("max support reaction (kN)", f"{s['max_support_reaction'] / 1e3:.5g}"),
        (
            "rope slack events, landings",
            f"{s['slack_events']}, {s['landings']}"
            + (f" (first at {s['first_landing_time']:.4g} s)" if s["first_landing_time"] is not None else ""),
        ),
        ("payload velocity range (m/s)", _fmt_pair(s["payload_velocity_range"])),
        (
            "payload angle range, mean (deg)",
            f"{_fmt_pair(s['payload_angle_range_deg'])}; {s['payload_angle_mean_deg']:.4g}",
        ),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"hoistdyn: case '{s['case']}'")
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")


def _progress(total: int, desc: str):
    """A progress bar on stderr, shown only on a terminal and only once the work has taken a second."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, delay=1.0, file=sys.stderr, disable=None, leave=False)


def _emit(args, data, show, wrote: str | None = None) -> int:
    """``--json``: only the JSON on stdout; otherwise the human table (and what ``--out`` wrote)."""
    if args.json:
        print(json.dumps(data))
    else:
        show(data)
        if args.out and wrote:
            print(f"  wrote {wrote} to {args.out}")
    return 0


def _cmd_run(args) -> int:
    from .model.plausibility import output_stride, preflight
    from .results.options import OutputGrid
    from .results.simulate import simulate

    case = _case(args.case)
    out = _out_dir(args.out)
    preflight(case)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        grid = None
        if out is not None and (k := output_stride(case)) > 1:
            grid = OutputGrid(k * case.analysis.time_step)
            warnings.warn(
                f"the time histories keep every {k}th instant (a step of {grid.step:.4g} s) to stay within "
                "the output budget; the summary's peaks do not depend on it",
                stacklevel=1,
            )
        result = simulate(case, output=grid)
        s = result.summary
    for w in caught:  # re-issued for main() to print; --json carries them too
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    s = {**s, "warnings": [str(w.message) for w in caught if not issubclass(w.category, DeprecationWarning)]}
    with _progress(6 if args.out else 2, "hoistdyn run") as bar:
        bar.update(2)
        if out is not None:
            from .outputs.plots import run_images
            from .outputs.report import html_report
            from .studies.convergence import modal_convergence

            (out / "summary.json").write_text(json.dumps(s, indent=2) + "\n")
            ds = result.to_xarray()
            ds.to_netcdf(out / "results.nc", engine="scipy")
            from .results.dataset import histories_table

            histories_table(ds).to_csv(out / "histories.csv", index=False)
            bar.update()
            conv = modal_convergence(result)
            bar.update()
            images = run_images(result, ds)
            for name, png in images.items():
                (out / name).write_bytes(png)
            bar.update()
            report = html_report(result, conv, images, warnings=s["warnings"])
            (out / "report.html").write_text(report, encoding="utf-8")
            bar.update()
    return _emit(args, s, _print_summary, "summary.json, results.nc, histories.csv, report.html and figures")


def _cmd_paper(args) -> int:
    from .outputs.paper_table import markdown_table
    from .studies.paper import compare_with_paper

    out = _out_dir(args.out)
    cmp = compare_with_paper(multibody=not args.no_multibody, progress=sys.stderr.isatty())
    table = markdown_table(cmp)
    if out is not None:
        (out / "paper_comparison.json").write_text(json.dumps(cmp.rows(), indent=2) + "\n")
        (out / "paper_comparison.md").write_text(table + "\n")
    if args.json:
        print(json.dumps(cmp.rows()))
    else:
        print(
            "The paper's published values beside hoistdyn on the printed parameters "
            "(Δ: difference from the published MATLAB value, %)"
        )
        print(table)
        print("Why they differ: docs/paper.md (Comparison with the paper).")
    return 0


def _cmd_modes(args) -> int:
    from .model.modes import beam_modes

    case = _case(args.case)
    if args.n is not None and not 1 <= args.n <= 50:
        raise CaseError(f"-n {args.n}: the number of modes must be 1..50 (as analysis.modes)")
    m = beam_modes(case, args.n)
    if args.json:
        print(
            json.dumps(
                {
                    "frequencies_hz": m.frequencies_hz.tolist(),
                    "beta": m.beta.tolist(),
                    "at_carriages": m.at_carriages.T.tolist(),
                }
            )
        )
        return 0
    names = " ".join(f"Y(x={x:g})".rjust(12) for x in m.carriage_positions)
    print(f"mass-loaded beam of case '{case.name}' (carriages as lumped masses, eq. 11, 16)")
    print(f"  mode   beta/pi  frequency (Hz) {names}")
    for j in range(m.n):
        vals = " ".join(f"{v:12.5f}" for v in m.at_carriages[:, j])
        print(f"  {j + 1:4d} {m.beta[j] / np.pi:9.6f} {m.frequencies_hz[j]:15.6g} {vals}")
    return 0


def _cmd_case(args) -> int:
    sys.stdout.write(builtin_case_text(args.name))
    return 0


def _table(title: str, header: tuple[str, ...], rows: list[tuple]) -> None:
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    print(title)
    print("  " + "  ".join(str(h).rjust(w) for h, w in zip(header, widths)))
    for r in rows:
        print("  " + "  ".join(str(c).rjust(w) for c, w in zip(r, widths)))


def _g(v: float) -> str:
    return f"{v:.5g}"


def _print_validation(d: dict) -> None:
    a, m, e = d["analytical"], d["multibody"], d["relative_error_percent"]
    print(f"hoistdyn validate: case '{a['case']}'  (multibody: {m['model']})")
    rows = [
        (j + 1, f"{fa:.7g}", f"{fm:.7g}", f"{ee:.2g}")
        for j, (fa, fm, ee) in enumerate(zip(a["frequencies_hz"], m["frequencies_hz"], e["frequencies_hz"]))
    ]
    _table(
        "Eigenfrequencies of the mass-loaded girder (as the paper's Table 4)",
        ("mode", "analytical (Hz)", "multibody (Hz)", "error (%)"),
        rows,
    )
    from .model import labels

    pos = a["carriage_positions"]
    spec = [
        ("t1 lift-off time (s)", "lift_off_time", None),
        ("support a leaves the ground (s)", "support_lift_off_times", 0),
        ("support b leaves the ground (s)", "support_lift_off_times", 1),
        *(
            (f"{labels.carriage_peak(i)} max |{labels.carriage(i, x)}| (m)", "max_carriage_displacement", i)
            for i, x in enumerate(pos)
        ),
        (f"{labels.GIRDER} max |girder deflection| (m)", "max_beam_deflection", None),
        (f"x of {labels.GIRDER} (m)", "max_beam_deflection_position", None),
        (f"{labels.MOMENT} max |bending moment| (N m)", "max_bending_moment", None),
        (f"x of {labels.MOMENT} (m)", "max_bending_moment_position", None),
        ("F max rope force sum (N)", "max_rope_force_sum", None),
        ("phi1", "phi1", None),
        ("phi2", "phi2", None),
        ("payload velocity max (m/s)", "payload_velocity_range", 1),
        ("payload angle min (deg)", "payload_angle_range_deg", 0),
        ("payload angle max (deg)", "payload_angle_range_deg", 1),
        ("payload angle mean (deg)", "payload_angle_mean_deg", None),
    ]
    rows = []
    for label, key, i in spec:
        pick = (lambda x: x) if i is None else (lambda x, i=i: x[i])
        rows.append((label, _g(pick(a[key])), _g(pick(m[key])), f"{pick(e[key]):.2g}"))
    print()
    _table(
        "Results (as the paper's Table 6; error = 100 |multibody - analytical| / |analytical|)",
        ("quantity", "analytical", "multibody", "error (%)"),
        rows,
    )


def _cmd_validate(args) -> int:
    from .checks.multibody import MultibodyOptions
    from .checks.validate import validate

    case = _case(args.case)
    out = _out_dir(args.out)
    from .model.modes import beam_modes
    from .model.plausibility import highest_frequency_hz

    f = max(
        float(beam_modes(case).frequencies_hz.max()),
        highest_frequency_hz(case.replace(analysis={"modes": 1})),
    )
    if not (math.isfinite(args.step) and args.step > 0):
        raise CaseError(f"--step {args.step:g}: the time step must be a number > 0 (s), e.g. 1e-4")
    if not args.step <= 1 / (20 * f):
        raise CaseError(
            f"--step {args.step:g}: generalized-alpha needs 20 steps per period of the fastest vibration "
            f"compared ({f:.4g} Hz); use --step {1 / (20 * f):.2g} or smaller"
        )
    opt = MultibodyOptions(elements=args.elements, step=args.step, rope=args.rope)
    v = validate(case, opt, progress=not args.json and sys.stderr.isatty() or args.progress)
    d = v.to_dict()
    if out is not None:
        from .outputs.plots import overlay

        (out / "validation.json").write_text(json.dumps(d, indent=2) + "\n")
        overlay(
            {"analytical": v.analytical.to_xarray(), "multibody (Exudyn)": v.multibody.to_xarray()},
            v.analytical.lift_off_time,
            out,
        )
    return _emit(args, d, _print_validation, "validation.json and overlay_*.png")


def _cmd_sweep(args) -> int:
    from .studies.codes import hoisting_class_of
    from .studies.sweeps import parse_vary, sweep

    case = _case(args.case)
    if not args.vary:
        raise CaseError("give at least one --vary path=start:stop:num")
    parsed = [parse_vary(v) for v in args.vary]
    paths = [p for p, _ in parsed]
    twice = sorted({p for p in paths if paths.count(p) > 1})
    if twice:
        raise CaseError(f"--vary {twice[0]} is given more than once; give each path once")
    vary = dict(parsed)
    out = Path(args.out)
    if out.suffix not in (".parquet", ".csv"):
        raise CaseError(f"--out {out}: the file must end in .parquet or .csv")
    if out.is_dir():
        raise CaseError(f"--out {out}: is a directory; give a .parquet or .csv file")
    _writable_dir(out.parent, out)
    total = int(np.prod([len(v) for v in vary.values()]))
    scheduler, cluster = args.scheduler, None
    if args.workers is not None and not 1 <= args.workers <= 256:
        raise CaseError(f"--workers {args.workers}: the number of Dask worker processes must be 1..256")
    from .model.plausibility import sweep_estimate

    est = sweep_estimate(case, total, distributed=bool(args.scheduler or args.workers))
    print(
        f"hoistdyn sweep: {total:,} cases, about {est['seconds']:.2g} s of solving "
        "(at this machine's measured rate)",
        file=sys.stderr,
    )
    if args.workers:
        from dask.distributed import Client, LocalCluster

        cluster = LocalCluster(
            n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        scheduler = Client(cluster)
    try:
        from tqdm import tqdm

        with tqdm(total=total, desc="sweep", unit="case", file=sys.stderr, disable=None, delay=1.0) as bar:
            df = sweep(case, vary, scheduler=scheduler, progress=bar.update)
    finally:
        if cluster is not None:
            scheduler.close()
            cluster.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix == ".csv":
        df.to_csv(out, index=False)
    else:
        df.to_parquet(out, index=False)
    bad = int(df["error"].notna().sum())
    print(f"hoistdyn sweep: {len(df)} cases ({bad} invalid) written to {out}")
    if bad == len(df):  # nothing to summarise or draw
        first = df["error"].iloc[0]
        print(
            f"hoistdyn: error: every one of the {len(df)} cases is invalid (the table lists each one's "
            f"error); the first: {first}",
            file=sys.stderr,
        )
        return 2
    from .outputs.plots import save, sweep_line_figure, sweep_map_figure
    from .studies.sweeps import sweep_summary

    summary = sweep_summary(df, list(vary))
    if len(summary):
        summary.to_csv(out.with_name(out.stem + "_summary.csv"), index=False)
        _table(
            "  extremes over the valid cases (also in " + out.stem + "_summary.csv)",
            ("output", "", "value", *vary),
            [
                (r["output"], r["extreme"], f"{r['value']:.5g}", *(f"{r[p]:.5g}" for p in vary))
                for _, r in summary.iterrows()
            ],
        )
    if len(vary) == 2 and len(summary):
        x, y = list(vary)
        path = save(sweep_map_figure(df, x, y), out.with_name(out.stem + "_map.png"))
        print(f"  maps of phi2 and the girder's stress (or moment) over {x} and {y}: {path}")
    elif len(vary) == 1 and "hoist.speed" not in vary and len(summary):
        (x,) = vary
        path = save(sweep_line_figure(df, x), out.with_name(out.stem + "_lines.png"))
        print(f"  phi2 and the girder's stress (or moment) against {x}: {path}")
    if "hoist.speed" in vary:
        from .outputs.plots import phi2_speed_figure

        others = [p for p in vary if p != "hoist.speed"]
        fig_path = save(phi2_speed_figure(df, "hoist.speed", others), out.with_name(out.stem + "_phi2.png"))
        print(f"  phi2 against hoisting speed with the EN 13001-2 classes: {fig_path}")
        ok = df[df["error"].isna()]
        for v, g in ok.groupby("hoist.speed"):
            lo, hi = g["phi2"].min(), g["phi2"].max()
            cls = hoisting_class_of(hi, v)
            rng = f"{lo:.3f}..{hi:.3f}" if hi > lo else f"{hi:.3f}"
            print(f"  v_h = {v:.4g} m/s: phi2 = {rng} -> EN 13001-2 {cls}")
    return 0


def _print_design(d: dict) -> None:
    print(f"hoistdyn design: case '{d['case']}'")
    print(
        f"  drive class {d['drive_class'] or '(all)'}, "
        f"hoisting class {d['hoisting_class'] or '(not assumed)'}, "
        f"v_h,max = {d['rated_speed']:.4g} m/s, v_h,cs = {d['creep_speed']:.4g} m/s"
    )
    for a in d["assumptions"]:
        print(f"  assumed: {a}")
    rows = []
    for lc in d["load_cases"]:
        sim = lc["simulated"]
        en = lc["en13001_phi2"]
        mc = lc["monte_carlo"]
        rows.append(
            (
                lc["drive_class"],
                lc["load_combination"],
                lc["speed_rule"],
                f"{lc['characteristic_speed']:.4g}",
                f"{lc['design_phi2']:.4f}" + (f" (p{mc['percentile']:g})" if mc else ""),
                *(f"{en[h]:.4f}" for h in ("HC1", "HC2", "HC3", "HC4")),
                lc["hoisting_class_reached"] or "failed",
                f"{sim['deflection_amplification']:.4f}",
            )
        )
    _table(
        "phi2 by simulation beside EN 13001-2:2014 4.2.2.2 (Tables 2A, 2B)",
        (
            "class",
            "comb.",
            "v_h",
            "v_h m/s",
            "phi2 sim.",
            "HC1",
            "HC2",
            "HC3",
            "HC4",
            "reached",
            "defl. ampl.",
        ),
        rows,
    )
    for lc in d["load_cases"]:
        mc = lc["monte_carlo"]
        if mc:
            print(
                f"  Monte Carlo {lc['drive_class']} {lc['load_combination']}: {mc['valid']} samples "
                f"({mc['failed']} failed): mean {mc['mean']:.4f}, 95th {mc['p95']:.4f}, "
                f"99th {mc['p99']:.4f}, max {mc['max']:.4f}"
            )
    if d["phi3"]:
        p3 = d["phi3"]
        print(
            f"  phi3: {p3['released_mass']:g} kg let go {p3['after_lift_off']:g} s after lift-off: simulated "
            f"{p3['simulated']:.4f}, EN 13001-2 4.2.2.3 {p3['en13001_phi3']:.4f} (beta3 = {p3['beta3']:g})"
        )
    if d["checks"]:
        _table(
            "checks",
            ("", "check", "simulated", "limit", "clause"),
            [
                (
                    "ok" if c["ok"] else "FAIL",
                    c["check"],
                    f"{c['simulated']:.5g}",
                    f"{c['limit']:.5g}",
                    c["clause"],
                )
                for c in d["checks"]
            ],
        )
    print(
        "  other codes at the rated speed: "
        + ", ".join(f"{k} {v:.4f}" for k, v in d["other_codes_at_rated_speed"].items())
    )
    for e in d["errors"]:
        print(f"  failed: {e}")


def _cmd_design(args) -> int:
    from .studies.design import design

    case = _case(args.case)
    out = _out_dir(args.out)
    if args.samples is not None:
        if case.design is None or not case.design.uncertain:
            raise CaseError("--samples needs [design] uncertain = {...} in the case")
        case = case.replace(design={"samples": args.samples})
    total = case.design.samples * 2 if case.design and case.design.uncertain else 0
    with _progress(total, "hoistdyn design") as bar:
        result = design(case, scheduler=args.scheduler, progress=bar.update if total else None)
    d = result.to_dict()
    if args.out:
        from .outputs.design_note import design_html, design_images

        images = design_images(result)
        for name, png in images.items():
            (out / name).write_bytes(png)
        (out / "design.html").write_text(design_html(result, images), encoding="utf-8")
        (out / "design.json").write_text(json.dumps(d, indent=2) + "\n")
    code = _emit(args, d, _print_design, "design.html, design.json and figures")
    failed = [c["check"] for c in d["checks"] if not c["ok"]]
    if args.check and failed:  # for scripts and CI: the note is written, the status says it fails
        print(f"hoistdyn design: {len(failed)} check(s) fail: {'; '.join(failed)}", file=sys.stderr)
        return 1
    return code


def _print_fatigue(d: dict) -> None:
    lc = f" (class {d['lift_class']})" if d["lift_class"] else ""
    print(f"hoistdyn fatigue: case '{d['case']}', {d['total_lifts']:.4g} lifts over the design life{lc}")
    _table(
        "lift types (each simulated through lift-off and its hanging oscillation)",
        ("", "mass kg", "share", "lifts", "centre m", "speed m/s", "t1 s", "followed s", "phi2 code"),
        [
            (
                i + 1,
                f"{t['mass']:.4g}",
                f"{t['share']:.4g}",
                f"{t['lifts']:.4g}",
                f"{t['centre']:.4g}",
                f"{t['speed']:.4g}",
                f"{t['lift_off_time']:.4g}",
                f"{t['followed']:.4g}" + ("" if t["settled"] else " (not settled)"),
                f"{t['code_phi2']:.4f}",
            )
            for i, t in enumerate(d["lift_types"])
        ],
    )
    rows = []
    for x in d["details"]:
        rd = x["limit_stress_range"]
        rows.append(
            (
                "ok" if x["ok"] else "FAIL",
                x["name"],
                f"{x['category'] / 1e6:.4g}",
                f"{x['slope']:g}",
                f"{x['partial_factor']:g}",
                f"{x['s_m']:.4g} ({x['S_class']})",
                f"{x['max_stress_range'] / 1e6:.4g}",
                "inf" if rd is None else f"{rd / 1e6:.4g}",
                f"{x['utilisation']:.4f}",
                f"{x['damage']:.4g}",
                f"{x['code_damage']['phi2']['ratio']:.3g}" if x["code_damage"]["phi2"]["ratio"] else "-",
                f"{x['code_damage']['phi_fat']['ratio']:.3g}"
                if x["code_damage"]["phi_fat"]["ratio"]
                else "-",
            )
        )
    _table(
        "EN 13001-3-1 proof per detail (stresses in MPa)",
        (
            "",
            "detail",
            "Δσ_c",
            "m",
            "γ_mf",
            "s_m (S)",
            "Δσ̂_Sd",
            "Δσ_Rd",
            "Δσ̂/Δσ_Rd",
            "D",
            "D/D φ2",
            "D/D φ_fat",
        ),
        rows,
    )
    cls = d["code_classes"]
    print(
        f"  D/D φ2: the simulated damage over the codes' one range per lift, φ2 Δσ_static "
        f"(EN 13001-2, {cls['hoisting_class']} {cls['drive_class']}); D/D φ_fat: over EN 1991-3's "
        "(1 + φ2)/2 Δσ_static"
    )
    for a in d["assumptions"]:
        print(f"  assumed: {a}")
    print(f"  note: {d['unchecked']}")


def _cmd_fatigue(args) -> int:
    from .studies.fatigue import fatigue

    case = _case(args.case or "paper-fatigue")
    out = _out_dir(args.out)
    result = fatigue(case)  # (its warnings reach main(), which prints them once)
    d = result.to_dict()
    if out is not None:
        from .outputs.fatigue_note import fatigue_html, fatigue_images

        images = fatigue_images(result)
        for name, png in images.items():
            (out / name).write_bytes(png)
        (out / "fatigue.html").write_text(fatigue_html(result, images), encoding="utf-8")
        (out / "fatigue.json").write_text(json.dumps(d, indent=2) + "\n")
    return _emit(args, d, _print_fatigue, "fatigue.html, fatigue.json and figures")


def _print_calibration(d: dict) -> None:
    rec = d["record"]
    print(
        f"hoistdyn calibrate: case '{d['case']}' fitted to {rec['source']} ({rec['rows']} rows, "
        f"{', '.join(rec['channels'])})"
    )
    _table(
        "parameters (95 % interval: value ± t(0.975, n − p) standard errors)",
        ("parameter", "start", "fitted", "std error", "95 % interval"),
        [
            (
                k,
                f"{v['initial']:.6g}",
                f"{v['value']:.8g}",
                "inf" if v["std_error"] is None else f"{v['std_error']:.3g}",
                "-" if None in v["ci95"] else f"{v['ci95'][0]:.6g} … {v['ci95'][1]:.6g}",
            )
            for k, v in d["parameters"].items()
        ],
    )
    _table(
        "residuals (calibrated model minus measured)",
        ("channel", "RMS", "unit"),
        [(c, f"{v['value']:.4g}", v["unit"]) for c, v in d["residual_rms"].items()],
    )
    names = list(d["parameters"])
    if len(names) > 1:
        _table(
            "correlation",
            ("", *range(1, len(names) + 1)),
            [
                (
                    f"{i + 1} {a}",
                    *(
                        "-" if d["correlation"][a][b] is None else f"{d['correlation'][a][b]:+.3f}"
                        for b in names
                    ),
                )
                for i, a in enumerate(names)
            ],
        )
    print(
        f"  {d['iterations']} iterations, {d['evaluations']} runs; "
        f"converged: {d['converged']} ({d['message']})"
    )


def _cmd_calibrate(args) -> int:
    from .studies.calibration import calibrate, parse_fit

    case = _case(args.case)
    out = _out_dir(args.out)
    if not args.fit:
        raise ValueError("--fit: name at least one parameter, e.g. --fit beam.second_moment")
    fit = [parse_fit(p) for spec in args.fit for p in spec.split(",") if p.strip()]
    noise = {}
    for spec in args.noise or []:
        name, _, value = spec.partition("=")
        try:
            noise[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--noise '{spec}': give CHANNEL=LEVEL in the channel's unit") from None
    result = calibrate(
        case,
        args.record,
        fit,
        time_offset=args.fit_time_offset,
        noise=noise,
        loss=args.loss,
        max_iterations=args.max_iterations,
    )  # (its warnings reach main(), which prints them once)
    d = result.to_dict()
    if out is not None:  # everything computed first: nothing is half-written
        from .outputs.calibration_note import calibrated_toml, calibration_html, calibration_images

        images = calibration_images(result)
        files = {
            "calibrated.toml": calibrated_toml(result),
            "calibration.json": json.dumps(d, indent=2) + "\n",
            "calibration.html": calibration_html(result, images),
        }
        for name, png in images.items():
            (out / name).write_bytes(png)
        for name, text in files.items():
            (out / name).write_text(text, encoding="utf-8")
    return _emit(args, d, _print_calibration, "calibrated.toml, calibration.json, calibration.html")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="hoistdyn", description="Uprising dynamics of double-carriage overhead cranes."
    )
    from .results.provenance import __version__

    p.add_argument("--version", action="version", version=f"hoistdyn {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="simulate pre-tensing and lifting; print phi1, phi2 and the peaks")
    r.add_argument(
        "case", nargs="?", help="TOML case file or a built-in case name (default: the built-in paper case)"
    )
    r.add_argument("--json", action="store_true", help="print only the summary as JSON")
    r.add_argument(
        "--out",
        metavar="DIR",
        help="write summary.json, results.nc (netCDF), PNG figures and report.html to DIR",
    )
    r.set_defaults(func=_cmd_run)
    m = sub.add_parser("modes", help="natural frequencies and mode values of the mass-loaded beam")
    m.add_argument("case", nargs="?")
    m.add_argument("-n", type=int, default=None, help="number of modes (default: analysis.modes)")
    m.add_argument("--json", action="store_true")
    m.set_defaults(func=_cmd_modes)
    v = sub.add_parser("validate", help="compare with the independent Exudyn multibody model (Tables 4, 6)")
    v.add_argument("case", nargs="?")
    v.add_argument(
        "--json", action="store_true", help="print only {analytical, multibody, relative_error_percent}"
    )
    v.add_argument("--out", metavar="DIR", help="write validation.json and overlay plots")
    v.add_argument(
        "--rope",
        choices=["spring", "segments"],
        default="spring",
        help="ropes as springs (default) or as chains of ~20 cm ANCF segments (Section 7.1)",
    )
    v.add_argument("--elements", type=int, default=48, help="girder elements (>= 40)")
    v.add_argument("--step", type=float, default=1e-4, help="generalized-alpha time step (s)")
    v.add_argument(
        "--progress", action="store_true", help="show the progress bar even when not on a terminal"
    )
    v.set_defaults(func=_cmd_validate)
    pp = sub.add_parser("paper", help="the paper's published numbers beside hoistdyn's on the paper case")
    pp.add_argument("--out", metavar="DIR", help="write paper_comparison.json and paper_comparison.md")
    pp.add_argument("--json", action="store_true")
    pp.add_argument("--no-multibody", action="store_true", help="skip the Exudyn model")
    pp.set_defaults(func=_cmd_paper)
    sw = sub.add_parser("sweep", help="parameter grid over case fields (batched exact solver, optional Dask)")
    sw.add_argument("case", nargs="?")
    sw.add_argument(
        "--vary",
        action="append",
        metavar="PATH=START:STOP:NUM",
        help="e.g. hoist.speed=0.05:0.5:10 or carriage[1].position=5,5.5,6 (repeatable)",
    )
    sw.add_argument("--out", required=True, metavar="FILE", help="results table, .parquet or .csv")
    sw.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="run on an existing dask.distributed cluster"
    )
    sw.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N processes")
    sw.set_defaults(func=_cmd_sweep)
    de = sub.add_parser(
        "design", help="phi2 (and phi3) by simulation for the hoist drive classes, beside EN 13001-2"
    )
    de.add_argument("case", nargs="?", help="TOML case file (with a [design] table) or a built-in case name")
    de.add_argument("--out", metavar="DIR", help="write design.html, design.json and the figures")
    de.add_argument("--json", action="store_true", help="print only the results as JSON")
    de.add_argument("--check", action="store_true", help="exit with status 1 when a design check fails")
    de.add_argument("--samples", type=int, metavar="N", help="Monte Carlo samples (overrides design.samples)")
    de.add_argument("--scheduler", metavar="ADDRESS", help="run the Monte Carlo on a Dask scheduler")
    de.set_defaults(func=_cmd_design)
    fa = sub.add_parser(
        "fatigue",
        help="girder fatigue over the crane's duty: rainflow of every simulated lift, EN 13001-3-1 proof",
    )
    fa.add_argument(
        "case",
        nargs="?",
        help="TOML case file with a [fatigue] table, or a built-in case (default: paper-fatigue)",
    )
    fa.add_argument("--out", metavar="DIR", help="write fatigue.html, fatigue.json and the figures")
    fa.add_argument("--json", action="store_true", help="print only the results as JSON")
    fa.set_defaults(func=_cmd_fatigue)

    ca = sub.add_parser(
        "calibrate",
        help="fit case parameters to a measured lift (least squares), with uncertainties",
    )
    ca.add_argument("case", help="TOML case file or a built-in case name: the start of the fit")
    ca.add_argument(
        "record",
        help="the measured lift: CSV, Parquet or netCDF with 'time' (s from the drive's start) and "
        "channels named as histories.csv (rope_force_1, bending_moment@9.75, ...), SI units",
    )
    ca.add_argument(
        "--fit",
        action="append",
        metavar="PATH[=LO:HI]",
        help="case paths to fit, comma-separated or repeated: beam.second_moment, "
        "carriage[0].rope.stiffness=1e6:5e6, beam.damping_ratio=0:0.1, ...",
    )
    ca.add_argument(
        "--fit-time-offset", action="store_true", help="also fit the record time at which the drive starts"
    )
    ca.add_argument(
        "--noise",
        action="append",
        metavar="CHANNEL=LEVEL",
        help="a channel's noise level (standard deviation, in its unit); default: from the residuals",
    )
    ca.add_argument(
        "--loss",
        default="linear",
        choices=["linear", "soft_l1", "huber", "cauchy", "arctan"],
        help="robust loss of scipy.optimize.least_squares (default linear)",
    )
    ca.add_argument("--max-iterations", type=int, default=50, help="model evaluations per stage (default 50)")
    ca.add_argument(
        "--out", metavar="DIR", help="write calibrated.toml, calibration.json and calibration.html"
    )
    ca.add_argument("--json", action="store_true", help="print only the results as JSON")
    ca.set_defaults(func=_cmd_calibrate)

    c = sub.add_parser("case", help="print a built-in case file to copy and edit")
    c.add_argument("name", choices=list(BUILTIN_CASES))
    c.set_defaults(func=_cmd_case)
    return p


def _kernels_cached(directory: Path | None = None) -> bool:
    """Whether Numba's cache of the engine's compiled kernels exists (next to the modules, or in
    NUMBA_CACHE_DIR): without it the first run compiles them, which takes some seconds."""
    if directory is None:
        if os.environ.get("NUMBA_CACHE_DIR"):
            directory = Path(os.environ["NUMBA_CACHE_DIR"])
        else:
            from . import engine

            directory = Path(engine.__file__).parent / "__pycache__"
    return directory.is_dir() and any(directory.rglob("kernels.*.nbi"))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command != "case" and not _kernels_cached():
        print(
            "hoistdyn: compiling the numerical kernels for this machine, on every core (once after "
            "installing, some seconds; later runs load them in a fraction of a second)",
            file=sys.stderr,
        )
        from .engine.precompile import compile_kernels

        compile_kernels()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = args.func(args)
        except BrokenPipeError:  # `hoistdyn run | head`: the reader has gone, end quietly
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            return 1
        except (KeyboardInterrupt, SystemError) as exc:  # (a Ctrl-C inside a compiled call: the latter)
            from .studies.workers import interrupted

            if not interrupted(exc):
                raise
            print("hoistdyn: interrupted", file=sys.stderr)
            return 130
        except CaseError as exc:
            print(f"hoistdyn: error: {exc}", file=sys.stderr)
            code = 2
        except ValueError as exc:  # option values the case schema cannot see (e.g. -n 0)
            print(f"hoistdyn: error: {exc}", file=sys.stderr)
            code = 2
        except SimulationError as exc:  # a valid case the model cannot carry through
            print(f"hoistdyn: error: {exc}", file=sys.stderr)
            code = 1
        except (RuntimeError, OSError) as exc:  # a solver that failed, a cluster out of reach
            print(f"hoistdyn: error: {type(exc).__name__}: {exc}", file=sys.stderr)
            code = 1
    for w in caught:
        if not issubclass(w.category, DeprecationWarning):
            print(f"hoistdyn: warning: {w.message}", file=sys.stderr)
    return code


def cli() -> None:
    """The ``hoistdyn`` program: :func:`main`, and on Ctrl-C an exit at once.

    A sweep's worker threads (where the platform does not fork worker processes, which the sweep
    ends itself) cannot be stopped inside a chunk; the interpreter would wait for them at exit, so
    the program leaves without waiting (nothing is written after an interrupt anyway).
    A Ctrl-C outside the command (printing the warnings, winding down) ends the same way; once the
    command has returned, its results are written and a late Ctrl-C is ignored.

    The program takes Ctrl-C whatever its parent left: an ignored SIGINT is inherited across exec,
    and Python then leaves it ignored (a sweep started so went on for good after Ctrl-C).
    """
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        code = main()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except KeyboardInterrupt:
        print("hoistdyn: interrupted", file=sys.stderr)
        code = 130
    if code == 130:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    cli()
