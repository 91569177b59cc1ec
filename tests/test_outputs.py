"""One output transaction (``cellact.outputs``): every file a command writes is checked
before any work, written beside its target and moved into place at the end; nothing a
command did not write is ever overwritten or deleted without ``--force`` (and a file inside
a report folder that cellact did not write, never)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cellact import designs
from cellact.errors import BackendError
from cellact.outputs import REPORT_MARKER, Outputs

AS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def _snapshot(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file under ``folder``: its bytes and mtime (ns)."""
    return {p.relative_to(folder).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _cellact(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cellact", *args], cwd=cwd, text=True,
                          capture_output=True, timeout=300)


# ---- the transaction itself ---------------------------------------------------------------

def test_commit_moves_every_target_into_place(tmp_path):
    with Outputs() as tx:
        a = tx.file(tmp_path / "a.txt", "-o", (".txt",))
        b = tx.file(tmp_path / "b.txt", "--figure", (".txt",))
        tx.write_text(a, "A")
        tx.write_text(b, "B")
        assert not (tmp_path / "a.txt").exists()  # nothing in place before the end
        assert sorted(p.name for p in tmp_path.iterdir())[0].startswith(".a.txt.cellact-")
    assert (tmp_path / "a.txt").read_text() == "A" and (tmp_path / "b.txt").read_text() == "B"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


def test_a_failure_leaves_nothing_and_the_old_file_as_it_was(tmp_path):
    old = tmp_path / "a.txt"
    old.write_text("keep")
    before = _snapshot(tmp_path)
    with pytest.raises(RuntimeError, match="boom"), Outputs(force=True) as tx:
        t = tx.file(old, "-o", (".txt",))
        tx.write_text(t, "new")
        raise RuntimeError("boom")
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize(
    ("make", "target", "message"),
    [
        (lambda d: None, "no/such/x.txt", "the folder {d}/no/such does not exist"),
        (lambda d: (d / "f").write_text("x"), "f/x.txt", "{d}/f is a file, not a folder"),
        (lambda d: (d / "x.txt").write_text("x"), "x.txt", "x.txt: exists already; cellact "
         "never overwrites a file it did not write (choose a new name, or --force"),
        (lambda d: (d / "x.txt").mkdir(), "x.txt", "x.txt: is a folder; expected a file name"),
        (lambda d: None, "x.csv", "-o {d}/x.csv: expected a .txt file name"),
        (lambda d: (d / "in.txt").write_text("design"), "in.txt",
         "in.txt: is an input of this command; it is never overwritten"),
    ],
)
def test_declared_targets_are_checked_at_once(tmp_path, make, target, message):
    make(tmp_path)
    before = _snapshot(tmp_path)
    tx = Outputs([tmp_path / "in.txt"])
    with pytest.raises(BackendError) as info:
        tx.file(tmp_path / target, "-o", (".txt",))
    assert message.format(d=tmp_path) in str(info.value)
    assert _snapshot(tmp_path) == before


def test_an_input_behind_a_symlink_is_still_an_input(tmp_path):
    (tmp_path / "design.toml").write_text("x")
    (tmp_path / "link.toml").symlink_to(tmp_path / "design.toml")
    with pytest.raises(BackendError, match="is an input of this command"):
        Outputs([tmp_path / "design.toml"], force=True).file(tmp_path / "link.toml", "-o",
                                                             (".toml",))


def test_two_targets_cannot_be_the_same_file(tmp_path):
    tx = Outputs()
    tx.file(tmp_path / "a.png", "-o", (".png",))
    with pytest.raises(BackendError, match="is also -o .*a.png; expected two different"):
        tx.file(tmp_path / "." / "a.png", "--figure", (".png",))


@pytest.mark.skipif(AS_ROOT, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(BackendError, match="is not writable"):
            Outputs().file(ro / "x.txt", "-o", (".txt",))
    finally:
        ro.chmod(0o755)


def _fake_report(folder: Path, text: str) -> None:
    (folder / "figures").mkdir()
    (folder / "index.html").write_text(text)
    (folder / "summary.json").write_text("{}")
    (folder / "figures" / "a.png").write_text(text)


def _write_fake(out: Path, text: str, force: bool = False) -> None:
    with Outputs(force=force) as tx:
        t = tx.folder(out, "-o")
        assert t is not None
        _fake_report(tx.folder_path(t), text)


def test_report_folder_marker_rules(tmp_path):
    out = tmp_path / "r"
    _write_fake(out, "one")
    marker = json.loads((out / REPORT_MARKER).read_text())
    assert sorted(marker["files"]) == ["figures/a.png", "index.html", "summary.json"]
    _write_fake(out, "two")  # its own, unchanged: replaced
    assert (out / "index.html").read_text() == "two"
    (out / "notes.txt").write_text("mine")
    before = _snapshot(out)
    with pytest.raises(BackendError, match="notes.txt was not written by cellact"):
        _write_fake(out, "three")
    assert _snapshot(out) == before
    (out / "figures" / "a.png").write_text("edited")
    with pytest.raises(BackendError, match="figures/a.png was changed since cellact wrote it"):
        _write_fake(out, "three")
    _write_fake(out, "four", force=True)  # its own files replaced, the user's kept
    assert (out / "index.html").read_text() == "four"
    assert (out / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]  # no temporaries left


def test_force_never_replaces_a_users_file_in_a_folder(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.json").write_text('{"mine": true}')
    before = _snapshot(out)
    for force in (False, True):
        with pytest.raises(BackendError, match="summary.json|holds no cellact report"):
            _write_fake(out, "x", force=force)
        assert _snapshot(out) == before


# ---- every writing command, through the command line ---------------------------------------

@pytest.fixture(scope="module")
def data_file(tmp_path_factory):
    """A short measured record, written by ``cellact simulate -o``."""
    folder = tmp_path_factory.mktemp("data")
    path = folder / "rec.csv"
    run = _cellact("simulate", "--duration", "0.5 s", "--sample-rate", "1000 Hz",
                   "--no-linear", "-o", str(path), cwd=folder)
    assert run.returncode == 0, run.stderr
    return path


#: (command arguments, the option that names the output, a file name it accepts). Each
#: command's arguments are short runs, so that the accepted case is quick.
WRITERS = [
    (["bode", "--points", "20"], "--figure", "out.png"),
    (["simulate", "--duration", "0.02 s"], "-o", "out.csv"),
    (["simulate", "--duration", "0.02 s"], "--figure", "out.svg"),
    (["sweep", "--vary", "layer2.k_x=5 N/mm..10 N/mm:2"], "-o", "out.nc"),
    (["sweep", "--vary", "layer2.k_x=5 N/mm..10 N/mm:2"], "--figure", "out.png"),
    (["sample", "--vary", "layer2.k_x=12 N/mm ± 5 %", "--samples", "8", "--modes", "1"],
     "-o", "out.nc"),
    (["tune", "--target", "mode1=40 Hz", "--free", "k_x"], "-o", "out.toml"),
    (["frf", "{data}", "--fmin", "5 Hz"], "-o", "out.csv"),
    (["frf", "{data}", "--fmin", "5 Hz"], "--figure", "out.png"),
    (["fit", "paper_prototype", "{data}", "--fmin", "5 Hz"], "-o", "out.toml"),
    (["fit", "paper_prototype", "{data}", "--fmin", "5 Hz"], "--figure", "out.png"),
    (["servo"], "-o", "out.toml"),
    (["servo"], "--figure", "out.png"),
    (["servo"], "--loop-figure", "out.png"),
    (["resonate", "--duration", "2 s"], "--figure", "out.png"),
]
SLOW = {"fit", "servo", "resonate", "sample"}


def _args(args, data):
    return [a.format(data=data) for a in args]


@pytest.mark.parametrize(("args", "option", "name"), WRITERS,
                         ids=[f"{a[0]}{o}" for a, o, _ in WRITERS])
def test_an_existing_file_is_refused_and_untouched(cli, tmp_path, data_file, args, option,
                                                   name):
    target = tmp_path / name
    target.write_bytes(b"the user's")
    os.utime(target, ns=(1_000_000_000, 1_000_000_000))
    before = _snapshot(tmp_path)
    run = cli(*_args(args, data_file), option, str(target))
    assert run.code == 2, run.stderr
    assert run.stderr.strip() == (f"error: {option} {target}: exists already; cellact never "
                                  "overwrites a file it did not write (choose a new name, or "
                                  "--force to replace it)")
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize(("args", "option", "name"),
                         [w for w in WRITERS if w[0][0] not in SLOW],
                         ids=[f"{a[0]}{o}" for a, o, _ in WRITERS if a[0] not in SLOW])
def test_force_replaces_an_existing_file(cli, tmp_path, data_file, args, option, name):
    target = tmp_path / name
    target.write_bytes(b"old")
    run = cli(*_args(args, data_file), option, str(target), "--force")
    assert run.code == 0, run.stderr
    assert target.read_bytes() != b"old" and target.stat().st_size > 100
    assert [p.name for p in tmp_path.iterdir()] == [name]  # no temporaries left


@pytest.mark.parametrize(
    ("where", "message"),
    [("no/such/{name}", "the folder {d}/no/such does not exist"),
     ("afile/{name}", "{d}/afile is a file, not a folder")],
)
@pytest.mark.parametrize(("args", "option", "name"), WRITERS,
                         ids=[f"{a[0]}{o}" for a, o, _ in WRITERS])
def test_a_bad_folder_is_refused_before_any_work(cli, tmp_path, data_file, args, option, name,
                                                 where, message):
    (tmp_path / "afile").write_text("x")
    before = _snapshot(tmp_path)
    run = cli(*_args(args, data_file), option, str(tmp_path / where.format(name=name)))
    assert run.code == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert message.format(d=tmp_path) in run.stderr
    assert _snapshot(tmp_path) == before


@pytest.mark.skipif(AS_ROOT, reason="root writes into read-only folders")
@pytest.mark.parametrize(("args", "option", "name"), WRITERS[:3])
def test_a_read_only_folder_is_refused_by_the_commands(cli, tmp_path, data_file, args, option,
                                                       name):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        run = cli(*_args(args, data_file), option, str(ro / name))
        assert run.code == 2 and "is not writable" in run.stderr
        assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o755)


def test_an_input_is_never_an_output(cli, tmp_path, data_file):
    design, odd = tmp_path / "d.toml", tmp_path / "d.svg"  # a design file named d.svg
    design.write_text(designs.path("paper_prototype").read_text())
    odd.write_text(designs.path("paper_prototype").read_text())
    before = _snapshot(tmp_path)
    for args in (["tune", str(design), "--target", "mode1=40 Hz", "--free", "k_x", "-o",
                  str(design), "--force"],
                 ["bode", str(odd), "--figure", str(odd), "--force"],
                 ["fit", str(design), str(data_file), "-o", str(design), "--force"]):
        run = cli(*args)
        assert run.code == 2, run.stderr
        assert f"{args[1]}: is an input of this command; it is never overwritten" \
            in run.stderr
    assert _snapshot(tmp_path) == before
    data_before = data_file.read_bytes()
    run = cli("frf", str(data_file), "-o", str(data_file), "--force")
    assert run.code == 2 and "is an input of this command" in run.stderr
    assert data_file.read_bytes() == data_before


def test_sweep_onto_its_own_input_is_refused(cli, tmp_path):
    result = tmp_path / "s.nc"
    assert cli("sweep", "--vary", "layer2.k_x=5 N/mm..10 N/mm:2", "-o", str(result)).code == 0
    before = _snapshot(tmp_path)
    run = cli("sweep", str(result), "--vary", "layer2.k_x=5 N/mm..10 N/mm:2", "-o", str(result),
              "--force")
    assert run.code == 2 and "is an input of this command" in run.stderr
    assert _snapshot(tmp_path) == before


@pytest.mark.parametrize(("args", "option"), [
    (["simulate", "--duration", "0.02 s", "-o", "out.csv"], "--figure"),
    (["frf", "{data}", "--fmin", "5 Hz", "-o", "out.csv"], "--figure"),
    (["sweep", "--vary", "layer2.k_x=5 N/mm..10 N/mm:2", "-o", "out.nc"], "--figure"),
])
def test_a_bad_second_target_writes_nothing(cli, tmp_path, monkeypatch, data_file, args,
                                            option):
    monkeypatch.chdir(tmp_path)
    run = cli(*_args(args, data_file), option, "no/such/f.png")
    assert run.code == 2 and "no/such does not exist" in run.stderr
    assert list(tmp_path.iterdir()) == []


def test_the_same_path_twice_is_refused(cli, tmp_path):
    run = cli("simulate", "--duration", "0.02 s", "-o", str(tmp_path / "x.csv"), "--figure",
              str(tmp_path / "x.csv"))
    assert run.code == 2 and "expected a .png, .svg or .pdf file name" in run.stderr
    run = cli("servo", "--figure", str(tmp_path / "x.png"), "--loop-figure",
              str(tmp_path / "x.png"))
    assert run.code == 2 and "is also --figure" in run.stderr
    assert list(tmp_path.iterdir()) == []


# ---- report -o DIR ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("report")
    run = _cellact("report", "-o", "out", cwd=cwd)
    assert run.returncode == 0, run.stderr
    return cwd


def test_report_leaves_a_marker_of_what_it_wrote(reported):
    import hashlib

    out = reported / "out"
    marker = json.loads((out / REPORT_MARKER).read_text())
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert set(marker["files"]) == files - {REPORT_MARKER}
    for name, digest in marker["files"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest


def test_report_replaces_a_folder_it_wrote(reported):
    run = _cellact("report", "-o", "out", cwd=reported)
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in reported.iterdir()) == ["out"]  # no temporaries left


def test_report_refuses_a_folder_of_the_users(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "summary.json").write_text('{"my": "results"}')
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    before = _snapshot(tmp_path)
    for extra in ([], ["--force"]):
        run = _cellact("report", "-o", "mine", *extra, cwd=tmp_path)
        assert run.returncode == 2, run.stderr
        assert len(run.stderr.strip().splitlines()) == 1
        assert ("holds no cellact report" if not extra else
                "holds summary.json, which cellact did not write") in run.stderr
        assert _snapshot(tmp_path) == before


def test_report_refuses_a_marked_folder_the_user_changed(reported, tmp_path):
    import shutil

    out = tmp_path / "out"
    shutil.copytree(reported / "out", out)
    (out / "index.html").write_text("my edits")
    before = _snapshot(tmp_path)
    run = _cellact("report", "-o", "out", cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip() == (
        "error: -o out: an earlier report, but index.html was changed since cellact wrote it; "
        "choose another folder, or --force to write over the report's own files only")
    assert _snapshot(tmp_path) == before


def test_report_refuses_a_file_or_a_missing_parent(tmp_path):
    (tmp_path / "afile").write_text("x")
    for target, message in (("afile", "-o afile: exists and is not a folder"),
                            ("no/such/r", "the folder")):
        run = _cellact("report", "-o", target, cwd=tmp_path)
        assert run.returncode == 2 and message in run.stderr, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
