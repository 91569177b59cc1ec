"""Presentation: tables in the units people read, JSON in SI, and the HTML report.

Submodules (imported where used, so that ``import cellact.report`` is cheap): ``tables``
(tables shared by the command line and the report), ``jsonify`` (results as JSON-ready
dicts, SI), ``builder`` (:func:`~cellact.report.builder.write_report`: the HTML report, its
figures and ``summary.json``), ``sections`` (one module per section of the report, in order).
"""

__all__ = ["tables", "jsonify", "builder", "sections"]
