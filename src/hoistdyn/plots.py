"""Figures (matplotlib, Agg): time histories, envelopes, mode shapes, model overlays."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402


def _finish(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def overlay(datasets: dict[str, xr.Dataset], lift_off_time: float, out: Path) -> list[Path]:
    """Carriage displacements, rope force sum and payload angle of several models on one time axis."""
    out = Path(out)
    paths = []
    specs = [
        ("carriage_displacement", "carriage displacement (mm)", 1e3, "overlay_carriage_displacement.png"),
        ("rope_force_sum", "rope force sum F1 + F2 (kN)", 1e-3, "overlay_rope_force_sum.png"),
        ("payload_angle", "payload rotation θc (deg)", 1.0, "overlay_payload_angle.png"),
    ]
    styles = ["-", "--", ":", "-."]
    for var, label, scale, name in specs:
        fig, ax = plt.subplots(figsize=(8, 4))
        for (model, ds), ls in zip(datasets.items(), styles):
            da = ds[var] * scale
            if "carriage" in da.dims:
                for c in da.carriage.values:
                    ax.plot(ds.time, da.sel(carriage=c), ls, lw=1.2, label=f"{model}, carriage {int(c)}")
            else:
                ax.plot(ds.time, da, ls, lw=1.2, label=model)
        ax.axvline(lift_off_time, color="k", lw=0.8, alpha=0.6)
        ax.annotate(" lift-off", (lift_off_time, ax.get_ylim()[1]), va="top", fontsize=8)
        ax.set_xlabel("time from the start of pre-tensing (s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        paths.append(_finish(fig, out / name))
    return paths


def time_axis(ds: xr.Dataset, lifting: bool) -> tuple[xr.Dataset, np.ndarray, str]:
    """The lifting part on the lifting time (as the paper's figures) or everything on the global time."""
    if lifting:
        part = (
            ds.where(ds.phase == "lifting", drop=True)
            if "phase" in ds
            else ds.dropna("time", subset=["lifting_time"])
        )
        return part, part.lifting_time.values, "time since lift-off (s)"
    return ds, ds.time.values, "time from the start of pre-tensing (s)"
