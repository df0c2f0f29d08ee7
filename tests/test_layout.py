"""The package reads as its pipeline: model -> engine -> results -> checks -> studies -> outputs -> cli.

A module imports only modules of its own stage or of a stage below it (lazy imports inside functions
included), no two modules import each other, directly or round a longer loop, and the public API is
the one the README documents.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import hoistdyn as hd

PKG = Path(hd.__file__).parent

#: the stages, lowest first; ``_compiled`` (the compile options) lies below them all
STAGES = ["_compiled", "model", "engine", "results", "checks", "studies", "outputs", "cli"]

PUBLIC = {
    "BUILTIN_CASES", "AssumptionWarning", "BeamModes", "CalibrationError", "CalibrationResult", "Case",
    "CaseError", "DesignResult", "Exact", "RecordError", "calibrate",
    "FatigueResult", "OutputGrid", "ParameterPathError", "RK4", "SimulationError", "SimulationResult", "beam_modes",
    "builtin_case", "builtin_case_text", "case_from_dict", "compile_kernels", "design", "fatigue", "load_case", "loads_case",
    "paper_case", "paper_case_text", "sample", "sensitivity", "simulate", "sweep",
}  # fmt: skip


def _modules() -> dict[str, Path]:
    out = {}
    for p in PKG.rglob("*.py"):
        parts = list(p.relative_to(PKG).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(["hoistdyn", *parts])] = p
    return out


def _imports(name: str, path: Path) -> set[str]:
    """hoistdyn modules that ``name`` imports anywhere in its body (a package's names resolved to
    its modules where they are modules)."""
    is_pkg = path.name == "__init__.py"
    found = set()
    mods = _modules()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("hoistdyn")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join([*base, *([node.module] if node.module else [])])
            elif (node.module or "").startswith("hoistdyn"):
                target = node.module
            else:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                found.add(sub if sub in mods else target)
    return found - {name}


def _stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "hoistdyn"


GRAPH = {m: _imports(m, p) for m, p in _modules().items()}


def test_at_most_ten_entries_at_the_top():
    entries = [p.name for p in PKG.iterdir() if p.name != "__pycache__"]
    assert len(entries) <= 10, sorted(entries)
    assert {p.removesuffix(".py") for p in entries} == {*STAGES, "__init__"}


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if m != "hoistdyn"))
def test_a_module_imports_only_its_own_stage_and_those_below(module):
    here = STAGES.index(_stage(module))
    bad = sorted(i for i in GRAPH[module] if _stage(i) == "hoistdyn" or STAGES.index(_stage(i)) > here)
    assert not bad, f"{module} imports {bad} (a stage above it, or the package itself)"


def test_no_import_cycle():
    state: dict[str, int] = {}

    def visit(m, path):
        state[m] = 1
        for n in sorted(GRAPH.get(m, ())):
            if state.get(n) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*path[path.index(n) :], n]))
            if n not in state:
                visit(n, [*path, n])
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])


def test_every_stage_says_what_it_holds_and_may_import():
    for stage in STAGES[1:-1]:
        doc = ast.get_docstring(ast.parse((PKG / stage / "__init__.py").read_text()))
        assert doc and "Imports" in doc, stage


def test_only_the_cli_knows_the_command_line():
    for m, p in _modules().items():
        if m != "hoistdyn.cli":
            assert "argparse" not in p.read_text(), m
            assert "hoistdyn.cli" not in GRAPH[m], m


def test_the_public_api_imports_from_hoistdyn():
    assert set(hd.__all__) == PUBLIC
    for name in PUBLIC:
        assert getattr(hd, name) is not None
    assert isinstance(hd.__version__, str) and hd.__version__


def test_the_outputs_run_no_simulation():
    """Figures and reports receive results: no output module imports the engine or calls a run."""
    for m, p in _modules().items():
        if _stage(m) == "outputs":
            assert not {i for i in GRAPH[m] if _stage(i) == "engine"}, m
            text = p.read_text()
            for call in (
                "simulate(",
                "solve_group(",
                "summaries(",
                "sweep(",
                "sample(",
                "design(",
                "fatigue(",
            ):
                assert call not in text, (m, call)


def test_import_and_a_single_run_load_no_table_or_figure_library():
    """Issue 26 (a warm `hoistdyn run` in about a second): pandas and xarray cost ~0.6 s to import,
    matplotlib more, and a run without --out needs none of them; they load where they are used (a
    sweep's table, a record, the dataset, a figure). A fresh interpreter, so no other test's imports
    count."""
    import subprocess
    import sys

    code = (
        "import sys, warnings\nwarnings.simplefilter('ignore')\nimport hoistdyn as hd\n"
        "print(sorted(m for m in ('pandas', 'xarray', 'matplotlib', 'dask') if m in sys.modules))\n"
        "hd.simulate(hd.paper_case()).summary\n"
        "print(sorted(m for m in ('pandas', 'xarray', 'matplotlib', 'dask') if m in sys.modules))\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:2] == ["[]", "[]"], p.stdout
