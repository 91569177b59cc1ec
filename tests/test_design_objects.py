"""Design objects: the formulas of eqs. (1)-(3) against hand-worked values."""

import dataclasses
import math

import pytest

from cellact.design import FlexureHinge, PZTStack
from cellact.errors import DesignError


def test_table_i_flexure_stiffness(prototype):
    # eq. (2), hand-worked: 110e9 * 5.01e-3 * (0.1e-3)^3 / (12 * 3.51e-3) = 0.0130840456 N*m/rad
    layer = prototype.layers[1]
    assert layer.k_a == pytest.approx(0.013084045584, rel=1e-10)
    assert layer.k_c == layer.k_a


def test_flexure_bending_stress_and_yield_rotation():
    hinge = FlexureHinge(modulus=110e9, width=5.01e-3, thickness=0.1e-3, length=3.51e-3,
                         yield_strength=400e6)
    # sigma = E t alpha / (2 L) = 110e9 * 1e-4 * 0.1 / 7.02e-3 = 156.695 MPa (hand-worked)
    assert hinge.bending_stress(0.1) == pytest.approx(156.695156695e6, rel=1e-9)
    assert hinge.bending_stress(-0.1) == hinge.bending_stress(0.1)
    # same from M = k alpha and sigma = 6 M / (b t^2)
    moment = hinge.torsional_stiffness * 0.1
    assert hinge.bending_stress(0.1) == pytest.approx(6 * moment / (5.01e-3 * 1e-8), rel=1e-12)
    assert hinge.bending_stress(hinge.yield_rotation) == pytest.approx(400e6, rel=1e-12)


def test_stack_from_datasheet():
    # Sec. IV-A: 460 N, 12 um, 150 V -> k = 38.33 N/um, beta = 80 nm/V
    stack = PZTStack(blocked_force=460.0, free_displacement=12e-6, max_voltage=150.0)
    assert stack.stiffness == pytest.approx(460 / 12e-6, rel=1e-12)
    assert stack.displacement_per_volt == pytest.approx(8e-8, rel=1e-12)


def test_stack_from_films_eq3():
    # beta = N d33 = 100 * 650 pm/V = 65 nm/V; free = 9.75 um; blocked = 80 N/um * 9.75 um = 780 N
    stack = PZTStack.from_films(stiffness=80e6, film_count=100, d33=650e-12, max_voltage=150.0)
    assert stack.displacement_per_volt == pytest.approx(6.5e-8, rel=1e-12)
    assert stack.free_displacement == pytest.approx(9.75e-6, rel=1e-12)
    assert stack.blocked_force == pytest.approx(780.0, rel=1e-12)
    assert stack.stiffness == pytest.approx(80e6, rel=1e-12)


def test_gain_eq1(prototype):
    layer = prototype.layers[1]
    assert layer.displacement_gain == pytest.approx(1 / math.tan(math.radians(8)), rel=1e-12)
    assert layer.strain_gain == pytest.approx(28 / 13 * 7.115369722384, rel=1e-10)


def test_paper_gain_225():
    # Sec. II: cot(theta0) = 5 and l_a/l_b = 3 in each of two layers give (5 x 3)^2 = 225
    from cellact import designs
    from cellact.statics.performance import analyze_statics

    theta = f"{math.atan(1 / 5)!r} rad"
    design = designs.load("three_layer", [
        "layer1.theta0=" + theta, "layer1.body_width=12 mm", "layer1.body_length=4 mm",
        "layer2.theta0=" + theta, "layer2.body_width=15 mm", "layer2.body_length=5 mm",
    ])
    design = dataclasses.replace(design, layers=design.layers[:2])
    assert [layer.strain_gain for layer in design.layers] == pytest.approx([15, 15], rel=1e-12)
    assert analyze_statics(design).gain_product == pytest.approx(225, rel=1e-12)


def test_prototype_mass_matches_nested_prototype(prototype):
    # 4 m1 + 2 m2 + 2 m4 + m_p = 1.38 + 1.384 + 0.1702 + 12 g = 14.9342 g (Ueda 2010: 15 g)
    assert prototype.mass == pytest.approx(14.9342e-3, rel=1e-12)
    assert prototype.suspended_masses[1] == pytest.approx(12e-3, rel=1e-12)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"thickness": 4e-3}, "thickness = 4 mm: expected less than the flexure length"),
        ({"width": 0.0}, "width = 0 mm: expected a length greater than zero"),
        ({"modulus": -1.0}, "modulus = -1e-09 GPa: expected an elastic modulus greater than zero"),
    ],
)
def test_flexure_api_errors(change, message):
    base = {"modulus": 110e9, "width": 5e-3, "thickness": 1e-4, "length": 3.5e-3}
    with pytest.raises(DesignError, match=message):
        FlexureHinge(**(base | change))


def test_objects_are_immutable(prototype):
    with pytest.raises(dataclasses.FrozenInstanceError):
        prototype.layers[1].theta0 = 0.1  # type: ignore[misc]


def test_lumped_unit_only_innermost(prototype):
    lumped, rhombus = prototype.layers
    with pytest.raises(DesignError, match="layer2.kind = 'lumped': a lumped unit hides"):
        dataclasses.replace(prototype, layers=(lumped, lumped))
    with pytest.raises(DesignError, match="at least one layer"):
        dataclasses.replace(prototype, layers=())
