"""The report's sections, in order. A new section is a module here and a line in SECTIONS."""

from cellact.report.sections import (
    design,
    frequency,
    identification,
    loads,
    modes,
    power,
    resonance,
    response,
    servo,
    statics,
)

SECTIONS = (design, statics, modes, frequency, response, loads, servo, resonance, power,
            identification)

__all__ = ["SECTIONS", "design", "statics", "modes", "frequency", "response", "loads", "servo",
           "resonance", "power", "identification"]
