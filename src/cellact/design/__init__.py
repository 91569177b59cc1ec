"""Design objects: what an actuator is, in SI, immutable.

The classes and file functions below are importable from here; the modules that define
them: ``stack`` (with ``hysteresis``), ``rhombus``, ``flexure``, ``lumped`` (the layers
and what they hold),
``chain`` (the chain and the whole `Design`), ``drive`` and ``servo`` (how it is driven,
damped and controlled), ``load`` (what the output drives), ``file`` (TOML with units),
``fields`` (one description of each value drives checking, reading and writing),
``paths`` (values by dotted key), ``batch`` (the struct-of-arrays view over a batch) and
``compensator`` (rational expressions in s, parsed without ``eval``).
"""

from cellact.design.chain import Chain, Design, Layer
from cellact.design.drive import Damping, Drive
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
from cellact.design.hysteresis import StackHysteresis
from cellact.design.load import ChainLoad, FlappingWingLoad, Load, LoadNetwork, MassLoad, SpringLoad
from cellact.design.lumped import LumpedUnit
from cellact.design.rhombus import RhombusLayer
from cellact.design.servo import Servo
from cellact.design.stack import PZTStack

__all__ = [
    # the modules (for the API reference; ``from cellact.design import *`` imports them)
    "batch", "chain", "compensator", "drive", "fields", "file", "flexure", "hysteresis", "load",
    "lumped",
    "paths", "rhombus", "servo", "stack",
    # what they define that most callers need
    "Chain",
    "ChainLoad",
    "FlappingWingLoad",
    "Load",
    "LoadNetwork",
    "MassLoad",
    "SpringLoad",
    "Damping",
    "Design",
    "Drive",
    "FlexureHinge",
    "Layer",
    "LumpedUnit",
    "PZTStack",
    "RhombusLayer",
    "Servo",
    "StackHysteresis",
    "apply_overrides",
    "design_from_table",
    "design_to_table",
    "dumps_design",
    "load_design",
    "loads_design",
    "save_design",
]
