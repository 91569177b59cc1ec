"""Figures of parameter studies: frequencies against one parameter, or a map over two."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from cellact.units import to_display

__all__ = ["sweep_figure"]


def _axis(ds, key: str) -> tuple[np.ndarray, str]:  # noqa: ANN001
    coord = ds[key]
    unit = coord.attrs.get("units", "1")
    display = coord.attrs.get("display_units", unit)
    from cellact.units import KINDS

    kind = next((k for k, v in KINDS.items() if v.si == unit and v.display == display), None)
    values = coord.values if kind is None else to_display(coord.values, kind)
    label = f"{key} (1)" if display == "1" else f"{key} ({display.replace('um', 'µm')})"
    return np.asarray(values), label


def sweep_figure(ds) -> Figure:  # noqa: ANN001
    """One parameter: each mode's frequency against it; two: a map of the first mode."""
    dims = [d for d in ds["natural_frequency"].dims if d != "mode"]
    fig = Figure(figsize=(6.6, 4.4), layout="constrained")
    ax = fig.add_subplot()
    if len(dims) == 1:
        x, label = _axis(ds, dims[0])
        for mode in ds["mode"].values:
            ax.plot(x, ds["natural_frequency"].sel(mode=mode).values, label=f"mode {mode}")
        ax.set_xlabel(label)
        ax.set_ylabel("natural frequency (Hz)")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    else:
        x, xl = _axis(ds, dims[0])
        y, yl = _axis(ds, dims[1])
        f1 = ds["natural_frequency"].sel(mode=1).values  # (nx, ny)
        mesh = ax.pcolormesh(x, y, f1.T, shading="auto")
        contours = ax.contour(x, y, f1.T, colors="w", linewidths=0.6)
        ax.clabel(contours, fontsize="x-small", fmt="%.0f Hz")
        fig.colorbar(mesh, ax=ax, label="first natural frequency (Hz)")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
    ax.set_title(f"{ds.attrs.get('design', '')}: {ds.attrs.get('varied', '')}")
    return fig
