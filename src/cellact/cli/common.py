"""What every command shares: reading a design with overrides, printing, and user errors.

The library is imported inside the functions, when a command runs: typer needs only the
commands' signatures to register them, and ``cellact --help`` should not pay for the units
registry, the statics or SciPy.
"""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import typer
from rich.console import Console
from rich.table import Table as RichTable

from cellact.errors import CellactError

if TYPE_CHECKING:
    from cellact.design.chain import Design
    from cellact.report.tables import Table

__all__ = ["out", "err", "user_errors", "read_design", "print_table", "print_json", "warn",
           "parse_bounds", "check_new_design_file"]

out = Console(highlight=False, soft_wrap=True)
err = Console(stderr=True, highlight=False, soft_wrap=True)

F = TypeVar("F", bound=Callable[..., Any])


def user_errors(func: F) -> F:
    """Turn a cellact error into one line on stderr and exit status 2."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except CellactError as exc:
            err.print(f"error: {exc}", markup=False)
            raise typer.Exit(2) from None

    return wrapper  # type: ignore[return-value]


def read_design(file: str | None, overrides: list[str] | None) -> Design:
    """The design in ``file`` (a path, or the name of a built-in design), or the default.

    A name that is not a file but is a built-in design's name (``three_layer``)
    loads that design.
    """
    from cellact import designs
    from cellact.design.file import load_design

    sets = list(overrides or [])
    if file is None:
        return designs.load(designs.DEFAULT, sets)
    if not Path(file).exists() and file in designs.names():
        return designs.load(file, sets)
    return load_design(file, sets)


def parse_bounds(design: Design, items: list[str],
                 resolve: Callable[[Design, str], str] | None = None
                 ) -> dict[str, tuple[float, float]]:
    """``NAME=LOW..HIGH`` options, in the units of the named design value, to SI.

    ``resolve`` turns a name into a key path (default: the name is the key path).
    """
    from cellact.design.paths import field_at
    from cellact.errors import DesignError
    from cellact.units import parse_number, parse_quantity

    out = {}
    for item in items:
        name, sep, rng = item.partition("=")
        lo, dots, hi = rng.strip().strip('"').partition("..")
        if not sep or not dots:
            raise DesignError(f"--bounds {item!r}: expected NAME=LOW..HIGH")
        key = resolve(design, name) if resolve else name.strip()
        _, spec = field_at(design, key)
        if spec.kind is None:
            out[key] = (parse_number(lo, f"--bounds {name}"), parse_number(hi, f"--bounds {name}"))
        else:
            out[key] = (parse_quantity(lo, spec.kind, f"--bounds {name}"),
                        parse_quantity(hi, spec.kind, f"--bounds {name}"))
    return out


def check_new_design_file(path: Path | None) -> None:
    """An output design file must be a new ``.toml``: cellact never overwrites a file."""
    from cellact.errors import DesignError

    if path is None:
        return
    if path.suffix.lower() != ".toml":
        raise DesignError(f"-o {path}: expected a .toml file name")
    if path.exists():
        raise DesignError(f"-o {path}: exists already; cellact never overwrites a file, so "
                          "choose a new name")


def warn(messages: tuple[str, ...] | list[str]) -> None:
    """Print physics warnings on stderr, one line each."""
    for message in messages:
        err.print(f"warning: {message}", style="yellow", markup=False)


def print_table(table: Table) -> None:
    """Print a :class:`cellact.report.tables.Table` with rich."""
    rich = RichTable(title=table.title, title_justify="left", caption=table.note or None,
                     caption_justify="left")
    for column in table.columns:
        rich.add_column(column)
    for row in table.rows:
        rich.add_row(*row)
    out.print(rich)


def print_json(data: Any) -> None:
    """Print JSON on stdout, plain (no colour), for other programs to read."""
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")
