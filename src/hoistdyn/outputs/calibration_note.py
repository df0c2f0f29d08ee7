"""The outputs of ``hoistdyn calibrate``: the calibrated case file, the figures and a self-contained
``calibration.html``.

Everything shown is the calibration's (:class:`hoistdyn.studies.calibration.CalibrationResult`):
the measured channels, the start and the fitted model's at the record's instants, the parameters and
their uncertainties; nothing here runs the model.
"""

from __future__ import annotations

import html

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..studies.calibration import CalibrationResult  # noqa: E402
from .plots import png_bytes  # noqa: E402
from .report import CSS, warnings_block  # noqa: E402
from .report import html_image as _img  # noqa: E402
from .report import html_table as _table  # noqa: E402


def calibrated_toml(result: CalibrationResult) -> str:
    """The case with the fitted values as a TOML case file; a header names the record (its SHA-256)
    and each fitted value with its standard error."""
    import tomli_w

    data = result.calibrated.model_dump(exclude_none=True)
    if "fatigue" in data and "lift_class" in data["fatigue"]:  # the case file's key
        data["fatigue"]["class"] = data["fatigue"].pop("lift_class")
    rec = result.record
    lines = [
        f"# calibrated by hoistdyn calibrate from case '{result.case.name}'",
        f"# record: {rec.source} ({len(rec.time)} rows; {', '.join(rec.names)})",
        f"# record sha256: {rec.sha256 or 'a table given in memory'}",
        "# fitted (value +- standard error, 95 % interval):",
    ]
    for p, v, s, (lo, hi) in zip(result.parameters, result.values, result.std_errors, result.ci95):
        lines.append(f"#   {p.path} = {v:.10g} +- {s:.3g}  [{lo:.6g}, {hi:.6g}]  (start {p.initial:.6g})")
    if any(p.path == "time_offset" for p in result.parameters):
        lines.append("#   (time_offset: the record's time at which the drive starts; not a case key)")
    lines.append(f"# converged: {result.converged} ({result.message})")
    return "\n".join(lines) + "\n\n" + tomli_w.dumps(data)


def channels_figure(result: CalibrationResult):
    """Each recorded channel: measured, the start model and the fitted model; residuals below."""
    rec = result.record
    n = len(rec.channels)
    fig, axes = plt.subplots(
        2 * n,
        1,
        figsize=(8.2, 2.9 * n + 1.2 * n),
        sharex=True,
        squeeze=False,
        gridspec_kw={"height_ratios": [3, 1.2] * n},
    )
    axes = axes[:, 0]
    t = rec.time
    for k, c in enumerate(rec.channels):
        ax, ar = axes[2 * k], axes[2 * k + 1]
        ax.plot(t, rec.values[:, k], ".", ms=1.5, color="0.55", label="measured")
        ax.plot(t, result.initial_fit[:, k], "--", lw=0.9, color="C1", label="start case")
        ax.plot(t, result.fitted[:, k], lw=1.0, color="C0", label="calibrated case")
        ax.set_ylabel(f"{c.name} ({c.unit})", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        ar.plot(t, result.residuals[:, k], lw=0.6, color="C3")
        ar.axhline(0.0, color="0.3", lw=0.5)
        ar.set_ylabel(f"residual ({c.unit})", fontsize=8)
        ar.grid(alpha=0.3)
    axes[-1].set_xlabel("record time (s)")
    axes[0].set_title(f"Measured and fitted channels, '{result.case.name}'", fontsize=10)
    fig.text(
        0.01,
        0.003,
        "residual = calibrated model minus measured, at the record's instants",
        fontsize=7.5,
        color="0.3",
    )
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    return fig


def _interval(pair, fmt: str) -> str:
    lo, hi = (
        ("−∞" if pair[0] is None else format(pair[0], fmt)),
        ("∞" if pair[1] is None else format(pair[1], fmt)),
    )
    return f"{lo} … {hi}"


def calibration_images(result: CalibrationResult) -> dict[str, bytes]:
    fig = channels_figure(result)
    try:
        return {"calibration_channels.png": png_bytes(fig, tight=False)}
    finally:
        plt.close(fig)


def calibration_html(result: CalibrationResult, images: dict[str, bytes]) -> str:
    """The self-contained calibration note (figures embedded)."""
    d = result.to_dict()
    rec = d["record"]
    names = list(d["parameters"])
    parts = [
        f"<h1>Calibration of '{html.escape(result.case.name)}' to a measured lift</h1>",
        f"<p>Record <code>{html.escape(rec['source'])}</code>: {rec['rows']} rows from "
        f"{rec['time'][0]:g} s to {rec['time'][1]:g} s, channels {html.escape(', '.join(rec['channels']))}"
        f"; SHA-256 <code>{html.escape(str(rec['sha256']))}</code>.</p>",
        f"<p>{html.escape(d['method'])}; loss {html.escape(d['loss'])}; {d['iterations']} iterations, "
        f"{d['evaluations']} runs of the model; converged: {d['converged']} "
        f"({html.escape(d['message'])}).</p>",
    ]
    parts.append(warnings_block(result.warnings))
    parts += [
        "<h2>Parameters</h2>",
        _table(
            [
                "parameter (SI, as in the case file)",
                "start",
                "fitted",
                "standard error",
                "95 % interval",
                "bounds",
            ],
            [
                [
                    k,
                    v["initial"],
                    f"{v['value']:.9g}",
                    v["std_error"],
                    _interval(v["ci95"], ".6g"),
                    _interval(v["bounds"], "g"),
                ]
                for k, v in d["parameters"].items()
            ],
        ),
        "<h2>Correlation of the fitted parameters</h2>",
        _table([""] + names, [[a] + [d["correlation"][a][b] for b in names] for a in names]),
        "<h2>Residuals</h2>",
        _table(
            ["channel", "RMS of model − measured", "unit", "noise level used"],
            [[c, v["value"], v["unit"], d["noise"][c]] for c, v in d["residual_rms"].items()],
        ),
        f"<p>Residual variance s² = {d['residual_variance']:.6g} (the weighted residuals' Σr²/(n − p)).</p>",
        _img(images, "calibration_channels.png"),
        "<h2>What the uncertainties mean</h2><ul>"
        "<li>They are linearised at the optimum: cov = s² (JᵀJ)⁻¹ of the weighted residuals; "
        "a 95 % interval is the value ± t(0.975, n − p) standard errors.</li>"
        "<li>They assume independent noise at the record's instants and a model that can fit the "
        "record: a misfit (a parameter not fitted, a drift, a filter) shows as residuals with "
        "structure in the figure, and the intervals are then too narrow.</li>"
        "<li>Parameters correlated above 0.98 cannot be told apart by this record; the warnings "
        "name a channel that would separate them.</li></ul>",
    ]
    body = "\n".join(p for p in parts if p)
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>hoistdyn calibration</title>"
        f"<style>{CSS}</style></head><body>{body}</body></html>"
    )
