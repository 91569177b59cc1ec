"""The report's sections, in order. A new section is a module here and a line in SECTIONS."""

from cellact.report.sections import design, frequency, modes, response, statics

SECTIONS = (design, statics, modes, frequency, response)

__all__ = ["SECTIONS"]
