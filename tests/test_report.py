"""Figures, the HTML report and the comparison with the paper (issue: figures and report)."""

from html.parser import HTMLParser

import pytest

import hoistdyn as hd
from hoistdyn.cli import main
from hoistdyn.outputs.paper_table import markdown_table
from hoistdyn.outputs.plots import run_figures
from hoistdyn.outputs.report import html_report
from hoistdyn.studies.paper import PUBLISHED, PaperComparison, printed


@pytest.fixture(scope="module")
def figures(paper_result):
    import matplotlib.pyplot as plt

    figs = run_figures(paper_result)
    yield figs
    for f in figs.values():
        plt.close(f)


@pytest.fixture(scope="module")
def slack_data():
    """Paper-on-ground at 0.6 m/s: the ropes go slack after lift-off."""
    import warnings

    import hoistdyn as hd

    case = hd.builtin_case("paper-on-ground").replace(hoist={"speed": 0.6}, analysis={"duration": 1.0})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hd.AssumptionWarning)
        return hd.simulate(case).to_xarray()


def _texts(ax):
    return ax.get_xlabel() + " " + ax.get_ylabel() + " " + ax.get_title()


def test_every_figure_has_lines_and_labelled_axes(figures):
    assert len(figures) == 12
    for name, fig in figures.items():
        for ax in fig.axes:
            assert ax.lines or ax.collections, name
            # (a bar chart's categories name its y axis themselves)
            assert ax.get_ylabel() or all(t.get_text() for t in ax.get_yticklabels()), name
        assert any(ax.get_xlabel() for ax in fig.axes), name


def test_paper_figures_use_the_lifting_time_and_units(figures, paper_result):
    for name, unit in (("payload_rise", "mm"), ("payload_velocity", "m/s"), ("payload_rotation", "deg")):
        fig = figures[f"{name}.png"]
        ax = fig.axes[0]
        assert "time since lift-off" in ax.get_xlabel() and unit in ax.get_ylabel()
        t = ax.lines[0].get_xdata()
        assert t[0] == pytest.approx(0.0, abs=1e-12)
        assert t[-1] == pytest.approx(paper_result.case.analysis.duration, rel=1e-9)


def test_phase_boundary_and_weight_are_marked(figures, paper_result):
    ax = figures["rope_forces.png"].axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert any("lift-off" in s for s in labels) and any("m g" in s for s in labels)
    assert {"F1 + F2, hoist load"} <= set(labels)
    weight = next(line for line in ax.lines if "m g" in line.get_label())
    assert weight.get_ydata()[0] == pytest.approx(98.1)


def test_envelope_shows_d3_and_static_deflection(figures, paper_result):
    ax = figures["beam_deflection_envelope.png"].axes[0]
    labels = " ".join(line.get_label() for line in ax.lines)
    assert "D_girder" in labels and "hanging at rest" in labels
    d3 = next(line for line in ax.lines if line.get_label().startswith("D_girder"))
    assert abs(d3.get_ydata()[0]) == pytest.approx(paper_result.summary["max_beam_deflection"] * 1e3)


def test_mode_shapes_mark_the_carriages(figures):
    ax = figures["mode_shapes.png"].axes[0]
    assert sum("mode" in line.get_label() for line in ax.lines) == 3
    assert [t.get_text() for t in ax.texts] == ["1", "2"]  # numbered above the dotted lines
    assert sum(line.get_label().startswith("carriages") for line in ax.lines) == 1


class _Tables(HTMLParser):
    def __init__(self):
        super().__init__()
        self.h2, self.tables, self.imgs, self._in_h2 = [], 0, [], False

    def handle_starttag(self, tag, attrs):
        self._in_h2 = tag == "h2"
        self.tables += tag == "table"
        if tag == "img":
            self.imgs.append(dict(attrs)["src"])

    def handle_data(self, data):
        if self._in_h2:
            self.h2.append(data)
            self._in_h2 = False


def test_html_report_is_self_contained_with_every_table(paper_result):
    conv = {"modes": (3, 6), "max_beam_deflection": (1.0, 1.001), "max_rope_force_sum": (1.0, 1.0)}
    text = html_report(paper_result, conv)
    p = _Tables()
    p.feed(text)
    for title in (
        "Case inputs",
        "the paper's Table 4",
        "the paper's Table 5",
        "the paper's Table 6",
        "Assumption checks",
        "Derived inputs",
        "Provenance",
    ):
        assert any(title in h for h in p.h2), title
    assert p.tables == 7
    assert len(p.imgs) == 12 and all(src.startswith("data:image/png;base64,") for src in p.imgs)
    assert "http" not in text.replace("data:image", "")
    assert "φ1" in text and "φ2" in text and "eq. 30" in text and "consistent" in text


def test_run_out_writes_report_and_pngs(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path)]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert {
        "summary.json",
        "results.nc",
        "report.html",
        "payload_rise.png",
        "bending_moment_envelope.png",
        "rope_forces.png",
        "mode_shapes.png",
    } <= names
    for p in tmp_path.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_paper_table_contains_every_published_value(paper_result):
    """Each published value appears with the digits the paper prints (10.6271, not 10.63)."""
    fake = PaperComparison({"consistent": paper_result.summary})
    table = markdown_table(fake)
    cells = {c.strip() for line in table.splitlines() for c in line.split("|")}
    for label, _, _, matlab, adams, _ in PUBLISHED:
        assert label in table
        assert printed(matlab) in cells
        if adams is not None:
            assert printed(adams) in cells
    for v in ("10.6271", "40.7298", "85.6621", "10.5138", "39.5935", "82.1520", "0.304", "126.46", "119.77"):
        assert v in cells
    assert "| F (Table 6) (kN) |" in table


def test_paper_command(capsys):
    assert main(["paper", "--no-multibody"]) == 0
    out = capsys.readouterr().out
    assert "published MATLAB" in out and "hoistdyn consistent" in out and "hoistdyn paper" in out


def test_lift_off_figures_show_the_regimes(slack_data):
    """Support reactions fall to 0 where each support leaves the ground; slack rope intervals are
    shaded where the force is 0; the timeline has one bar row per element; the drive speed is drawn."""
    import matplotlib.pyplot as plt

    from hoistdyn.outputs.plots import (
        hoist_speed_figure,
        regime_timeline_figure,
        rope_force_figure,
        support_reaction_figure,
    )

    ds = slack_data
    fig = support_reaction_figure(ds)
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert {"support a", "support b"} <= set(labels)
    assert sum("leaves the ground" in lb for lb in labels) == 2
    fig2 = rope_force_figure(ds)
    spans = [p for p in fig2.axes[0].patches if "slack" in (p.get_label() or "")]
    assert spans, "slack intervals are shaded"
    slack_times = ds.time.values[~ds.rope_taut.values[:, 0]]
    assert ds.rope_force.values[~ds.rope_taut.values[:, 0], 0].max() == 0 and len(slack_times)
    fig3 = regime_timeline_figure(ds)
    assert [t.get_text() for t in fig3.axes[0].get_yticklabels()] == [
        "support a on the ground",
        "support b on the ground",
        "rope 1 taut",
        "rope 2 taut",
    ]
    assert len(fig3.axes[0].collections) == 4
    fig4 = hoist_speed_figure(ds)
    assert fig4.axes[0].lines[0].get_ydata().max() == pytest.approx(0.6)
    for f in (fig, fig2, fig3, fig4):
        plt.close(f)


class _Cells(HTMLParser):
    """The rows of every table: lists of cell texts."""

    def __init__(self):
        super().__init__()
        self.rows, self._cell = [], None

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self.rows.append([])
        elif tag in ("td", "th"):
            self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.rows[-1].append(self._cell)
            self._cell = None


def test_the_case_inputs_table_shows_every_input_in_full(tmp_path):
    """ground.supports showed as 2.0 (the 5.7 became a CSS class) and design.uncertain as "uniform"."""
    case = hd.builtin_case("paper-on-ground").replace(
        design={"drive_class": "HD2", "uncertain": {"hoist.speed": ["uniform", 0.1, 0.15]}}
    )
    result = hd.simulate(case)
    p = _Cells()
    p.feed(html_report(result, None, {}))
    cells = {r[0]: r[1] for r in p.rows if len(r) >= 2}
    assert cells["ground.supports"] == "[2, 5.7]"
    assert cells["design.uncertain.hoist.speed"] == "[uniform, 0.1, 0.15]"
    assert cells["carriage[1].position"] == "5.7"
    units = {r[0]: r[2] for r in p.rows if len(r) >= 3}
    assert units["bending_stiffness_EI"] == "N m²" and units["rope_stiffness"] == "N/m"  # derived inputs
    assert units["hoist.speed"] == "m/s" and units["ground.supports"] == "m"
    dumped = dict(_flatten_inputs(case.model_dump(exclude_none=True)))
    assert set(dumped) <= set(cells)  # every input has its row


def _flatten_inputs(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict) and not (k == "uncertain" and not v):
            yield from _flatten_inputs(v, f"{prefix}{k}.")
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for i, item in enumerate(v):
                yield from _flatten_inputs(item, f"{prefix}{k}[{i}].")
        else:
            yield f"{prefix}{k}", v


def test_the_report_and_the_terminal_use_the_same_units(paper_result, capsys):
    """The CLI printed kN and kN m, the report N and N m."""
    p = _Cells()
    p.feed(html_report(paper_result, None, {}))
    rows = {r[0]: r for r in p.rows if len(r) == 3}
    s = paper_result.summary
    f = rows["F, max (F1 + F2)"]
    assert f[2] == "kN" and float(f[1]) == pytest.approx(s["max_rope_force_sum"] / 1e3, rel=1e-5)
    m = rows["max bending moment with self-weight"]
    assert m[2] == "kN m" and float(m[1]) == pytest.approx(s["total_max_bending_moment"] / 1e3, rel=1e-5)
    assert main(["run", "paper"]) == 0
    out = capsys.readouterr().out
    assert "max rope force sum F (kN)" in out and "with self-weight (kN m)" in out
