"""``nico-life rerun MEMORY``: a Rerun recording of a memory (the ``[rerun]`` extra); and the
options that stream a running daemon (``run``/``resume --rerun``)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from nico_life.cli.errors import fail

err = Console(stderr=True)

RERUN_HELP = "Stream the run to a Rerun viewer, spawned here (needs the rerun extra)."
RERUN_TO_HELP = ("Stream the run to a Rerun viewer at this address (HOST:PORT or "
                 "rerun+http://HOST:PORT/relay) or into this .rrd file (implies --rerun).")


def rerun_stream(rerun: bool, rerun_to: Optional[str], *, name: str):
    """The open Rerun stream the options ask for (None: no streaming), opened before anything
    is made; rerun-sdk missing or no viewer to spawn: one line, exit 2."""
    if not rerun and rerun_to is None:
        return None
    from nico_life.recording import RerunMissing
    from nico_life.recording.sdk import ViewerUnavailable, open_stream

    if rerun_to is not None and rerun_to.endswith(".rrd") and not Path(rerun_to).parent.is_dir():
        fail(f"--rerun-to: the folder {Path(rerun_to).parent} does not exist")
    try:
        return open_stream(name=name, to=rerun_to, spawn=rerun_to is None)
    except RerunMissing as exc:
        fail(f"--rerun: {exc}")
    except ViewerUnavailable as exc:
        fail(f"--rerun: {exc}")


def _out(memory: Path, out: Optional[Path], *, to: Optional[str], spawn: bool) -> Optional[Path]:
    """The .rrd to write (None: streamed to a viewer); a bad choice is one line, exit 2."""
    if to is not None and spawn:
        fail("--to and --spawn: choose one viewer")
    if to is not None or spawn:
        return None
    out = memory.with_suffix(".rrd") if out is None else out
    if out.suffix != ".rrd" or not out.parent.is_dir():
        fail(f"--out: {out} must be an .rrd file in a folder that exists")
    return out


def rerun_command(
    memory: Path = typer.Argument(..., help="The memory file of a run (read only)."),
    out: Optional[Path] = typer.Option(None, "--out", help="The recording (.rrd; default: "
                                       "MEMORY's name with .rrd)."),
    to: Optional[str] = typer.Option(None, "--to", help="Stream to a Rerun viewer at this "
                                     "address (HOST:PORT) instead of a file."),
    spawn: bool = typer.Option(False, "--spawn", help="Stream to a Rerun viewer started here."),
    reaches: int = typer.Option(5, min=0, help="Fresh reaches the memory's replica makes, "
                                "frame by frame (0: none)."),
    seed: int = typer.Option(0, help="Seeds the reaches' targets."),
    workspace: Optional[str] = typer.Option(None, help="Where their balls lie: table | free "
                                            "(default: the run's)."),
    colour: str = typer.Option("habituation", "--colour", help="The neurons' colours: "
                               "habituation or links."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress lines."),
) -> None:
    """A Rerun recording of a memory: NICO's body and eyes as its replica reaches, the maps at
    every snapshot, the probe's curves, the reaches' errors and the events on one timeline."""
    from nico_life.recording import RerunMissing
    from nico_life.recording.maps import COLOURINGS
    from nico_life.recording.sdk import ViewerUnavailable
    from nico_life.skills.tools.options import WORKSPACES
    from nico_life.skills.tools.trial import succeeded
    from nico_life.store import StoreError

    if colour not in COLOURINGS:
        fail(f"--colour: {colour!r} is not one of {', '.join(COLOURINGS)}")
    if workspace is not None and workspace not in WORKSPACES:
        fail(f"--workspace: {workspace!r} is not one of {', '.join(WORKSPACES)}")
    out = _out(memory, out, to=to, spawn=spawn)
    streamed = out is None
    from nico_life.recording import record

    try:
        result = record(memory, out, reaches=reaches, seed=seed,
                        workspace=workspace, colour_by=colour, to=to, spawn=spawn,
                        tick=None if quiet else (lambda what: err.print(f"recording {what}",
                                                                        highlight=False)))
    except (StoreError, RerunMissing, ViewerUnavailable, OSError) as exc:
        fail(str(exc))
    where = "the viewer" if streamed else f"{result.out} ({result.bytes / 1e6:.1f} MB)"
    hits = int(succeeded(result.reach_errors_cm).sum()) if result.reach_errors_cm else 0
    typer.echo(f"{memory}: recorded into {where} in {result.seconds:.1f} s: {result.metric_rows} "
               f"metric values, {result.events} events, the maps at steps "
               f"{', '.join(map(str, result.map_steps))}, {len(result.reach_errors_cm)} reaches "
               f"({hits} within 3 cm, {result.frames} frames)" +
               ("" if streamed else f"; open it with `rerun {result.out}`"))
