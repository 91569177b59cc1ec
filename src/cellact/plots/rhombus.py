"""Drawing of a rhombus layer at rest and at full stroke."""

from __future__ import annotations

import math

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from cellact.design.rhombus import RhombusLayer

__all__ = ["rhombus_figure"]


def _outline(layer: RhombusLayer, rotation: float, side: float) -> tuple[list[float], list[float]]:
    """Closed outline through apexes and corners, in mm, base apex at the origin."""
    l1 = layer.oblique_link_length * 1e3
    th = layer.theta0 + rotation
    c, s = l1 * math.cos(th), l1 * math.sin(th)
    xs = [0, c, c, 0, -c, -c, 0]
    ys = [0, s, s + side, 2 * s + side, s + side, s, 0]
    return xs, ys


def _draw(ax: Axes, layer: RhombusLayer, rotation: float, side: float, **style: object) -> None:
    xs, ys = _outline(layer, rotation, side)
    ax.plot(xs, ys, **style)  # type: ignore[arg-type]
    ax.plot(xs[:-1], ys[:-1], "o", ms=4, color=style.get("color", "k"),  # type: ignore[arg-type]
            label=f"hinges, {style.get('label', '')}")


def rhombus_figure(layer: RhombusLayer, rotation: float, title: str) -> Figure:
    """The rhombus at rest (dashed) and at full stroke (solid), true to scale.

    The side links are drawn with a nominal length; the dots are the flexure hinges.
    """
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    l1 = layer.oblique_link_length * 1e3
    side = 0.6 * l1 * math.sin(layer.theta0)
    _draw(ax, layer, 0.0, side, color="0.55", ls="--", lw=1.2, label="at rest")
    _draw(ax, layer, rotation, side, color="C0", lw=2.0,
          label=f"full stroke (θ = {math.degrees(layer.theta0 + rotation):.3g}°)")
    c = l1 * math.cos(layer.theta0 + rotation)
    y_mid = l1 * math.sin(layer.theta0 + rotation) + side / 2
    n = layer.units_in_series
    width = 2 * c / n
    for i in range(n):
        ax.add_patch(Rectangle((-c + i * width + 0.05 * width, y_mid - 0.3 * side),
                               0.9 * width, 0.6 * side, color="C1", alpha=0.5,
                               label="units inside" if i == 0 else None))
    ax.set_aspect("equal")
    ax.set_xlabel("along the input axis (mm)")
    ax.set_ylabel("along the output axis (mm)")
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(alpha=0.3)
    ax.margins(0.05, 0.25)
    return fig
