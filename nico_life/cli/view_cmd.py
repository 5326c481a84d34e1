"""``nico-life video`` and ``nico-life watch``: see the robot reach, and a running daemon live."""

from __future__ import annotations

import re
import time
from contextlib import nullcontext
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console, Group
from rich.live import Live
from rich.panel import Panel
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.text import Text

from nico_life import render_threads_per_core
from nico_life.cli.errors import fail

err = Console(stderr=True)


def _size(text: str) -> tuple[int, int]:
    from nico_life.body.arena import SCENE_MAX_SIZE

    m = re.fullmatch(r"(\d+)x(\d+)", text.strip())
    if not m:
        fail(f"--size: {text!r} is not WIDTHxHEIGHT (e.g. 640x480)")
    w, h = int(m[1]), int(m[2])
    if not (16 <= w <= SCENE_MAX_SIZE[0] and 16 <= h <= SCENE_MAX_SIZE[1]) or w % 2 or h % 2:
        fail(f"--size: {w}x{h} must be even numbers from 16x16 to "
             f"{SCENE_MAX_SIZE[0]}x{SCENE_MAX_SIZE[1]}")
    return w, h


def video_command(
    memory: Path = typer.Argument(..., help="The memory file of a run (read only)."),
    out: Path = typer.Option(..., "--out", help="The video: .mp4, .avi or .gif."),
    reaches: int = typer.Option(5, min=1, help="Reach attempts to film."),
    workspace: Optional[str] = typer.Option(None, help="Where the balls lie: table | free "
                                            "(default: the run's)."),
    seed: int = typer.Option(0, help="Seeds the ball positions."),
    size: str = typer.Option("640x480", help="WIDTHxHEIGHT of the video."),
    fps: float = typer.Option(30.0, min=1.0, max=120.0, help="Frames per second."),
    seconds_per_reach: float = typer.Option(4.0, min=0.5, help="Length of each reach's clip."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
) -> None:
    """Film the memory's NICO reaching for balls: a third-person view, the eye's view inset."""
    from nico_life.agent.film import VIDEO_SUFFIXES, film
    from nico_life.skills.tools.options import WORKSPACES
    from nico_life.store import StoreError

    if out.suffix.lower() not in VIDEO_SUFFIXES:
        fail(f"--out: {out} must end in {', '.join(VIDEO_SUFFIXES)}")
    if workspace is not None and workspace not in WORKSPACES:
        fail(f"--workspace: {workspace!r} is not one of {', '.join(WORKSPACES)}")
    if not out.parent.is_dir():
        fail(f"--out: the folder {out.parent} does not exist")
    dims = _size(size)
    render_threads_per_core()  # big frames: before the film's renderers are made
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=err, transient=True, disable=quiet) as bars:
        task = bars.add_task(f"filming {memory.name}", total=reaches)
        try:
            result = film(memory, out, reaches=reaches, workspace=workspace, seed=seed, size=dims,
                          fps=fps, seconds_per_reach=seconds_per_reach,
                          tick=lambda n: bars.advance(task, n))
        except (StoreError, OSError) as exc:
            fail(str(exc))
    typer.echo(f"{out}: {result.frames} frames, {dims[0]}x{dims[1]} at {fps:g} fps, "
               f"{result.bytes / 1e6:.2f} MB, {result.hits}/{reaches} hits, "
               f"written in {result.seconds:.1f} s")


def _lines(path: Path, g) -> list[str]:
    from nico_life.agent.watch import sparkline

    lines = [_head(path, g)]
    if g.windows:
        _, ok, med = zip(*g.windows)
        w = g.windows[1][0] - g.windows[0][0] if len(g.windows) > 1 else 0
        lines.append(f"success  {sparkline(ok, lo=0, hi=1)}  {100 * ok[-1]:.1f} % (last window"
                     + (f" of {w} steps)" if w else ")"))
        lines.append(f"median   {sparkline(med, lo=0)}  {med[-1]:.2f} cm")
    lines.append("neurons  " + ", ".join(f"{n} {k}" for n, k in g.neurons.items()))
    lines.append("links    " + ", ".join(f"{n} {k}" for n, k in g.links.items()))
    lines.append("events   " + ("; ".join(f"{s}: {e}" for s, e in g.events) or "none yet")
                 + (f"; next at {g.next_event[0]}: {g.next_event[1]}" if g.next_event else ""))
    return lines


def _head(path: Path, g) -> str:
    of = f"/{g.steps}" if g.steps else ""
    speed = "-" if g.steps_per_s is None else f"{g.steps_per_s:.2f}"
    age = "-" if g.checkpoint_age_s is None else f"{g.checkpoint_age_s:.1f} s ago"
    who = f"writer pid {g.writer}" if g.writer else "no writer"
    return (f"{path}: step {g.step if g.step is not None else '-'}{of}, {speed} steps/s, "
            f"last checkpoint {age}, {who}")


def _plain(path: Path, g) -> str:
    head = _head(path, g)
    if g.windows:
        _, ok, med = g.windows[-1]
        head += f", success {100 * ok:.1f} %, median {med:.2f} cm"
    return head


def watch_command(
    memory: Path = typer.Argument(..., help="The memory file a run is writing (read only)."),
    every: float = typer.Option(1.0, min=0.05, help="Seconds between looks."),
    window: int = typer.Option(25, min=1, help="Steps per window of the success line."),
) -> None:
    """A live view of a memory while a daemon writes it; ends when the writer stops."""
    from nico_life.agent.watch import glance
    from nico_life.store import StoreError

    console = Console()

    def look():
        try:
            return glance(memory, window=window)
        except StoreError as exc:
            fail(str(exc))

    live = Live(console=console, auto_refresh=False) if console.is_terminal else None

    def show(g) -> None:
        if live is None:  # a log: one line a look
            typer.echo(_plain(memory, g))
        else:
            live.update(Panel(Group(*(Text(line) for line in _lines(memory, g))),
                              title="nico-life watch"), refresh=True)

    g = look()
    try:
        with live or nullcontext():
            while True:
                show(g)
                if g.writer is None:
                    return
                time.sleep(every)
                g = look()
    except (KeyboardInterrupt, BrokenPipeError):  # Ctrl-C, or `watch ... | head` has enough
        return
