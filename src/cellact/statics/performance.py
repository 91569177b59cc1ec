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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cellact.design.chain import Design
from cellact.design.lumped import LumpedUnit
from cellact.design.rhombus import RhombusLayer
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
    "analyze_statics",
    "stroke_curve",
    "MUSCLE",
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


@dataclass(frozen=True)
class Strokes:
    """One displacement by each prediction, m (signed where stated)."""

    ideal: float
    kinematic: float
    compliant: float
    compliant_linear: float

    def map(self, f: object) -> Strokes:
        """Apply ``f`` to every prediction."""
        return Strokes(*(f(getattr(self, p)) for p in PREDICTIONS))  # type: ignore[operator]


@dataclass(frozen=True)
class LayerStatics:
    """Statics of one unit of one layer at the analysed voltage.

    Displacements are signed: positive when the unit's output extends.
    """

    index: int
    kind: str
    gain: float
    gain_basis: str
    displacement_gain: float
    output: Strokes
    stiffness: float
    blocked_force: float
    input: Strokes | None = None
    rotation: float | None = None
    kinematic_rotation: float | None = None
    hinge_stress: dict[str, float] = field(default_factory=dict)
    flat_input: float | None = None
    square_input: float | None = None
    goes_flat: bool = False
    goes_square: bool = False
    effective_strain: float | None = None


@dataclass(frozen=True)
class StaticsResult:
    """Statics of the whole chain at one voltage.

    ``free_displacement`` holds magnitudes of the chain's output stroke;
    ``output_motion`` says whether it extends or contracts.
    """

    voltage: float
    layers: tuple[LayerStatics, ...]
    free_displacement: Strokes
    output_motion: str
    blocked_force: float
    stiffness: float
    length: float | None
    effective_strain: float | None
    effective_strains: Strokes | None
    gain_product: float
    pzt_strain: float | None
    mass: float
    volume: float | None
    work_per_stroke: float
    energy_density: float | None
    specific_energy: float
    blocked_stress: float | None
    warnings: tuple[str, ...]


def _innermost(design: Design, fraction: float) -> tuple[Source, LayerStatics | None]:
    """The source inside layer 1, or layer 1 itself when it is a lumped unit."""
    first = design.layers[0]
    if isinstance(first, LumpedUnit):
        free = first.output_sign * first.free_displacement * fraction
        stats = LayerStatics(
            index=1, kind="lumped",
            gain=first.free_displacement / design.stack.free_displacement,
            gain_basis="displacement",
            displacement_gain=first.free_displacement / design.stack.free_displacement,
            output=Strokes(free, free, free, free), stiffness=first.stiffness,
            blocked_force=abs(first.stiffness * free),
            effective_strain=None if first.length is None else abs(free) / first.length,
        )
        return Source(free, first.stiffness), stats
    stack = design.stack
    return Source(stack.free_displacement * fraction, stack.stiffness), None


def _rhombus(index: int, layer: RhombusLayer, inner: Strokes, k_in: float,
             warnings: list[str]) -> tuple[LayerStatics, Strokes]:
    th0, l1 = layer.theta0, layer.oblique_link_length
    n_s, n_p = layer.units_in_series, layer.units_in_parallel
    x_in = inner.map(lambda d: n_s * d)
    k_chain = combine(Source(0.0, k_in), n_s, n_p).stiffness
    flat, square = flat_input_displacement(th0, l1), square_input_displacement(th0, l1)

    kin = float(output_displacement(th0, l1, x_in.kinematic))
    goes_flat, goes_square = x_in.kinematic > flat, x_in.kinematic < square
    if goes_flat:
        kin = -2 * l1 * math.sin(th0)
    elif goes_square:
        kin = 2 * l1 * (1 - math.sin(th0))
    kin_theta = math.acos(min(1.0, max(0.0, math.cos(th0) + x_in.kinematic / (2 * l1))))

    linear = linear_output(layer, Source(x_in.compliant_linear, k_chain))
    large = free_output(layer, Source(x_in.compliant, k_chain))
    out = Strokes(ideal=float(small_angle_output(th0, x_in.ideal)), kinematic=kin,
                  compliant=large.output, compliant_linear=linear.free_displacement)
    stress = {"apex": layer.apex_hinge.bending_stress(large.rotation),
              "corner": layer.corner_hinge.bending_stress(large.rotation)}
    stats = LayerStatics(
        index=index, kind="rhombus", gain=layer.strain_gain, gain_basis="strain",
        displacement_gain=layer.displacement_gain, output=out, stiffness=linear.stiffness,
        blocked_force=abs(linear.blocked_force), input=x_in, rotation=large.rotation,
        kinematic_rotation=kin_theta - th0, hinge_stress=stress, flat_input=flat,
        square_input=square, goes_flat=goes_flat, goes_square=goes_square,
        effective_strain=abs(out.compliant) / layer.body_length,
    )
    _layer_warnings(stats, layer, warnings)
    return stats, out


def _layer_warnings(stats: LayerStatics, layer: RhombusLayer, warnings: list[str]) -> None:
    name = f"layer{stats.index}"
    assert stats.input is not None and stats.rotation is not None
    mm = lambda v: format_quantity(abs(v), "small_length", 4)  # noqa: E731
    if stats.goes_flat:
        warnings.append(
            f"{name}: the rhombus goes flat at an input of {mm(stats.flat_input or 0)}, before "
            f"the full input stroke of {mm(stats.input.kinematic)}; the exact kinematics caps "
            f"its output at {format_quantity(abs(stats.output.kinematic), 'length', 4)}"
        )
    if stats.goes_square:
        warnings.append(
            f"{name}: the oblique links stand square at an input of "
            f"{mm(stats.square_input or 0)}, before the full input stroke of "
            f"{mm(stats.input.kinematic)}"
        )
    end = -layer.theta0 if stats.rotation < 0 else math.pi / 2 - layer.theta0
    if abs(stats.rotation - end) < 1e-9:
        warnings.append(f"{name}: even with its compliance the rhombus is driven to "
                        f"{'flat' if end < 0 else 'square'}")
    for where, hinge in (("apex", layer.apex_hinge), ("corner", layer.corner_hinge)):
        sigma = stats.hinge_stress[where]
        if hinge.yield_strength is not None and sigma > hinge.yield_strength:
            warnings.append(
                f"{name}: the {where} flexures turn {math.degrees(abs(stats.rotation)):.3g} deg at "
                f"full stroke, a bending stress of {format_quantity(sigma, 'stress', 4)}, over "
                f"their yield strength of {format_quantity(hinge.yield_strength, 'stress', 4)}"
            )
        if where == "apex" and layer.corner_flexure is None:
            break
    span = 2 * layer.oblique_link_length * math.cos(layer.theta0)
    if span > layer.body_width:
        warnings.append(
            f"{name}: the oblique links span {format_quantity(span, 'length', 4)} along the "
            f"input axis, more than body_width = {format_quantity(layer.body_width, 'length', 4)}"
        )
    rise = 2 * layer.oblique_link_length * math.sin(layer.theta0)
    if rise > layer.body_length:
        warnings.append(
            f"{name}: the oblique links rise {format_quantity(rise, 'length', 4)} along the "
            f"output axis, more than body_length = "
            f"{format_quantity(layer.body_length, 'length', 4)}"
        )


def _inner_length(design: Design, index: int) -> float | None:
    """Length along the output axis of one unit of layer ``index`` (1-based); 0 is the stack."""
    if index == 0:
        return design.stack.length
    layer = design.layers[index - 1]
    return layer.body_length if isinstance(layer, RhombusLayer) else layer.length


def analyze_statics(design: Design, voltage: float | None = None) -> StaticsResult:
    """Statics of a design at ``voltage`` (default: the stack's maximum voltage).

    Parameters
    ----------
    design : Design
        The actuator.
    voltage : float, optional
        Drive voltage, V, between 0 and the stack's maximum.

    Returns
    -------
    StaticsResult
    """
    v_max = design.stack.max_voltage
    voltage = v_max if voltage is None else float(voltage)
    fraction = voltage / v_max
    warnings: list[str] = []
    source, first = _innermost(design, fraction)
    layers: list[LayerStatics] = [] if first is None else [first]
    strokes = Strokes(*(source.free_displacement,) * 4)
    stiffness = source.stiffness
    start = 1 if first is not None else 0
    for i, layer in enumerate(design.layers[start:], start=start + 1):
        assert isinstance(layer, RhombusLayer)
        inner_len = _inner_length(design, i - 1)
        if inner_len is not None and inner_len * layer.units_in_series > layer.body_width:
            warnings.append(
                f"layer{i}: {layer.units_in_series} units of "
                f"{format_quantity(inner_len, 'length', 4)} in series are longer than "
                f"body_width = {format_quantity(layer.body_width, 'length', 4)}"
            )
        stats, strokes = _rhombus(i, layer, strokes, stiffness, warnings)
        stiffness = stats.stiffness
        layers.append(stats)

    n = design.chain.units
    top, outer = layers[-1], design.outermost
    free = top.output.map(lambda d: abs(n * d))
    blocked = top.blocked_force
    chain_stiffness = top.stiffness / n
    if isinstance(outer, RhombusLayer):
        length: float | None = n * outer.body_length
        volume: float | None = n * outer.body_length * outer.body_width * outer.depth
        area: float | None = outer.body_width * outer.depth
    else:
        length = None if outer.length is None else n * outer.length
        volume = area = None
    strains = None if length is None else free.map(lambda d: d / length)
    work = 0.5 * blocked * free.compliant
    stack_strain = design.stack.strain
    return StaticsResult(
        voltage=voltage,
        layers=tuple(layers),
        free_displacement=free,
        output_motion="extends" if top.output.compliant >= 0 else "contracts",
        blocked_force=blocked,
        stiffness=chain_stiffness,
        length=length,
        effective_strain=None if strains is None else strains.compliant,
        effective_strains=strains,
        gain_product=float(np.prod([s.gain for s in layers])),
        pzt_strain=None if stack_strain is None else stack_strain * fraction,
        mass=design.mass,
        volume=volume,
        work_per_stroke=work,
        energy_density=None if volume is None else work / volume,
        specific_energy=work / design.mass,
        blocked_stress=None if area is None else blocked / area,
        warnings=tuple(warnings),
    )


def stroke_curve(design: Design, voltages: ArrayLike) -> dict[str, NDArray[np.float64]]:
    """Free displacement magnitude of the chain for each voltage, by each prediction, m.

    Returns a dict with ``voltage`` and one array per prediction, shape ``(nvoltages,)``.
    """
    volts = np.asarray(voltages, dtype=float)
    rows = [analyze_statics(design, float(v)).free_displacement for v in volts]
    out = {"voltage": volts}
    for p in PREDICTIONS:
        out[p] = np.array([getattr(r, p) for r in rows])
    return out
