"""The fatigue note of ``hoistdyn fatigue``: figures and a self-contained ``fatigue.html``.

Everything shown is the fatigue study's (:class:`hoistdyn.studies.fatigue.FatigueResult`): the
histories, the counted cycles and the proof; nothing here computes a stress.
"""

from __future__ import annotations

import html

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..studies import fatigue_codes as fc  # noqa: E402
from ..studies.fatigue import FatigueResult  # noqa: E402
from .plots import png_bytes  # noqa: E402
from .report import CSS, Styled, warnings_block  # noqa: E402
from .report import html_image as _img  # noqa: E402
from .report import html_table as _table  # noqa: E402

MPA = 1e-6


def history_figure(result: FatigueResult, k: int):
    """The stress history σ(t) of each lift type at detail k, with the turning points counted."""
    fig, ax = plt.subplots(figsize=(8.2, 4.6))
    for lr in result.lifts:
        t, s = lr.display
        color = f"C{lr.index % 10}"
        label = f"{lr.index + 1}: {lr.case.payload.mass:g} kg at {lr.case.payload.centre:g} m"
        ax.plot(t, s[:, k] * MPA, color=color, lw=0.9, label=label)
        tp, sp = lr.histories[k]
        ax.plot(tp, sp * MPA, ".", color=color, ms=3)
        ax.axvline(lr.lift_off_time, color=color, lw=0.6, ls=":")
    d = result.details[k]
    ax.set_xlabel("time from the start of hoisting t (s)")
    ax.set_ylabel("stress range from unloaded Δσ(t) = M / W (MPa)")
    ax.set_title(f"Stress history of each lift type at '{d['name']}'", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right", title="lift type", title_fontsize=8)
    fig.text(
        0.01,
        0.005,
        "dots: the turning points counted (rainflow, with the unloaded state before and after); "
        "dotted lines: lift-off",
        fontsize=7.5,
        color="0.3",
    )
    fig.subplots_adjust(bottom=0.16)
    return fig


def range_figure(result: FatigueResult, k: int):
    """Cycles over the design life by stress range at detail k, stacked by lift type (log scale)."""
    fig, ax = plt.subplots(figsize=(8.2, 4.4))
    top = max(float(lr.cycles[k][:, 0].max()) if len(lr.cycles[k]) else 0.0 for lr in result.lifts)
    edges = np.linspace(0.0, top * MPA * 1.0001, 41) if top > 0 else np.linspace(0, 1, 41)
    bottom = np.zeros(len(edges) - 1)
    for lr in result.lifts:
        c = lr.cycles[k]
        n, _ = np.histogram(c[:, 0] * MPA, bins=edges, weights=c[:, 2] * lr.lifts)
        ax.bar(
            edges[:-1],
            n,
            width=np.diff(edges),
            bottom=bottom,
            align="edge",
            color=f"C{lr.index % 10}",
            label=f"{lr.index + 1}: {lr.case.payload.mass:g} kg",
        )
        bottom += n
    d = result.details[k]
    ax.set_yscale("log")
    if bottom.max() > 0:
        ax.set_ylim(bottom[bottom > 0].min() / 3, bottom.max() * 3)
    ax.set_xlabel("stress range Δσ (MPa)")
    ax.set_ylabel("cycles over the design life")
    ax.set_title(f"Rainflow count over the life at '{d['name']}'", fontsize=10)
    ax.axvline(d["max_stress_range"] * MPA, color="k", lw=0.8, ls="--", label="Δσ̂ (largest range)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, title="lift type", title_fontsize=8)
    return fig


def damage_figure(result: FatigueResult):
    """Palmgren-Miner damage of each detail by lift type, beside the codes' one range per lift
    (one panel per detail, each on its own scale)."""
    nd = len(result.details)
    fig, axes = plt.subplots(nd, 1, figsize=(8.2, 0.6 + 1.25 * nd), squeeze=False)
    rows = ["simulated", "codes: φ2", "EN 1991-3: φ_fat"]
    for ax, d in zip(axes[:, 0], result.details):
        left = 0.0
        for j, lr in enumerate(result.lifts):
            v = d["damage_by_lift_type"][j]
            ax.barh(
                0,
                v,
                left=left,
                color=f"C{lr.index % 10}",
                height=0.6,
                label=f"lift type {lr.index + 1}" if ax is axes[0, 0] else None,
            )
            left += v
        ax.barh(1, d["code_damage"]["phi2"]["damage"], color="0.55", height=0.6)
        ax.barh(2, d["code_damage"]["phi_fat"]["damage"], color="0.8", height=0.6)
        ax.set_yticks([0, 1, 2], rows, fontsize=8)
        ax.invert_yaxis()
        ax.set_title(f"{d['name']}: D = {d['damage']:.3g}", fontsize=9, loc="left")
        ax.grid(alpha=0.3, axis="x")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 3))
    axes[-1, 0].set_xlabel("damage over the design life D (Palmgren-Miner; 1 = the detail's life)")
    axes[0, 0].legend(
        fontsize=7.5,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        frameon=False,
        title="simulated",
        title_fontsize=8,
    )
    fig.suptitle(
        "Fatigue damage per detail: simulated lifts against the codes' single range per lift", fontsize=10
    )
    return fig


def fatigue_images(result: FatigueResult) -> dict[str, bytes]:
    out = {}
    for k in range(len(result.details)):
        out[f"fatigue_history_{k + 1}.png"] = png_bytes(history_figure(result, k), tight=False)
        out[f"fatigue_ranges_{k + 1}.png"] = png_bytes(range_figure(result, k))
    out["fatigue_damage.png"] = png_bytes(damage_figure(result))
    return out


def fatigue_html(result: FatigueResult, images: dict[str, bytes]) -> str:
    """The self-contained fatigue note (figures embedded)."""
    d = result.to_dict()
    f = result.case.fatigue
    cls = f" (class {f.lift_class}, {fc.CLAUSES['U_class']})" if f.lift_class else ""
    parts = [
        f"<h1>Fatigue note: girder details of '{html.escape(result.case.name)}'</h1>",
        "<p>Every lift type of the duty is simulated through pre-tensing, lift-off and its hanging "
        "oscillation; the stress history at each detail is counted by rainflow (ASTM E1049-85) and "
        f"proved as {fc.EN13001_3_1} asks, beside the codes' one stress range per lift.</p>",
        f"<p class='note'><b>Not checked against the standards' texts:</b> {html.escape(fc.UNCHECKED)}.</p>",
    ]
    parts.append(warnings_block(result.warnings))
    parts += [
        "<h2>Duty</h2>",
        f"<p>{f.total_lifts:.6g} lifts over the design life{html.escape(cls)}.</p>",
        _table(
            [
                "lift type",
                "mass (kg)",
                "share",
                "lifts",
                "centre (m)",
                "speed (m/s)",
                "drive",
                "lift-off t1 (s)",
                "followed after t1 (s)",
                "φ2 of the codes",
            ],
            [
                [
                    i + 1,
                    t["mass"],
                    t["share"],
                    t["lifts"],
                    t["centre"],
                    t["speed"],
                    Styled(t["drive"], "drive"),
                    t["lift_off_time"],
                    t["followed"] if t["settled"] else Styled(f"{t['followed']:g} (not settled)", "bad"),
                    t["code_phi2"],
                ]
                for i, t in enumerate(d["lift_types"])
            ],
        ),
        "<h2>Proof per detail</h2>",
        _table(
            [
                "detail",
                "x (m)",
                "W (m³)",
                "Δσ_c (MPa)",
                "m",
                "γ_mf",
                "s_m",
                "S",
                "Δσ̂_Sd (MPa)",
                "Δσ_Rd (MPa)",
                "Δσ̂_Sd / Δσ_Rd",
                "D",
                "ok",
            ],
            [
                [
                    x["name"],
                    x["position"],
                    x["section_modulus"],
                    x["category"] * MPA,
                    x["slope"],
                    x["partial_factor"],
                    x["s_m"],
                    x["S_class"],
                    x["max_stress_range"] * MPA,
                    "∞" if x["limit_stress_range"] is None else x["limit_stress_range"] * MPA,
                    x["utilisation"],
                    x["damage"],
                    Styled("✓", "ok") if x["ok"] else Styled("✗", "bad"),
                ]
                for x in d["details"]
            ],
        ),
        "<p>s_m = ν k_m: "
        + html.escape(fc.CLAUSES["stress_history"])
        + "; Δσ_Rd: "
        + html.escape(fc.CLAUSES["limit_stress_range"])
        + "; proof: "
        + html.escape(fc.CLAUSES["proof"])
        + "; γ_mf: "
        + html.escape(fc.CLAUSES["partial_factor"])
        + "; S: "
        + html.escape(fc.CLAUSES["S_class"])
        + "; D: "
        + html.escape(fc.CLAUSES["damage"])
        + ", D = (Δσ̂_Sd / Δσ_Rd)^m.</p>",
        "<h2>What the bounces cost: simulated damage against the codes' single range</h2>",
        _table(
            [
                "detail",
                "cycles per lift (by type)",
                "D simulated",
                "D codes (φ2)",
                "ratio",
                "D EN 1991-3 (φ_fat)",
                "ratio",
            ],
            [
                [
                    x["name"],
                    x["cycles_per_lift"],
                    x["damage"],
                    x["code_damage"]["phi2"]["damage"],
                    x["code_damage"]["phi2"]["ratio"] or "—",
                    x["code_damage"]["phi_fat"]["damage"],
                    x["code_damage"]["phi_fat"]["ratio"] or "—",
                ]
                for x in d["details"]
            ],
        ),
        f"<p>The codes' range: φ2 Δσ_static per lift, φ2 of {html.escape(fc.CLAUSES['phi2'])} for "
        f"{html.escape(result.classes[0])} and {html.escape(result.classes[1])}; EN 1991-3: "
        f"{html.escape(fc.CLAUSES['phi_fat'])}. Δσ_static is the hanging payload's moment at rest "
        "over W.</p>",
        _img(images, "fatigue_damage.png"),
    ]
    for k, x in enumerate(d["details"]):
        parts += [
            f"<h2>Detail '{html.escape(x['name'])}' at {x['position']:g} m</h2>",
            _img(images, f"fatigue_history_{k + 1}.png"),
            _img(images, f"fatigue_ranges_{k + 1}.png"),
        ]
    parts += [
        "<h2>Assumptions</h2><ul>"
        + "".join(f"<li>{html.escape(a)}</li>" for a in result.assumptions)
        + "</ul>"
    ]
    body = "\n".join(p for p in parts if p)
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>hoistdyn fatigue note</title>"
        f"<style>{CSS}</style></head><body>{body}</body></html>"
    )
