"""Design files: round trip, overrides, built-ins."""

import pytest

from cellact import designs
from cellact.design import dumps_design, load_design, loads_design, save_design
from cellact.errors import DesignFileError


@pytest.mark.parametrize("name", designs.names())
def test_round_trip_is_identical(name):
    design = designs.load(name)
    again = loads_design(dumps_design(design))
    assert again == design
    assert dumps_design(again) == dumps_design(design)


def test_builtin_names():
    assert {"paper_prototype", "three_layer", "muscle_chain"} <= set(designs.names())


def test_prototype_values_from_table_i(prototype):
    layer = prototype.layers[1]
    assert layer.theta0 == pytest.approx(0.13962634015954636, rel=1e-15)  # 8 deg
    assert layer.oblique_link_length == pytest.approx(12.9e-3, rel=1e-15)
    assert layer.k_x == pytest.approx(12e3, rel=1e-15)
    assert layer.k_y == pytest.approx(4.3e3, rel=1e-15)
    assert layer.oblique_link_inertia == pytest.approx(4.3e-9, rel=1e-15)
    assert layer.units_in_series == 6
    assert prototype.layers[0].free_displacement == pytest.approx(80e-6, rel=1e-15)


def test_overrides_apply_with_units(prototype):
    design = designs.load("paper_prototype",
                          ["chain.units=3", 'layer2.theta0="6 deg"', "layer2.k_x=20 N/mm"])
    assert design.chain.units == 3
    assert design.layers[1].theta0 == pytest.approx(0.10471975511965977, rel=1e-15)
    assert design.layers[1].k_x == pytest.approx(20e3, rel=1e-15)
    assert design.layers[1].k_y == prototype.layers[1].k_y


def test_override_creates_optional_table():
    design = designs.load("paper_prototype", [
        "layer2.corner_flexure.modulus=110 GPa", "layer2.corner_flexure.width=5.01 mm",
        "layer2.corner_flexure.thickness=0.2 mm", "layer2.corner_flexure.length=3.51 mm"])
    layer = design.layers[1]
    assert layer.k_c == pytest.approx(8 * layer.k_a, rel=1e-12)  # cubic in thickness


def test_save_never_overwrites(tmp_path, prototype):
    target = tmp_path / "d.toml"
    save_design(prototype, target)
    assert load_design(target) == prototype
    with pytest.raises(DesignFileError, match="exists already"):
        save_design(prototype, target)


def test_examples_folder_is_the_builtin_folder():
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    example = repo / "examples" / "paper_prototype.toml"
    assert example.read_text() == designs.path("paper_prototype").read_text()
