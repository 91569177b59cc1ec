"""cellact: design and dynamic analysis of cellular PZT muscle actuators."""

__version__ = "0.1.0"

from cellact import designs  # noqa: E402
from cellact.design import Design, load_design, loads_design, save_design  # noqa: E402
from cellact.errors import CellactError, DesignError, DesignFileError, ModelError  # noqa: E402
from cellact.statics.performance import StaticsResult, analyze_statics, stroke_curve  # noqa: E402

__all__ = [
    "__version__",
    "CellactError",
    "Design",
    "DesignError",
    "DesignFileError",
    "ModelError",
    "StaticsResult",
    "analyze_statics",
    "designs",
    "load_design",
    "loads_design",
    "save_design",
    "stroke_curve",
]
