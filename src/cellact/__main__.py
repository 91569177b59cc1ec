"""``python -m cellact``: the same as the ``cellact`` command."""

from cellact.cli import main

main()
