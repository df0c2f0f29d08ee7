"""Issue 10: the documentation builds without warnings, and every example in it runs.

Each page's Python blocks run in order in one namespace (as a reader would paste them), each
``hoistdyn`` command of its shell blocks runs through the CLI, each TOML block is a valid case (or
[design] table); every case-file key and every summary key is documented.
"""

import contextlib
import io
import re
import shlex
import subprocess
import sys
import tomllib
import typing
import warnings
from pathlib import Path

import pytest
from pydantic import BaseModel

import hoistdyn as hd
from hoistdyn.cli import main
from hoistdyn.model.case import Design

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def blocks(path: Path, lang: str) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", path.read_text(), flags=re.S | re.M)


def test_docs_build_without_warnings(tmp_path):
    pytest.importorskip("mkdocs")
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "-f",
            str(ROOT / "mkdocs.yml"),
            "-d",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    assert "WARNING" not in p.stderr, p.stderr
    assert (tmp_path / "index.html").exists() and (tmp_path / "case-file" / "index.html").exists()


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A directory with the my-crane.toml the examples read."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my-crane.toml").write_text(hd.builtin_case_text("paper-on-ground"))
    return tmp_path


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p, "python")], ids=lambda p: p.name)
def test_python_examples_run(page, workdir):
    ns: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for code in blocks(page, "python"):
            exec(compile(code, str(page), "exec"), ns)


def _commands(page: Path) -> list[str]:
    out = []
    for block in blocks(page, "bash"):
        for line in block.splitlines():
            line = line.strip()
            if line.startswith("hoistdyn "):
                out.append(re.split(r"\s+#", line)[0])
    return out


@pytest.mark.parametrize("page", [p for p in PAGES if _commands(p)], ids=lambda p: p.name)
def test_shell_examples_run(page, workdir):
    for cmd in _commands(page):
        argv = shlex.split(cmd)[1:]
        target = None
        if ">" in argv:
            target = Path(argv[argv.index(">") + 1])
            argv = argv[: argv.index(">")]
        buf = io.StringIO()
        with (
            contextlib.redirect_stdout(buf),
            contextlib.redirect_stderr(io.StringIO()),
            warnings.catch_warnings(),
        ):
            warnings.simplefilter("ignore")
            assert main(argv) == 0, cmd
        if target is not None:
            target.write_text(buf.getvalue())
            hd.load_case(target)


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p, "toml")], ids=lambda p: p.name)
def test_toml_examples_are_valid(page):
    for text in blocks(page, "toml"):
        data = tomllib.loads(text)
        if "beam" in data:
            hd.loads_case(text)
        elif "design" in data:
            Design(**data["design"])
        elif "fatigue" in data:  # a [fatigue] table, on the crane of the built-in paper-fatigue case
            hd.loads_case(hd.builtin_case_text("paper-fatigue").split("[fatigue]")[0] + text)


def _paths(model, prefix=""):
    for name, field in model.model_fields.items():
        subs = []
        for arg in (field.annotation, *typing.get_args(field.annotation)):
            for a in (arg, *typing.get_args(arg)):
                if isinstance(a, type) and issubclass(a, BaseModel):
                    subs.append(a)
        if subs:
            for s in subs:
                yield from _paths(s, f"{prefix}{name}.")
        else:
            yield prefix + name


def test_every_case_key_is_documented():
    text = (ROOT / "docs" / "case-file.md").read_text()
    missing = [p for p in _paths(hd.Case) if f"`{p}`" not in text]
    assert not missing, missing


def test_every_summary_key_is_documented(paper_result):
    text = (ROOT / "docs" / "results.md").read_text()
    missing = [k for k in paper_result.summary if f"`{k}`" not in text]
    assert not missing, missing


def test_outputs_speak_of_the_standards_and_physics_not_of_how_the_project_was_made(tmp_path):
    """design.html said "the issue that asked for this note"; codes.py "the search tool holds only ..."."""
    import re

    src = Path(hd.__file__).parent
    words = re.compile(r"\bthe issue\b|\bissue \d+\b|search tool", re.I)
    for p in src.rglob("*.py"):
        assert not words.search(p.read_text()), p
    case = tmp_path / "c.toml"
    case.write_text(hd.builtin_case_text("paper-on-ground") + '\n[design]\ndrive_class = "HD2"\n')
    assert main(["design", str(case), "--out", str(tmp_path / "o"), "--json"]) == 0
    assert not words.search((tmp_path / "o" / "design.html").read_text())
