"""Stroke-versus-voltage figure."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

__all__ = ["stroke_voltage_figure"]

_LABELS = {
    "ideal": "ideal (small angle, rigid)",
    "kinematic": "kinematic (exact, rigid)",
    "compliant": "compliant (exact, hinges + links + units)",
    "compliant_linear": "compliant, linearised",
}


def stroke_voltage_figure(curve: Mapping[str, NDArray[np.float64]],
                          references: Sequence[tuple[str, float, float]] = ()) -> Figure:
    """Free displacement (mm) against voltage (V) for each prediction.

    ``references`` are printed points ``(label, voltage, displacement in m)``.
    """
    fig = Figure(figsize=(6.4, 4.0), layout="constrained")
    ax = fig.add_subplot()
    volts = curve["voltage"]
    for key, label in _LABELS.items():
        ax.plot(volts, curve[key] * 1e3, label=label, lw=2 if key == "compliant" else 1.3)
    for i, (label, v, x) in enumerate(references):
        ax.plot([v], [x * 1e3], marker="s^v"[i % 3], ls="none", ms=8, color="k", mfc="none",
                label=label)
    ax.set_xlabel("voltage (V)")
    ax.set_ylabel("free displacement (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return fig
