"""Issue 10: figures as a reader sees them -- no text box overlaps another, legends stay off the data,
nothing is cut off, every mark is explained, titles are in words (the paper's figure numbers go in
the captions). The boxes are the ones matplotlib reports after drawing."""

import itertools

import numpy as np
import pandas as pd
import pytest
from matplotlib.transforms import Bbox

import hoistdyn as hd
from conftest import edit
from hoistdyn.outputs import plots
from test_lift_off_reference import CASES

#: boxes may touch (anti-aliasing, rounding of the extents): overlaps below 1.5 px are not overlaps
TOL = 1.5


def _ticks(axis):
    return [t.label1 for t in axis._update_ticks() if t.label1.get_visible()] + [
        t.label2 for t in axis._update_ticks() if t.label2.get_visible()
    ]


def boxes(fig):
    """(what, window extent) of every visible text (each legend as one box) after tight_layout."""
    fig.tight_layout()
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    out = []
    for ax in fig.axes:
        texts = [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        texts += [ax.xaxis.get_offset_text(), ax.yaxis.get_offset_text()]
        texts += _ticks(ax.xaxis) + _ticks(ax.yaxis)
        out += [
            (t.get_text(), t.get_window_extent(r)) for t in texts if t.get_visible() and t.get_text().strip()
        ]
        if (leg := ax.get_legend()) is not None:
            out.append((f"legend of {ax.get_title() or ax.get_ylabel()}", leg.get_window_extent(r)))
    return out


def _overlap(a: Bbox, b: Bbox) -> float:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return min(w, h) if w > 0 and h > 0 else 0.0


def check(fig, name):
    bx = boxes(fig)
    W, H = fig.canvas.get_width_height()
    for what, b in bx:
        assert b.x0 >= -TOL and b.y0 >= -TOL and b.x1 <= W + TOL and b.y1 <= H + TOL, (
            f"{name}: {what!r} cut off"
        )
    for (wa, a), (wb, b) in itertools.combinations(bx, 2):
        assert _overlap(a, b) <= TOL, f"{name}: {wa!r} overlaps {wb!r}"
    r = fig.canvas.get_renderer()
    data = [ax.get_window_extent(r) for ax in fig.axes if ax.get_label() != "<colorbar>"]
    for ax in fig.axes:
        if (leg := ax.get_legend()) is not None:
            lb = leg.get_window_extent(r)
            assert all(_overlap(lb, d) <= TOL for d in data), f"{name}: the legend covers the data"
            # every mark explained: each line, marker and band drawn has a legend entry
            labelled = {t.get_text() for t in leg.get_texts()}
            for art in ax.lines + ax.collections + ax.patches:
                lab = art.get_label()
                if lab and not lab.startswith("_"):
                    assert lab in labelled, f"{name}: {lab!r} not in the legend"
    for ax in fig.axes:
        assert "analogue" not in ax.get_title() and "Fig." not in ax.get_title(), name


def _run_cases():
    linear = edit(hd.paper_case(), hoist={"speed": 0.6}, analysis={"ropes": "linear"})
    slack = hd.builtin_case("paper-on-ground").replace(hoist={"speed": 0.6})
    three = hd.loads_case(CASES["supports_ramp_three_carriages"])
    close = hd.paper_case().replace(
        carriage=[
            *[c.model_dump(exclude_none=True) for c in hd.paper_case().carriage],
            {"position": 5.9, "mass": 500.0},
        ]
    )
    return {"paper": hd.paper_case(), "linear": linear, "slack": slack, "three": three, "close": close}


@pytest.fixture(scope="module", params=list(_run_cases()))
def run_figures(request):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = hd.simulate(_run_cases()[request.param])
    figs = plots.run_figures(result)
    yield request.param, result, figs
    import matplotlib.pyplot as plt

    for f in figs.values():
        plt.close(f)


def test_run_figures_have_no_overlapping_text(run_figures):
    case, _, figs = run_figures
    assert set(figs) == set(plots.CAPTIONS)  # every figure has its caption
    for name, fig in figs.items():
        check(fig, f"{case}/{name}")


def test_peaks_are_marked_with_value_and_time(run_figures):
    case, result, figs = run_figures
    s = result.summary
    leg = {name: [t.get_text() for t in f.axes[0].get_legend().get_texts()] for name, f in figs.items()}
    F = s["max_rope_force_sum"] / 1e3
    assert any(t.startswith(f"F = max sum {F:.4g} kN at t = ") for t in leg["rope_forces.png"]), leg[
        "rope_forces.png"
    ]
    D = s["max_beam_deflection"] * 1e3
    assert any(f"D_girder = {D:.4g} mm" in t for t in leg["beam_deflection_envelope.png"])
    M = s["total_max_bending_moment"] / 1e3
    assert any(f"{M:.4g} kN m" in t for t in leg["bending_moment_envelope.png"])
    for i, d in enumerate(s["max_carriage_displacement"]):
        # the figure's sample of the displacement peaks within the output step of the exact one
        got = [t for t in leg["carriage_displacement.png"] if t.startswith(f"D{i + 1} = ")]
        assert len(got) == 1 and float(got[0].split()[2]) == pytest.approx(d * 1e3, rel=1e-3)


def test_slack_and_compression_are_shown(run_figures):
    case, result, figs = run_figures
    texts = [t.get_text() for t in figs["rope_forces.png"].axes[0].get_legend().get_texts()]
    pushes = min(result.summary["min_rope_force"]) < 0
    assert pushes == (case == "linear")
    assert ("compression: a wire rope cannot push" in texts) == pushes
    if case == "slack":
        assert result.summary["slack_events"] > 0 and any(t.endswith("slack") for t in texts)


def test_sweep_and_code_figures_have_no_overlapping_text():
    rng = np.random.default_rng(1)
    v, k = np.meshgrid(np.linspace(0.05, 0.5, 5), np.linspace(1e6, 5e6, 4))
    df = pd.DataFrame(
        {
            "hoist.speed": v.ravel(),
            "carriage[0].rope.stiffness": k.ravel(),
            "phi2": 1 + v.ravel() + 0.01 * rng.random(v.size),
            "max_beam_deflection": 0.01 * v.ravel(),
            "total_max_bending_moment": 1e5 * v.ravel(),
            "max_bending_stress": [np.nan] * v.size,
            "error": [None] * (v.size - 1) + ["bad"],
        }
    )
    check(plots.sweep_map_figure(df, "hoist.speed", "carriage[0].rope.stiffness"), "map")
    check(plots.sweep_line_figure(df, "carriage[0].rope.stiffness"), "line")
    check(plots.phi2_speed_figure(df), "phi2 speed")


def test_the_check_finds_what_the_issue_reported():
    """The checker itself: the old layouts it must reject (long stacked y-labels, a legend on the curves)."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for ax, lab in zip(
        axes,
        [
            "payload centre rise y (mm)",
            "payload centre velocity (m/s)",
            "payload rotation θc (deg, clockwise +)",
        ],
    ):
        ax.plot([0, 1], [0, 1], label="y")
        ax.set_ylabel(lab)
    with pytest.raises(AssertionError, match="overlaps"):
        check(fig, "stacked labels")
    fig, ax = plt.subplots()
    ax.plot(np.linspace(0, 1, 50), np.linspace(0, 1, 50) ** 2, label="curve")
    ax.legend(loc="upper left")
    with pytest.raises(AssertionError, match="covers the data"):
        check(fig, "legend inside")
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], "r^", label="peak")
    ax.legend([ax.lines[0]], ["something else"], loc="upper left", bbox_to_anchor=(1.01, 1))
    with pytest.raises(AssertionError, match="not in the legend"):
        check(fig, "unexplained mark")
    plt.close("all")


def test_sweep_figures_label_their_axes_with_units(paper):
    """Sweep figures labelled axes with bare case paths (`hoist.speed`) and no units."""
    import matplotlib.pyplot as plt

    df = hd.sweep(paper, {"hoist.speed": [0.1, 0.2], "payload.centre": [3.5, 4.3]})
    fig = plots.sweep_map_figure(df, "hoist.speed", "payload.centre")
    assert (
        fig.axes[0].get_xlabel() == "hoist.speed (m/s)" and fig.axes[0].get_ylabel() == "payload.centre (m)"
    )
    plt.close(fig)
    fig = plots.sweep_line_figure(df[df["payload.centre"] == 3.5], "hoist.speed")
    assert fig.axes[0].get_xlabel() == "hoist.speed (m/s)"
    plt.close(fig)
    fig = plots.phi2_speed_figure(df, "hoist.speed", ["payload.centre"])
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "payload.centre = 3.5 m" in legend
    plt.close(fig)


def test_the_payload_figures_give_the_time_mean_a_unit(paper_result):
    import matplotlib.pyplot as plt

    fig = plots.payload_lifting_figure(paper_result.to_xarray(), "payload_angle")
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(t.startswith("time mean") and t.endswith("deg") for t in legend), legend
    plt.close(fig)


def _line(ax, prefix: str):
    (line,) = [ln for ln in ax.lines if ln.get_label().startswith(prefix)]
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def test_the_plotted_data_are_the_summary_and_the_histories_in_the_labelled_units(run_figures):
    """Each curve is the dataset's history in the unit its axis names (kN, mm, m/s), and each
    marked peak is the summary's value at the summary's time or place: a figure that plotted metres
    under a millimetre label, or a peak of another run, fails here. (The rope forces' peaks were
    the largest samples, up to 5e-5 s and 5e-7 off the summary's certified ones.)"""
    case, result, figs = run_figures
    s, ds = result.summary, result.to_xarray()
    t = ds["time"].values
    ax = figs["rope_forces.png"].axes[0]
    assert "kN" in ax.get_ylabel()
    x, y = _line(ax, "F1 + F2")
    np.testing.assert_allclose(x, t)
    np.testing.assert_allclose(y, ds["rope_force_sum"].values / 1e3, rtol=1e-12, atol=1e-12)
    x, y = _line(ax, "F = max sum")
    assert (x[0], y[0]) == pytest.approx(
        (s["max_rope_force_sum_time"], s["max_rope_force_sum"] / 1e3), rel=1e-12
    )
    for i in (1, 2):
        x, y = _line(ax, f"F{i}, rope {i}")
        np.testing.assert_allclose(y, ds["rope_force"].sel(rope=i).values / 1e3, rtol=1e-12, atol=1e-12)
        x, y = _line(ax, f"max F{i} ")
        assert (x[0], y[0]) == pytest.approx(
            (s["max_rope_force_time"][i - 1], s["max_rope_force"][i - 1] / 1e3), rel=1e-12
        )
    ax = figs["carriage_displacement.png"].axes[0]
    assert "mm" in ax.get_ylabel()
    for i, c in enumerate(ds["carriage"].values):
        _, y = _line(ax, f"carriage {c} (")
        np.testing.assert_allclose(y, ds["carriage_displacement"].sel(carriage=c).values * 1e3, rtol=1e-12)
        _, y = _line(ax, f"D{c} = ")
        assert abs(y[0]) == pytest.approx(s["max_carriage_displacement"][i] * 1e3, rel=1e-12)
    ax = figs["beam_deflection_envelope.png"].axes[0]
    assert "mm" in ax.get_ylabel()
    x, y = _line(ax, "D_girder = ")
    assert (x[0], abs(y[0])) == pytest.approx(
        (s["max_beam_deflection_position"], s["max_beam_deflection"] * 1e3), rel=1e-12
    )
    ax = figs["bending_moment_envelope.png"].axes[0]
    assert "kN m" in ax.get_ylabel()
    x, y = _line(ax, "max with self-weight")
    assert (x[0], y[0]) == pytest.approx(
        (s["total_max_bending_moment_position"], s["total_max_bending_moment"] / 1e3), rel=1e-12
    )
    ax = figs["payload_rise.png"].axes[0]
    assert "mm" in ax.get_ylabel()
    lifting = ds["lifting_time"].values
    x, y = _line(ax, "rise y")
    keep = ~np.isnan(lifting)
    np.testing.assert_allclose(x, lifting[keep])
    np.testing.assert_allclose(y, ds["payload_displacement"].values[keep] * 1e3, rtol=1e-12, atol=1e-12)
    ax = figs["hoist_speed.png"].axes[0]
    assert "m/s" in ax.get_ylabel()
    _, y = _line(ax, "hoist speed")
    np.testing.assert_allclose(y, ds["hoist_speed"].values, rtol=1e-12)
    for ax in (figs["rope_forces.png"].axes[0], figs["carriage_displacement.png"].axes[0]):
        x, _ = _line(ax, "lift-off t1 = ")
        assert x[0] == pytest.approx(s["lift_off_time"], rel=1e-12)
