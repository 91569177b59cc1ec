"""Figures of the stack's hysteresis: the measured loop against the fitted PI model, and the
loop compensated by the exact inverse (``docs/hysteresis.md``)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from cellact.design.hysteresis import StackHysteresis
from cellact.dynamics.hysteresis import PIOperator

__all__ = ["loop_figure", "compensated_loop"]


def compensated_loop(hysteresis: StackHysteresis, beta: float, v_min: float, v_max: float,
                     points: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """(commanded effective voltage, free displacement) of a triangular command between
    v_min and v_max through the inverse operator and the stack (eqs. H5-H7): a straight
    line of slope β, up to rounding, where the model is exact."""
    op = PIOperator.from_hysteresis(hysteresis)
    inv = op.inverse()
    half = np.linspace(v_min, v_max, points)
    command = np.concatenate((np.zeros(1), half, half[::-1][1:], half[1:], half[::-1][1:]))
    voltage = inv(beta * command)
    return command, op(voltage)


def loop_figure(voltage: ArrayLike, displacement: ArrayLike, fitted: ArrayLike,
                hysteresis: StackHysteresis | None = None, beta: float | None = None,
                offset: float = 0.0) -> Figure:
    """The measured loop, the fitted model on the same voltages, and (given ``hysteresis``
    and the stack's β) the loop compensated by the inverse against the commanded voltage;
    displacements in µm."""
    v = np.asarray(voltage, dtype=float)
    d = np.asarray(displacement, dtype=float)
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.subplots()
    ax.plot(v, d * 1e6, ".", ms=2.5, color="0.45", label="measured")
    ax.plot(v, np.asarray(fitted, dtype=float) * 1e6, lw=1.4, label="fitted PI model")
    if hysteresis is not None and beta is not None:
        command, y = compensated_loop(hysteresis, beta, float(np.min(v)), float(np.max(v)))
        ax.plot(command, (y + offset) * 1e6, lw=1.2, ls="--",
                label="compensated (inverse, then model), against the command")
    ax.set_xlabel("voltage (V)")
    ax.set_ylabel("free displacement (µm)")
    ax.set_title("stack hysteresis loop")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return fig
