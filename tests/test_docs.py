"""The documentation says what the code does; the API reference builds from it."""

from __future__ import annotations

import html
import importlib
import pkgutil
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import pytest

import cellact
from cellact.design import FlexureHinge, LumpedUnit, PZTStack, RhombusLayer
from cellact.design.chain import Chain
from cellact.design.drive import Damping, Drive
from cellact.design.fields import specs
from cellact.design.load import ChainLoad, FlappingWingLoad, MassLoad, SpringLoad
from cellact.design.servo import Servo

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("cls", [PZTStack, LumpedUnit, RhombusLayer, FlexureHinge, Chain,
                                 Drive, Damping, FlappingWingLoad, MassLoad, SpringLoad,
                                 ChainLoad, Servo])
def test_every_key_is_documented(cls):
    text = (ROOT / "docs" / "design-file.md").read_text()
    keys = list(specs(cls)) + list(getattr(cls, "alternate", {}).get("keys", {}))
    missing = [k for k in keys if f"`{k}`" not in text]
    assert not missing, f"docs/design-file.md lacks {missing}"


def test_readme_opens_with_the_two_commands():
    text = (ROOT / "README.md").read_text()
    first_block = re.search(r"```sh\n(.*?)```", text, re.S).group(1)
    commands = [line.split("#")[0].strip() for line in first_block.strip().splitlines()]
    assert commands == ["make demo", "make test"]


def test_readme_python_example_runs(capsys):
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    assert len(code.strip().splitlines()) == 5
    exec(compile(code, "README.md", "exec"), {})
    assert "free displacement" in capsys.readouterr().out


# --- the API reference (pdoc) ------------------------------------------------------------------

#: Seconds the whole reference may take to build (about 15 s alone on the CI machine).
BUILD_BUDGET_S = 60.0

#: Docstrings whose markup pdoc leaves as it is (a ``:math:`` role split over two lines, or
#: holding a backslash pdoc's role pattern does not take), by object. Each is a defect to fix
#: in its module (one role per line); the test fails when one is fixed and still listed here,
#: and on any new one.
KNOWN_UNRENDERED: dict[str, int] = {}

_LEFT_OVER = re.compile(r":(?:class|func|mod|meth|data|attr|math|obj|exc|ref):`"
                        r"|^\s*\.\. [\w-]+::|^\s*-{3,}\s*$", re.M)


def _public_modules() -> list[str]:
    return ["cellact", *(info.name for info in pkgutil.walk_packages(cellact.__path__, "cellact.")
                         if not any(part.startswith("_") for part in info.name.split(".")))]


@dataclass(frozen=True)
class Reference:
    folder: Path
    seconds: float
    warnings: list[str]

    def page(self, module: str) -> str:
        return (self.folder / f"{module.replace('.', '/')}.html").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Reference:
    """The reference built as ``make docs`` builds it (pdoc's API, its options there)."""
    import pdoc
    import pdoc.render

    makefile = (ROOT / "Makefile").read_text()
    assert "-m pdoc --docformat numpy --math --output-directory build/api cellact" in makefile
    folder = tmp_path_factory.mktemp("api")
    pdoc.render.configure(docformat="numpy", math=True)
    started = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pdoc.pdoc("cellact", output_directory=folder)
    return Reference(folder, time.perf_counter() - started,
                     [f"{w.category.__name__}: {w.message}" for w in caught])


def test_the_reference_builds_without_warnings_in_time(reference):
    assert reference.warnings == []
    assert reference.seconds < BUILD_BUDGET_S


def test_every_public_module_has_a_page(reference):
    missing = [m for m in _public_modules()
               if not (reference.folder / f"{m.replace('.', '/')}.html").is_file()]
    assert not missing, f"pages missing from the API reference: {missing}"


def test_the_index_leads_to_every_subpackage(reference):
    index = (reference.folder / "index.html").read_text()
    assert 'url=./cellact.html' in index
    top = reference.page("cellact")
    for name in cellact._SUBMODULES:
        assert f'href="cellact/{name}.html"' in top, f"cellact.html does not link {name}"
    for package in _public_modules():
        module = importlib.import_module(package)
        if not hasattr(module, "__path__"):
            continue
        page, leaf = reference.page(package), package.rpartition(".")[2]
        for info in pkgutil.iter_modules(module.__path__):
            if not info.name.startswith("_"):
                assert f'href="{leaf}/{info.name}.html"' in page, (package, info.name)


def _docstring_html(page: str, name: str) -> str:
    """The rendered docstring of ``name`` on a page (its section, up to the next one)."""
    start = page.index(f'<section id="{name}">')
    end = page.find("<section id=", start + 1)
    section = page[start:end if end > 0 else None]
    found = re.search(r'<div class="docstring">(.*?)</div>', section, re.S)
    assert found, f"{name} has no docstring on its page"
    return found.group(1)


def _text(fragment: str) -> str:
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", fragment)).split())


@pytest.mark.parametrize("name", sorted(cellact._SOURCES))
def test_each_entry_point_page_holds_its_docstring(reference, name):
    value = getattr(cellact, name)
    first = (value.__doc__ or "").strip().splitlines()[0]
    words = re.findall(r"[A-Za-z]{4,}", re.sub(r":\w+:", "", first))  # not the roles' names
    assert words, f"{name}: no docstring"
    for module in (cellact._SOURCES[name], "cellact"):  # its module's page, and the index's
        shown = _text(_docstring_html(reference.page(module), name))
        assert all(w in shown for w in words), (module, name, first, shown[:200])


def test_numpydoc_sections_and_math_are_rendered(reference):
    simulate = _docstring_html(reference.page("cellact.analysis.simulate"), "simulate")
    assert re.search(r"<h6[^>]*>Parameters</h6>", simulate)
    assert "----------" not in simulate
    frequency = reference.page("cellact.analysis.frequency")  # its docstring opens with math
    module_docstring = re.search(r'<div class="docstring">(.*?)</div>', frequency, re.S)
    assert module_docstring and r"\(" in module_docstring.group(1)  # MathJax inline
    assert ":math:" not in module_docstring.group(1) and "mathjax" in frequency.lower()


def test_no_docstring_markup_is_left_unrendered():
    """Left-over reST or numpydoc markup, per documented object, against the known list."""
    import pdoc.doc
    import pdoc.docstrings

    def objects(namespace, module: str):
        yield namespace
        for member in namespace.members.values():
            if member.taken_from[0] != module:
                continue  # documented where it is defined
            if isinstance(member, pdoc.doc.Class):
                yield from objects(member, module)
            else:
                yield member

    found: dict[str, int] = {}
    for module in _public_modules():
        for obj in objects(pdoc.doc.Module.from_name(module), module):
            text = pdoc.docstrings.convert(obj.docstring, "numpy", None)
            count = len(_LEFT_OVER.findall(re.sub(r"```.*?```", "", text, flags=re.S)))
            if count:
                found[obj.fullname] = count
    assert found == KNOWN_UNRENDERED
