"""Every hostile case of :mod:`tests.fuzz.cases` through the real command line.

A module fixture lays out one folder per case, runs all the cases (three at a time, each in
a new process: forked from a server that has imported cellact, or with
``CELLACT_FUZZ_SUBPROCESS=1`` a plain ``python -m cellact``), and snapshots every folder
before and after; one test per case then asserts what issue 11 promises: exit status 2,
exactly one non-empty line on stderr (holding the case's fragments), no traceback, no file
created or changed, within the case's time limit.
"""

from __future__ import annotations

import hashlib
import json
import os
import resource
import stat
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from .cases import CASES, FAMILIES, WAITING, Case, counts
from .forkserver import MEMORY_LIMIT

ROOT = Path(__file__).resolve().parents[2]
JOBS = 3
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


@dataclass
class Result:
    code: int | str
    stdout: str
    stderr: str
    seconds: float
    changed: list[str]
    cpu: float = 0.0


def _snapshot(folder: Path) -> dict[str, str]:
    """Every entry under ``folder``: its kind, and for a file a hash of its bytes."""
    out: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            rel = str(path.relative_to(folder))
            mode = path.lstat().st_mode
            if stat.S_ISREG(mode):
                out[rel] = "file " + hashlib.sha256(path.read_bytes()).hexdigest()
            elif stat.S_ISDIR(mode):
                out[rel] = "dir"
            else:
                out[rel] = f"other {stat.S_IFMT(mode)}"
    return out


def _layout(case: Case, folder: Path) -> None:
    folder.mkdir(parents=True)
    for name, data in case.files:
        path = folder / name
        if data is None:
            path.mkdir(parents=True, exist_ok=True)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
    for item in case.setup:
        kind, _, name = item.partition(":")
        if kind == "fifo":
            os.mkfifo(folder / name)
        elif kind == "readonly":
            (folder / name).chmod(0o555)


def _changes(before: dict[str, str], after: dict[str, str]) -> list[str]:
    return sorted({f"created {k}" for k in after.keys() - before.keys()}
                  | {f"deleted {k}" for k in before.keys() - after.keys()}
                  | {f"changed {k}" for k in before.keys() & after.keys()
                     if before[k] != after[k]})


def _run_forked(requests: list[dict]) -> dict[str, tuple[int | str, float, float]]:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1", "PYTHONPATH": str(ROOT / "src"), "COLUMNS": "100"}
    server = subprocess.Popen([sys.executable, str(Path(__file__).with_name("forkserver.py")),
                               str(JOBS)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                              text=True, env=env, cwd=ROOT)
    assert server.stdin is not None and server.stdout is not None
    server.stdin.write("".join(json.dumps(r) + "\n" for r in requests))
    server.stdin.close()
    results = {}
    with server.stdout:
        for line in server.stdout:
            r = json.loads(line)
            results[r["id"]] = (r["code"], r["seconds"], r.get("cpu", 0.0))
    server.wait(timeout=60)
    return results


def _limit_memory() -> None:
    """The fork server's memory limit, in a plain subprocess (before it runs Python)."""
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def _run_subprocess(requests: list[dict]) -> dict[str, tuple[int | str, float, float]]:
    def one(r: dict) -> tuple[str, tuple[int | str, float, float]]:
        start = time.monotonic()
        with open(r["stdout"], "w") as out, open(r["stderr"], "w") as err:
            try:
                code: int | str = subprocess.run(
                    [sys.executable, "-m", "cellact", *r["args"]], cwd=r["cwd"], stdout=out,
                    stderr=err, stdin=subprocess.DEVNULL, timeout=r["timeout"],
                    env={**os.environ, "COLUMNS": "100"}, preexec_fn=_limit_memory).returncode
            except subprocess.TimeoutExpired:
                code = "timeout"
        return r["id"], (code, time.monotonic() - start, 0.0)

    with ThreadPoolExecutor(JOBS) as pool:
        return dict(pool.map(one, requests))


def run_cases(cases: tuple[Case, ...] | list[Case], base: Path,
              subprocesses: bool = False) -> dict[str, Result]:
    """Run ``cases``, each in its own folder under ``base``; their results by id."""
    requests, before = [], {}
    for i, case in enumerate(cases):
        folder = base / f"{i:04d}" / "work"
        _layout(case, folder)
        before[case.id] = _snapshot(folder)
        requests.append({"id": case.id, "args": list(case.args), "cwd": str(folder),
                         "stdout": str(folder.parent / "stdout"),
                         "stderr": str(folder.parent / "stderr"), "timeout": case.timeout})
    run = _run_subprocess if subprocesses else _run_forked
    codes = run(requests)
    results = {}
    for i, (case, r) in enumerate(zip(cases, requests, strict=True)):
        folder = base / f"{i:04d}" / "work"
        for item in case.setup:
            if item.startswith("readonly:"):
                (folder / item.partition(":")[2]).chmod(0o755)
        code, seconds, cpu = codes.get(case.id, ("not run", 0.0, 0.0))
        results[case.id] = Result(code, Path(r["stdout"]).read_text(errors="replace"),
                                  Path(r["stderr"]).read_text(errors="replace")
                                  .replace(str(folder), "<folder>"), seconds,
                                  _changes(before[case.id], _snapshot(folder)), cpu)
    return results


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Result]:
    start = time.monotonic()
    out = run_cases(CASES, tmp_path_factory.mktemp("fuzz"),
                    subprocesses=os.environ.get("CELLACT_FUZZ_SUBPROCESS") == "1")
    out["__seconds__"] = Result(0, "", "", time.monotonic() - start, [],
                                sum(r.cpu for r in out.values()))
    return out


def check(case: Case, r: Result) -> None:
    """What issue 11 promises of a hostile command line."""
    shown = f"{case.args!r:.300}\nexit {r.code}\nstderr: {r.stderr[-2000:]}"
    assert r.code != "timeout", f"no answer within {case.timeout} s: {shown}"
    assert "Traceback" not in r.stderr + r.stdout, shown
    assert r.code == 2, shown
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one non-empty line on stderr: {shown}"
    for fragment in case.expect:
        assert fragment in lines[0], f"{fragment!r} not in the message: {shown}"
    assert not r.changed, f"files changed: {r.changed}: {shown}"


def _param(case: Case):  # noqa: ANN202
    marks = []
    if any(s.startswith("readonly:") for s in case.setup) and IS_ROOT:
        marks.append(pytest.mark.skip(reason="root may write in a read-only folder"))
    if case.id in WAITING:
        marks.append(pytest.mark.xfail(strict=True, reason=f"waiting for {WAITING[case.id]}"))
    return pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hostile_case(results: dict[str, Result], case: Case) -> None:
    check(case, results[case.id])


def test_case_table(results: dict[str, Result]) -> None:
    """At least 300 cases over every family of issue 11; the counts and the time are
    printed (``pytest -s``) for the closing note."""
    found = counts()
    print("\nhostile cases per family: " + ", ".join(f"{k} {v}" for k, v in found.items())
          + f"; total {sum(found.values())}; run in {results['__seconds__'].seconds:.1f} s "
            f"({results['__seconds__'].cpu:.1f} s of CPU in the cases)")
    assert sum(found.values()) >= 300
    assert all(found[f] >= 10 for f in FAMILIES)


def test_forked_runs_match_real_processes(tmp_path: Path) -> None:
    """The fork server is a speed-up, not a different program: a case of each family run as
    a plain ``python -m cellact`` gives the same status and stderr."""
    sample = [next(c for c in CASES if c.family == f and not c.setup) for f in FAMILIES]
    sample += [c for c in CASES if c.id in ("data-frf-csv no units", "resources-bode 1e8 points",
                                            "structure-file-non-UTF-8")]
    forked = run_cases(sample, tmp_path / "forked")
    real = run_cases(sample, tmp_path / "real", subprocesses=True)
    for case in sample:
        a, b = forked[case.id], real[case.id]
        assert (a.code, a.stderr, a.changed) == (b.code, b.stderr, b.changed), case.id
