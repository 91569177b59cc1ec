"""Every code block of README.md and docs/*.md runs, as its language says.

- ```python: executed in a new namespace, in a temporary folder that holds a copy of the
  repository's ``examples/``; a block of ``>>>`` lines is run as a doctest instead.
- ```sh, ```console (its ``$`` lines), ```shell, ```bash: each line is a ``cellact ...``
  command, run through the real command line (``python -m cellact``) in that folder; it
  must exit 0, or with the status a trailing ``# exits N`` comment gives.
- ```toml: parsed with tomllib; a whole design (a ``[stack]`` and a ``[layer1]`` with
  values) is also read with ``loads_design``. ```yaml and ```json: parsed.
- ```text: output, grammars and usage lines; not code, nothing to run.

A block that is not meant to run (``make``, an install, a cluster, a long run) says so in
the document, with a visible comment on the line before it::

    <!-- not run: the reason -->

and is reported as skipped with that reason. A block without a language, or with one
this file does not know, fails: the document must say what the block is.
"""

from __future__ import annotations

import doctest
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: Seconds a block may take: documents show small runs; a long one is marked not run.
BLOCK_BUDGET_S = 30.0

_FENCE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})\s*(?P<info>[^`]*?)\s*$")
_NOT_RUN = re.compile(r"^<!--\s*not run\b:?\s*(?P<reason>.*?)\s*-->$")
_EXITS = re.compile(r"#\s*exits\s+(?P<status>\d+)\b")
SHELLS = ("sh", "console", "shell", "bash")
LANGUAGES = ("python", *SHELLS, "toml", "yaml", "json", "text")


@dataclass(frozen=True)
class Block:
    """A fenced code block: where it is, its language, its code, and why it is not run."""

    path: Path
    line: int  # of the opening fence, 1-based
    language: str
    code: str
    not_run: str | None  # the reason given in the document, or None

    @property
    def filename(self) -> str:
        """The document's path from the repository's root (its name, for one made in a test)."""
        return str(self.path.relative_to(ROOT) if self.path.is_relative_to(ROOT)
                   else self.path.name)

    @property
    def id(self) -> str:
        return f"{self.filename}:{self.line}:{self.language or 'none'}"


def blocks_of(path: Path, text: str | None = None) -> list[Block]:
    """The fenced blocks of a Markdown document, in order."""
    lines = (path.read_text(encoding="utf-8") if text is None else text).splitlines()
    found: list[Block] = []
    i = 0
    while i < len(lines):
        opening = _FENCE.match(lines[i])
        if opening is None:
            i += 1
            continue
        fence = opening["fence"]
        language = opening["info"].split()[0].lower() if opening["info"] else ""
        end = i + 1
        while end < len(lines) and not (lines[end].strip().startswith(fence[0] * len(fence))
                                        and not lines[end].strip().strip(fence[0])):
            end += 1
        before = i - 1
        while before >= 0 and not lines[before].strip():
            before -= 1
        marker = _NOT_RUN.match(lines[before].strip()) if before >= 0 else None
        reason = None
        if marker is not None:
            reason = marker["reason"]
            if not reason:
                raise AssertionError(f"{path}:{before + 1}: '<!-- not run -->' without a reason")
        indent = len(opening["indent"])  # a block in a list item: its lines, dedented
        code = "\n".join(line[indent:] if not line[:indent].strip() else line
                         for line in lines[i + 1:end])
        found.append(Block(path, i + 1, language, code + "\n", reason))
        i = end + 1
    return found


def _all_blocks() -> list[Block]:
    return [block for path in DOCUMENTS for block in blocks_of(path)]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A temporary working folder with a copy of the repository's examples."""
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _run_python(block: Block) -> None:
    filename = block.filename
    if any(line.lstrip().startswith(">>>") for line in block.code.splitlines()):
        test = doctest.DocTestParser().get_doctest(block.code, {}, block.id, filename,
                                                   block.line)
        report: list[str] = []
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS
                                       | doctest.NORMALIZE_WHITESPACE)
        runner.run(test, out=report.append)
        assert runner.failures == 0, "".join(report)
        assert runner.tries > 0
    else:
        # blank lines in front, so that a traceback gives the line in the document
        code = "\n" * block.line + block.code
        exec(compile(code, filename, "exec"), {"__name__": "__doc_block__"})


def commands_of(block: Block) -> list[tuple[list[str], int]]:
    """The ``cellact`` command lines of a shell block, each with the status it must end
    with."""
    lines = block.code.splitlines()
    if block.language == "console":
        lines = [line.strip()[2:] for line in lines if line.strip().startswith("$ ")]
    joined: list[str] = []
    for line in lines:
        if joined and joined[-1].endswith("\\"):
            joined[-1] = joined[-1][:-1] + " " + line.strip()
        else:
            joined.append(line.strip())
    commands = []
    for line in joined:
        if not line or line.startswith("#"):
            continue
        status = _EXITS.search(line)
        args = shlex.split(line, comments=True)
        if args[0] != "cellact":
            raise AssertionError(
                f"{block.id}: {line!r} is not a cellact command; run only cellact here, or put "
                "'<!-- not run: the reason -->' on the line before the block")
        commands.append((args[1:], int(status["status"]) if status else 0))
    return commands


def _run_shell(block: Block, cwd: Path) -> None:
    commands = commands_of(block)
    assert commands, f"{block.id}: a shell block with no cellact command"
    for args, expected in commands:
        done = subprocess.run([sys.executable, "-m", "cellact", *args], cwd=cwd,
                              capture_output=True, text=True, timeout=120,
                              env={**os.environ, "COLUMNS": "120"})
        assert done.returncode == expected, (
            f"{block.id}: cellact {shlex.join(args)} exited {done.returncode}, the document "
            f"says {expected}\n--- stdout\n{done.stdout}\n--- stderr\n{done.stderr}")


def _run_toml(block: Block) -> None:
    table = tomllib.loads(block.code)
    if table.get("stack") and table.get("layer1"):  # a whole design, not a skeleton
        from cellact import loads_design

        loads_design(block.code, source=block.id)


def run_block(block: Block, cwd: Path) -> None:
    """Run one block as its language says (see the module's docstring)."""
    if block.language not in LANGUAGES:
        what = f"in {block.language!r}" if block.language else "without a language"
        raise AssertionError(f"{block.id}: a block {what}; say what it is: one of "
                             f"{', '.join(LANGUAGES)} (text: output, grammar, usage)")
    if block.language == "python":
        _run_python(block)
    elif block.language in SHELLS:
        _run_shell(block, cwd)
    elif block.language == "toml":
        _run_toml(block)
    elif block.language == "yaml":
        yaml.safe_load(block.code)
    elif block.language == "json":
        json.loads(block.code)


_BLOCKS = _all_blocks()


@pytest.mark.parametrize("block", _BLOCKS, ids=[b.id for b in _BLOCKS])
def test_block(block: Block, workdir: Path) -> None:
    if block.not_run is not None:
        pytest.skip(f"not run: {block.not_run}")
    if block.language == "text":
        return  # not code: output, grammar, usage
    started = time.perf_counter()
    run_block(block, workdir)
    took = time.perf_counter() - started
    assert took < BLOCK_BUDGET_S, (f"{block.id} took {took:.1f} s; show a smaller run, or mark "
                                   "it '<!-- not run: the reason -->'")


def test_the_documents_have_blocks():
    assert len(DOCUMENTS) > 5 and len(_BLOCKS) > 10
    assert any(b.language == "python" and b.not_run is None for b in _BLOCKS)


# --- the runner itself, on a document made here ------------------------------------------------

_SAMPLE = """\
# A sample

```sh
cellact validate examples/three_layer.toml
cellact validate examples/three_layer.toml \\
    --set layer2.theta0="95 deg"      # exits 2
```

<!-- not run: needs a cluster -->

```sh
dask scheduler
```

```console
$ cellact validate examples/no_such_file.toml   # exits 2
error: ...
```

- in a list:

  ```toml
  [stack]
  ```

```
no language
```
"""


def test_the_runner_reads_markers_statuses_and_languages(tmp_path):
    path = tmp_path / "sample.md"
    found = blocks_of(path, _SAMPLE)
    assert [(b.line, b.language, b.not_run) for b in found] == [
        (3, "sh", None), (11, "sh", "needs a cluster"), (15, "console", None),
        (22, "toml", None), (26, "", None)]
    assert commands_of(found[0]) == [
        (["validate", "examples/three_layer.toml"], 0),
        (["validate", "examples/three_layer.toml", "--set", "layer2.theta0=95 deg"], 2)]
    assert commands_of(found[2]) == [(["validate", "examples/no_such_file.toml"], 2)]
    assert found[3].code == "[stack]\n"
    with pytest.raises(AssertionError, match="not a cellact command"):
        commands_of(found[1])
    with pytest.raises(AssertionError, match="without a language"):
        run_block(found[4], tmp_path)


def test_the_runner_runs_the_command_line_and_checks_the_status(workdir):
    found = blocks_of(workdir / "sample.md", _SAMPLE)
    run_block(found[0], workdir)  # exit 0, then the documented exit 2
    run_block(found[2], workdir)
    wrong = Block(found[0].path, 1, "sh", "cellact validate examples/no_such_file.toml\n", None)
    with pytest.raises(AssertionError, match="exited 2, the document says 0"):
        run_block(wrong, workdir)


def test_the_runner_loads_a_whole_design_and_runs_doctests(tmp_path):
    text = (ROOT / "examples" / "three_layer.toml").read_text()
    run_block(Block(tmp_path / "d.md", 1, "toml", text, None), tmp_path)
    broken = text.replace("[layer1]", "[layer1]\nthetta0 = 1", 1)
    with pytest.raises(ValueError, match="thetta0"):
        run_block(Block(tmp_path / "d.md", 1, "toml", broken, None), tmp_path)
    run_block(Block(tmp_path / "d.md", 1, "python", ">>> 1 + 1\n2\n", None), tmp_path)
    with pytest.raises(AssertionError, match="Failed example"):
        run_block(Block(tmp_path / "d.md", 1, "python", ">>> 1 + 1\n3\n", None), tmp_path)
