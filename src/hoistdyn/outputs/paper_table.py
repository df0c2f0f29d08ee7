"""The comparison with the paper's published numbers as a Markdown table (``hoistdyn paper``)."""

from __future__ import annotations

from ..studies.paper import PaperComparison, printed


def _g(v) -> str:
    return "–" if v is None else f"{v:.4g}"


def markdown_table(cmp: PaperComparison) -> str:
    """The comparison as a Markdown table (the README shows it)."""
    names = list(cmp.models)
    lines = [
        "| quantity | published MATLAB | published ADAMS | "
        + " | ".join(f"hoistdyn {n} (Δ %)" for n in names)
        + " |",
        "|" + "---|" * (3 + len(names)),
    ]
    for r in cmp.rows():
        cells = []
        for n in names:
            d = r[f"{n}_difference_percent"]
            cells.append(f"{_g(r[n])} ({'–' if d is None else f'{d:+.0f}'})")
        unit = f" ({r['unit']})" if r["unit"] else ""
        lines.append(
            f"| {r['quantity']}{unit} | {printed(r['published_matlab_as_printed'])} | "
            f"{printed(r['published_adams_as_printed'])} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)
