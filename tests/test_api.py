"""The package's public names: ``cellact.__all__``, imported on first use."""

from __future__ import annotations

import importlib
import sys

import pytest

import cellact


@pytest.mark.parametrize("name", cellact.__all__)
def test_every_public_name_resolves(name):
    assert getattr(cellact, name) is not None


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
    from cellact import CellactError, DesignError, DesignFileError, ModelError

    assert issubclass(DesignError, CellactError)
    assert issubclass(DesignFileError, CellactError)
    assert issubclass(ModelError, CellactError)


def test_version_on_the_command_line(cli):
    run = cli("--version")
    assert run.code == 0 and run.stdout.strip() == f"cellact {cellact.__version__}"
