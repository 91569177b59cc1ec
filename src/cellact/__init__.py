"""cellact: design and dynamic analysis of cellular PZT muscle actuators.

The names below are imported on first use (a module ``__getattr__``, PEP 562), not with the
package: every ``cellact.*`` import runs this file first, and the command line must start
without the units registry, the statics and what they import.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "CellactError",
    "Design",
    "DesignBatch",
    "DesignError",
    "DesignFileError",
    "ModelError",
    "StaticsResult",
    "analyze_statics",
    "designs",
    "evaluate",
    "load_design",
    "loads_design",
    "sample",
    "save_design",
    "statics",
    "stroke_curve",
    "sweep",
]

#: Where each public name is defined: ``name -> module``. ``designs`` is itself a module.
_SOURCES: dict[str, str] = {
    "CellactError": "cellact.errors",
    "Design": "cellact.design",
    "DesignBatch": "cellact.design.batch",
    "DesignError": "cellact.errors",
    "DesignFileError": "cellact.errors",
    "ModelError": "cellact.errors",
    "StaticsResult": "cellact.statics.performance",
    "analyze_statics": "cellact.statics.performance",
    "designs": "cellact.designs",
    "evaluate": "cellact.analysis.design_space",
    "load_design": "cellact.design",
    "loads_design": "cellact.design",
    "sample": "cellact.analysis.sample",
    "save_design": "cellact.design",
    "statics": "cellact.statics.performance",
    "stroke_curve": "cellact.statics.performance",
    "sweep": "cellact.analysis.sweep",
}


def __getattr__(name: str) -> Any:
    """Import a public name on first use and keep it in the package's namespace."""
    source = _SOURCES.get(name)
    if source is None:
        raise AttributeError(f"module 'cellact' has no attribute {name!r}")
    module = importlib.import_module(source)
    value = module if source == f"cellact.{name}" else getattr(module, name)
    globals()[name] = value  # later look-ups find it without calling __getattr__
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:
    from cellact import designs
    from cellact.analysis.design_space import evaluate
    from cellact.analysis.sample import sample
    from cellact.analysis.sweep import sweep
    from cellact.design import Design, load_design, loads_design, save_design
    from cellact.design.batch import DesignBatch
    from cellact.errors import CellactError, DesignError, DesignFileError, ModelError
    from cellact.statics.performance import StaticsResult, analyze_statics, statics, stroke_curve
