"""``nico-life doctor``: versions, rendering, the numba cache and the cores, a line each."""

from __future__ import annotations

import typer


def doctor_command() -> None:
    """Check this machine: versions, the rendering backend and a test render of each eye, the
    numba cache, the cores. One line per check and a fix line for each that fails; exit 0 when
    every check passes, 1 otherwise."""
    from nico_life.doctor import run_checks

    failed = 0
    for check in run_checks():
        failed += not check.ok
        for line in check.lines():
            typer.echo(line)
    typer.echo(f"{failed} check{'s' if failed != 1 else ''} failed" if failed else
               "every check passed")
    raise typer.Exit(1 if failed else 0)
