"""The HTML report: sections, inline figures, PNG and SVG files, and summary.json.

A section is a module in :mod:`cellact.report.sections` with a ``build(context)``
function returning a :class:`Section`; adding one to ``SECTIONS`` there adds it
to the report. The context computes each analysis once and shares it.
"""

from __future__ import annotations

import html
import io
import json
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cached_property
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from cellact import __version__
from cellact.analysis.modes import ModesResult
from cellact.design.chain import Design
from cellact.dynamics.linear import LinearModel
from cellact.errors import DesignFileError, ModelError
from cellact.report.tables import Table
from cellact.statics.performance import StaticsResult, analyze_statics

__all__ = ["Context", "MeasuredData", "Section", "Plot", "write_report", "render_table"]


@dataclass(frozen=True)
class Plot:
    """A figure of a section, saved as ``figures/<name>.png`` and ``.svg``."""

    name: str
    caption: str
    figure: Figure


@dataclass
class Section:
    """What a section contributes: blocks in order (HTML text, tables, plots) and a summary."""

    key: str
    title: str
    blocks: list[str | Table | Plot] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class MeasuredData:
    """Measured data for the report: a file, its columns, the parameters to fit."""

    path: Path
    columns: Any = None
    fit: tuple[str, ...] = ("k_x", "k_y")


class Context:
    """The design and the analyses of it, each computed once for all sections."""

    def __init__(self, design: Design, data: MeasuredData | None = None) -> None:
        self.design = design
        self.data = data

    @cached_property
    def statics(self) -> StaticsResult:
        """Statics at the maximum voltage."""
        return analyze_statics(self.design)

    @cached_property
    def linear_models(self) -> dict[str, LinearModel]:
        """The linear model by each formulation that can describe the design."""
        from cellact.dynamics.formulations import FORMULATIONS, linearize

        models = {}
        for name in FORMULATIONS:
            try:
                models[name] = linearize(self.design, name)
            except ModelError:
                continue
        return models

    @cached_property
    def modes(self) -> dict[str, ModesResult]:
        """Modes by each formulation (the lowest 20 for long chains)."""
        from cellact.analysis.modes import DENSE_LIMIT, analyze_modes

        return {name: analyze_modes(m, lowest=None if m.ndof <= DENSE_LIMIT else 20)
                for name, m in self.linear_models.items()}


def render_table(table: Table) -> str:
    """A table as HTML."""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
                   for row in table.rows)
    note = f'<p class="note">{html.escape(table.note)}</p>' if table.note else ""
    return (f"<h3>{html.escape(table.title)}</h3><table><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>{note}")


def _svg(fig: Figure) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    text = buf.getvalue()
    return text[text.index("<svg"):]


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #aaa;margin-top:2em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}.note{color:#555;font-size:.85em}
.warn{background:#fff4d6;border-left:4px solid #e0a800;padding:.4em .8em}
figure{margin:1em 0}figcaption{color:#555;font-size:.9em}svg{max-width:100%;height:auto}
"""


def _render(design: Design, sections: list[Section], plots_html: dict[str, str]) -> str:
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
             f"<title>cellact report: {html.escape(design.name)}</title><style>{_CSS}</style>"
             "</head><body>",
             f"<h1>cellact report: {html.escape(design.name)}</h1>",
             f"<p class='note'>cellact {__version__}, "
             f"{datetime.now(UTC).strftime('%Y-%m-%d %H:%M UTC')}</p><ul>"]
    parts += [f"<li><a href='#{s.key}'>{html.escape(s.title)}</a></li>" for s in sections]
    parts.append("</ul>")
    for s in sections:
        parts.append(f"<h2 id='{s.key}'>{html.escape(s.title)}</h2>")
        for block in s.blocks:
            if isinstance(block, Table):
                parts.append(render_table(block))
            elif isinstance(block, Plot):
                parts.append(f"<figure>{plots_html[block.name]}<figcaption>"
                             f"{html.escape(block.caption)}</figcaption></figure>")
            else:
                parts.append(block)
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(design: Design, output: str | Path, *, source: Path | None = None,
                 data: MeasuredData | None = None,
                 progress: Callable[[str, int, int], None] | None = None) -> Path:
    """Write the report of ``design`` into the folder ``output``.

    The report is built in a temporary folder beside ``output`` and moved into
    place only when complete, so a failed run leaves no partial output. An
    existing ``output`` is replaced only if it holds an earlier cellact report.

    Raises
    ------
    DesignFileError
        If ``output`` is a file, a folder that is not a cellact report, or holds
        the design file itself.
    """
    from cellact.report.sections import SECTIONS

    output = Path(output)
    _check_output(output, source)
    if data is not None:
        _check_output(output, data.path)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{output.name}-", dir=output.parent))
    try:
        context = Context(design, data)
        sections: list[Section] = []
        total = len(SECTIONS) + 1
        for i, module in enumerate(SECTIONS):
            if progress:
                progress(module.TITLE, i, total)
            sections.append(module.build(context))
        if progress:
            progress("figures and page", total - 1, total)
        figures = tmp / "figures"
        figures.mkdir()
        plots_html: dict[str, str] = {}
        listing = []
        for s in sections:
            for block in s.blocks:
                if isinstance(block, Plot):
                    block.figure.savefig(figures / f"{block.name}.png", dpi=120)
                    block.figure.savefig(figures / f"{block.name}.svg")
                    plots_html[block.name] = _svg(block.figure)
                    listing.append({"name": block.name, "caption": block.caption,
                                    "png": f"figures/{block.name}.png",
                                    "svg": f"figures/{block.name}.svg"})
        (tmp / "index.html").write_text(_render(design, sections, plots_html), encoding="utf-8")
        summary = {
            "cellact_version": __version__,
            "sections": [s.key for s in sections],
            "figures": listing,
            **{s.key: s.summary for s in sections if s.summary},
        }
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False),
                                          encoding="utf-8")
        if progress:
            progress("done", total, total)
        if output.exists():
            shutil.rmtree(output)
        tmp.rename(output)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return output


def _check_output(output: Path, source: Path | None) -> None:
    if output.exists() and not output.is_dir():
        raise DesignFileError(f"{output}: exists and is not a folder; choose another -o")
    if output.is_dir() and any(output.iterdir()) and not (output / "summary.json").exists():
        raise DesignFileError(f"{output}: folder is not empty and holds no cellact report; "
                              "choose another -o")
    if source is not None and output.exists():
        if source.resolve().is_relative_to(output.resolve()):
            raise DesignFileError(f"{output}: holds the input file {source}; the report would "
                                  "replace it; choose another -o")
