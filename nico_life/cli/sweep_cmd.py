"""``nico-life sweep``: many runs of a scenario over seeds and a grid, locally or on Ray."""

from __future__ import annotations

import logging
import os
import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from nico_life.cli.errors import fail

err = Console(stderr=True)

RAY_OPTION = typer.Option(None, "--ray", is_flag=False, flag_value="local", metavar="[ADDRESS]",
                          help="Run on Ray: a local instance, or join the cluster at ADDRESS "
                          "(or `auto`). Needs `pip install 'nico-life\\[ray]'`.")


def default_jobs() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def open_pool_or_fail(jobs: int, ray: str | None):
    from nico_life.sweep.pool import RayMissing, open_pool

    try:
        return open_pool(jobs, ray=ray is not None, address=None if ray in (None, "local") else ray)
    except RayMissing as exc:
        fail(str(exc))
    except Exception as exc:  # Ray could not start or reach its cluster
        fail(f"--ray {ray}: Ray did not start ({exc.__class__.__name__}: {exc})")


class _Bars:
    """One bar per run and one for the whole sweep, moved from the runs' checkpoints (the first
    call gives every run's step before any starts)."""

    def __init__(self, bars: Progress, sweep):
        self.bars, self.sweep = bars, sweep
        self.total = bars.add_task("all runs", total=sum(r.steps for r in sweep.runs), rate="")
        self.tasks, self.seen = {}, {}
        self.t0 = self.start_steps = None

    def __call__(self, steps: dict) -> None:
        for run in self.sweep.runs:
            if run.run_id in steps and run.run_id not in self.tasks:
                self.tasks[run.run_id] = self.bars.add_task(f"  {run.run_id}", total=run.steps,
                                                            rate="")
        self.seen.update({k: v for k, v in steps.items() if v is not None})
        for run_id, tid in self.tasks.items():
            self.bars.update(tid, completed=self.seen.get(run_id) or 0)
        done = sum(self.seen.values())
        if self.t0 is None:
            self.t0, self.start_steps = time.perf_counter(), done
        rate = (done - self.start_steps) / max(time.perf_counter() - self.t0, 1e-9)
        self.bars.update(self.total, completed=done, rate=f"{rate:.2f} steps/s")


def _print_summary(outcome: dict, out: Path) -> None:
    from nico_life.sweep.summary import event_rows, summary_rows

    console = Console(width=max(Console().width, 140))
    head, rows = summary_rows(outcome["summary"])
    table = Table(*head, title=f"{outcome['summary']['name']}: mean over seeds [95 % CI]")
    for row in rows:
        table.add_row(*row)
    console.print(table)
    head, rows = event_rows(outcome["summary"])
    if rows:
        table = Table(*head, title="adaptation on the probe, event by event: mean over seeds")
        for row in rows:
            table.add_row(*row)
        console.print(table)
    typer.echo(f"{len(outcome['done'])} run(s) done, {len(outcome['skipped'])} already finished, "
               f"{len(outcome['stopped'])} stopped, {len(outcome['failed'])} failed in "
               f"{outcome['seconds']:.1f} s; summary in {out / 'summary.json'}")


def sweep_command(
    file: Path = typer.Argument(..., help="The sweep file (YAML)."),
    out: Path = typer.Option(..., "--out", help="Folder for the runs' memories and summary.json."),
    jobs: Optional[int] = typer.Option(None, "--jobs", min=1, help="Runs at once (default: the "
                                       "number of cores; on Ray: its CPUs)."),
    ray: Optional[str] = RAY_OPTION,
    quiet: bool = typer.Option(False, "--quiet", help="Logs only, no progress bars."),
) -> None:
    """Run a scenario over seeds and a grid of settings; summarise with 95 % intervals."""
    from nico_life.cli.run_cmd import _setup_logging
    from nico_life.store import StoreError
    from nico_life.sweep.driver import SweepMismatch, run_sweep
    from nico_life.sweep.spec import SweepError, load_sweep

    _setup_logging(quiet=False)
    logging.getLogger("nico_life").setLevel(logging.INFO if quiet else logging.WARNING)
    try:
        sweep = load_sweep(file)
    except SweepError as exc:
        for problem in exc.problems:
            err.print(f"error: {problem}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(2)
    if out.exists() and not out.is_dir():
        fail(f"--out: {out} exists and is not a folder")
    pool = open_pool_or_fail(jobs or default_jobs(), ray)
    try:
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TextColumn("{task.fields[rate]}"), TimeElapsedColumn(), console=err,
                      transient=True, disable=quiet) as bars:
            outcome = run_sweep(sweep, out, pool, on_progress=None if quiet else _Bars(bars, sweep))
    except (SweepMismatch, StoreError) as exc:  # a fork that could not be written
        fail(str(exc))
    finally:
        pool.close()
    _print_summary(outcome, out)
    if outcome["failed"]:
        raise typer.Exit(1)
