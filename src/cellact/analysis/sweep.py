"""Parameter studies: one or two design values varied over a grid.

Every grid point is a design checked like a file (:func:`cellact.design.paths.with_values`);
its natural frequencies come from one batched eigen-solve over all points (the designs share
their coordinates), its statics from :func:`cellact.statics.analyze_statics`. The result is
an ``xarray.Dataset`` with the varied values as coordinates and units in the attributes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import product

import numpy as np
from numpy.typing import NDArray

from cellact.design.chain import Design
from cellact.design.paths import field_at, with_values
from cellact.dynamics.formulations import linearize
from cellact.errors import DesignError
from cellact.statics.performance import analyze_statics
from cellact.units import KINDS, parse_quantity

__all__ = ["Axis", "parse_axis", "sweep", "batched_frequencies"]

_RANGE = re.compile(r"^\s*(?P<start>[^.][^:]*?)\s*\.\.\s*(?P<stop>[^:]+?)\s*:\s*(?P<n>\d+)"
                    r"\s*(?::\s*(?P<scale>lin|log))?\s*$")


@dataclass(frozen=True)
class Axis:
    """A varied design value: its key path, SI values, SI unit and display unit."""

    key: str
    values: NDArray[np.float64]
    unit: str
    display: str


def parse_axis(design: Design, spec: str) -> Axis:
    """``KEY=START..STOP:N[:log]``, e.g. ``layer2.flexure.thickness=0.05 mm..0.2 mm:50``."""
    key, sep, rng = spec.partition("=")
    key = key.strip()
    if not sep:
        raise DesignError(f"--vary {spec!r}: expected KEY=START..STOP:N, e.g. "
                          "layer2.flexure.thickness=0.05 mm..0.2 mm:50")
    _, field = field_at(design, key)
    m = _RANGE.match(rng.strip().strip('"'))
    if not m:
        raise DesignError(f"--vary {key}={rng}: expected START..STOP:N[:log], e.g. "
                          "0.05 mm..0.2 mm:50")
    n = int(m.group("n"))
    if n < 2:
        raise DesignError(f"--vary {key}: {n} points; expected at least 2")
    if field.role == "quantity":
        assert field.kind is not None
        lo = parse_quantity(m.group("start"), field.kind, f"--vary {key} start")
        hi = parse_quantity(m.group("stop"), field.kind, f"--vary {key} stop")
        unit, display = KINDS[field.kind].si, KINDS[field.kind].display
    elif field.role in ("count", "number"):
        try:
            lo, hi = float(m.group("start")), float(m.group("stop"))
        except ValueError:
            raise DesignError(f"--vary {key}={rng}: expected plain numbers") from None
        unit = display = "1"
    else:
        raise DesignError(f"--vary {key}: only numeric values can be varied")
    if m.group("scale") == "log":
        if lo <= 0 or hi <= 0:
            raise DesignError(f"--vary {key}: a log range needs positive ends")
        values = np.geomspace(lo, hi, n)
    else:
        values = np.linspace(lo, hi, n)
    if field.role == "count":
        values = np.unique(np.round(values))
    return Axis(key, values, unit, display)


def batched_frequencies(models: Sequence, modes: int) -> NDArray[np.float64]:  # noqa: ANN001
    """Lowest natural frequencies (Hz) of models sharing their size: one batched solve.

    M = L Lᵀ (batched Cholesky), eigenvalues of L⁻¹ K L⁻ᵀ (batched ``eigvalsh``);
    shape (nmodels, modes).
    """
    m = np.stack([x.mass.toarray() for x in models])
    k = np.stack([x.stiffness.toarray() for x in models])
    chol = np.linalg.cholesky(m)
    a = np.linalg.solve(chol, np.linalg.solve(chol, k).transpose(0, 2, 1))
    w2 = np.linalg.eigvalsh(0.5 * (a + a.transpose(0, 2, 1)))[:, :modes]
    return np.sqrt(np.clip(w2, 0, None)) / (2 * math.pi)


def sweep(design: Design, axes: Sequence[Axis], modes: int = 4, formulation: str = "derived",
          progress: Callable[[float], None] | None = None):  # noqa: ANN201
    """Natural frequencies and static figures over the grid of ``axes`` (one or two).

    Returns an ``xarray.Dataset`` with dimensions ``axes`` (+ ``mode``) and variables
    ``natural_frequency`` (Hz), ``free_displacement`` (m, compliant), ``blocked_force`` (N),
    ``hinge_stress`` (Pa, largest at full stroke) and ``stiffness`` (N/m).
    """
    import xarray as xr

    if not 1 <= len(axes) <= 2:
        raise DesignError(f"{len(axes)} --vary options: expected one or two")
    if len({a.key for a in axes}) != len(axes):
        raise DesignError("--vary: each key may be varied once")
    shape = tuple(len(a.values) for a in axes)
    points = list(product(*(a.values for a in axes)))
    models, statics = [], []
    for i, point in enumerate(points):
        d = with_values(design, {a.key: v for a, v in zip(axes, point, strict=True)})
        models.append(linearize(d, formulation))
        statics.append(analyze_statics(d))
        if progress:
            progress(0.9 * (i + 1) / len(points))
    sizes = {m.ndof for m in models}
    modes = min(modes, min(sizes))
    if len(sizes) == 1:
        freqs = batched_frequencies(models, modes)
    else:  # the number of coordinates varies (chain.units): one solve per size
        freqs = np.concatenate([batched_frequencies([m], modes) for m in models])
    if progress:
        progress(1.0)
    dims = [a.key for a in axes]
    coords: dict[str, object] = {
        a.key: (a.key, a.values, {"units": a.unit, "display_units": a.display}) for a in axes}
    coords["mode"] = ("mode", np.arange(1, modes + 1))

    def grid(values: list[float]) -> NDArray[np.float64]:
        return np.array(values, dtype=float).reshape(shape)

    stress = [max((max(s.hinge_stress.values()) for s in r.layers if s.hinge_stress),
                  default=math.nan) for r in statics]
    data = {
        "natural_frequency": ([*dims, "mode"], freqs.reshape(*shape, modes), {"units": "Hz"}),
        "free_displacement": (dims, grid([r.free_displacement.compliant for r in statics]),
                              {"units": "m", "prediction": "compliant"}),
        "blocked_force": (dims, grid([r.blocked_force for r in statics]), {"units": "N"}),
        "stiffness": (dims, grid([r.stiffness for r in statics]), {"units": "N/m"}),
        "hinge_stress": (dims, grid(stress), {"units": "Pa", "at": "full stroke"}),
    }
    return xr.Dataset(data, coords=coords, attrs={"design": design.name,
                                                  "formulation": formulation,
                                                  "varied": ", ".join(dims)})
