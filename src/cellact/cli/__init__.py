"""Command-line entry point."""

from cellact.cli.app import app

__all__ = ["app", "main"]


def main() -> None:
    """Run the ``cellact`` command."""
    app()
