"""The report's sections, in order. A new section is a module here and a line in SECTIONS."""

from cellact.report.sections import (
    design,
    frequency,
    loads,
    modes,
    resonance,
    response,
    servo,
    statics,
)

SECTIONS = (design, statics, modes, frequency, response, loads, servo, resonance)

__all__ = ["SECTIONS"]
