"""The design note of ``hoistdyn design``: figures and a self-contained ``design.html``."""

from __future__ import annotations

import base64
import html

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..studies import codes  # noqa: E402
from ..studies.design import DesignResult  # noqa: E402
from .plots import png_bytes  # noqa: E402
from .report import (
    CSS,  # noqa: E402
    Styled,  # noqa: E402
)
from .report import html_table as _table  # noqa: E402

MARKERS = {"HD1": "o", "HD2": "s", "HD3": "^", "HD4": "D", "HD5": "v"}


def phi2_classes_figure(result: DesignResult):
    """Simulated phi2 of every drive class and load combination against v_h, with the HC lines."""
    fig, ax = plt.subplots(figsize=(8.2, 4.9))
    vmax = result.inputs.rated_speed
    v = np.linspace(0.0, 1.05 * vmax, 50)
    for hc, ls in zip(codes.HOISTING_CLASSES, ["-", "--", "-.", ":"]):
        ax.plot(v, codes.en13001_phi2(v, hc), color="0.35", ls=ls, lw=0.9, label=f"EN 13001-2 {hc}")
    checked = result.inputs.drive_class
    for lc in result.load_cases:
        if lc.summary["error"]:
            continue
        filled = lc.combination == "A1/B1"
        mine = lc.drive_class == checked  # the checked class on top, larger, edged in black
        ax.plot(
            lc.characteristic_speed,
            lc.phi2,
            MARKERS[lc.drive_class],
            ms=10 if mine else 6,
            mfc=f"C{int(lc.drive_class[2]) - 1}" if filled else "none",
            mec="k" if mine else f"C{int(lc.drive_class[2]) - 1}",
            mew=1.4 if mine else 1.0,
            zorder=5 if mine else 3,
            ls="none",
            label=f"{lc.drive_class} {lc.combination} (simulated{', checked' if mine else ''})",
        )
    ax.set_xlabel("characteristic hoisting speed v_h (m/s)")
    ax.set_ylabel("φ2 = max hoist load / (m g)")
    ax.set_title("Dynamic factor φ2 by simulation for each hoist drive class")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.text(
        0.01,
        0.01,
        "filled: load combinations A1/B1; open: C1 (equal drive profiles coincide). HD5 A1/B1 is drawn "
        "at v_h = 0.\nLines: phi2,min + beta2 v_h (HD1, HD2, HD4); for HD3 and HD5 in A1/B1 phi2,min is "
        "1.05 in every class (see the table).",
        fontsize=8,
        color="0.3",
    )
    # fixed margins: the legend right of the axes, the footnote below the x-axis label
    fig.subplots_adjust(left=0.09, right=0.7, top=0.92, bottom=0.2)
    return fig


def _profile_warning(result: DesignResult) -> str:
    """Where the whole profile's peak exceeds the assumed class's phi2: say so, and what covers it."""
    hc = result.inputs.hoisting_class
    items = "".join(
        f"<li>{lc.drive_class} {lc.combination}: the whole profile peaks at {lc.profile_phi2:.4f}, above "
        f"{hc}'s φ2 = {lc.en_phi2[hc]:.4f} (the lift-off alone: {lc.summary['phi2']:.4f}); the "
        "acceleration after lift-off must be covered by φ5 (EN 13001-2:2014 4.2.3.1)</li>"
        for lc in result.profile_exceeds_class
    )
    return f"<ul class='bad'>{items}</ul>" if items else ""


def monte_carlo_figure(result: DesignResult):
    """Histogram of the Monte Carlo phi2 of the chosen class, with its percentiles and the code."""
    mcs = [lc for lc in result.load_cases if lc.monte_carlo]
    if not mcs:
        return None
    fig, axes = plt.subplots(1, len(mcs), figsize=(4.4 * len(mcs) + 2.4, 3.8), squeeze=False)
    hc = result.inputs.hoisting_class
    for ax, lc in zip(axes[0], mcs):
        mc = lc.monte_carlo
        ax.hist(mc["samples"], bins=40, color="C0", alpha=0.75)
        marks = [
            (mc["mean"], "k", "-", f"mean {mc['mean']:.4f}"),
            (mc["p95"], "C1", "--", f"95th percentile {mc['p95']:.4f}"),
            (mc["p99"], "C3", ":", f"99th percentile {mc['p99']:.4f}"),
        ]
        if hc:
            marks.append((lc.en_phi2[hc], "C2", "-.", f"EN 13001-2 {hc}: {lc.en_phi2[hc]:.4f}"))
        for x, c, ls, lab in marks:
            ax.axvline(x, color=c, ls=ls, lw=1.2, label=lab)
        ax.set_xlabel("φ2")
        ax.set_ylabel("samples")
        ax.set_title(f"{lc.drive_class} {lc.combination}: {mc['valid']} samples", fontsize=10)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def design_images(result: DesignResult) -> dict[str, bytes]:
    out = {}
    for name, maker in (
        ("design_phi2_classes.png", phi2_classes_figure),
        ("design_monte_carlo.png", monte_carlo_figure),
    ):
        fig = maker(result)
        if fig is not None:
            out[name] = png_bytes(fig, tight=name != "design_phi2_classes.png")
            plt.close(fig)
    return out


def design_html(result: DesignResult, images: dict[str, bytes]) -> str:
    """The self-contained design note (figures embedded)."""

    inp = result.inputs
    parts = [
        f"<h1>Design note: dynamic factors of '{html.escape(result.case.name)}'</h1>",
        "<p>φ2 (and φ3) by calculation as EN 13001-2:2014 4.2.2 and ISO 8686-1 allow, from the "
        "planar model of hoistdyn (girder modes, carriages, tension-only ropes, the payload standing "
        "on the ground), beside the codes' formulas.</p>",
        "<h2>Inputs</h2>",
        _table(
            ["input", "value"],
            [
                ["drive class", inp.drive_class or "all five (none chosen)"],
                ["hoisting class assumed", inp.hoisting_class or "none (the class reached is shown)"],
                ["rated speed v_h,max (m/s)", inp.rated_speed],
                ["creep speed v_h,cs (m/s)", inp.creep_speed],
                ["drive acceleration (m/s²)", inp.acceleration if inp.acceleration else "none (step)"],
                ["payload mass (kg)", result.case.payload.mass],
                ["ground model", result.case.ground.model],
                ["girder modes", result.case.analysis.modes],
                ["simulated time after lift-off (s)", result.case.analysis.duration],
            ],
        ),
        "<h2>Assumptions</h2><ul>" + "".join(f"<li>{html.escape(a)}</li>" for a in inp.assumptions) + "</ul>",
    ]
    if result.checks:
        parts += [
            "<h2>Checks</h2>",
            _table(
                ["check", "simulated", "limit", "unit", "ok", "clause"],
                [
                    [
                        c["check"],
                        c["simulated"],
                        c["limit"],
                        "— (a factor)" if c["unit"] == "1" else c["unit"],
                        Styled("✓", "ok") if c["ok"] else Styled("✗", "bad"),
                        c["clause"],
                    ]
                    for c in result.checks
                ],
            ),
        ]
    parts += [
        "<h2>φ2 for each drive class (EN 13001-2:2014 Tables 2A, 2B)</h2>",
        _table(
            [
                "class",
                "combination",
                "v_h rule",
                "v_h (m/s)",
                "drive",
                "φ2 simulated",
                "HC1",
                "HC2",
                "HC3",
                "HC4",
                "class reached",
            ],
            [
                [
                    lc.drive_class,
                    lc.combination,
                    lc.speed_rule,
                    lc.characteristic_speed,
                    Styled(lc.drive, "drive"),
                    lc.phi2 if not lc.summary["error"] else lc.summary["error"],
                    *[lc.en_phi2[h] for h in codes.HOISTING_CLASSES],
                    lc.reached_class,
                ]
                for lc in result.load_cases
            ],
        ),
        "<h2>The hoist load over the whole drive profile</h2>"
        "<p>φ2 is the hoist load of the lift-off at the class's characteristic speed. A drive that "
        "lifts off slowly and then accelerates the hanging load to the rated speed loads the hoist "
        "again: that is EN 13001-2:2014's φ5 (4.2.3.1, loads from the acceleration of drives), not "
        "φ2. The peak over the whole profile, beside φ2:</p>",
        _table(
            ["class", "combination", "φ2 simulated", "peak over the whole profile / m g", "profile"],
            [
                [
                    lc.drive_class,
                    lc.combination,
                    lc.summary["phi2"],
                    "—" if lc.profile_phi2 is None else lc.profile_phi2,
                    lc.profile,
                ]
                for lc in result.load_cases
                if not lc.summary["error"]
            ],
        ),
        _profile_warning(result),
        "<p>The girder: the paper's deflection amplification (eq. 32, dynamic over static deflection "
        "under the hanging payload) is not EN 13001-2's φ1 (the self-weight excitation factor).</p>",
        _table(
            [
                "class",
                "combination",
                "deflection amplification (eq. 32)",
                "max deflection (m)",
                "with self-weight (m)",
                "max bending moment with self-weight (N m)",
                "bending stress with self-weight (Pa)",
            ],
            [
                [
                    lc.drive_class,
                    lc.combination,
                    lc.summary["phi1"],
                    lc.summary["max_beam_deflection"],
                    lc.summary["total_max_beam_deflection"],
                    lc.summary["total_max_bending_moment"],
                    "no section modulus"
                    if lc.summary["max_bending_stress"] is None
                    else lc.summary["max_bending_stress"],
                ]
                for lc in result.load_cases
                if not lc.summary["error"]
            ],
        ),
    ]
    for name, title in (
        ("design_phi2_classes.png", "φ2 against the characteristic speed"),
        ("design_monte_carlo.png", "Monte Carlo envelope"),
    ):
        if name in images:
            b64 = base64.b64encode(images[name]).decode()
            parts.append(f'<h2>{title}</h2><img alt="{title}" src="data:image/png;base64,{b64}">')
    mcs = [lc for lc in result.load_cases if lc.monte_carlo]
    if mcs:
        parts.append(
            _table(
                [
                    "class",
                    "combination",
                    "samples",
                    "failed",
                    "mean",
                    "95th",
                    "99th",
                    "max",
                    f"design value ({result.percentile:g}th)",
                ],
                [
                    [
                        lc.drive_class,
                        lc.combination,
                        lc.monte_carlo["valid"],
                        lc.monte_carlo["failed"],
                        lc.monte_carlo["mean"],
                        lc.monte_carlo["p95"],
                        lc.monte_carlo["p99"],
                        lc.monte_carlo["max"],
                        lc.monte_carlo["design_value"],
                    ]
                    for lc in mcs
                ],
            )
        )
        mc = mcs[0].monte_carlo
        parts.append(
            f"<p>Sampled (seed {mc['seed']}, {mc['requested']} samples per load combination):</p>"
            + _table(
                ["case path", "distribution", "a", "b"],
                [[p, d[0], float(d[1]), float(d[2])] for p, d in mc["distributions"].items()],
            )
            + "<p>uniform: a = low, b = high; normal: a = mean, b = standard deviation.</p>"
        )
    if result.phi3:
        p3 = result.phi3
        parts += [
            "<h2>φ3: part of the payload let go (EN 13001-2:2014 4.2.2.3)</h2>",
            _table(
                ["quantity", "value"],
                [
                    ["released mass Δm (kg)", p3["released_mass"]],
                    ["released at, after lift-off (s)", p3["after_lift_off"]],
                    ["drive", f"{p3['drive_class']} A1/B1: {p3['drive']}"],
                    ["φ3 simulated = least hoist load after the release / (m g)", p3["simulated"]],
                    [
                        f"φ3 EN 13001-2 = 1 − (Δm/m)(1 + β3), β3 = {p3['beta3']:g} ({p3['release_rate']})",
                        p3["en13001_phi3"],
                    ],
                ],
            ),
        ]
    parts += [
        "<h2>The other codes at the rated speed</h2>",
        _table(
            ["code", "factor on the hoist load", "source"],
            [[k, v, _source(k)] for k, v in result.other_codes.items()],
        ),
        "<p>The standards' texts could not be checked from here; the numbers and clauses are as in "
        "wide use. EN 13001-2 Table 2B's C1 speed for HD3 is taken as v_h,max (the creep lost); some "
        "readings of the table give v_h,cs there.</p>",
    ]
    if result.errors:
        parts.append(
            "<h2>Profiles that failed</h2><ul>"
            + "".join(f"<li>{html.escape(e)}</li>" for e in result.errors)
            + "</ul>"
        )
    from ..results.provenance import provenance

    parts.append(
        "<h2>Provenance</h2>"
        + _table(
            ["", ""], [[k, v] for k, v in provenance(result.case, "exact (closed form per regime)").items()]
        )
    )
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>hoistdyn design: {html.escape(result.case.name)}</title>"
        f"<style>{CSS}</style></head><body>{''.join(parts)}</body></html>"
    )


def _source(name: str) -> str:
    if name.startswith("EN"):
        return "EN 13001-2:2014 4.2.2.2, Table 2A (HD1, A1/B1)"
    if name.startswith("FEM"):
        return "FEM 1.001 (1998) 2.2.2.1.1: 1 + 0.6 V_L, ≥ 1.15, V_L ≤ 1 m/s"
    if name.startswith("DIN"):
        return "DIN 15018-1 (1984) Table 2"
    return "CMAA 70 (2020) 3.3.2.1.1.3: HLF = 0.005/fpm, 0.15..0.5"
