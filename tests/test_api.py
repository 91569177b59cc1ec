"""The package's public names: ``cellact.__all__``, imported on first use, and the
``__all__`` of every subpackage (which the API reference follows, see ``test_docs.py``)."""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import inspect
import pkgutil
import re
import sys
from pathlib import Path

import pytest

import cellact

PACKAGE = Path(cellact.__file__).parent


def _public_modules() -> list[str]:
    """Every module of cellact whose dotted name has no part starting with ``_``."""
    names = ["cellact"]
    for info in pkgutil.walk_packages(cellact.__path__, "cellact."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


def _packages() -> list[str]:
    return [m for m in _public_modules() if hasattr(importlib.import_module(m), "__path__")]


@pytest.mark.parametrize("name", cellact.__all__)
def test_every_public_name_resolves(name):
    assert getattr(cellact, name) is not None


@pytest.mark.parametrize("name", [n for n in cellact.__all__ if n != "__version__"])
def test_every_public_name_is_documented_in_the_package_docstring(name):
    # one bullet a name, "- ``name``: what it is" (``cellact.name`` for a module)
    bullet = re.compile(rf"^- ``(cellact\.)?{re.escape(name)}``: \S", re.M)
    assert bullet.search(cellact.__doc__ or ""), f"cellact's docstring has no bullet for {name}"


def test_the_docstring_lists_no_name_that_is_not_public():
    listed = re.findall(r"^- ``(?:cellact\.)?(\w+)``:", cellact.__doc__ or "", re.M)
    assert len(listed) == len(set(listed))
    assert set(listed) == set(cellact.__all__) - {"__version__"}


def test_the_package_docstring_example_runs():
    result = doctest.testmod(cellact, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 3 and result.failed == 0


def test_public_names_are_the_lazy_tables():
    assert set(cellact.__all__) == {"__version__", *cellact._SUBMODULES, *cellact._SOURCES}
    assert len(cellact.__all__) == 1 + len(cellact._SUBMODULES) + len(cellact._SOURCES)


def test_the_modules_listed_are_every_top_level_module():
    top = {info.name for info in pkgutil.iter_modules(cellact.__path__)
           if not info.name.startswith("_")}
    assert set(cellact._SUBMODULES) == top


@pytest.mark.parametrize("name", sorted(cellact._SOURCES))
def test_a_name_is_the_object_of_its_defining_module(name):
    """No copies and no aliases: the name is the object of the module that defines it, under
    the same name, and no name hides a module of the package (as ``statics``, the batched
    function, would hide ``cellact.statics``, the subpackage)."""
    source = cellact._SOURCES[name]
    value = getattr(cellact, name)
    assert value is getattr(importlib.import_module(source), name)
    if inspect.isclass(value) or inspect.isfunction(value):
        assert (value.__module__, value.__name__) == (source, name)
    assert name not in cellact._SUBMODULES


def test_a_subpackage_is_the_same_module_however_it_is_reached():
    import cellact.statics.performance

    assert cellact.statics is sys.modules["cellact.statics"]
    assert cellact.analyze_statics is cellact.statics.performance.analyze_statics


def test_star_import_gives_every_public_name():
    namespace: dict[str, object] = {}
    exec("from cellact import *", namespace)
    assert set(cellact.__all__) <= set(namespace)


def test_from_import_is_the_defining_modules_object():
    from cellact import Design, analyze_statics, designs

    assert analyze_statics is importlib.import_module("cellact.statics.performance").analyze_statics
    assert Design is importlib.import_module("cellact.design").Design
    assert designs is sys.modules["cellact.designs"]
    assert designs.paper_prototype().name


def test_dir_lists_the_public_names():
    assert set(cellact.__all__) <= set(dir(cellact))


def test_public_names_are_unique():
    assert len(cellact.__all__) == len(set(cellact.__all__))


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'analyse_statics'"):
        cellact.analyse_statics  # noqa: B018
    assert not hasattr(cellact, "not_a_name")


def test_errors_are_the_error_module_family():
    from cellact import (
        BackendError,
        CellactError,
        DataError,
        DesignError,
        DesignFileError,
        ModelError,
    )

    for error in (DesignError, DesignFileError, ModelError, DataError, BackendError):
        assert issubclass(error, CellactError)


def test_version_on_the_command_line(cli):
    run = cli("--version")
    assert run.code == 0 and run.stdout.strip() == f"cellact {cellact.__version__}"


# --- subpackages -------------------------------------------------------------------------------

def test_every_folder_of_python_files_is_a_package():
    folders = {p.parent for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}
    missing = sorted(str(f.relative_to(PACKAGE)) for f in folders
                     if not (f / "__init__.py").is_file())
    assert not missing, f"folders without an __init__.py: {missing}"


@pytest.mark.parametrize("package", _packages())
def test_every_subpackage_has_a_docstring_and_an_all(package):
    module = importlib.import_module(package)
    assert (module.__doc__ or "").strip(), f"{package} has no docstring"
    assert isinstance(getattr(module, "__all__", None), list | tuple), f"{package}: no __all__"


@pytest.mark.parametrize("package", _packages())
def test_every_name_in_a_subpackage_all_exists(package):
    module = importlib.import_module(package)
    missing = [name for name in module.__all__ if not hasattr(module, name)
               and importlib.util.find_spec(f"{package}.{name}") is None]
    assert not missing, f"{package}.__all__ names what does not exist: {missing}"
    namespace: dict[str, object] = {}
    exec(f"from {package} import *", namespace)
    assert set(module.__all__) <= set(namespace)


@pytest.mark.parametrize("package", _packages())
def test_every_public_submodule_is_in_its_package_all(package):
    """pdoc documents the submodules a package's ``__all__`` names, and only those: a new
    module is listed in its package's ``__all__`` (and docstring) to be in the reference."""
    module = importlib.import_module(package)
    submodules = {info.name for info in pkgutil.iter_modules(module.__path__)
                  if not info.name.startswith("_")}
    unlisted = sorted(submodules - set(module.__all__))
    assert not unlisted, f"add {unlisted} to {package}.__all__ (src/{package.replace('.', '/')}/" \
                         "__init__.py)"
