"""``nico-life verify`` / ``restore`` / ``fork``: a memory checked through, put back from a
snapshot, or branched at a step."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from nico_life.cli.errors import fail


def verify_command(
    path: Path = typer.Argument(..., help="The memory file (SQLite) of a run, or a snapshot."),
) -> None:
    """Check a memory through: integrity, schema, the digest recomputed against the stored one.
    Exit 0 when sound, 2 when not (with the snapshot that restores it)."""
    from nico_life.store.recovery import verify
    from nico_life.store.snapshots import restore_hint

    findings = verify(path)
    for f in findings:
        typer.echo(f"{'ok  ' if f.ok else 'FAIL'}  {f.check:<11} {f.text}")
    if all(f.ok for f in findings):
        return
    hint = restore_hint(path) or "it has no snapshots to restore from"
    if hint not in findings[-1].text:
        typer.echo(f"      {hint}")
    raise typer.Exit(2)


def restore_command(
    path: Path = typer.Argument(..., help="The memory file to put a snapshot back in place of."),
    step: Optional[int] = typer.Option(None, "--step", min=0, help="The snapshot's step "
                                       "(default: the newest sound one)."),
) -> None:
    """Put a snapshot back in place of a memory (the memory is kept aside, never deleted); then
    `nico-life resume` continues from the snapshot's step."""
    from nico_life.store import StoreError
    from nico_life.store.recovery import restore

    try:
        snap, aside = restore(path, step=step)
    except StoreError as exc:
        fail(str(exc))
    kept = f"; the memory that was there is now {aside}" if aside is not None else ""
    typer.echo(f"{path}: restored the snapshot of step {snap.step}{kept}; continue with "
               f"`nico-life resume {path}`")


def fork_command(
    memory: Path = typer.Argument(..., help="The memory to fork."),
    new: Path = typer.Argument(..., help="The fork's memory file (must not exist)."),
    step: Optional[int] = typer.Option(None, "--step", min=0, help="Fork at this snapshot's step "
                                       "(default: the last checkpoint)."),
    scenario: Optional[Path] = typer.Option(None, "--scenario", help="The fork's scenario: its "
                                            "future (its past must agree with MEMORY's)."),
) -> None:
    """A new memory whose life up to --step is MEMORY's and whose future follows --scenario;
    `nico-life resume NEW` lives it."""
    from nico_life.agent.fork import fork
    from nico_life.cli.run_cmd import _load
    from nico_life.store import StoreError

    text = source = None
    if scenario is not None:
        text, source = _load(scenario).text, str(scenario)
    try:
        made = fork(memory, new, step=step, scenario_text=text,
                    scenario_source=source or f"{memory} (its scenario)")
    except StoreError as exc:
        fail(str(exc))
    typer.echo(f"{new}: a fork of {memory} at step {made.step}; live it with "
               f"`nico-life resume {new}`")
