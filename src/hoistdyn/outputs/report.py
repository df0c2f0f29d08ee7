"""A self-contained HTML report of one run (figures embedded, no network needed)."""

from __future__ import annotations

import base64
import html
from typing import TYPE_CHECKING, NamedTuple

from ..model import labels
from .plots import CAPTIONS, run_images

if TYPE_CHECKING:
    from ..results.simulate import SimulationResult

CSS = """body{font-family:system-ui,sans-serif;max-width:75em;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:0.25em 0.6em}
th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}.bad{color:#b00;font-weight:bold}
.ok{color:#070}img{max-width:100%;border:1px solid #ddd;margin:0.3em 0}
figure{margin:1em 0 2em}figcaption{font-size:0.9em;color:#444}td.drive{min-width:16em}"""


def _flatten(d, prefix=""):
    for k, v in d.items():
        path = f"{prefix}{k}"
        if isinstance(v, dict):
            yield from _flatten(v, path + ".")
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for i, item in enumerate(v):
                yield from _flatten(item, f"{path}[{i}].")
        else:
            yield path, v, labels.UNITS.get(k, "")


class Styled(NamedTuple):
    """A table cell shown in a CSS class (``ok``, ``bad``)."""

    text: str
    css: str


def _text(v) -> str:
    """A value as a table shows it: numbers to 6 digits, lists and tuples in full, comma-separated."""
    if isinstance(v, bool | int) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_text(e) for e in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_text(e)}" for k, e in v.items()) + "}"
    return str(v)


def html_table(header: list[str], rows: list[list]) -> str:
    """An HTML table: floats to 6 digits, right-aligned; a :class:`Styled` value is a styled cell;
    lists, tuples and dicts appear in full."""

    def cell(v):
        if isinstance(v, Styled):
            return f'<td class="{v.css}">{html.escape(str(v.text))}</td>'
        if isinstance(v, float):
            return f'<td class="n">{v:.6g}</td>'
        return f"<td>{html.escape(_text(v))}</td>"

    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(cell(v) for v in r) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def html_image(images: dict[str, bytes], name: str) -> str:
    """The PNG ``images[name]`` embedded in a paragraph (empty when there is none)."""
    import base64

    if name not in images:
        return ""
    data = base64.b64encode(images[name]).decode()
    return f'<p><img alt="{html.escape(name)}" src="data:image/png;base64,{data}"></p>'


def _table(caption: str, header: list[str], rows: list[list]) -> str:
    return f"<h2>{html.escape(caption)}</h2>\n{html_table(header, rows)}\n"


def warnings_block(messages: list[str]) -> str:
    """The run's warnings at the top of the report (empty when there are none)."""
    if not messages:
        return ""
    items = "".join(f"<li>{html.escape(m)}</li>" for m in messages)
    return f"<h2>Warnings</h2><ul class='bad'>{items}</ul>"


def html_report(
    result: SimulationResult,
    convergence: dict | None = None,
    images: dict[str, bytes] | None = None,
    warnings: list[str] | None = None,
) -> str:
    """The report as one HTML string; ``images`` are PNG bytes by file name (made if not given).

    ``convergence``: :func:`hoistdyn.studies.convergence.modal_convergence` of the result (without it
    the checks table has no convergence rows). ``warnings``: the run's warnings (``hoistdyn run``
    passes what it caught); by default those the simulation gave (``result.warnings``).
    """
    s, case = result.summary, result.case
    a = case.analysis
    images = images if images is not None else run_images(result)
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>hoistdyn: {html.escape(case.name)}</title>"
        f"<style>{CSS}</style></head><body>",
        f"<h1>hoistdyn report: {html.escape(case.name)}</h1>",
        warnings_block(result.warnings if warnings is None else warnings),
        f"<p>Formulation <b>{a.formulation}</b>, solver <b>{a.solver}</b>, {result.modes.n} modes, "
        f"{a.duration:g} s of lifting after lift-off. Equation and table numbers refer to the paper.</p>",
    ]
    parts.append(
        _table(
            "Case inputs",
            ["field", "value", "unit"],
            [
                [p, v if not isinstance(v, int | float) else float(v), u]
                for p, v, u in _flatten(case.model_dump(exclude_none=True))
            ],
        )
    )
    parts.append(
        _table(
            "Eigenfrequencies of the mass-loaded girder (the paper's Table 4)",
            ["mode", "β", "f (Hz)"],
            [
                [j + 1, float(b), float(f)]
                for j, (b, f) in enumerate(zip(result.modes.beta, result.modes.frequencies_hz))
            ],
        )
    )
    pos = s["carriage_positions"]
    rows = [
        [f"y{i + 1}0, {labels.carriage(i, pos[i])} displacement", float(y), "m"]
        for i, y in enumerate(s["carriage_displacement_at_lift_off"])
    ]
    rows += [
        [f"v{i + 1}0, {labels.carriage(i, pos[i])} velocity", float(v), "m/s"]
        for i, v in enumerate(s["carriage_velocity_at_lift_off"])
    ]
    rows.append(
        [
            "t1, lift-off: the ground carries nothing (eq. 22 for the release model)",
            float(s["lift_off_time"]),
            "s",
        ]
    )
    parts.append(_table("State at lift-off (the paper's Table 5)", ["quantity", "value", "unit"], rows))
    G = labels.GIRDER
    rows = [
        [f"{labels.carriage_peak(i)}, max |{labels.carriage(i, pos[i])} displacement|", float(d), "m"]
        for i, d in enumerate(s["max_carriage_displacement"])
    ]
    rows += [
        [f"{G}, max |girder deflection| (the paper's D3)", float(s["max_beam_deflection"]), "m"],
        [
            f"x, t of {G}",
            f"{s['max_beam_deflection_position']:.4g} m, {s['max_beam_deflection_time']:.4g} s",
            "",
        ],
        [f"y_s, static deflection at x of {G}", float(s["static_deflection"]), "m"],
        ["max |girder deflection| with self-weight", float(s["total_max_beam_deflection"]), "m"],
        [f"{labels.MOMENT}, max bending moment of the ropes' loads", s["max_bending_moment"] / 1e3, "kN m"],
        [
            f"x, t of {labels.MOMENT}",
            f"{s['max_bending_moment_position']:.4g} m, {s['max_bending_moment_time']:.4g} s",
            "",
        ],
        ["max bending moment, payload hanging at rest", s["static_bending_moment"] / 1e3, "kN m"],
        [
            "max bending moment of the self-weight (girder, carriages)",
            s["self_weight_bending_moment"] / 1e3,
            "kN m",
        ],
        ["max bending moment with self-weight", s["total_max_bending_moment"] / 1e3, "kN m"],
        [
            "max bending stress with self-weight (M / W)",
            "no section modulus given" if s["max_bending_stress"] is None else s["max_bending_stress"] / 1e6,
            "MPa",
        ],
        ["F, max (F1 + F2)", s["max_rope_force_sum"] / 1e3, "kN"],
        ["max F1, F2 (left, right rope)", " / ".join(f"{v / 1e3:.6g}" for v in s["max_rope_force"]), "kN"],
        ["min F1, F2 after lift-off", " / ".join(f"{v / 1e3:.6g}" for v in s["min_rope_force"]), "kN"],
        [
            "supports leave the ground (a / b)",
            " / ".join(f"{v:.6g}" for v in s["support_lift_off_times"]),
            "s",
        ],
        ["max support reaction", s["max_support_reaction"] / 1e3, "kN"],
        ["rope slack events / landings", f"{s['slack_events']} / {s['landings']}", ""],
        [f"φ1 = {G} / y_s (eq. 32)", float(s["phi1"]), ""],
        ["φ2 = F / (m g) (eq. 33)", float(s["phi2"]), ""],
        [
            "payload velocity min / max",
            f"{s['payload_velocity_range'][0]:.4g} / {s['payload_velocity_range'][1]:.4g}",
            "m/s",
        ],
        [
            "payload angle min / max / mean",
            f"{s['payload_angle_range_deg'][0]:.4g} / "
            f"{s['payload_angle_range_deg'][1]:.4g} / {s['payload_angle_mean_deg']:.4g}",
            "deg",
        ],
    ]
    parts.append(_table("Results (the paper's Table 6, extended)", ["quantity", "value", "unit"], rows))
    change = s["rope_length_change"]
    checks = [
        [
            "rope length change v0 t / l0 (assumption 4, eq. 30)",
            f"{100 * change:.2f} %",
            Styled("holds (< 5 %)", "ok") if change < 0.05 else Styled("violated (≥ 5 %)", "bad"),
        ]
    ]
    for key, label in (("max_beam_deflection", labels.GIRDER), ("max_rope_force_sum", "F")):
        if convergence is None:  # no study handed over: no row
            break
        n1, n2 = convergence["modes"]
        v1, v2 = convergence[key]
        rel = abs(v2 / v1 - 1)
        checks.append(
            [
                f"modal convergence of {label}: {n1} → {n2} modes",
                f"{100 * rel:.3f} %",
                Styled("converged (< 1 %)", "ok") if rel < 0.01 else Styled("add modes (≥ 1 %)", "bad"),
            ]
        )
    least = min(s["min_rope_force"])
    if a.tension_only:
        checks.append(
            [
                "ropes after lift-off (tension-only)",
                f"least force {least / 1e3:.4g} kN, {s['slack_events']} slack events",
                Styled("a rope goes slack", "bad") if least <= 0 else Styled("ropes stay taut", "ok"),
            ]
        )
    else:
        checks.append(
            [
                "smallest rope force after lift-off (linear ropes may push)",
                f"{least / 1e3:.4g} kN",
                Styled(
                    "a rope would push: use tension-only ropes"
                    + (" (with formulation = consistent)" if a.formulation == "paper" else ""),
                    "bad",
                )
                if least < 0
                else Styled("ropes stay in tension", "ok"),
            ]
        )
    parts.append(_table("Assumption checks", ["check", "value", "verdict"], checks))
    parts.append("<h2>Figures</h2>")
    for name, png in images.items():
        b64 = base64.b64encode(png).decode("ascii")
        parts.append(
            f"<figure><img alt='{html.escape(name)}' src='data:image/png;base64,{b64}'>"
            f"<figcaption>{html.escape(CAPTIONS.get(name, ''))} <code>{html.escape(name)}</code>"
            "</figcaption></figure>"
        )
    from ..results.provenance import DERIVED_UNITS, derived_inputs, provenance

    derived = [
        [k, ", ".join(f"{x:.6g}" for x in v) if isinstance(v, list) else float(v), DERIVED_UNITS[k]]
        for k, v in derived_inputs(case).items()
    ]
    parts.append(
        _table(
            "Derived inputs (EI eq. 29, rho A eq. 2, k eq. 31, l1, l2)",
            ["quantity", "value", "unit"],
            derived,
        )
    )
    parts.append(_table("Provenance", ["", "value"], [[k, v] for k, v in provenance(case).items()]))
    parts.append("</body></html>")
    return "\n".join(parts)
