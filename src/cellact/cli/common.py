"""What every command shares: reading a design with overrides, options with units, voltage
limits, resource limits, output options, printing, and user errors.

The library is imported inside the functions, when a command runs: typer needs only the
commands' signatures to register them, and ``cellact --help`` should not pay for the units
registry, the statics or SciPy.
"""

from __future__ import annotations

import functools
import json
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.table import Table as RichTable

from cellact.errors import CellactError, DesignError

if TYPE_CHECKING:
    from cellact.analysis.budget import Estimate
    from cellact.design.chain import Design
    from cellact.report.tables import Table

__all__ = ["out", "err", "user_errors", "read_design", "design_default", "design_inputs",
           "print_table", "print_json", "warn", "parse_bounds", "quantity", "check_voltage",
           "check_drive", "voltage_limits", "memory_limit", "check_budget", "ForceOpt",
           "MaxMemoryOpt", "MaxTimeOpt"]

ForceOpt = Annotated[bool, typer.Option(
    "--force", help="Replace existing output files (a folder or a .zarr only when cellact "
                    "wrote it; a file cellact did not write inside a folder never).")]
MaxMemoryOpt = Annotated[str, typer.Option(
    "--max-memory", metavar="SIZE",
    help='Refuse runs estimated to need more memory than this, e.g. "8 GiB".')]
#: The default of ``--max-memory``.
MAX_MEMORY_DEFAULT = "2 GiB"
MaxTimeOpt = Annotated[str, typer.Option(
    "--max-time", metavar="TIME",
    help='Refuse runs estimated to take longer than this, e.g. "3 h".')]
#: The default of ``--max-time``.
MAX_TIME_DEFAULT = "1 h"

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


def read_design(file: str | None, overrides: list[str] | None,
                default: str | None = None) -> Design:
    """The design in ``file`` (a path, or the name of a built-in design), or ``default``
    (a built-in design's name; :data:`cellact.designs.DEFAULT` when None).

    A name that is not a file but is a built-in design's name (``three_layer``)
    loads that design. Short names in ``--set`` (``k_x=12 N/mm``) are resolved as in every
    command (:func:`cellact.design.paths.resolve_key`).
    """
    from cellact import designs
    from cellact.design.file import load_design

    def load(sets: list[str]) -> Design:
        if file is None:
            return designs.load(default or designs.DEFAULT, sets)
        if not _exists(file) and file in designs.names():
            return designs.load(file, sets)
        return load_design(file, sets)

    return load(_resolve_sets(load, list(overrides or [])))


def _resolve_sets(load: Callable[[list[str]], Design], sets: list[str]) -> list[str]:
    """``--set`` items with short names replaced by their key paths, and an element of a
    number list (``zeta_2=0.03``, ``damping.mode_ratios[1]=0.03``) by the whole list."""
    from cellact.design.paths import (
        ALIASES,
        LAYER_SHORT_NAMES,
        element_of,
        element_override,
        resolve_key,
    )
    from cellact.units import parse_number

    short = set(LAYER_SHORT_NAMES) | set(ALIASES)

    def special(key: str) -> bool:
        return key in short or key.startswith("zeta_") or key.endswith("]")

    if not any(special(item.partition("=")[0].strip()) for item in sets):
        return sets
    base = load([])
    out: list[str] = []
    for item in sets:
        key, sep, value = item.partition("=")
        if special(key.strip()) and sep:
            path = resolve_key(base, key, "--set")
            item = f"{path}={value}"
            if element_of(base, path) is not None:  # the list as the items before left it
                item = element_override(load(out), path, parse_number(
                    value.strip().strip('"'), f"--set {path}"))
        out.append(item)
    return out


def design_default(keys: Sequence[str]) -> str | None:
    """The built-in design a command without a FILE uses for these keys: the flapping wing
    when a key is the load's, else the default design (None)."""
    return "flapping_wing" if any(k.strip().startswith("load.") for k in keys) else None


def _exists(path: str | Path) -> bool:
    """Whether ``path`` exists; False for a name the system cannot look up (too long)."""
    try:
        return Path(path).exists()
    except (OSError, ValueError):
        return False


def design_inputs(file: str | None) -> list[Path]:
    """The input files a design argument names (none for a built-in design's name)."""
    return [] if file is None or not _exists(file) else [Path(file)]


def parse_bounds(design: Design, items: list[str],
                 resolve: Callable[[Design, str], str] | None = None
                 ) -> dict[str, tuple[float, float]]:
    """``NAME=LOW..HIGH`` options, in the units of the named design value, to SI.

    ``resolve`` turns a name into a key path (default:
    :func:`cellact.design.paths.resolve_key`, short names included).
    """
    from cellact.design.paths import field_at, resolve_key
    from cellact.units import parse_number, parse_quantity

    out = {}
    for item in items:
        name, sep, rng = item.partition("=")
        lo, dots, hi = rng.strip().strip('"').partition("..")
        if not sep or not dots:
            raise DesignError(f"--bounds {item!r}: expected NAME=LOW..HIGH")
        key = resolve(design, name) if resolve else resolve_key(design, name, "--bounds")
        _, spec = field_at(design, key)
        if spec.kind is None:
            out[key] = (parse_number(lo, f"--bounds {name}"), parse_number(hi, f"--bounds {name}"))
        else:
            out[key] = (parse_quantity(lo, spec.kind, f"--bounds {name}"),
                        parse_quantity(hi, spec.kind, f"--bounds {name}"))
        if not out[key][0] < out[key][1]:
            raise DesignError(f"--bounds {name.strip()}={rng.strip()}: expected LOW below HIGH")
    return out


def quantity(raw: str, kind: str, option: str) -> float:
    """An option's value with its unit, in SI: ``--voltage "100 V"``.

    A bare number (``--voltage 100``) is refused, the same way for every option and every
    design-file value (:func:`cellact.units.parse_quantity`).
    """
    from cellact.units import parse_quantity

    return parse_quantity(raw, kind, option)


def voltage_limits(design: Design) -> tuple[float, float, str]:
    """The stack's lowest and highest voltage and how the lowest is known.

    The highest is ``stack.max_voltage``. The lowest is the stack's minimum when the design
    gives one (``stack.min_voltage``), otherwise 0 V for a DC level and -V_max for a drive
    signal's excursions (see :func:`check_voltage`, :func:`check_drive`).
    """
    low = getattr(design.stack, "min_voltage", None)
    return (float("nan") if low is None else float(low), float(design.stack.max_voltage),
            "the stack's minimum" if low is not None else "")


def check_voltage(design: Design, volts: float, option: str) -> float:
    """A DC voltage (an operating point: ``statics --voltage``, ``--bias``), checked against
    the stack's limits: from its minimum (0 V when the design gives none) to its maximum."""
    low, high, _ = voltage_limits(design)
    low = 0.0 if low != low else low  # NaN: no minimum given
    if not low <= volts <= high:
        raise DesignError(f"{option} = {volts:g} V: expected a voltage from {low:g} V to the "
                          f"stack's maximum of {high:g} V")
    return volts


def check_drive(design: Design, lowest: float, highest: float, what: str) -> None:
    """A drive signal's range (``simulate``'s, a resonant drive's), checked against the
    stack's limits: at most its maximum, at least its minimum (when the design gives none,
    -V_max: a drive may swing below 0 V about a bias, by no more than the rating)."""
    low, high, _ = voltage_limits(design)
    floor = -high if low != low else low
    if highest > high or lowest < floor:
        bad = highest if highest > high else lowest
        raise DesignError(f"{what}: reaches {bad:.4g} V; expected a drive from {floor:g} V to "
                          f"the stack's maximum of {high:g} V")


_MEMORY = re.compile(r"^\s*(?P<n>[0-9]+(?:\.[0-9]*)?(?:[eE][+-]?[0-9]{1,3})?)\s*"
                     r"(?P<unit>[KMGT]i?B|[kKMGT]B|B)\s*$")
_MEMORY_UNITS = {"B": 1, "kB": 10**3, "KB": 10**3, "MB": 10**6, "GB": 10**9, "TB": 10**12,
                 "KiB": 2**10, "MiB": 2**20, "GiB": 2**30, "TiB": 2**40}


def memory_limit(text: str) -> float:
    """``--max-memory "8 GiB"`` in bytes (B, kB, MB, GB, TB, KiB, MiB, GiB, TiB)."""
    m = _MEMORY.match(text) if len(text) <= 40 else None
    if not m or m.group("unit") not in _MEMORY_UNITS:
        raise DesignError(f"--max-memory = {text[:40]!r}: expected a size with its unit, "
                          'e.g. "8 GiB"')
    value = float(m.group("n")) * _MEMORY_UNITS[m.group("unit")]
    if not value > 0:
        raise DesignError(f"--max-memory = {text}: expected more than zero")
    return value


def check_budget(estimate: Estimate, limit: str, time_limit: str = MAX_TIME_DEFAULT) -> None:
    """Refuse, before any work, a run estimated to need more memory than ``--max-memory``
    or more time than ``--max-time``."""
    from cellact.analysis.budget import shown_bytes, shown_seconds

    allowed = memory_limit(limit)
    if estimate.memory > allowed:
        raise DesignError(f"would need ~{shown_bytes(estimate.memory)} (and about "
                          f"{shown_seconds(estimate.seconds)}) for {estimate.what}; the limit "
                          f"is {shown_bytes(allowed)}; raise it with --max-memory")
    seconds = quantity(time_limit, "time", "--max-time")
    if not seconds > 0:
        raise DesignError(f"--max-time {time_limit}: expected more than zero")
    if estimate.seconds > seconds:
        raise DesignError(f"would take about {shown_seconds(estimate.seconds)} (and "
                          f"~{shown_bytes(estimate.memory)}) for {estimate.what}; the limit "
                          f"is {shown_seconds(seconds)}; raise it with --max-time")


def warn(messages: tuple[str, ...] | list[str]) -> None:
    """Print physics warnings on stderr, one line each."""
    for message in messages:
        err.print(f"warning: {message}", style="yellow", markup=False)


def print_table(table: Table) -> None:
    """Print a :class:`cellact.report.tables.Table` with rich.

    On a terminal the table fits its width; in a pipe or a file it is printed as wide as
    its content (rich would otherwise wrap and cut it at 80 columns), so that every key and
    value is whole for the program that reads it.
    """
    from rich.markup import escape

    terminal = out.is_terminal
    rich = RichTable(title=escape(table.title), title_justify="left",
                     caption=escape(table.note) if terminal and table.note else None,
                     caption_justify="left")
    for column in table.columns:
        rich.add_column(escape(column), no_wrap=not terminal)
    for row in table.rows:  # text as written: "time [s]" is a column name, not rich markup
        rich.add_row(*map(escape, row))
    if terminal:
        out.print(rich)
        return
    wide = Console(highlight=False, width=100_000, no_color=True, force_terminal=False)
    with wide.capture() as capture:
        wide.print(rich)
    lines = [line.rstrip() for line in capture.get().splitlines()]
    if table.note:
        lines.append(table.note)  # whole, on its own line (a caption wraps at the table)
    sys.stdout.write("\n".join(lines) + "\n")


def print_json(data: Any) -> None:
    """Print JSON on stdout, plain (no colour), for other programs to read."""
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")
