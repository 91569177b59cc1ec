r"""The lumped elements of Fig. 4(b), derived from the stiffness network of the layers.

The dynamic model of Sec. III sees the units inside the outermost rhombus as two corner
elements in series across the rhombus, one at each side link: a spring :math:`k_x` in
parallel with a force source :math:`f_0`, and a spring :math:`k_y` that holds the suspended
mass to the side link along the output axis. The statics sees the same units as one
Thevenin source across the two corners: a free displacement :math:`\delta_{in}` behind a
stiffness :math:`k_{in}` (:mod:`cellact.statics.network`). The two agree when

.. math::
    \frac{k_x}{2} = k_{in}, \qquad
    \frac{2 f_0}{k_x} = \delta_{in}
    \quad\Longrightarrow\quad
    k_x = 2 k_{in}, \qquad \frac{f_0}{V} = \frac{k_x\,\delta_{in}}{2 V_{max}},

so that the dynamic model's DC stroke equals the statics' linear stroke (up to the links'
axial compliance, which the dynamic model leaves out, as the paper does). The statics
has nothing to say about :math:`k_y`: the suspended mass follows the side links at DC. Its
default takes the units' attachment as stiff across as along the input axis,
:math:`k_y = k_x`; the paper fitted :math:`k_y` to its measurement (Table I), and a design
file that knows better states it.

A value the design file gives overrides the derived one; :func:`disagreements` says, in
words, where it differs from the derivation by more than :data:`TOLERANCE`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cellact.statics.performance import inner_source
from cellact.units import format_quantity

__all__ = ["TOLERANCE", "LumpedElements", "lumped_elements", "disagreements", "value_in_use"]

#: Relative difference between a given and a derived lumped element beyond which it is
#: worth a warning.
TOLERANCE = 0.2


@dataclass(frozen=True)
class LumpedElements:
    """The values the dynamic model uses (given, or derived where not), and the derivations.

    Each is a float, or an array over a batch: ``k_x`` and ``k_y`` in N/m at each corner,
    ``force_per_volt`` in N/V at each corner. ``derived_*`` are what the stiffness network
    gives; ``force_per_volt``'s derivation uses the ``k_x`` in use, so that the DC stroke
    matches the statics whatever the stiffness. ``inner_stiffness`` and
    ``inner_free_displacement`` (signed: + when the units inside push the corners apart) are
    the Thevenin source of the units inside at the stack's maximum voltage.
    """

    k_x: Any
    k_y: Any
    force_per_volt: Any
    derived_k_x: Any
    derived_k_y: Any
    derived_force_per_volt: Any
    inner_stiffness: Any
    inner_free_displacement: Any


def lumped_elements(design: Any) -> LumpedElements:
    """k_x, k_y and f0/V of the outermost rhombus, given or derived (module docstring).

    ``design`` is a :class:`~cellact.design.Design` or a
    :class:`~cellact.design.batch.DesignBatch`; its outermost layer must be a rhombus.
    """
    outer = design.outermost
    source = inner_source(design)
    k_in, delta = source.stiffness, np.abs(source.free_displacement)
    derived_k_x = 2 * k_in
    k_x = derived_k_x if outer.k_x is None else outer.k_x
    derived_k_y = derived_k_x
    k_y = derived_k_y if outer.k_y is None else outer.k_y
    derived_f = k_x * delta / (2 * design.stack.max_voltage)
    given_f = design.drive.force_per_volt
    return LumpedElements(k_x=k_x, k_y=k_y,
                          force_per_volt=derived_f if given_f is None else given_f,
                          derived_k_x=derived_k_x, derived_k_y=derived_k_y,
                          derived_force_per_volt=derived_f, inner_stiffness=k_in,
                          inner_free_displacement=source.free_displacement)


def disagreements(design: Any) -> list[str]:
    """Where a single design's given k_x or force_per_volt differs from its derivation by
    more than :data:`TOLERANCE`, in words with both numbers.

    ``k_y`` is not checked: its default is an assumption, not a consequence of the network.
    """
    if design.outermost.kind != "rhombus":
        return []
    e = lumped_elements(design)
    name = f"layer{design.depth}"
    inside = (f"{design.outermost.units_in_series} x layer{design.depth - 1} in series"
              if design.depth > 1 else f"{design.outermost.units_in_series} stacks in series")
    out = []
    checks = (
        (f"{name}.k_x", design.outermost.k_x, e.derived_k_x, "stiffness",
         f"2 x {format_quantity(e.inner_stiffness, 'stiffness', 4)}, {inside}"),
        ("drive.force_per_volt", design.drive.force_per_volt, e.derived_force_per_volt,
         "force_per_volt",
         f"k_x x {format_quantity(abs(e.inner_free_displacement), 'small_length', 4)} / "
         f"(2 x {design.stack.max_voltage:g} V), which makes the dynamic DC stroke the statics "
         "stroke"),
    )
    for key, given, derived, kind, how in checks:
        if given is None or abs(given - derived) <= TOLERANCE * abs(derived):
            continue
        out.append(f"{key} = {format_quantity(given, kind, 4)} is {given / derived:.3g} x the "
                   f"{format_quantity(derived, kind, 4)} the layers inside give ({how})")
    return out


def value_in_use(design: Any, key: str) -> Any:
    """The value the models use for a full key path: the design file's, or, where the file
    leaves it out, the derived one (the outermost layer's ``k_x``, ``k_y`` and
    ``suspended_mass``, ``drive.force_per_volt``); ``None`` for another value left out."""
    from cellact.design.paths import field_at

    value, _ = field_at(design, key)
    if value is not None or design.outermost.kind != "rhombus":
        return value
    outer = f"layer{design.depth}."
    if key in (outer + "k_x", outer + "k_y", "drive.force_per_volt"):
        e = lumped_elements(design)
        return {outer + "k_x": e.k_x, outer + "k_y": e.k_y,
                "drive.force_per_volt": e.force_per_volt}[key]
    if key == outer + "suspended_mass":
        return design.suspended_masses[-1]
    return None
