"""Command-line entry point."""

from __future__ import annotations

import sys

import typer

from cellact.cli.app import app

__all__ = ["app", "main"]


def main() -> None:
    """Run the ``cellact`` command.

    Usage errors (an unknown option, a value that is not a number) end like every other
    user error: one line on stderr and exit status 2. ``cellact`` alone prints the help.
    """
    try:
        result = app(prog_name="cellact", standalone_mode=False)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        print("error: aborted", file=sys.stderr)
        sys.exit(1)
    except typer.TyperException as exc:  # typer's usage errors (its bundled click's)
        ctx = getattr(exc, "ctx", None)
        if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
            print(ctx.get_help())
            sys.exit(0)
        message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
        command = f" ({ctx.command_path})" if ctx is not None else ""
        print(f"error{command}: {message}", file=sys.stderr)
        sys.exit(2)
    sys.exit(result if isinstance(result, int) else 0)
