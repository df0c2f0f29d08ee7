"""Figures (matplotlib, Agg backend): what a crane engineer puts in a design note.

Each ``*_figure`` function returns a :class:`matplotlib.figure.Figure` (so tests can look at its
artists); :func:`run_images` renders them all as PNG.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from ..model import labels  # noqa: E402

if TYPE_CHECKING:
    from ..results.simulate import SimulationResult

PAYLOAD = {
    "payload_displacement": ("rise y (mm)", 1e3, "Payload centre rise after lift-off"),
    "payload_velocity": ("velocity (m/s)", 1.0, "Payload centre velocity after lift-off"),
    "payload_angle": ("rotation θc (deg)", 1.0, "Payload rotation after lift-off (clockwise +, left end up)"),
}
#: the run figures' file names: the payload's, in the order of the paper's Figs. 5-7
PAYLOAD_FILES = {
    "payload_displacement": "payload_rise.png",
    "payload_velocity": "payload_velocity.png",
    "payload_angle": "payload_rotation.png",
}

#: what each run figure shows and what its marks mean (the report prints it under the figure)
CAPTIONS = {
    "payload_rise.png": "The payload centre's rise from its rest on the ground, from lift-off on "
    "(the paper's Fig. 5). ▲ marks the largest value.",
    "payload_velocity.png": "The payload centre's velocity from lift-off on (the paper's Fig. 6); "
    "dotted: its time mean; ▲/▼ the largest and smallest value.",
    "payload_rotation.png": "The payload's rotation θc from lift-off on (the paper's Fig. 7), clockwise "
    "positive (left end up); dotted: its time mean; ▲/▼ the extremes.",
    "payload_whole_time.png": "Rise, velocity and rotation of the payload over the whole hoisting. Grey: the "
    "payload still on the ground (the ropes are being stretched, 'pre-tensing'); dashed: lift-off t1.",
    "carriage_displacement.png": "Vertical displacement of each carriage (up positive); ▼ marks each "
    "carriage's largest |displacement| (D1, D2, ...). Grey: the payload still on the ground.",
    "rope_forces.png": "Rope forces (tension positive) and their sum, the hoist load. ▲ marks the largest "
    "sum F (eq. 33) and each rope's largest force; shaded bands: a rope slack (it carries nothing); "
    "red band: compression, which only the paper's linear ropes can show (a wire rope cannot push).",
    "support_reactions.png": "What the ground carries under the payload; dotted: each support leaves the "
    "ground; dashed: lift-off t1, when the ground carries nothing.",
    "hoist_speed.png": "The hoist drive's winding speed: ramps, creep and the rated speed.",
    "regime_timeline.png": "Which support is on the ground and which rope is taut, when (bars).",
    "beam_deflection_envelope.png": "Largest and smallest girder deflection over the whole time at every x "
    "(band), the static deflection of the hanging payload, and D_girder (▼), the largest |deflection| "
    "(the paper's D3); dotted lines: the carriages.",
    "bending_moment_envelope.png": "Largest and smallest bending moment over the whole time at every x "
    "(band, sagging positive, from the ropes' loads), the moment of the payload hanging at rest, the "
    "self-weight's moment, and the largest moment with the self-weight (▼); dotted lines: the carriages.",
    "mode_shapes.png": "The girder's mode shapes with the carriages as lumped masses (eq. 16); dotted lines: "
    "the carriages.",
}


def _mark_lift_off(ax, t1: float) -> None:
    ax.axvline(t1, color="k", lw=0.8, ls="--", alpha=0.7, label=f"lift-off t1 = {t1:.4g} s")
    ax.axvspan(0, t1, color="0.9", zorder=0, label="payload on the ground")


def _legend_outside(ax, **kw) -> None:
    """The legend to the right of the axes, clear of the curves."""
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def _mark_carriages(ax, case) -> None:
    """Dotted lines at the carriages, numbered 1, 2, ... above the axes (close ones share a number)."""
    pos = np.array([c.position for c in case.carriage])
    for i, x in enumerate(pos):
        ax.axvline(x, color="0.5", lw=0.7, ls=":", label="carriages (numbered above)" if i == 0 else None)
    groups: list[list[int]] = []
    for i in np.argsort(pos):  # numbers closer than 4 % of the span would overlap
        if groups and pos[i] - pos[groups[-1][-1]] < 0.04 * case.beam.span:
            groups[-1].append(int(i))
        else:
            groups.append([int(i)])
    for g in groups:
        label = ",".join(str(i + 1) for i in sorted(g))
        where = float(pos[g].mean())
        ax.text(where, 1.01, label, transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=7)


def _style(ax, xlabel: str, ylabel: str, title: str | None = None) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10, pad=12)
    ax.grid(alpha=0.3)


def _peak(
    ax, t, y, fmt: str, unit: str, lowest=False, color="C3", what="max", since_lift_off=False, at=None
) -> None:
    """Mark the largest (or smallest) value of y(t) with its value and time in the legend; ``at``:
    the (time, value) of the summary's certified peak instead of the largest sample."""
    if at is None:
        k = int(np.nanargmin(y) if lowest else np.nanargmax(y))
        at = (t[k], y[k])
    tp, yp = at
    when = f"{tp:.4g} s after lift-off" if since_lift_off else f"t = {tp:.4g} s"
    label = f"{what} {yp:{fmt}} {unit} at {when}"
    ax.plot([tp], [yp], "v" if lowest else "^", color=color, ms=6, label=label)


def payload_lifting_figure(ds: xr.Dataset, var: str):
    """One of the paper's Figs. 5-7: a payload quantity against the time since lift-off."""
    label, scale, title = PAYLOAD[var]
    lift = ds.where(ds.phase == "lifting", drop=True)
    t, y = lift.lifting_time.values, lift[var].values * scale
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(t, y, lw=1.2, label=label.split(" (")[0])
    unit = label.split("(")[1].rstrip(")")
    _peak(ax, t, y, ".4g", unit, since_lift_off=True)
    if var != "payload_displacement":
        _peak(ax, t, y, ".4g", unit, lowest=True, color="C2", what="min", since_lift_off=True)
        mean = float(np.trapezoid(lift[var], lift.lifting_time) / float(lift.lifting_time[-1]))
        ax.axhline(mean * scale, color="C3", lw=0.8, ls=":", label=f"time mean {mean * scale:.3g} {unit}")
    _style(
        ax, "time since lift-off (s)", "payload " + label, f"{title} ({ds.attrs['formulation']} formulation)"
    )
    _legend_outside(ax)
    return fig


def payload_full_figure(ds: xr.Dataset):
    """Payload rise, velocity and rotation over the whole time, pre-tensing shaded."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    t1 = ds.attrs["lift_off_time"]
    for ax, (var, (label, scale, _)) in zip(axes, PAYLOAD.items()):
        ax.plot(ds.time, ds[var] * scale, lw=1.1, label="payload")
        _mark_lift_off(ax, t1)
        _style(ax, "", label)
    axes[0].set_title("Payload over the whole hoisting", fontsize=10)
    _legend_outside(axes[0])
    axes[-1].set_xlabel("time from the start of hoisting (s)")
    fig.align_ylabels(axes)
    return fig


def carriage_figure(ds: xr.Dataset, summary: dict | None = None):
    """Carriage displacements; the peak values marked are the summary's D_i (certified, between
    samples) when it is given, at the largest sample's time; else the largest samples."""
    fig, ax = plt.subplots(figsize=(9, 3.6))
    t = ds.time.values
    for k, c in enumerate(ds.carriage.values):
        y = ds.carriage_displacement.sel(carriage=c).values * 1e3
        x = float(ds.carriage_position.values[k])
        ax.plot(t, y, lw=1.1, color=f"C{k}", label=labels.carriage(k, x))
        j = int(np.argmax(np.abs(y)))
        tp, yp = t[j], y[j]
        if summary is not None:
            yp = float(np.copysign(summary["max_carriage_displacement"][k] * 1e3, y[j]))
        ax.plot(
            [tp],
            [yp],
            "v" if yp < 0 else "^",
            color=f"C{k}",
            ms=6,
            label=f"{labels.carriage_peak(k)} = {abs(yp):.4g} mm at t = {tp:.4g} s",
        )
    _mark_lift_off(ax, ds.attrs["lift_off_time"])
    _style(
        ax,
        "time from the start of hoisting (s)",
        "carriage displacement (mm, up +)",
        "Carriage displacements",
    )
    _legend_outside(ax)
    return fig


def _spans(t: np.ndarray, on: np.ndarray) -> list[tuple[float, float]]:
    """(start, width) of the runs where ``on`` holds, on the sample times t."""
    on = np.asarray(on, bool)
    edges = np.flatnonzero(np.diff(np.r_[False, on, False].astype(int)))
    return [(float(t[a]), float(t[min(b, len(t) - 1)] - t[a])) for a, b in zip(edges[::2], edges[1::2])]


def rope_force_figure(ds: xr.Dataset, summary: dict | None = None):
    """Rope forces and their sum; the peaks marked are the summary's (certified, between samples)
    when it is given, else the largest samples."""
    fig, ax = plt.subplots(figsize=(9, 3.6))
    t = ds.time.values
    if "rope_taut" in ds and ds.attrs.get("tension_only_ropes", 1):
        for i, r in enumerate(ds.rope.values):
            for k, (a, w) in enumerate(_spans(t, ~ds.rope_taut.sel(rope=r).values)):
                ax.axvspan(
                    a, a + w, color=f"C{i}", alpha=0.15, lw=0, label=f"rope {i + 1} slack" if k == 0 else None
                )
    for i, r in enumerate(ds.rope.values):
        F = ds.rope_force.sel(rope=r).values / 1e3
        car = int(ds.rope_carriage.values[i])
        ax.plot(t, F, lw=1.0, color=f"C{i}", label=f"F{i + 1}, {labels.rope(i)} from carriage {car}")
        at = (
            None
            if summary is None
            else (summary["max_rope_force_time"][i], summary["max_rope_force"][i] / 1e3)
        )
        _peak(ax, t, F, ".4g", "kN", color=f"C{i}", what=f"max F{i + 1}", at=at)
    Fs = ds.rope_force_sum.values / 1e3
    ax.plot(t, Fs, "k", lw=1.3, label="F1 + F2, hoist load")
    at = (
        None if summary is None else (summary["max_rope_force_sum_time"], summary["max_rope_force_sum"] / 1e3)
    )
    _peak(ax, t, Fs, ".4g", "kN", color="k", what="F = max sum", at=at)
    w = ds.attrs["payload_weight"] / 1e3
    ax.axhline(w, color="C3", lw=1.0, ls="-.", label=f"payload weight m g = {w:.4g} kN")
    low = float(ds.rope_force.min()) / 1e3
    if low < 0:
        ax.axhspan(low * 1.1, 0, color="C3", alpha=0.12, lw=0, label="compression: a wire rope cannot push")
    _mark_lift_off(ax, ds.attrs["lift_off_time"])
    _style(ax, "time from the start of hoisting (s)", "rope force (kN, tension +)", "Rope forces")
    _legend_outside(ax)
    return fig


def support_reaction_figure(ds: xr.Dataset):
    """Ground reactions on the payload's supports (release model: the holding force), lift-offs marked.

    The time axis ends a little after the ground last carried the payload (it is 0 afterwards).
    """
    fig, ax = plt.subplots(figsize=(9, 3.6))
    t = ds.time.values
    t1 = ds.attrs["lift_off_time"]
    R = ds.support_reaction.values
    if ds.attrs.get("ground_model") == "release":
        ax.plot(t, R[:, 0] / 1e3, lw=1.4, label="holding force m g - F1 - F2")
    else:
        for k, s_ in enumerate(ds.support.values):
            ax.plot(t, R[:, k] / 1e3, lw=1.4, color=f"C{k}", label=f"support {s_}")
        for k, (s_, tl) in enumerate(zip(ds.support.values, ds.attrs.get("support_lift_off_times", []))):
            if np.isfinite(tl):
                ax.axvline(tl, color=f"C{k}", lw=0.9, ls=":", label=f"{s_} leaves the ground at {tl:.4g} s")
    ax.axvline(t1, color="k", lw=0.8, ls="--", label=f"lift-off t1 = {t1:.4g} s")
    loaded = np.flatnonzero(np.abs(R).max(axis=1) > 0)
    last = t[loaded[-1]] if len(loaded) else t1
    ax.set_xlim(0, min(t[-1], 1.4 * max(last, t1)))
    ax.set_ylim(bottom=min(0.0, R.min() / 1e3 * 1.05))
    _style(ax, "time from the start of hoisting (s)", "reaction (kN)", "Ground reactions on the payload")
    _legend_outside(ax)
    return fig


def hoist_speed_figure(ds: xr.Dataset):
    """The drive: hoist speed du/dt against time (ramps, creep)."""
    fig, ax = plt.subplots(figsize=(9, 3.0))
    ax.plot(ds.time, ds.hoist_speed, "k", lw=1.3, label="hoist speed")
    _mark_lift_off(ax, ds.attrs["lift_off_time"])
    ax.set_ylim(bottom=0)
    _style(ax, "time from the start of hoisting (s)", "hoist speed du/dt (m/s)", "Hoist drive")
    _legend_outside(ax)
    return fig


def regime_timeline_figure(ds: xr.Dataset):
    """What touches the ground and which ropes are taut, when: one bar per element."""
    t = ds.time.values
    rows = []
    if ds.attrs.get("ground_model") == "release":
        rows.append(("payload held", ds.support_contact.sel(support="a").values, "C2"))
    else:
        for s_ in ds.support.values:
            rows.append((f"support {s_} on the ground", ds.support_contact.sel(support=s_).values, "C2"))
    for i, r in enumerate(ds.rope.values):
        rows.append((f"rope {i + 1} taut", ds.rope_taut.sel(rope=r).values, "C0"))
    fig, ax = plt.subplots(figsize=(8, 0.55 * len(rows) + 1.4))
    for k, (_, on, color) in enumerate(rows):
        ax.broken_barh(_spans(t, on), (k - 0.35, 0.7), facecolors=color, alpha=0.8)
    ax.set_yticks(range(len(rows)), [r[0] for r in rows], fontsize=8)
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.invert_yaxis()
    ax.set_xlim(t[0], t[-1])
    t1 = ds.attrs["lift_off_time"]
    ax.axvline(t1, color="k", lw=0.8, ls="--", label=f"lift-off t1 = {t1:.4g} s")
    _style(ax, "time from the start of hoisting (s)", "", "What acts when")
    ax.grid(alpha=0.3, axis="x")
    _legend_outside(ax)
    return fig


def envelope_figure(result: SimulationResult):
    """Largest and smallest girder deflection over the time at every x, D_girder and the static y_s."""
    s, case, env = result.summary, result.case, result.girder_envelopes
    x = env.x.values
    lo, hi = env.deflection_min.values * 1e3, env.deflection_max.values * 1e3
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.fill_between(x, lo, hi, color="C0", alpha=0.3, label="dynamic envelope")
    ax.plot(x, env.hanging_deflection.values * 1e3, "C2--", lw=1.2, label="payload hanging at rest (y_s)")
    x3, d3 = s["max_beam_deflection_position"], s["max_beam_deflection"] * 1e3
    sign = -1.0 if lo.min() < -hi.max() else 1.0
    ax.plot(
        [x3],
        [sign * d3],
        "rv",
        label=f"D_girder = {d3:.4g} mm at x = {x3:.4g} m,\nt = {s['max_beam_deflection_time']:.4g} s",
    )
    _mark_carriages(ax, case)
    _style(
        ax,
        "position along the span x (m)",
        "girder deflection (mm, up +)",
        f"Girder deflection envelope (φ1 = D_girder / y_s = {s['phi1']:.3f})",
    )
    _legend_outside(ax)
    return fig


def moment_envelope_figure(result: SimulationResult):
    """Largest and smallest bending moment over the time at every x, with the static moments and M_max."""
    s, case, env = result.summary, result.case, result.girder_envelopes
    x = env.x.values
    lo, hi = env.moment_min.values / 1e3, env.moment_max.values / 1e3
    Msw = env.self_weight_moment.values / 1e3
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.fill_between(x, lo, hi, color="C0", alpha=0.3, label="dynamic envelope (ropes)")
    ax.plot(x, env.hanging_moment.values / 1e3, "C2--", lw=1.2, label="payload hanging at rest")
    ax.plot(x, Msw, "C7-.", lw=1.0, label="self-weight (girder, carriages)")
    ax.plot(x, hi + Msw, "C3", lw=1.0, label="envelope with self-weight")
    xm, mt = s["total_max_bending_moment_position"], s["total_max_bending_moment"] / 1e3
    stress = s["max_bending_stress"]
    extra = f", σ = {stress / 1e6:.4g} MPa" if stress is not None else ""
    ax.plot([xm], [mt], "rv", label=f"max with self-weight {mt:.4g} kN m\nat x = {xm:.4g} m{extra}")
    _mark_carriages(ax, case)
    ax.set_ylim(bottom=min(0.0, float(lo.min()) * 1.1))
    _style(ax, "position along the span x (m)", "bending moment (kN m, sagging +)", "Girder bending moment")
    _legend_outside(ax)
    return fig


def mode_shape_figure(result: SimulationResult, n: int | None = None):
    modes, case = result.modes, result.case
    n = min(n or modes.n, modes.n)
    x = np.linspace(0, case.beam.span, 301)
    Y = modes.shape(x)
    fig, ax = plt.subplots(figsize=(9, 3.6))
    for j in range(n):
        ax.plot(x, Y[:, j], lw=1.2, label=f"mode {j + 1}: {modes.frequencies_hz[j]:.4g} Hz")
    _mark_carriages(ax, case)
    _style(
        ax,
        "position along the span x (m)",
        "mode shape Y(ξ) (eq. 16)",
        "Mode shapes of the mass-loaded girder",
    )
    _legend_outside(ax)
    return fig


def png_bytes(fig, dpi: int = 110, *, tight: bool = True) -> bytes:
    """The figure as PNG (and closed); ``tight=False`` keeps the figure's own margins."""
    import io

    buf = io.BytesIO()
    if tight:
        fig.tight_layout()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def save(fig, path: Path) -> Path:
    Path(path).write_bytes(png_bytes(fig))
    return path


def _run_figure_makers(result: SimulationResult, ds: xr.Dataset):
    """(file name, maker) of every figure of ``hoistdyn run --out``."""
    makers = [(PAYLOAD_FILES[var], lambda var=var: payload_lifting_figure(ds, var)) for var in PAYLOAD]
    makers += [
        ("payload_whole_time.png", lambda: payload_full_figure(ds)),
        ("carriage_displacement.png", lambda: carriage_figure(ds, result.summary)),
        ("rope_forces.png", lambda: rope_force_figure(ds, result.summary)),
        ("support_reactions.png", lambda: support_reaction_figure(ds)),
        ("hoist_speed.png", lambda: hoist_speed_figure(ds)),
        ("regime_timeline.png", lambda: regime_timeline_figure(ds)),
        ("beam_deflection_envelope.png", lambda: envelope_figure(result)),
        ("bending_moment_envelope.png", lambda: moment_envelope_figure(result)),
        ("mode_shapes.png", lambda: mode_shape_figure(result)),
    ]
    return makers


def run_figures(result: SimulationResult, ds: xr.Dataset | None = None) -> dict[str, object]:
    """All figures of ``hoistdyn run --out``, by file name (the caller closes them)."""
    ds = result.to_xarray() if ds is None else ds
    return {name: make() for name, make in _run_figure_makers(result, ds)}


def run_images(result: SimulationResult, ds: xr.Dataset | None = None) -> dict[str, bytes]:
    """All run figures rendered as PNG bytes, by file name (one figure open at a time)."""
    ds = result.to_xarray() if ds is None else ds
    return {name: png_bytes(make()) for name, make in _run_figure_makers(result, ds)}


def overlay(datasets: dict[str, xr.Dataset], lift_off_time: float, out: Path) -> list[Path]:
    """Carriage displacements, rope force sum and payload angle of several models on one time axis."""
    out = Path(out)
    paths = []
    specs = [
        ("carriage_displacement", "carriage displacement (mm)", 1e3, "overlay_carriage_displacement.png"),
        ("rope_force_sum", "rope force sum F1 + F2 (kN)", 1e-3, "overlay_rope_force_sum.png"),
        ("payload_angle", "payload rotation θc (deg)", 1.0, "overlay_payload_angle.png"),
    ]
    for var, label, scale, name in specs:
        fig, ax = plt.subplots(figsize=(8, 4))
        for (model, ds), ls in zip(datasets.items(), ["-", "--", ":", "-."]):
            da = ds[var] * scale
            if "carriage" in da.dims:
                for c in da.carriage.values:
                    ax.plot(ds.time, da.sel(carriage=c), ls, lw=1.2, label=f"{model}, carriage {int(c)}")
            else:
                ax.plot(ds.time, da, ls, lw=1.2, label=model)
        _mark_lift_off(ax, lift_off_time)
        _style(ax, "time from the start of hoisting (s)", label)
        _legend_outside(ax)
        paths.append(save(fig, out / name))
    return paths


def phi2_speed_figure(df, speed: str = "hoist.speed", group_by: list[str] | None = None):
    """phi2 against hoisting speed with the EN 13001-2 lines phi2 = phi2_min + beta2 v_h (HC1-HC4)."""
    from ..studies.codes import HOISTING_CLASSES, en13001_phi2

    ok = df[df["error"].isna()]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    v = np.linspace(0.0, max(float(ok[speed].max()), 0.1) * 1.05, 50)
    for (name, _), ls in zip(HOISTING_CLASSES.items(), ["-", "--", "-.", ":"]):
        ax.plot(v, en13001_phi2(v, name), "k", ls=ls, lw=0.9, label=f"EN 13001-2 {name}")
    groups = [((), ok)] if not group_by else list(ok.groupby(group_by))
    if len(groups) <= 8:
        for key, g in groups:
            g = g.sort_values(speed)
            label = (
                ", ".join(
                    f"{p} = {k:.4g}"
                    + (f" {labels.UNITS[p.split('.')[-1]]}" if p.split(".")[-1] in labels.UNITS else "")
                    for p, k in zip(group_by or [], np.atleast_1d(key))
                )
                or "hoistdyn"
            )
            ax.plot(g[speed], g["phi2"], "o-", ms=3, lw=1.2, label=label)
    else:
        stats = ok.groupby(speed)["phi2"].agg(["min", "max", "median"])
        ax.fill_between(
            stats.index,
            stats["min"],
            stats["max"],
            alpha=0.3,
            label=f"hoistdyn, range over {len(groups)} combinations of {', '.join(group_by)}",
        )
        ax.plot(stats.index, stats["median"], "C0-", lw=1.2, label="hoistdyn, median")
    _style(ax, "hoisting speed v_h (m/s)", "dynamic factor φ2", "φ2 against hoisting speed")
    _legend_outside(ax)
    return fig


def _girder_output(ok) -> tuple[str, str, float]:
    """The girder's design quantity of a sweep: the stress if the case gives W, else the moment."""
    if "max_bending_stress" in ok and ok["max_bending_stress"].notna().any():
        return "max_bending_stress", "max bending stress with self-weight (MPa)", 1e-6
    return "total_max_bending_moment", "max bending moment with self-weight (kN m)", 1e-3


def sweep_map_figure(df, x: str, y: str):
    """A 2-D sweep as maps of phi2 and of the girder's stress (or moment) over the two varied inputs."""
    ok = df[df["error"].isna()]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, (key, label, scale) in zip(axes, (("phi2", "dynamic factor φ2", 1.0), _girder_output(ok))):
        grid = ok.pivot_table(index=y, columns=x, values=key) * scale
        mesh = ax.pcolormesh(grid.columns, grid.index, grid.to_numpy(), shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=label)
        bad = df[df["error"].notna()]
        if len(bad):
            ax.plot(bad[x], bad[y], "rx", ms=5, label="not a valid case (see the error column)")
            ax.legend(
                loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=8, frameon=False, borderaxespad=0.2
            )
        _style(ax, labels.path_label(x), labels.path_label(y))
        ax.set_title(label.split(" (")[0], fontsize=10, pad=30 if len(bad) else 12)
    fig.tight_layout()
    return fig


def sweep_line_figure(df, x: str):
    """A 1-D sweep of any input: phi2 and the girder's stress (or moment) against it."""
    ok = df[df["error"].isna()].sort_values(x)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, (key, label, scale) in zip(axes, (("phi2", "dynamic factor φ2", 1.0), _girder_output(ok))):
        ax.plot(ok[x], ok[key] * scale, "o-", ms=3, lw=1.2)
        _style(ax, labels.path_label(x), label, label.split(" (")[0])
    fig.tight_layout()
    return fig
