"""Built-in designs: TOML files in ``cellact/examples`` (``examples/`` in the repository).

>>> from cellact import designs
>>> designs.paper_prototype().layers[1].units_in_series
6
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from cellact.design.chain import Design
from cellact.design.file import load_design
from cellact.errors import DesignError

__all__ = ["DEFAULT", "names", "path", "load", "paper_prototype", "three_layer", "muscle_chain",
           "flapping_wing"]

#: The design used when a command is given no file.
DEFAULT = "paper_prototype"


def names() -> list[str]:
    """Names of the built-in designs."""
    folder = resources.files("cellact") / "examples"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def path(name: str) -> Path:
    """Path of a built-in design file."""
    if name not in names():
        raise DesignError(f"design {name!r}: no such built-in design; expected one of "
                          f"{', '.join(names())}")
    return Path(str(resources.files("cellact") / "examples" / f"{name}.toml"))


def load(name: str, overrides: list[str] | tuple[str, ...] = ()) -> Design:
    """Load a built-in design by name, with optional ``KEY=VALUE`` overrides."""
    return load_design(path(name), overrides)


def paper_prototype() -> Design:
    """The paper's prototype: Table I and Sec. IV-A (the default design)."""
    return load("paper_prototype")


def three_layer() -> Design:
    """An illustrative three-layer design (Fig. 1)."""
    return load("three_layer")


def muscle_chain() -> Design:
    """Five prototype units in series (the muscle of Fig. 2)."""
    return load("muscle_chain")


def flapping_wing() -> Design:
    """The prototype driving the flapping-wing test system of Sec. V (k_w = 11 N/m,
    m_c = 1.1 g, m_w = 0.45 g)."""
    return load("flapping_wing")
