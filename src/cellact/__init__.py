"""cellact: design and dynamic analysis of cellular PZT muscle actuators.

The work flows one way: a design file (TOML with units) becomes an immutable `Design` in SI;
its statics, its linear model and the analyses of that model give typed results. The names
below are the main entry points, importable from `cellact` itself; each is the object of the
module that defines it, whose page documents the rest of that module.

>>> import cellact
>>> design = cellact.designs.paper_prototype()
>>> stroke = cellact.analyze_statics(design).free_displacement  # m, at 150 V
>>> stroke.compliant < stroke.kinematic < stroke.ideal  # each model step costs
True
>>> modes = cellact.analyze_modes(cellact.linearize(design))
>>> len(modes.modes)  # 2N natural frequencies for N units
2

The names are imported on first use (a module ``__getattr__``, PEP 562), not with the
package: every ``cellact.*`` import runs this file first, and the command line must start
without the units registry, the statics and what they import.

Subpackages and modules
-----------------------
Each is imported on first use too (``cellact.dynamics`` works without an
``import cellact.dynamics``), and its own page lists what it holds.

- ``cellact.design``: what an actuator is: immutable SI objects and TOML files with units.
- ``cellact.designs``: the built-in designs by name (``designs.paper_prototype()``).
- ``cellact.statics``: amplification through the layers: kinematics, stiffness, performance.
- ``cellact.dynamics``: the chain model, its formulations and linear models, batched frequencies.
- ``cellact.analysis``: modes, frequency responses, simulation, design spaces, servo, fits.
- ``cellact.backends``: chunks of a design space mapped in-process or on Dask, and stored.
- ``cellact.measure``: measured records (CSV, TDMS, LVM, UFF) and FRF estimation.
- ``cellact.report``: tables, JSON and the HTML report.
- ``cellact.plots``: matplotlib figures.
- ``cellact.cli``: the ``cellact`` command line, a thin layer over the library.
- ``cellact.outputs``: every file a command writes, checked first and moved into place last.
- ``cellact.errors``: the error family.
- ``cellact.units``: the one grammar of quantities with units, and their display.
- ``cellact.paper``: the paper's printed values, for comparisons.

Designs
-------
- ``load_design``: read a design file, with ``KEY=VALUE`` overrides, into a `Design`.
- ``loads_design``: the same from TOML text.
- ``save_design``: write a design back to a TOML file with units (never over another file).
- ``dumps_design``: a design as TOML text with units.
- ``Design``: the whole actuator: stack, layers, chain, drive, damping, load and servo.
- ``Chain``: the outermost units in series.
- ``PZTStack``: the piezoelectric stack in every innermost cell.
- ``RhombusLayer``: one layer of rhombus strain amplifiers.
- ``LumpedUnit``: an amplified unit given by its datasheet: free displacement, blocked force, mass.
- ``FlexureHinge``: the notch hinges of a rhombus layer.
- ``Drive``: the voltage-to-force gain of the dynamic model.
- ``Damping``: the damping model: modal, Rayleigh, viscous or none.
- ``Servo``: a compensator and the loop it closes.
- ``MassLoad``: a rigid mass moving with the output.
- ``SpringLoad``: a spring (and damper) from the output to ground.
- ``FlappingWingLoad``: the flapping-wing test system of the paper's Sec. V.
- ``ChainLoad``: a chain of masses, springs and dampers hanging from the output.
- ``DesignBatch``: a design with some of its values replaced by arrays over a batch.

Statics
-------
- ``analyze_statics``: stroke, blocked force, stiffness, hinge stress and energy of a design.
- ``StaticsResult``: what `analyze_statics` returns.
- ``stroke_curve``: free displacement against voltage, by each of the three predictions.

Dynamics
--------
- ``linearize``: the linear model (M, C, K, inputs, outputs) of a design, by formulation.
- ``chain_model``: the nonlinear chain model of a design, with its load.
- ``LinearModel``: what `linearize` returns: M, C, K, inputs, outputs and state space.
- ``analyze_modes``: natural frequencies, mode shapes, effective masses and zeros.
- ``ModesResult``: what `analyze_modes` returns.
- ``frequency_response``: the response of an output to an input, for one model or many.
- ``FrequencyResponse``: what `frequency_response` returns.
- ``log_grid``: a logarithmic frequency grid (Hz).
- ``simulate``: the nonlinear (and linear) time response to a drive voltage.
- ``Simulation``: what `simulate` returns.
- ``step``: a voltage step, a drive for `simulate`.
- ``sine``: a sine voltage.
- ``chirp``: a swept sine voltage (the paper's experiment by default).
- ``sampled``: a sampled voltage, interpolated.

Design spaces
-------------
- ``evaluate``: the batched engine: statics and natural frequencies of many designs at once.
- ``parse_axis``: a ``KEY=START..STOP:N[:log]`` axis of a sweep.
- ``sweep``: natural frequencies and static figures over a grid of one to four values.
- ``parse_tolerance``: a ``KEY=NOMINAL ± TOL`` tolerance of a sample.
- ``sample``: manufacturing tolerances through the model, with Sobol' indices.
- ``parse_target``: a ``mode1=30 Hz`` target of a tuning.
- ``tune``: the free values that put modes at target frequencies.

Measured data and fits
----------------------
- ``read_record``: a measured record (CSV, TDMS, LVM, UFF) in SI.
- ``estimate_frf``: the frequency response (H1/H2) and coherence of a time record.
- ``TimeRecord``: a measured input and output against time.
- ``FRFRecord``: a measured frequency response with its coherence.
- ``fit_model``: weighted least squares of design values to a measured FRF.
- ``FitResult``: what `fit_model` returns.
- ``fit_hysteresis``: a Prandtl–Ishlinskii hysteresis fitted to a measured quasi-static loop.

The stack as a transducer
-------------------------
- ``electrical_port``: the stack's electrical port of a linear model: charge per coordinate, C0.
- ``ElectricalPort``: what `electrical_port` returns.
- ``analyze_impedance``: the admittance Y(jω), short- and open-circuit frequencies, couplings.
- ``ImpedanceResult``: what `analyze_impedance` returns.
- ``analyze_power``: amplifier power, load power, efficiency and W/kg at a drive.
- ``PowerResult``: what `analyze_power` returns.
- ``PIOperator``: the Prandtl–Ishlinskii hysteresis operator and its exact inverse.

Control
-------
- ``parse_compensator``: a compensator C(s) written as a rational expression in ``s``.
- ``analyze_loop``: margins, closed-loop stability and step metrics of C(s) on a model.
- ``design_compensator``: automatic loop shaping to a bandwidth and margins.
- ``servo_step``: a closed-loop step through the nonlinear model, with voltage limits.

Errors
------
- ``CellactError``: the base of every error cellact raises on purpose.
- ``DesignError``: a design value is wrong (also a ``ValueError``).
- ``DesignFileError``: a design file cannot be read (also an ``OSError``).
- ``ModelError``: a model was asked for something its inputs cannot give.
- ``DataError``: measured data cannot be used.
- ``BackendError``: where a batch runs or is stored cannot be used.

"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: The subpackages and modules, imported on first use as attributes of the package.
_SUBMODULES = ("design", "designs", "statics", "dynamics", "analysis", "backends", "measure",
               "report", "plots", "cli", "outputs", "errors", "units", "paper")

__all__ = [
    "__version__",
    # subpackages and modules
    "design", "designs", "statics", "dynamics", "analysis", "backends", "measure", "report",
    "plots", "cli", "outputs", "errors", "units", "paper",
    # designs
    "load_design", "loads_design", "save_design", "dumps_design",
    "Design", "Chain", "PZTStack", "RhombusLayer", "LumpedUnit", "FlexureHinge", "Drive",
    "Damping", "Servo", "MassLoad", "SpringLoad", "FlappingWingLoad", "ChainLoad", "DesignBatch",
    # statics
    "analyze_statics", "StaticsResult", "stroke_curve",
    # dynamics
    "linearize", "chain_model", "LinearModel", "analyze_modes", "ModesResult",
    "frequency_response", "FrequencyResponse", "log_grid", "simulate", "Simulation",
    "step", "sine", "chirp", "sampled",
    # design spaces
    "evaluate", "parse_axis", "sweep", "parse_tolerance", "sample", "parse_target", "tune",
    # measured data and fits
    "read_record", "estimate_frf", "TimeRecord", "FRFRecord", "fit_model", "FitResult",
    "fit_hysteresis",
    # the stack as a transducer
    "electrical_port", "ElectricalPort", "analyze_impedance", "ImpedanceResult",
    "analyze_power", "PowerResult", "PIOperator",
    # control
    "parse_compensator", "analyze_loop", "design_compensator", "servo_step",
    # errors
    "CellactError", "DesignError", "DesignFileError", "ModelError", "DataError", "BackendError",
]

#: Where each public name is defined: ``name -> module``.
_SOURCES: dict[str, str] = {
    # designs
    "load_design": "cellact.design.file",
    "loads_design": "cellact.design.file",
    "save_design": "cellact.design.file",
    "dumps_design": "cellact.design.file",
    "Design": "cellact.design.chain",
    "Chain": "cellact.design.chain",
    "PZTStack": "cellact.design.stack",
    "RhombusLayer": "cellact.design.rhombus",
    "LumpedUnit": "cellact.design.lumped",
    "FlexureHinge": "cellact.design.flexure",
    "Drive": "cellact.design.drive",
    "Damping": "cellact.design.drive",
    "Servo": "cellact.design.servo",
    "MassLoad": "cellact.design.load",
    "SpringLoad": "cellact.design.load",
    "FlappingWingLoad": "cellact.design.load",
    "ChainLoad": "cellact.design.load",
    "DesignBatch": "cellact.design.batch",
    # statics
    "analyze_statics": "cellact.statics.performance",
    "StaticsResult": "cellact.statics.performance",
    "stroke_curve": "cellact.statics.performance",
    # dynamics
    "linearize": "cellact.dynamics.formulations",
    "chain_model": "cellact.dynamics.formulations",
    "LinearModel": "cellact.dynamics.linear",
    "analyze_modes": "cellact.analysis.modes",
    "ModesResult": "cellact.analysis.modes",
    "frequency_response": "cellact.analysis.frequency",
    "FrequencyResponse": "cellact.analysis.frequency",
    "log_grid": "cellact.analysis.frequency",
    "simulate": "cellact.analysis.simulate",
    "Simulation": "cellact.analysis.simulate",
    "step": "cellact.analysis.signals",
    "sine": "cellact.analysis.signals",
    "chirp": "cellact.analysis.signals",
    "sampled": "cellact.analysis.signals",
    # design spaces
    "evaluate": "cellact.analysis.design_space",
    "parse_axis": "cellact.analysis.sweep",
    "sweep": "cellact.analysis.sweep",
    "parse_tolerance": "cellact.analysis.sample",
    "sample": "cellact.analysis.sample",
    "parse_target": "cellact.analysis.tune",
    "tune": "cellact.analysis.tune",
    # measured data and fits
    "read_record": "cellact.measure.readers",
    "estimate_frf": "cellact.measure.frf",
    "TimeRecord": "cellact.measure.records",
    "FRFRecord": "cellact.measure.records",
    "fit_model": "cellact.analysis.fit",
    "FitResult": "cellact.analysis.fit",
    "fit_hysteresis": "cellact.analysis.hysteresis_fit",
    # the stack as a transducer
    "electrical_port": "cellact.dynamics.electromechanics",
    "ElectricalPort": "cellact.dynamics.electromechanics",
    "analyze_impedance": "cellact.analysis.impedance",
    "ImpedanceResult": "cellact.analysis.impedance",
    "analyze_power": "cellact.analysis.power",
    "PowerResult": "cellact.analysis.power",
    "PIOperator": "cellact.dynamics.hysteresis",
    # control
    "parse_compensator": "cellact.design.compensator",
    "analyze_loop": "cellact.analysis.servo",
    "design_compensator": "cellact.analysis.servo",
    "servo_step": "cellact.analysis.closed_loop",
    # errors
    "CellactError": "cellact.errors",
    "DesignError": "cellact.errors",
    "DesignFileError": "cellact.errors",
    "ModelError": "cellact.errors",
    "DataError": "cellact.errors",
    "BackendError": "cellact.errors",
}



def __getattr__(name: str) -> Any:
    """Import a public name on first use and keep it in the package's namespace."""
    if name in _SUBMODULES:
        return importlib.import_module(f"cellact.{name}")  # the import sets the attribute
    source = _SOURCES.get(name)
    if source is None:
        raise AttributeError(f"module 'cellact' has no attribute {name!r}")
    value = getattr(importlib.import_module(source), name)
    globals()[name] = value  # later look-ups find it without calling __getattr__
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:
    from cellact import (
        analysis,
        backends,
        cli,
        design,
        designs,
        dynamics,
        errors,
        measure,
        outputs,
        paper,
        plots,
        report,
        statics,
        units,
    )
    from cellact.analysis.closed_loop import servo_step
    from cellact.analysis.design_space import evaluate
    from cellact.analysis.fit import FitResult, fit_model
    from cellact.analysis.frequency import FrequencyResponse, frequency_response, log_grid
    from cellact.analysis.hysteresis_fit import fit_hysteresis
    from cellact.analysis.impedance import ImpedanceResult, analyze_impedance
    from cellact.analysis.modes import ModesResult, analyze_modes
    from cellact.analysis.power import PowerResult, analyze_power
    from cellact.analysis.sample import parse_tolerance, sample
    from cellact.analysis.servo import analyze_loop, design_compensator
    from cellact.analysis.signals import chirp, sampled, sine, step
    from cellact.analysis.simulate import Simulation, simulate
    from cellact.analysis.sweep import parse_axis, sweep
    from cellact.analysis.tune import parse_target, tune
    from cellact.design.batch import DesignBatch
    from cellact.design.chain import Chain, Design
    from cellact.design.compensator import parse_compensator
    from cellact.design.drive import Damping, Drive
    from cellact.design.file import dumps_design, load_design, loads_design, save_design
    from cellact.design.flexure import FlexureHinge
    from cellact.design.load import ChainLoad, FlappingWingLoad, MassLoad, SpringLoad
    from cellact.design.lumped import LumpedUnit
    from cellact.design.rhombus import RhombusLayer
    from cellact.design.servo import Servo
    from cellact.design.stack import PZTStack
    from cellact.dynamics.electromechanics import ElectricalPort, electrical_port
    from cellact.dynamics.formulations import chain_model, linearize
    from cellact.dynamics.hysteresis import PIOperator
    from cellact.dynamics.linear import LinearModel
    from cellact.errors import (
        BackendError,
        CellactError,
        DataError,
        DesignError,
        DesignFileError,
        ModelError,
    )
    from cellact.measure.frf import estimate_frf
    from cellact.measure.readers import read_record
    from cellact.measure.records import FRFRecord, TimeRecord
    from cellact.statics.performance import StaticsResult, analyze_statics, stroke_curve
