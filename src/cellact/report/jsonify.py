"""Results as JSON-ready dicts, in SI units."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

from cellact.design.fields import specs
from cellact.design.rhombus import RhombusLayer

if TYPE_CHECKING:  # for the annotations only: analysis.modes imports SciPy
    from cellact.analysis.modes import ModesResult
    from cellact.design.chain import Design
    from cellact.statics.performance import StaticsResult

__all__ = ["design_si", "statics_json", "modes_json", "plain"]


def plain(value: Any) -> Any:
    """Dataclasses, tuples and numpy scalars as JSON-ready values (NaN as ``None``)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _fields_si(obj: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, spec in specs(type(obj)).items():
        value = getattr(obj, name)
        if spec.role == "part":
            out[name] = None if value is None else _fields_si(value)
        else:
            out[name] = list(value) if isinstance(value, tuple) else value
    return out


def design_si(design: Design) -> dict[str, Any]:
    """The resolved design in SI: every parameter, and the derived quantities."""
    layers = []
    for k, layer in enumerate(design.layers):
        entry = {"index": k + 1, "kind": layer.kind, **_fields_si(layer)}
        derived: dict[str, Any] = {"unit_mass": design.unit_masses[k]}
        if isinstance(layer, RhombusLayer):
            derived |= {"k_a": layer.k_a, "k_c": layer.k_c, "strain_gain": layer.strain_gain,
                        "displacement_gain": layer.displacement_gain,
                        "aspect_ratio": layer.aspect_ratio,
                        "suspended_mass": design.suspended_masses[k]}
        else:
            derived |= {"stiffness": layer.stiffness}
        entry["derived"] = derived
        layers.append(entry)
    stack = {**_fields_si(design.stack),
             "derived": {"stiffness": design.stack.stiffness,
                         "displacement_per_volt": design.stack.displacement_per_volt}}
    return {
        "units": "SI",
        "name": design.name,
        "description": design.description,
        "stack": stack,
        "layers": layers,
        "chain": _fields_si(design.chain),
        "drive": _fields_si(design.drive),
        "damping": _fields_si(design.damping),
        "load": None if design.load is None else {"kind": design.load.kind,
                                                  **_fields_si(design.load)},
        "servo": None if design.servo is None else _fields_si(design.servo),
        "reference": design.reference,
        "mass": design.mass,
    }


def statics_json(result: StaticsResult) -> dict[str, Any]:
    """The statics result in SI (m, N, N/m, fractions, J, Pa)."""
    out = plain(result)
    out["units"] = "SI"
    return out


def modes_json(result: ModesResult) -> dict[str, Any]:
    """The modes result as JSON: frequencies ascending, zeros, shapes, in SI."""
    return {
        "formulation": result.formulation,
        "convention": result.convention,
        "units": result.units,
        "total_modes": result.total_modes,
        "method": result.method,
        "natural_frequencies_hz": result.natural_frequencies_hz.tolist(),
        "zeros_hz": result.zeros_hz.tolist(),
        "zeros_of": result.zeros_of,
        "modes": [{"number": m.number, "frequency_hz": m.frequency_hz,
                   "effective_mass": plain(m.effective_mass), "description": m.description,
                   "shape": m.shape.tolist(), "shape_coordinates": "phi_1, y_p1, ..."}
                  for m in result.modes],
    }


def fit_json(result, modal) -> dict[str, Any]:  # noqa: ANN001
    """A physical fit and its modal cross-check, in SI."""
    return {
        "parameters": {name: {"value": v, "ci95_low": lo, "ci95_high": hi, "initial": x0,
                              **({} if result.bootstrap_ci95 is None else
                                 {"bootstrap_ci95": list(result.bootstrap_ci95[k])})}
                       for k, (name, v, (lo, hi), x0) in enumerate(zip(
                           result.names, result.values, result.ci95, result.initial,
                           strict=True))},
        "bootstrap_samples": result.bootstrap_samples,
        "correlation": result.correlation.tolist(),
        "residual_rms": result.residual_rms,
        "natural_frequencies_hz": result.natural_frequencies_after_hz.tolist(),
        "natural_frequencies_before_hz": result.natural_frequencies_before_hz.tolist(),
        "measured_peaks_hz": result.measured_peaks_hz.tolist(),
        "modal_fit": {"natural_frequencies_hz": modal.natural_frequencies_hz.tolist(),
                      "damping_ratios": modal.damping_ratios.tolist(),
                      "zeros_hz": modal.zeros_hz.tolist(),
                      "relative_error": modal.relative_error},
        "evaluations": result.evaluations,
        "seconds": result.seconds,
        "start": result.start,
        "starts": result.starts,
        "alternatives": [{"values": dict(zip(result.names, values, strict=True)),
                          "relative_cost": cost} for values, cost in result.alternatives],
    }
