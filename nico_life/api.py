"""nico-life from Python: run and resume runs, and read memories and sweeps as pandas tables.

```python
import nico_life

mem = nico_life.run("scenarios/quickstart.yaml", "quickstart.db")   # or nico_life.open(path)
mem.probe().plot(x="step", y=["success_rate", "ceiling"])           # one row per probe
sweep = nico_life.open_sweep("quick/")
sweep.probe().pivot_table(index="step", columns="seed", values="success_rate")
```

Errors are the CLI's: one line naming the file and the fix, as a :class:`~nico_life.store.StoreError`
(a memory) or a :class:`~nico_life.scenario.ScenarioError` (a scenario); never a raw sqlite3 or
KeyError. Reading never writes: :func:`open` works while a daemon writes the memory.
"""

from __future__ import annotations

import json
import signal
from contextlib import contextmanager
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

from nico_life.agent.probe_result import PROBE_FIELDS
from nico_life.agent.probe_report import COSTS, stored_probe_curve
from nico_life.agent.signals import stop_on_signals
from nico_life.agent.state import stored_scenario
from nico_life.scenario import Event, Scenario, load_scenario
from nico_life.store import MemoryStore, StoreError

if TYPE_CHECKING:
    import pandas as pd

    from nico_life.agent.loop import Agent

__all__ = ["Memory", "Sweep", "fork", "open", "open_sweep", "resume", "run"]

def _pandas():
    import pandas  # a dependency: the tables these users analyse

    return pandas


class Memory:
    """One run's memory, read-only (a daemon may go on writing it).

    Args:
        path: the memory file.

    Raises:
        StoreError: no such file, not a memory, or one this version cannot read (one line).
    """

    def __init__(self, path):
        self.path = Path(path)
        with MemoryStore.open(self.path, writer=False):
            pass  # the same checks and one-line errors as ``nico-life stats``

    def __repr__(self) -> str:
        return f"Memory({str(self.path)!r})"

    @contextmanager
    def _store(self) -> Iterator[MemoryStore]:
        with MemoryStore.open(self.path, writer=False) as st, st.snapshot():
            yield st

    @cached_property
    def scenario(self) -> Scenario:
        """The scenario the run was started with."""
        with self._store() as st:
            return stored_scenario(st)

    def stats(self) -> dict:
        """What ``nico-life stats --json`` prints: maps, links, experience, checkpoints, digest,
        the probe curve and the adaptation around each event."""
        from nico_life.agent.report import memory_report

        return memory_report(self.path)

    def probe(self) -> "pd.DataFrame":
        """One row per probe: ``step`` and a column per figure (``success_rate``,
        ``success_1cm_rate``, ``median_cm``, ``estimate_cm``, ``arm_cm``, ``seen_rate``,
        ``ceiling``), and what the robot had done before it: ``motions`` and ``clock_s`` (the
        robot's clock, seconds); empty when none ran."""
        with self._store() as st:
            rows = stored_probe_curve(st)
        return _pandas().DataFrame(rows, columns=["step", *PROBE_FIELDS, *COSTS])

    def metrics(self, name: str | None = None) -> "pd.DataFrame":
        """Every metric row (``step``, ``name``, ``value``) in the order written, or one name's
        (``reach_error_cm``, ``gaze_error_px``, ``probe:success_rate``, ``neurons:arm_motor``...)."""
        with self._store() as st:
            rows = st.metrics(name)
        return _pandas().DataFrame(rows, columns=["step", "name", "value"])

    def events(self) -> "pd.DataFrame":
        """The scenario events applied so far: ``step``, ``kind``, ``label``, ``args``."""
        with self._store() as st:
            rows = st.events()
        return _pandas().DataFrame(
            [(s, k, Event(s, k, a).label(), a) for s, k, a in rows],
            columns=["step", "kind", "label", "args"])

    def rerun(self, out=None, *, to: str | None = None, reaches: int = 5, seed: int = 0,
              colour_by: str = "habituation"):
        """A Rerun recording of the memory, as ``nico-life rerun`` (the ``[rerun]`` extra).

        Args:
            out: the ``.rrd`` file (default: the memory's name with ``.rrd``).
            to: stream to a Rerun viewer at this address (``HOST:PORT``) instead.
            reaches: fresh reaches of its replica, frame by frame.
            seed: seeds their targets.
            colour_by: the neurons' colours, ``habituation`` or ``links``.

        Returns:
            What was written (:class:`~nico_life.recording.offline.RecordingResult`).

        Raises:
            RerunMissing: rerun-sdk is not installed (the message says how to install it).
        """
        from nico_life.recording import record

        if out is None and to is None:
            out = self.path.with_suffix(".rrd")
        return record(self.path, out, to=to, reaches=reaches, seed=seed, colour_by=colour_by)

    @contextmanager
    def agent(self) -> Iterator["Agent"]:
        """The run's agent at its last checkpoint, rebuilt read-only (its skills, body, locks)."""
        from nico_life.agent.replica import replica

        with replica(self.path) as agent:
            yield agent


def open(path) -> Memory:  # noqa: A001 (nico_life.open, as the issue and the README name it)
    """A memory to read (:class:`Memory`); works while a daemon writes it."""
    return Memory(path)


def _live(store: MemoryStore, sc: Scenario, stop_at: int | None, progress: bool,
          rerun_to: str | None = None) -> None:
    from nico_life.agent import Agent
    from nico_life.recording import live_recording
    from nico_life.recording.sdk import close_stream, open_stream

    # before the agent: rerun-sdk missing is one line, nothing started
    stream = None if rerun_to is None else open_stream(name=store.path.name, to=rerun_to)
    try:
        agent = Agent(sc, store)
    except BaseException:
        if stream is not None:
            close_stream(stream)
        raise
    try:
        # Ctrl-C: after the step, a checkpoint (a physical NICO's torque off at once)
        with stop_on_signals(signal.SIGINT, on_signal=agent.halt) as stop, \
                live_recording(agent, stream) as recording:
            def on_step(s) -> None:
                if recording is not None:
                    recording.on_step(s)
                if progress:
                    print(f"\rstep {s.step + 1}: success {100 * s.success_rate:.0f} %", end="",
                          flush=True)
            agent.live(stop_at if stop_at is not None else sc.steps,
                       should_stop=lambda: stop["requested"], on_step=on_step)
        if progress:
            print()
    finally:
        agent.close()


def run(scenario: "str | Path | Scenario", db, *, steps: int | None = None,
        progress: bool = False, rerun_to: str | None = None) -> Memory:
    """Start a new run, as ``nico-life run``: the curriculum, then lifelong steps.

    Args:
        scenario: a scenario file, or a parsed :class:`~nico_life.scenario.Scenario`.
        db: the memory file to create (an existing one is refused: :func:`resume` it).
        steps: stop after this many steps (default: the scenario's; forever when it has none).
        progress: print the step and its success as the run goes.
        rerun_to: stream the run to Rerun, into this ``.rrd`` file or to a viewer at this address
            (``HOST:PORT``), as ``run --rerun-to`` (the ``[rerun]`` extra).

    Returns:
        The memory, to read.

    Raises:
        ScenarioError: the scenario file is not valid (every problem, with its line).
        StoreError: the file exists, or cannot be made.
    """
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
        _live(store, sc, steps, progress, rerun_to)
    return Memory(db)


def resume(db, *, steps: int | None = None, progress: bool = False,
           rerun_to: str | None = None) -> Memory:
    """Continue a run from its last checkpoint, as ``nico-life resume``.

    Args:
        db: the memory file.
        steps: run this many more steps (default: up to the scenario's end).
        progress: print the step and its success as the run goes.
        rerun_to: stream it to Rerun (an ``.rrd`` file or a viewer's ``HOST:PORT``).

    Raises:
        StoreError: no such memory, or another process writes it (one line).
    """
    with MemoryStore.open(db, writer=True) as store:
        sc = stored_scenario(store)
        last = store.last_step() or 0
        _live(store, sc, None if steps is None else last + steps, progress, rerun_to)
    return Memory(db)


def fork(memory, new, *, step: int | None = None,
         scenario: "str | Path | Scenario | None" = None) -> Memory:
    """A new memory whose life up to ``step`` is ``memory``'s and whose future follows
    ``scenario``, as ``nico-life fork``; :func:`resume` lives it.

    Args:
        memory: the memory to fork (read only).
        new: the fork's file (must not exist).
        step: the snapshot's step to fork at (default: the last checkpoint).
        scenario: the fork's scenario, a file or a parsed one (default: the parent's); its past
            (seed, sizes, the events before ``step``) must agree with the parent's.

    Raises:
        ScenarioError: the scenario file is not valid.
        StoreError: no such memory or snapshot, ``new`` exists, or the scenario disagrees with
            the parent's past (one line).
    """
    from nico_life.agent.fork import fork as make_fork

    text = source = None
    if scenario is not None:
        sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        text, source = sc.text, sc.source
    made = make_fork(memory, new, step=step, scenario_text=text,
                     scenario_source=source or f"{memory} (its scenario)")
    return Memory(made.path)


class Sweep:
    """A sweep's folder (``nico-life sweep --out DIR``): its runs, and tables over all of them.

    Args:
        folder: the sweep's folder (it holds ``summary.json`` and ``<run id>.sqlite`` files).

    Raises:
        StoreError: the folder holds no sweep (one line).
    """

    def __init__(self, folder):
        self.folder = Path(folder)
        path = self.folder / "summary.json"
        try:
            self._summary = json.loads(path.read_text())
            points = self._summary["points"]
        except (OSError, ValueError, KeyError, TypeError):
            raise StoreError(f"{self.folder}: not a sweep's folder (no readable summary.json); "
                             "run `nico-life sweep FILE --out DIR` into it first") from None
        self.runs = {rid: (dict(p["point"]), seed) for p in points
                     for rid, seed in zip(p["runs"], p["seeds"])}

    def __repr__(self) -> str:
        return f"Sweep({str(self.folder)!r}, {len(self.runs)} runs)"

    def summary(self) -> dict:
        """What ``summary.json`` holds: per grid point, means with 95 % intervals over seeds."""
        return self._summary

    def memory(self, run_id: str) -> Memory:
        """One run's memory."""
        return Memory(self.folder / f"{run_id}.sqlite")

    def _over_runs(self, table) -> "pd.DataFrame":
        pd = _pandas()
        frames = []
        for rid, (point, seed) in self.runs.items():
            df = table(self.memory(rid))
            frames.append(df.assign(run=rid, seed=seed, **point))
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def probe(self) -> "pd.DataFrame":
        """Every run's :meth:`Memory.probe`, with a column per grid field, ``seed`` and ``run``."""
        return self._over_runs(Memory.probe)

    def metrics(self, name: str | None = None) -> "pd.DataFrame":
        """Every run's :meth:`Memory.metrics`, with a column per grid field, ``seed`` and ``run``."""
        return self._over_runs(lambda m: m.metrics(name))


def open_sweep(folder) -> Sweep:
    """The sweep in ``folder`` (:class:`Sweep`)."""
    return Sweep(folder)
