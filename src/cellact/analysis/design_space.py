"""The design-space engine: statics and natural frequencies of many designs at once.

One design with some of its values replaced by arrays (a grid of a sweep, a sample of
tolerances) is evaluated as a :class:`~cellact.design.batch.DesignBatch`: the batched
statics (:func:`cellact.statics.performance.statics`) and the batched dynamics at rest
(:mod:`cellact.dynamics.batched`), block by block so that the working arrays stay in the
processor's cache. No point aborts the evaluation: a point whose values a design file
would refuse, or whose rhombus goes flat or whose flexures yield, is flagged in
``status`` (bits of :data:`STATUS`); the outputs of a point with invalid values are NaN.

>>> import numpy as np
>>> from cellact import designs
>>> out = evaluate(designs.paper_prototype(), {"layer2.theta0": np.radians([6.0, 8.0, 95.0])})
>>> np.round(out["natural_frequency"][:2, 0], 2)
array([37.13, 40.99])
>>> describe_status(out["status"][2])
['invalid_value']
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cellact.design.batch import DesignBatch
from cellact.design.chain import Design
from cellact.dynamics.batched import frequencies_and_zeros
from cellact.errors import DesignError
from cellact.statics.performance import PROBLEMS, statics

__all__ = ["STATUS", "OUTPUTS", "evaluate", "describe_status", "BLOCK"]

#: Status bits of a point, and what each means. Points with the first two have NaN outputs;
#: the others are computed but physically unusable.
STATUS: dict[str, tuple[int, str]] = {
    "invalid_value": (1, "a value out of its range (as a design file would refuse it)"),
    "invalid_geometry": (2, "values that contradict each other (a flexure thicker than long)"),
    **{name: (4 << i, text) for i, (name, text) in enumerate(PROBLEMS.items())},
}

#: What :func:`evaluate` returns: name -> (unit, description, whether it has a mode axis).
OUTPUTS: dict[str, tuple[str, str, bool]] = {
    "natural_frequency": ("Hz", "natural frequencies at rest, lowest first", True),
    "zero_frequency": ("Hz", "lowest zero of the top output's response to the sources", False),
    "free_displacement": ("m", "free stroke of the chain (compliant prediction)", False),
    "blocked_force": ("N", "blocked force of the chain", False),
    "stiffness": ("N/m", "output stiffness of the chain", False),
    "hinge_stress": ("Pa", "largest flexure bending stress at full stroke", False),
}

#: Designs evaluated together: the working arrays (~40 of them) stay in cache.
BLOCK = 65536


def evaluate(design: Design, values: Mapping[str, Any], modes: int = 4,
             voltage: float | None = None, with_statics: bool = True,
             block: int = BLOCK) -> dict[str, NDArray[Any]]:
    """Evaluate ``design`` with ``values`` varied: every output of :data:`OUTPUTS`.

    Parameters
    ----------
    design : Design
        The base design.
    values : mapping of str to array_like
        Key paths to SI values, each of shape ``(B,)`` (or scalars).
    modes : int
        Natural frequencies to return per point.
    voltage : float, optional
        Drive voltage of the statics (default: the stack's maximum).
    with_statics : bool
        Also the statics (stroke, force, stiffness, stress and their flags); without them
        only the frequencies, the zero and the value checks.
    block : int
        Designs evaluated together; the results do not depend on it.

    Returns
    -------
    dict of str to ndarray
        ``natural_frequency`` (B, modes), the others (B,), and ``status`` (B,) uint8.
    """
    if modes < 1:
        raise DesignError(f"modes = {modes}: expected at least 1")
    arrays = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in values.items()}
    size = max((a.shape[0] for a in arrays.values()), default=1)
    arrays = {k: np.broadcast_to(a, (size,)) for k, a in arrays.items()}
    names = [n for n in OUTPUTS if with_statics or n in ("natural_frequency", "zero_frequency")]
    out = {n: np.full((size, modes) if OUTPUTS[n][2] else (size,), np.nan) for n in names}
    out["status"] = np.zeros(size, dtype=np.uint8)
    for start in range(0, size, block):
        stop = min(start + block, size)
        part = DesignBatch(design, {k: a[start:stop] for k, a in arrays.items()})
        with np.errstate(all="ignore"):  # invalid points compute garbage: flagged, masked
            _evaluate_block(part, out, slice(start, stop), modes, voltage, with_statics)
    return out


def _evaluate_block(batch: DesignBatch, out: dict[str, NDArray[Any]], rows: slice,
                    modes: int, voltage: float | None, with_statics: bool) -> None:
    status = np.zeros(batch.size, dtype=np.uint8)
    for problem in batch.problems():
        status[problem.failed] |= STATUS[problem.reason][0]
    out["natural_frequency"][rows], zero = frequencies_and_zeros(batch, modes, 1)
    out["zero_frequency"][rows] = zero[:, 0]
    if with_statics:
        result = statics(batch, voltage)
        for name, flag in result.problems().items():
            status[np.broadcast_to(flag, status.shape)] |= STATUS[name][0]
        stress = [np.maximum(*layer.hinge_stress.values()) for layer in result.layers
                  if layer.hinge_stress]
        for name, value in (("free_displacement", result.free_displacement.compliant),
                            ("blocked_force", result.blocked_force),
                            ("stiffness", result.stiffness),
                            ("hinge_stress", functools.reduce(np.fmax, stress, np.nan))):
            out[name][rows] = value
    input_bits = STATUS["invalid_value"][0] | STATUS["invalid_geometry"][0]
    invalid = (status & input_bits) != 0
    for name, array in out.items():
        if name != "status":
            array[rows][invalid] = np.nan
    status[invalid] &= input_bits  # the physics of an invalid point means nothing
    out["status"][rows] = status


def describe_status(status: int) -> list[str]:
    """The names of the :data:`STATUS` bits set in one point's status."""
    return [name for name, (bit, _) in STATUS.items() if int(status) & bit]
