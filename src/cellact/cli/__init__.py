"""Command-line entry point: ``main`` runs the ``cellact`` command.

The commands are typer callbacks, one module per group: ``app`` (the application, and
validate, statics, report), ``dynamics`` (modes, bode, simulate), ``design_tools`` (sweep,
sample, tune), ``control_loops`` (servo, resonate), ``identify`` (frf, fit, fit-statics),
``transducer`` (impedance, power), ``hysteresis`` (fit-hysteresis);
``common`` holds what they share (reading a design, printing tables and JSON, user errors).
``cellact COMMAND --help`` documents each.
"""

from __future__ import annotations

import os
import sys
import traceback

import typer

from cellact.cli.app import app
from cellact.errors import CellactError

__all__ = ["app", "main", "handle", "common", "dynamics", "design_tools", "control_loops",
           "identify", "transducer", "hysteresis", "USAGE", "INTERNAL", "INTERRUPTED"]

#: Exit status of a user error: a bad option, value, design or data file (one line on stderr).
USAGE = 2
#: Exit status of an internal error, a bug to report (``EX_SOFTWARE`` of sysexits.h).
INTERNAL = 70
#: Exit status after Ctrl-C (128 + SIGINT).
INTERRUPTED = 130
#: Longest message of an internal error shown on its one line, in characters.
_SHOWN = 300


def _one_line(text: str) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= _SHOWN else line[:_SHOWN] + "…"


def handle(exc: BaseException) -> int:
    """Print one line on stderr for an exception that reached the top; return the exit status.

    A cellact error or a usage error is the user's (status :data:`USAGE`); Ctrl-C is
    :data:`INTERRUPTED`; anything else is a bug, :data:`INTERNAL`, with a hint to report
    it — never a traceback, unless the environment variable ``CELLACT_DEBUG=1`` asks for
    one (printed before the line).
    """
    if isinstance(exc, (KeyboardInterrupt, typer.Abort)):
        print("cellact: interrupted", file=sys.stderr)
        return INTERRUPTED
    if isinstance(exc, CellactError):
        print(f"error: {_one_line(str(exc))}", file=sys.stderr)
        return USAGE
    if isinstance(exc, typer.TyperException):  # typer's usage errors (its bundled click's)
        ctx = getattr(exc, "ctx", None)
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        command = f" ({ctx.command_path})" if ctx is not None else ""
        print(f"error{command}: {_one_line(message)}", file=sys.stderr)
        return USAGE
    if os.environ.get("CELLACT_DEBUG") == "1":
        traceback.print_exception(exc, file=sys.stderr)
    print(f"cellact: internal error: {type(exc).__name__}: {_one_line(str(exc))} — please "
          "report it with the command you ran", file=sys.stderr)
    return INTERNAL


def _quiet_stdout() -> None:
    """After a broken pipe (``cellact bode --csv | head``): send what is left to /dev/null,
    so that the interpreter's last flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def main() -> None:
    """Run the ``cellact`` command.

    Usage errors (an unknown option, a value that is not a number) end like every other
    user error: one line on stderr and exit status 2. ``cellact`` alone prints the help.
    Any other exception is an internal error: one line, exit status 70 (:func:`handle`).
    """
    try:
        result = app(prog_name="cellact", standalone_mode=False)
        sys.stdout.flush()  # a failing stdout (a full disk) is an error of this run
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except BrokenPipeError:  # the reader of stdout left: nothing to say, nobody to say it to
        _quiet_stdout()
        sys.exit(1)
    except typer.TyperException as exc:
        ctx = getattr(exc, "ctx", None)
        if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
            print(ctx.get_help())
            sys.exit(0)
        sys.exit(handle(exc))
    except (Exception, KeyboardInterrupt) as exc:  # noqa: BLE001  (the top-level handler)
        sys.exit(handle(exc))
    sys.exit(result if isinstance(result, int) else 0)
