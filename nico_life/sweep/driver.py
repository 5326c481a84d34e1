"""The sweep's driver: which runs are left, the pool they run on, progress, retries, stopping.

Runs that reached their last step are skipped; the others (new, or stopped earlier) start or
resume from their checkpoints. SIGINT (Ctrl-C) writes ``DIR/.stop``: every worker finishes its
step, checkpoints and returns. A run whose worker died is resubmitted (it resumes), twice at most.
"""

from __future__ import annotations

import json
import logging
import signal
import time
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

from nico_life.store import MemoryStore, StoreError, peek_step
from nico_life.sweep.spec import RunSpec, Sweep
from nico_life.sweep.summary import summarize
from nico_life.sweep.worker import run_memory, warm_up

__all__ = ["SweepMismatch", "SweepOutcome", "run_sweep"]

log = logging.getLogger("nico_life.sweep")
RETRIES = 2


class SweepMismatch(Exception):
    """A memory in DIR was started with another scenario than the sweep now gives its run."""


def _resumable_step(path: Path, run: RunSpec) -> int | None:
    """The step a run's memory holds (None: nothing yet), after checking that it was started
    with the scenario the sweep gives the run now."""
    if not path.exists():
        return None
    try:
        with MemoryStore.open(path, writer=False) as st:
            stored, step = st.run_info()["scenario"], st.last_step()
    except StoreError:
        return None  # not readable yet (being created): the worker will say
    if stored != run.scenario_text:
        raise SweepMismatch(f"{path}: this run was started with another scenario than the sweep "
                            "gives it now (the sweep or its scenario changed); use another --out, "
                            "or delete the folder to start over")
    return step


@contextmanager
def _stop_file_on_sigint(stop_file: Path):
    def handler(signum, frame):
        stop_file.touch()
        log.warning("signal %s: every run finishes its step and checkpoints",
                    signal.Signals(signum).name)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


class SweepOutcome(dict):
    """{"done", "skipped", "stopped", "failed": [run ids], "results": {run id: worker result},
    "summary": ..., "seconds": ...}"""


def run_sweep(sweep: Sweep, out_dir: Path, pool, *,
              on_progress: Callable[[dict[str, int | None]], None] | None = None,
              every_s: float = 0.5) -> SweepOutcome:
    """Run what is left of ``sweep`` into ``out_dir`` on ``pool``; write ``summary.json``.

    Args:
        on_progress: called with {run id: step of its last checkpoint or None}: once for every
            run before any starts, then every ``every_s`` seconds for the runs under way.
    """
    t0 = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    stop_file = out_dir / ".stop"
    stop_file.unlink(missing_ok=True)
    outcome = SweepOutcome(done=[], skipped=[], stopped=[], failed=[], results={})
    todo, steps = [], {}
    for run in sweep.runs:
        steps[run.run_id] = _resumable_step(out_dir / f"{run.run_id}.sqlite", run)
        if steps[run.run_id] == run.steps:
            outcome["skipped"].append(run.run_id)
        else:
            todo.append(run)
    if sweep.fork_from is not None:  # each new run starts as a fork of the shared past
        from nico_life.agent.fork import fork

        for run in todo:
            path = out_dir / f"{run.run_id}.sqlite"
            if not path.exists():
                made = fork(sweep.fork_from.memory, path, step=sweep.fork_from.step,
                            scenario_text=run.scenario_text, scenario_source=run.run_id)
                steps[run.run_id] = made.step
    if on_progress is not None:
        on_progress(steps)
    with _stop_file_on_sigint(stop_file):  # till the summary is written: Ctrl-C loses nothing
        if todo:
            warm_up()
            _schedule(todo, out_dir, pool, stop_file, outcome, on_progress, every_s)
        outcome["summary"] = summarize(sweep, out_dir)
        (out_dir / "summary.json").write_text(json.dumps(outcome["summary"], indent=2))
    stop_file.unlink(missing_ok=True)
    outcome["seconds"] = time.perf_counter() - t0
    return outcome


def _job(run: RunSpec, out_dir: Path, stop_file: Path) -> dict:
    return {"run_id": run.run_id, "path": str(out_dir / f"{run.run_id}.sqlite"),
            "scenario": run.scenario_text, "stop_file": str(stop_file)}


def _schedule(todo, out_dir, pool, stop_file, outcome, on_progress, every_s) -> None:
    tries = {r.run_id: 0 for r in todo}
    running = {pool.submit(run_memory, _job(r, out_dir, stop_file)): r for r in todo}
    while running:
        done, _ = wait(running, timeout=every_s, return_when=FIRST_COMPLETED)
        if on_progress is not None:
            on_progress({r.run_id: peek_step(out_dir / f"{r.run_id}.sqlite")
                         for r in running.values()})
        again, broken = [], False
        for future in done:
            run = running.pop(future)
            try:
                result = future.result()
            except Exception as exc:  # the worker died or raised: resume the run, or give up
                broken |= isinstance(exc, BrokenProcessPool)
                tries[run.run_id] += 1
                if tries[run.run_id] > RETRIES or stop_file.exists():
                    log.error("run %s failed: %s", run.run_id, exc)
                    outcome["failed"].append(run.run_id)
                else:
                    log.warning("run %s: its worker failed (%s); resuming it", run.run_id, exc)
                    again.append(run)
                continue
            outcome["results"][run.run_id] = result
            outcome[result["status"]].append(run.run_id)
            log.info("run %s: %s at step %d (%d steps in %.1f s)", run.run_id, result["status"],
                     result["step"], result["steps_run"], result["seconds"])
        if broken:  # a dead worker breaks a local pool: the runs still in it start again
            pool.restart()
            again += list(running.values())
            running.clear()
        for run in again:
            running[pool.submit(run_memory, _job(run, out_dir, stop_file))] = run
