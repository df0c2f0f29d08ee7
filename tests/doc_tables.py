"""The field tables of the user's reference (docs/*.md "What hoistdyn ... --json holds")."""

import pathlib
import re

DOCS = pathlib.Path(__file__).parents[1] / "docs"


def documented_fields(page: str, heading: str) -> dict[str, list[str]]:
    """The section ``### {heading}`` of docs/``page``: each ``####`` level (without its backticks)
    -> the fields its table lists (the first column's ``code`` names)."""
    text = (DOCS / page).read_text()
    section = text.split(f"### {heading}", 1)[1].split("\n## ", 1)[0]
    levels = re.split(r"^#### (.+)$", section, flags=re.M)[1:]
    return {
        head.replace("`", "").strip(): re.findall(r"^\| `([A-Za-z0-9_]+)` \|", body, flags=re.M)
        for head, body in zip(levels[::2], levels[1::2])
    }
