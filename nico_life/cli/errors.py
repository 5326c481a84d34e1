"""One-line errors with exit status 2: what the CLI prints instead of a traceback."""

from __future__ import annotations

import typer
from rich.console import Console

_err = Console(stderr=True, highlight=False, soft_wrap=True)


def fail(message: str, *, code: int = 2) -> None:
    """Print ``error: message`` to stderr and exit with ``code``."""
    _err.print(f"error: {message}", markup=False)
    raise typer.Exit(code)
