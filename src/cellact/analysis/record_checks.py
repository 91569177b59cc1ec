"""Whether a measured time record can be fitted by the linear model.

A rhombus goes flat when its oblique links reach θ = 0: the output of one unit has then
moved :math:`2 l_1 \\sin\\theta_0` from rest, and of the chain N times that. A record whose
output moves further than that from its rest position, either way, has passed through flat
(snap-through) or was not measured on this design; the linear model cannot describe it and
a fit of it would find nonsense values. The rest position is the output before the drive
starts: the median of the record's first :data:`REST_FRACTION`.

Clipped records (flat tops at a sensor's range) are refused where records are read
(:mod:`cellact.measure.records`).
"""

from __future__ import annotations

import math

import numpy as np

from cellact.design.chain import Design
from cellact.errors import DataError
from cellact.measure.records import TimeRecord
from cellact.units import format_quantity

__all__ = ["REST_FRACTION", "flat_stroke", "check_linear_record"]

#: Share of the record, from its start, whose median is the rest position.
REST_FRACTION = 0.01


def flat_stroke(design: Design) -> float:
    """Output travel from rest to flat of the whole chain, N · 2 l₁ sin θ₀, m."""
    outer = design.outermost
    if outer.kind != "rhombus":
        raise DataError("the dynamic model needs a rhombus as the outermost layer")
    return design.chain.units * 2 * outer.oblique_link_length * math.sin(outer.theta0)


def check_linear_record(design: Design, record: TimeRecord) -> None:
    """Raise :class:`DataError` when ``record``'s output travels from rest further than the
    design can go before it is flat (module docstring); the message says how far."""
    y = np.asarray(record.output, dtype=float)
    rest = float(np.median(y[:max(1, int(REST_FRACTION * len(y)))]))
    travel = float(np.max(np.abs(y - rest)))
    limit = flat_stroke(design)
    if travel > limit:
        raise DataError(
            f"{record.source}: the output {record.output_name!r} moves "
            f"{format_quantity(travel, 'length', 3)} from rest, more than the "
            f"{format_quantity(limit, 'length', 3)} that takes {design.name}'s rhombus from "
            "rest to flat: the record shows snap-through (or is not of this design), which "
            "the linear model cannot fit; choose another output column, or --insist to fit "
            "it anyway")
