"""The report's sections, in order. A new section is a module here and a line in SECTIONS."""

from cellact.report.sections import design, statics

SECTIONS = (design, statics)

__all__ = ["SECTIONS"]
