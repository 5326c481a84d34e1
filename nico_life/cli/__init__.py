"""The ``nico-life`` command line (a typer app)."""

from nico_life.cli.app import app, main

__all__ = ["app", "main"]
