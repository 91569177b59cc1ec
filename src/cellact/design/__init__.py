"""Design objects: what an actuator is, in SI, immutable."""

from cellact.design.chain import Chain, Design, Layer
from cellact.design.file import (
    apply_overrides,
    design_from_table,
    design_to_table,
    dumps_design,
    load_design,
    loads_design,
    save_design,
)
from cellact.design.flexure import FlexureHinge
from cellact.design.load import ChainLoad, FlappingWingLoad, Load, LoadNetwork, MassLoad, SpringLoad
from cellact.design.lumped import LumpedUnit
from cellact.design.rhombus import RhombusLayer
from cellact.design.stack import PZTStack

__all__ = [
    "Chain",
    "ChainLoad",
    "FlappingWingLoad",
    "Load",
    "LoadNetwork",
    "MassLoad",
    "SpringLoad",
    "Design",
    "FlexureHinge",
    "Layer",
    "LumpedUnit",
    "PZTStack",
    "RhombusLayer",
    "apply_overrides",
    "design_from_table",
    "design_to_table",
    "dumps_design",
    "load_design",
    "loads_design",
    "save_design",
]
