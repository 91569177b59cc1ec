"""Run ``cellact`` command lines in processes forked from one that has imported it already.

The harness runs several hundred command lines; starting Python and importing the command
line, NumPy, SciPy and pint for each would take most of its time. This server imports them
once, then forks one child per case: a new process, with its own working folder, standard
streams and exit status, running ``cellact.cli.main()`` exactly as the installed ``cellact``
script does (``sys.exit`` status, a traceback and status 1 for an uncaught exception, the
``atexit`` handlers). Set ``CELLACT_FUZZ_SUBPROCESS=1`` to run each case as a plain
``python -m cellact`` subprocess instead.

Protocol: one JSON request a line on stdin, ``{"id", "args", "cwd", "stdout", "stderr",
"timeout"}``; one JSON result a line on stdout as each case ends, ``{"id", "code",
"seconds", "cpu"}`` with ``code`` ``"timeout"`` for a case killed at its time limit. At most
``--jobs`` children run at once; the server ends when stdin is closed and all have ended.
"""

from __future__ import annotations

import json
import os
import resource
import select
import signal
import sys
import time
import traceback

#: Address-space limit of a child, bytes: a runaway allocation fails fast in the child
#: instead of swapping the machine (the issue's "> 4 GB" cases).
MEMORY_LIMIT = 3 * 2**30


def _preload() -> None:
    """Import every module of cellact and the libraries its commands import when they run,
    so that a child starts at once (no thread is started by these imports: forking is safe).
    """
    import importlib
    import pkgutil

    import cellact

    for module in pkgutil.walk_packages(cellact.__path__, "cellact."):
        if not module.name.endswith("__main__"):
            importlib.import_module(module.name)
    for name in ("scipy.linalg", "scipy.signal", "scipy.optimize", "xarray", "nptdms",
                 "pyuff", "matplotlib.pyplot"):
        try:
            importlib.import_module(name)
        except ImportError:  # pragma: no cover - an optional library
            pass
    import cellact.units as units

    units._registry()


def _child(request: dict) -> None:
    """In the forked child: run the command line and exit with its status."""
    code: object = 0
    try:
        os.chdir(request["cwd"])
        os.setsid()
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
        null = os.open(os.devnull, os.O_RDONLY)
        out = os.open(request["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        err = os.open(request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(null, 0)
        os.dup2(out, 1)
        os.dup2(err, 2)
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
        sys.argv = ["cellact", *request["args"]]
        from cellact.cli import main

        main()
    except SystemExit as exc:
        code = exc.code
    except BaseException:  # noqa: BLE001 - as the interpreter does: traceback, status 1
        traceback.print_exc()
        code = 1
    try:
        import atexit

        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    except BaseException:  # noqa: BLE001
        traceback.print_exc()
    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code & 0xFF
    else:  # sys.exit("text"): printed, status 1
        print(code, file=sys.stderr)
        sys.stderr.flush()
        status = 1
    os._exit(status)


def serve(jobs: int) -> None:
    import gc

    _preload()
    gc.collect()
    gc.freeze()  # the children's collector leaves the imported modules' objects alone
    sys.stdout.flush()
    sys.stderr.flush()
    running: dict[int, tuple[dict, float]] = {}
    pending: list[dict] = []
    buffer = b""
    open_in = True
    stdin = sys.stdin.fileno()

    def report(request: dict, code: object, started: float, cpu: float = 0.0) -> None:
        sys.stdout.write(json.dumps({"id": request["id"], "code": code, "cpu": cpu,
                                     "seconds": time.monotonic() - started}) + "\n")
        sys.stdout.flush()

    while open_in or pending or running:
        while pending and len(running) < jobs:
            request = pending.pop(0)
            pid = os.fork()
            if pid == 0:
                _child(request)
            running[pid] = (request, time.monotonic())
        if open_in:
            ready, _, _ = select.select([stdin], [], [], 0.01)
            if ready:
                chunk = os.read(stdin, 65536)
                if not chunk:
                    open_in = False
                buffer += chunk
                *lines, buffer = buffer.split(b"\n")
                pending += [json.loads(line) for line in lines if line.strip()]
        else:
            time.sleep(0.01)
        for pid, (request, started) in list(running.items()):
            done, status, usage = os.wait4(pid, os.WNOHANG)
            if done:
                del running[pid]
                code = os.waitstatus_to_exitcode(status)
                report(request, code if code >= 0 else f"signal {-code}", started,
                       usage.ru_utime + usage.ru_stime)
            elif time.monotonic() - started > request["timeout"]:
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                del running[pid]
                report(request, "timeout", started)


if __name__ == "__main__":
    serve(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
