"""Static performance of a layered actuator: stroke, force, stiffness, stress and energy.

Three predictions of the free displacement are carried through the layers side
by side, so that a designer sees what each modelling step costs:

``ideal``
    rigid links, small angles: each rhombus multiplies its input by cot θ0 (Sec. II);
``kinematic``
    rigid links, exact trigonometry (:mod:`cellact.statics.kinematics`), capped
    where a rhombus goes flat or square;
``compliant``
    the stiffness network of :mod:`cellact.statics.network` with exact
    trigonometry: hinges, link axial compliance and the stiffness of the units
    inside all take their share of the stroke;
``compliant_linear``
    the same network linearised at rest.

Blocked force and stiffness come from the linear network: at a blocked output
nothing moves far enough for the angles to matter.

Everything is computed over a batch of designs at once (:func:`statics`, on a
:class:`~cellact.design.batch.DesignBatch`); :func:`analyze_statics` is the batch of one,
with its warnings in words.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cellact.design.batch import DesignBatch
from cellact.design.chain import Design
from cellact.statics.kinematics import (
    flat_input_displacement,
    output_displacement,
    small_angle_output,
    square_input_displacement,
)
from cellact.statics.network import Source, combine, free_output, linear_output
from cellact.units import format_quantity

__all__ = [
    "Strokes",
    "LayerStatics",
    "StaticsResult",
    "statics",
    "inner_source",
    "analyze_statics",
    "stroke_curve",
    "MUSCLE",
    "PROBLEMS",
]


@dataclass(frozen=True)
class Muscle:
    """Skeletal muscle, for comparison: strain (fraction), stress and work density ranges (SI)."""

    strain: float = 0.20
    stress: tuple[float, float] = (0.1e6, 0.35e6)
    energy_density: tuple[float, float] = (8e3, 40e3)


#: Skeletal muscle's figures (the paper's Sec. I; I. W. Hunter and S. Lafontaine, 1992).
MUSCLE = Muscle()

PREDICTIONS = ("ideal", "kinematic", "compliant", "compliant_linear")

#: What can make a design physically unusable although its values are legal, as flags of
#: :meth:`StaticsResult.problems`.
PROBLEMS = {
    "goes_flat": "a rhombus goes flat before full stroke",
    "goes_square": "a rhombus's links stand square before full stroke",
    "over_yield": "a flexure is over its yield strength at full stroke",
    "does_not_fit": "the links or units do not fit in the body",
}


@dataclass(frozen=True)
class Strokes:
    """One displacement by each prediction, m (signed where stated); floats or arrays."""

    ideal: Any
    kinematic: Any
    compliant: Any
    compliant_linear: Any

    def map(self, f: object) -> Strokes:
        """Apply ``f`` to every prediction."""
        return Strokes(*(f(getattr(self, p)) for p in PREDICTIONS))  # type: ignore[operator]


@dataclass(frozen=True)
class LayerStatics:
    """Statics of one unit of one layer at the analysed voltage (floats, or arrays over a batch).

    Displacements are signed: positive when the unit's output extends. The boolean flags
    say what :func:`analyze_statics` warns of: ``goes_flat``/``goes_square`` (the rigid
    kinematics reaches flat or square before full stroke), ``driven_to_end`` (even with its
    compliance), ``over_yield`` per hinge, and the fit of the links (``span``, ``rise``) and of
    the units inside (``inner_span``) in the body.
    """

    index: int
    kind: str
    gain: Any
    gain_basis: str
    displacement_gain: Any
    output: Strokes
    stiffness: Any
    blocked_force: Any
    input: Strokes | None = None
    rotation: Any = None
    kinematic_rotation: Any = None
    hinge_stress: dict[str, Any] = field(default_factory=dict)
    flat_input: Any = None
    square_input: Any = None
    goes_flat: Any = False
    goes_square: Any = False
    effective_strain: Any = None
    driven_to_end: Any = False
    over_yield: dict[str, Any] = field(default_factory=dict)
    span: Any = None
    rise: Any = None
    inner_span: Any = None
    body_width: Any = None
    body_length: Any = None


@dataclass(frozen=True)
class StaticsResult:
    """Statics of the whole chain at one voltage (floats, or arrays over a batch).

    ``free_displacement`` holds magnitudes of the chain's output stroke;
    ``output_motion`` says whether it extends or contracts.
    """

    voltage: Any
    layers: tuple[LayerStatics, ...]
    free_displacement: Strokes
    output_sign: Any
    blocked_force: Any
    stiffness: Any
    length: Any
    effective_strain: Any
    effective_strains: Strokes | None
    gain_product: Any
    pzt_strain: Any
    mass: Any
    volume: Any
    work_per_stroke: Any
    energy_density: Any
    specific_energy: Any
    blocked_stress: Any
    warnings: tuple[str, ...] = ()

    @property
    def output_motion(self) -> str:
        """``"extends"`` or ``"contracts"`` (of a single design)."""
        return "extends" if self.output_sign > 0 else "contracts"

    def problems(self) -> dict[str, Any]:
        """The flags of :data:`PROBLEMS`, each true where some layer has it."""
        return {name: functools.reduce(np.logical_or, [_flags(layer, name)
                                                       for layer in self.layers], False)
                for name in PROBLEMS}

    def point(self, i: int) -> StaticsResult:
        """The result of design ``i`` of the batch, as floats."""
        return _take(self, i)


def _flags(layer: LayerStatics, name: str) -> Any:
    if layer.kind != "rhombus":
        return False
    if name == "over_yield":
        return functools.reduce(np.logical_or, layer.over_yield.values(), False)
    if name == "does_not_fit":
        return ((layer.span > layer.body_width) | (layer.rise > layer.body_length)
                | (layer.inner_span > layer.body_width))
    if name == "goes_flat":
        return layer.goes_flat | (layer.driven_to_end & (np.asarray(layer.rotation) < 0))
    return layer.goes_square | (layer.driven_to_end & (np.asarray(layer.rotation) > 0))


def _take(value: Any, i: int) -> Any:
    """Element ``i`` of every array in a (nested) result; scalars stay as they are."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.replace(value, **{f.name: _take(getattr(value, f.name), i)
                                             for f in dataclasses.fields(value)})
    if isinstance(value, dict):
        return {k: _take(v, i) for k, v in value.items()}
    if isinstance(value, tuple):
        return tuple(_take(v, i) for v in value)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return (value if value.ndim == 0 else value[i]).item()
    return value


def _innermost(design: Any, fraction: Any) -> tuple[Source, LayerStatics | None]:
    """The source inside layer 1, or layer 1 itself when it is a lumped unit."""
    first = design.layers[0]
    if first.kind == "lumped":
        free = first.output_sign * first.free_displacement * fraction
        gain = first.free_displacement / design.stack.free_displacement
        stats = LayerStatics(
            index=1, kind="lumped", gain=gain, gain_basis="displacement",
            displacement_gain=gain, output=Strokes(free, free, free, free),
            stiffness=first.stiffness, blocked_force=np.abs(first.stiffness * free),
            effective_strain=None if first.length is None else np.abs(free) / first.length,
        )
        return Source(free, first.stiffness), stats
    stack = design.stack
    return Source(stack.free_displacement * fraction, stack.stiffness), None


def _rhombus(index: int, layer: Any, inner: Strokes, k_in: Any, inner_length: Any
             ) -> tuple[LayerStatics, Strokes]:
    th0, l1 = layer.theta0, layer.oblique_link_length
    n_s, n_p = layer.units_in_series, layer.units_in_parallel
    x_in = inner.map(lambda d: n_s * d)
    k_chain = combine(Source(0.0, k_in), n_s, n_p).stiffness
    flat, square = flat_input_displacement(th0, l1), square_input_displacement(th0, l1)

    goes_flat, goes_square = x_in.kinematic > flat, x_in.kinematic < square
    kin = np.where(goes_flat, -2 * l1 * np.sin(th0),
                   np.where(goes_square, 2 * l1 * (1 - np.sin(th0)),
                            output_displacement(th0, l1, x_in.kinematic)))
    kin_theta = np.arccos(np.clip(np.cos(th0) + x_in.kinematic / (2 * l1), 0.0, 1.0))

    linear = linear_output(layer, Source(x_in.compliant_linear, k_chain))
    large = free_output(layer, Source(x_in.compliant, k_chain))
    out = Strokes(ideal=small_angle_output(th0, x_in.ideal), kinematic=kin,
                  compliant=large.output, compliant_linear=linear.free_displacement)
    hinges = {"apex": layer.apex_hinge}
    if layer.corner_flexure is not None:
        hinges["corner"] = layer.corner_hinge
    stress = {"apex": layer.apex_hinge.bending_stress(large.rotation),
              "corner": layer.corner_hinge.bending_stress(large.rotation)}
    over = {where: stress[where] > hinge.yield_strength for where, hinge in hinges.items()
            if hinge.yield_strength is not None}
    stats = LayerStatics(
        index=index, kind="rhombus", gain=layer.strain_gain, gain_basis="strain",
        displacement_gain=layer.displacement_gain, output=out, stiffness=linear.stiffness,
        blocked_force=np.abs(linear.blocked_force), input=x_in, rotation=large.rotation,
        kinematic_rotation=kin_theta - th0, hinge_stress=stress, flat_input=flat,
        square_input=square, goes_flat=goes_flat, goes_square=goes_square,
        effective_strain=np.abs(out.compliant) / layer.body_length,
        driven_to_end=large.overpowered, over_yield=over,
        span=2 * l1 * np.cos(th0), rise=2 * l1 * np.sin(th0),
        inner_span=np.nan if inner_length is None else inner_length * n_s,
        body_width=layer.body_width, body_length=layer.body_length,
    )
    return stats, out


def _inner_length(design: Any, index: int) -> Any:
    """Length along the output axis of one unit of layer ``index`` (1-based); 0 is the stack."""
    if index == 0:
        return design.stack.length
    layer = design.layers[index - 1]
    return layer.body_length if layer.kind == "rhombus" else layer.length


def inner_source(design: Design | DesignBatch) -> Source:
    """The Thevenin source of the units inside the outermost layer, across its input, at the
    stack's maximum voltage: the linear network of every layer inside, combined ``n_s`` in
    series and ``n_p`` in parallel (:mod:`cellact.statics.network`)."""
    d = design if isinstance(design, DesignBatch) else DesignBatch(design)
    source, first = _innermost(d, 1.0)
    start = 1 if first is not None else 0
    for layer in d.layers[start:-1]:
        source = linear_output(layer, combine(source, layer.units_in_series,
                                              layer.units_in_parallel))
    outer = d.outermost
    return combine(source, outer.units_in_series, outer.units_in_parallel)


def statics(design: Design | DesignBatch, voltage: ArrayLike | None = None) -> StaticsResult:
    """Statics of every design of a batch at ``voltage`` (default: the stack's maximum).

    Parameters
    ----------
    design : Design or DesignBatch
        The actuators (a design is the batch of one).
    voltage : float or ndarray, optional
        Drive voltage, V, broadcastable to the batch.

    Returns
    -------
    StaticsResult
        Every figure an array over the batch (or a float where nothing varies); no
        warnings in words: :meth:`StaticsResult.problems` has the flags.
    """
    d = design if isinstance(design, DesignBatch) else DesignBatch(design)
    v_max = d.stack.max_voltage
    voltage = v_max if voltage is None else np.asarray(voltage, dtype=float)
    fraction = voltage / v_max
    source, first = _innermost(d, fraction)
    layers: list[LayerStatics] = [] if first is None else [first]
    strokes = Strokes(*(source.free_displacement,) * 4)
    stiffness = source.stiffness
    start = 1 if first is not None else 0
    for i, layer in enumerate(d.layers[start:], start=start + 1):
        stats, strokes = _rhombus(i, layer, strokes, stiffness, _inner_length(d, i - 1))
        stiffness = stats.stiffness
        layers.append(stats)

    n = d.chain.units
    top, outer = layers[-1], d.outermost
    free = top.output.map(lambda v: np.abs(n * v))
    blocked = top.blocked_force
    if outer.kind == "rhombus":
        length: Any = n * outer.body_length
        volume: Any = n * outer.body_length * outer.body_width * outer.depth
        area: Any = outer.body_width * outer.depth
    else:
        length = None if outer.length is None else n * outer.length
        volume = area = None
    strains = None if length is None else free.map(lambda v: v / length)
    work = 0.5 * blocked * free.compliant
    stack_strain = d.stack.strain
    mass = d.mass
    return StaticsResult(
        voltage=voltage,
        layers=tuple(layers),
        free_displacement=free,
        output_sign=np.where(top.output.compliant >= 0, 1, -1),
        blocked_force=blocked,
        stiffness=top.stiffness / n,
        length=length,
        effective_strain=None if strains is None else strains.compliant,
        effective_strains=strains,
        gain_product=functools.reduce(np.multiply, [layer.gain for layer in layers]),
        pzt_strain=None if stack_strain is None else stack_strain * fraction,
        mass=mass,
        volume=volume,
        work_per_stroke=work,
        energy_density=None if volume is None else work / volume,
        specific_energy=work / mass,
        blocked_stress=None if area is None else blocked / area,
    )


def analyze_statics(design: Design, voltage: float | None = None) -> StaticsResult:
    """Statics of a design at ``voltage`` (default: the stack's maximum): the batch of one.

    Parameters
    ----------
    design : Design
        The actuator.
    voltage : float, optional
        Drive voltage, V, between 0 and the stack's maximum.

    Returns
    -------
    StaticsResult
        Floats, and the warnings in words.
    """
    from cellact.statics.lumped import disagreements

    result = statics(DesignBatch(design), voltage).point(0)
    return dataclasses.replace(result, warnings=_warnings(design, result)
                               + tuple(disagreements(design)))


def _warnings(design: Design, result: StaticsResult) -> tuple[str, ...]:
    """What a designer must know of a single design's statics, in words."""
    out: list[str] = []
    for stats in result.layers:
        if stats.kind != "rhombus":
            continue
        layer = design.layers[stats.index - 1]
        assert layer.kind == "rhombus"
        name = f"layer{stats.index}"
        inner_length = _inner_length(design, stats.index - 1)
        if inner_length is not None and stats.inner_span > layer.body_width:
            out.append(
                f"{name}: {layer.units_in_series} units of "
                f"{format_quantity(inner_length, 'length', 4)} in series are longer than "
                f"body_width = {format_quantity(layer.body_width, 'length', 4)}")
        out += _layer_warnings(stats, layer)
    return tuple(out)


def _layer_warnings(stats: LayerStatics, layer: Any) -> list[str]:
    name = f"layer{stats.index}"
    assert stats.input is not None and stats.rotation is not None
    mm = lambda v: format_quantity(abs(v), "small_length", 4)  # noqa: E731
    out = []
    if stats.goes_flat:
        out.append(
            f"{name}: the rhombus goes flat at an input of {mm(stats.flat_input or 0)}, before "
            f"the full input stroke of {mm(stats.input.kinematic)}; the exact kinematics caps "
            f"its output at {format_quantity(abs(stats.output.kinematic), 'length', 4)}")
    if stats.goes_square:
        out.append(
            f"{name}: the oblique links stand square at an input of "
            f"{mm(stats.square_input or 0)}, before the full input stroke of "
            f"{mm(stats.input.kinematic)}")
    if stats.driven_to_end:
        out.append(f"{name}: even with its compliance the rhombus is driven to "
                   f"{'flat' if stats.rotation < 0 else 'square'}")
    hinges = {"apex": layer.apex_hinge, "corner": layer.corner_hinge}
    for where, over in stats.over_yield.items():
        if over:
            out.append(
                f"{name}: the {where} flexures turn {math.degrees(abs(stats.rotation)):.3g} deg "
                f"at full stroke, a bending stress of "
                f"{format_quantity(stats.hinge_stress[where], 'stress', 4)}, over their yield "
                f"strength of {format_quantity(hinges[where].yield_strength, 'stress', 4)}")
    if stats.span > layer.body_width:
        out.append(
            f"{name}: the oblique links span {format_quantity(stats.span, 'length', 4)} along "
            f"the input axis, more than body_width = "
            f"{format_quantity(layer.body_width, 'length', 4)}")
    if stats.rise > layer.body_length:
        out.append(
            f"{name}: the oblique links rise {format_quantity(stats.rise, 'length', 4)} along "
            f"the output axis, more than body_length = "
            f"{format_quantity(layer.body_length, 'length', 4)}")
    return out


def stroke_curve(design: Design, voltages: ArrayLike) -> dict[str, NDArray[np.float64]]:
    """Free displacement magnitude of the chain for each voltage, by each prediction, m.

    Returns a dict with ``voltage`` and one array per prediction, shape ``(nvoltages,)``.
    The voltages are one batch.
    """
    volts = np.asarray(voltages, dtype=float)
    free = statics(DesignBatch(design), volts).free_displacement
    out = {"voltage": volts}
    for p in PREDICTIONS:
        out[p] = np.broadcast_to(getattr(free, p), volts.shape).astype(float)
    return out
