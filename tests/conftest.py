"""Shared fixtures: the built-in designs and a runner for the command line."""

from __future__ import annotations

from dataclasses import dataclass

import pytest
from typer.testing import CliRunner

from cellact import designs
from cellact.cli import app


@pytest.fixture(scope="session")
def prototype():
    """The paper's prototype (Table I, Sec. IV-A)."""
    return designs.paper_prototype()


@pytest.fixture(scope="session")
def three_layer():
    """The built-in three-layer example."""
    return designs.three_layer()


@dataclass
class Run:
    code: int
    stdout: str
    stderr: str


@pytest.fixture
def cli():
    """Run ``cellact ARGS`` in-process; returns exit code, stdout and stderr."""
    runner = CliRunner()

    def run(*args: str) -> Run:
        result = runner.invoke(app, list(args), catch_exceptions=False)
        return Run(result.exit_code, result.stdout, result.stderr)

    return run


@pytest.fixture
def refused(cli):
    """Run ``cellact ARGS`` and check it ends as a user error does: exit status 2, one line
    on stderr holding ``message``, no traceback, within a generous 30 s (no hang)."""
    import time

    def check(args, message: str) -> Run:
        start = time.perf_counter()
        run = cli(*args)
        assert run.code == 2, run.stderr
        assert message in run.stderr
        assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
        assert time.perf_counter() - start < 30
        return run

    return check
