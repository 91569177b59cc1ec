"""The HTML report: sections, inline figures, PNG, SVG and CSV files, and summary.json.

A section is a module in :mod:`cellact.report.sections` with a ``build(context)``
function returning a :class:`Section`; adding one to ``SECTIONS`` there adds it
to the report. The context computes each analysis once and shares it.
"""

from __future__ import annotations

import csv
import html
import io
import json
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from cellact import __version__
from cellact.analysis.modes import ModesResult
from cellact.design.chain import Design
from cellact.dynamics.linear import LinearModel
from cellact.errors import ModelError
from cellact.report.tables import Table
from cellact.statics.performance import StaticsResult, analyze_statics

__all__ = ["Context", "MeasuredData", "Section", "Sub", "Plot", "build_report", "write_report",
           "render_table", "curves_csv", "symbols_html"]


@dataclass(frozen=True)
class Plot:
    """A figure of a section, saved as ``figures/<name>.png`` and ``.svg``."""

    name: str
    caption: str
    figure: Figure


@dataclass
class Section:
    """What a section contributes: blocks in order (HTML text, subsection headings, tables,
    plots) and a summary. A section with no blocks is left out of the report; its
    ``reason`` (why it does not apply to this design) is listed in the header."""

    key: str
    title: str
    blocks: list[str | Sub | Table | Plot] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)
    reason: str = ""


@dataclass(frozen=True)
class MeasuredData:
    """Measured data for the report: a file, its columns, the parameters to fit, and
    whether to fit a record the linear model cannot describe (``insist``)."""

    path: Path
    columns: Any = None
    fit: tuple[str, ...] = ("k_x", "k_y")
    insist: bool = False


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


@dataclass(frozen=True)
class Sub:
    """A subsection heading inside a section: numbered, and listed in the contents."""

    title: str


def _slug(text: str) -> str:
    return "-".join("".join(c if c.isalnum() else " " for c in text.lower()).split())[:60]


#: A symbol written the file format's way: k_x, f_pzt^block, θ0, t_f³.
_SYMBOL = re.compile(r"(?<![\w.])([A-Za-zΔδθβσζαωΠ]{1,3})(?:_([A-Za-z0-9]{1,5}))?"
                     r"(?:\^([A-Za-z0-9]{1,6}))?([²³]?)(?![\w(])")
_GREEK_INDEX = re.compile(r"(?<![\w.])([θδ])([0-9])(?!\w)")


def symbols_html(text: str) -> str:
    """Escaped ``text`` with the paper's symbols typeset: ``k_x`` as k<sub>x</sub>,
    ``f_pzt^block`` as f<sub>pzt</sub><sup>block</sup>, ``θ0`` as θ<sub>0</sub>; file
    keys (``layer2.k_x``) and other words are left as they are."""
    def sub(m: re.Match[str]) -> str:
        base, low, high, power = m.groups()
        if low is None and high is None:
            return m.group(0)
        return (base + (f"<sub>{low}</sub>" if low else "")
                + (f"<sup>{high}</sup>" if high else "") + power)

    out = _SYMBOL.sub(sub, html.escape(text, quote=False))
    return _GREEK_INDEX.sub(r"\1<sub>\2</sub>", out)


def _cell(text: str, tag: str = "td") -> str:
    """A table cell: short ones (numbers with units) kept on one line, long ones given
    room, so that a wide table scrolls sideways instead of squeezing its words."""
    kind = "n" if len(text) <= 16 else "t"
    return f"<{tag} class='{kind}'>{symbols_html(text)}</{tag}>"


def render_table(table: Table, number: int | None = None) -> str:
    """A table as HTML: a numbered caption, the table in a wrapper that scrolls sideways
    on a narrow screen, and its note."""
    head = "".join(_cell(c, "th") for c in table.columns)
    body = "".join("<tr>" + "".join(_cell(c) for c in row) + "</tr>" for row in table.rows)
    note = f'<p class="note">{symbols_html(table.note)}</p>' if table.note else ""
    label = "" if number is None else f"<b>Table {number}.</b> "
    anchor = "" if number is None else f" id='table-{number}'"
    return (f"<div class='table'{anchor}><p class='caption'>{label}{symbols_html(table.title)}"
            f"</p><div class='scroll'><table><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table></div>{note}</div>")


#: Figures are written the same way every time: fixed SVG ids, no dates, no software tag.
_SVG_RC: dict[Any, Any] = {"svg.hashsalt": "cellact", "svg.fonttype": "path"}
_SVG_META: dict[str, Any] = {"Date": None, "Creator": None}
_PNG_META: dict[str, Any] = {"Software": None}


def _svg(fig: Figure) -> str:
    buf = io.StringIO()
    with matplotlib.rc_context(_SVG_RC):
        fig.savefig(buf, format="svg", metadata=_SVG_META)
    text = buf.getvalue()
    return text[text.index("<svg"):]


def _save_figure(fig: Figure, folder: Path, name: str) -> str:
    """``name``.png and ``name``.svg in ``folder``; the SVG text for the page."""
    with matplotlib.rc_context(_SVG_RC):
        fig.savefig(folder / f"{name}.png", dpi=120, metadata=_PNG_META)
        fig.savefig(folder / f"{name}.svg", metadata=_SVG_META)
    return _svg(fig)


def curves_csv(fig: Figure) -> str | None:
    """Every curve (a matplotlib line of two or more points) of ``fig`` as CSV text.

    Two columns per curve, named by panel, curve label and the axis labels (which carry
    the units); shorter curves are padded with empty cells. ``None`` when the figure has
    no curve.
    """
    columns: list[tuple[str, list[float]]] = []
    for p, ax in enumerate(fig.axes, start=1):
        xlabel, ylabel = ax.get_xlabel() or "x", ax.get_ylabel() or "y"
        title = ax.get_title()
        panel = f"panel {p}" + (f" ({title})" if title else "")
        for k, line in enumerate(ax.get_lines(), start=1):
            x = np.asarray(line.get_xdata(), dtype=float).ravel()
            y = np.asarray(line.get_ydata(), dtype=float).ravel()
            if len(x) < 2 or len(x) != len(y):
                continue
            label = str(line.get_label())
            name = f"curve {k}" if not label or label.startswith("_") else label
            columns.append((f"{panel}: {name}: {xlabel}", x.tolist()))
            columns.append((f"{panel}: {name}: {ylabel}", y.tolist()))
    if not columns:
        return None
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([c for c, _ in columns])
    for i in range(max(len(v) for _, v in columns)):
        writer.writerow([repr(v[i]) if i < len(v) else "" for _, v in columns])
    return buf.getvalue()


_CSS = """
*{box-sizing:border-box}
html{-webkit-text-size-adjust:100%;text-size-adjust:100%}
body{font-family:system-ui,sans-serif;line-height:1.45;max-width:1100px;margin:1.5em auto;
padding:0 1em;color:#222;overflow-wrap:break-word}
h1{border-bottom:2px solid #444;font-size:1.7em}h2{border-bottom:1px solid #aaa;margin-top:2em}
h3{margin-top:1.5em}
.scroll{overflow-x:auto;max-width:100%}
table{border-collapse:collapse;margin:.3em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}
td.n,th.n{white-space:nowrap}td.t{min-width:12em}th.t{min-width:8em}
.note{color:#555;font-size:.85em}.caption{margin:1em 0 .2em}
.warn{background:#fff4d6;border-left:4px solid #e0a800;padding:.4em .8em}
figure{margin:1em 0}figcaption{color:#444;font-size:.9em}
figure svg,img{max-width:100%;height:auto;display:block}
.files{font-size:.85em;margin:.2em 0}.files a{margin-right:.8em}
pre{overflow-x:auto;background:#f6f6f6;padding:.6em;font-size:.85em;max-width:100%}
code{overflow-wrap:anywhere}
nav ol{list-style:none;padding-left:0}nav ol ol{padding-left:1.4em;font-size:.95em}
@media print{
 body{max-width:none;margin:0;padding:0;font-size:10pt}
 a{color:inherit;text-decoration:none}
 .files{display:none}
 pre{white-space:pre-wrap}
 .scroll{overflow:visible}
 table{font-size:8pt}
}
h1,h2,h3,.caption{break-after:avoid;page-break-after:avoid}
figure,tr,.warn{break-inside:avoid;page-break-inside:avoid}
/* No fixed paper size: the printer's A4 or Letter, with margins that fit both. */
@page{margin:16mm 14mm 18mm 14mm;
 @bottom-center{content:"page " counter(page) " of " counter(pages);font-size:9pt;color:#555}}
"""


def _render(design: Design, sections: list[Section], plots_html: dict[str, str],
            files: dict[str, list[tuple[str, str]]], source_text: str | None,
            command: str | None, skipped: list[tuple[str, str]]) -> str:
    """The page: header, contents with subsections, numbered sections, tables and figures."""
    from cellact.paper import REFERENCES

    # number the subsections first, so that the contents can list them
    numbered: list[tuple[Section, str, list[tuple[str, str]]]] = []
    for i, s in enumerate(sections, start=1):
        subs = [(f"{s.key}-{_slug(b.title)}", f"{i}.{j} {b.title}")
                for j, b in enumerate((b for b in s.blocks if isinstance(b, Sub)), start=1)]
        numbered.append((s, f"{i}", subs))
    title = f"cellact report: {html.escape(design.name)}"
    parts = ["<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
             "<meta name='viewport' content='width=device-width, initial-scale=1'>"
             f"<title>{title}</title><style>{_CSS}</style></head><body>",
             f"<header><h1>{title}</h1>"]
    about = (f"A model of {html.escape(REFERENCES[design.reference])}: the paper's figures "
             "are set beside the model's where the paper states them."
             if design.reference in REFERENCES else
             "A design of its own, not one the paper describes: the report sets no paper "
             "figure beside it.")
    parts.append(f"<p>{about}</p>")
    parts.append(f"<p class='note'>Written by cellact {html.escape(__version__)}"
                 + (f" from <code>{html.escape(command)}</code>" if command else "")
                 + ". Each figure's PNG, SVG and curves (CSV) are in the folder "
                 "<code>figures/</code> beside this page; the numbers in "
                 "<code>summary.json</code> (SI units).</p>")
    if skipped:
        parts.append("<p class='note'>Not part of this report: " + "; ".join(
            f"{html.escape(t.lower())} ({html.escape(why)})" for t, why in skipped) + ".</p>")
    parts.append("</header><nav aria-label='Contents'><h2 id='contents'>Contents</h2><ol>")
    for s, n, subs in numbered:
        items = "".join(f"<li><a href='#{a}'>{symbols_html(t)}</a></li>" for a, t in subs)
        parts.append(f"<li><a href='#{s.key}'>{n} {html.escape(s.title)}</a>"
                     + (f"<ol>{items}</ol>" if items else "") + "</li>")
    parts.append(f"<li><a href='#inputs'>{len(numbered) + 1} Inputs of this report</a></li>"
                 "</ol></nav>")
    fig_no = table_no = 0
    for s, n, subs in numbered:
        parts.append(f"<section><h2 id='{s.key}'>{n} {html.escape(s.title)}</h2>")
        sub_iter = iter(subs)
        for block in s.blocks:
            if isinstance(block, Sub):
                anchor, text = next(sub_iter)
                parts.append(f"<h3 id='{anchor}'>{symbols_html(text)}</h3>")
            elif isinstance(block, Table):
                table_no += 1
                parts.append(render_table(block, table_no))
            elif isinstance(block, Plot):
                fig_no += 1
                links = "".join(f"<a href='{html.escape(href)}'>{html.escape(label)}</a>"
                                for label, href in files[block.name])
                parts.append(f"<figure id='figure-{fig_no}'>{plots_html[block.name]}"
                             f"<figcaption><b>Figure {fig_no}.</b> {symbols_html(block.caption)}"
                             f"</figcaption><p class='files'>{links}</p></figure>")
            else:
                parts.append(block)
        parts.append("</section>")
    parts.append(f"<section><h2 id='inputs'>{len(numbered) + 1} Inputs of this report</h2>")
    if command:
        parts.append(f"<p>The command:</p><pre>{html.escape(command)}</pre>")
    if source_text is not None:
        parts.append(f"<p>The design file, as read:</p><pre>{html.escape(source_text)}</pre>")
    parts.append("</section></body></html>")
    return "\n".join(parts) + "\n"


def build_report(design: Design, folder: Path, *, source: Path | None = None,
                 data: MeasuredData | None = None,
                 progress: Callable[[str, int, int], None] | None = None,
                 command: str | None = None) -> dict[str, Any]:
    """Write the report's files into the existing, empty ``folder``: ``index.html``,
    ``figures/`` (PNG, SVG and the curves as CSV of each figure) and ``summary.json``.

    The same inputs give the same bytes: no dates, fixed SVG ids, PNGs without metadata.
    ``source`` is the design file, embedded as read; ``command`` the command line that
    asked for the report, embedded as given. Returns the summary.
    """
    from cellact.report.sections import SECTIONS

    context = Context(design, data)
    sections: list[Section] = []
    skipped: list[tuple[str, str]] = []
    total = len(SECTIONS) + 1
    for i, module in enumerate(SECTIONS):
        if progress:
            progress(module.TITLE, i, total)
        section = module.build(context)
        if section.blocks:
            sections.append(section)
        elif section.reason:
            skipped.append((section.title, section.reason))
    if progress:
        progress("figures and page", total - 1, total)
    figures = folder / "figures"
    figures.mkdir()
    plots_html: dict[str, str] = {}
    files: dict[str, list[tuple[str, str]]] = {}
    listing = []
    for s in sections:
        for block in s.blocks:
            if isinstance(block, Plot):
                plots_html[block.name] = _save_figure(block.figure, figures, block.name)
                entry = {"name": block.name, "caption": block.caption,
                         "png": f"figures/{block.name}.png", "svg": f"figures/{block.name}.svg"}
                table = curves_csv(block.figure)
                if table is not None:
                    (figures / f"{block.name}.csv").write_text(table, encoding="utf-8")
                    entry["csv"] = f"figures/{block.name}.csv"
                files[block.name] = [("curves (CSV)" if k == "csv" else k.upper(), entry[k])
                                     for k in ("png", "svg", "csv") if k in entry]
                listing.append(entry)
    source_text = None
    if source is not None:
        source_text = source.read_text(encoding="utf-8", errors="replace")
    page = _render(design, sections, plots_html, files, source_text, command, skipped)
    (folder / "index.html").write_text(page, encoding="utf-8")
    summary = {
        "cellact_version": __version__,
        "command": command,
        "sections": [s.key for s in sections],
        "not_shown": dict(skipped),
        "figures": listing,
        **{s.key: s.summary for s in sections if s.summary},
    }
    (folder / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n",
                                         encoding="utf-8")
    if progress:
        progress("done", total, total)
    return summary


def write_report(design: Design, output: str | Path, *, source: Path | None = None,
                 data: MeasuredData | None = None,
                 progress: Callable[[str, int, int], None] | None = None,
                 force: bool = False, command: str | None = None) -> Path:
    """Write the report of ``design`` into the folder ``output``.

    The files go through one output transaction (:mod:`cellact.outputs`): the folder is
    checked before any work, the report is built in a temporary folder beside it and
    moved into place when complete, so a failed run leaves nothing. An existing
    ``output`` is replaced only when it holds an earlier report as cellact wrote it (its
    marker file, with the SHA-256 of each file); ``force`` writes over the earlier
    report's own files and keeps every other file.

    Raises
    ------
    BackendError
        If ``output`` is a file, a folder that is not a cellact report (or one the user
        changed, without ``force``), or holds an input file.
    """
    from cellact.outputs import Outputs

    inputs = [source, None if data is None else data.path]
    with Outputs(inputs, force=force) as tx:
        target = _check_output(tx, Path(output))
        build_report(design, tx.folder_path(target), source=source, data=data,
                     progress=progress, command=command)
    return Path(output)


def _check_output(tx: Any, output: Path) -> Any:
    """Declare the report folder in the output transaction ``tx`` (checked at once)."""
    target = tx.folder(output, "-o")
    assert target is not None
    return target
