"""``nico-life run`` / ``resume`` / ``scenario validate`` / ``report``: the daemon and its files."""

from __future__ import annotations

import logging
import signal
import sys
from collections import deque
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from nico_life.cli.errors import fail
from nico_life.cli.rerun_cmd import RERUN_HELP, RERUN_TO_HELP, rerun_stream

scenario_app = typer.Typer(help="Scenario files: check them before a run.", no_args_is_help=True)
err = Console(stderr=True)
log = logging.getLogger("nico_life")


def _setup_logging(quiet: bool) -> None:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s", "%H:%M:%S"))
    root = logging.getLogger("nico_life")
    root.handlers[:] = [handler]
    root.setLevel(logging.ERROR if quiet else logging.INFO)
    root.propagate = False


def _load(path: Path):
    from nico_life.scenario import ScenarioError, load_scenario

    try:
        return load_scenario(path)
    except ScenarioError as exc:
        for problem in exc.problems:
            err.print(f"error: {problem}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(2)


def _drive(agent, *, stop_at: int | None, quiet: bool, rerun=None) -> None:
    """Bootstrap when needed, then run steps until ``stop_at`` or a signal; checkpoint at the
    end. A memory that cannot be written any more ends the run: one line, exit 3. ``rerun``:
    an open Rerun stream the run is streamed to (closed at the end)."""
    from nico_life.agent import MemoryUnwritable
    from nico_life.agent.signals import stop_on_signals
    from nico_life.recording import live_recording

    from nico_life.physical import BusFault
    from nico_life.physical.rpc import RpcError

    try:
        with stop_on_signals(signal.SIGINT, signal.SIGTERM, on_signal=agent.halt) as stop, Progress(
                TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[info]}"),
                TimeElapsedColumn(), console=err, transient=True,
                # a person at the terminal answers the robot's questions: no bars over them
                disable=quiet or agent.body_label == "physical") as bars:
            def task(name, total):
                tid = bars.add_task(name, total=total, info="")
                return lambda n=1: bars.advance(tid, n)

            with live_recording(agent, rerun) as stream:
                bar = _step_bar(agent, bars, stop_at)
                on_step = bar if stream is None else lambda s: (stream.on_step(s), bar(s))
                agent.live(stop_at, should_stop=lambda: stop["requested"], progress=task,
                           on_step=on_step)
    except MemoryUnwritable as exc:
        fail(str(exc), code=3)
    except BusFault as exc:  # the torque is off; the memory holds its last checkpoint
        fail(f"{exc} (the memory holds step {agent.store.last_step()}: `nico-life resume "
             f"{agent.store.path} --body physical --port PORT`)", code=exc.exit_status)
    except RpcError as exc:
        fail(str(exc), code=FAULT_EXIT_CHANNEL)
    log.info("stopped at step %d; memory in %s", agent.step, agent.store.path)


def _step_bar(agent, bars, stop_at: int | None):
    """A progress bar of the steps, and the callback that moves it after each step."""
    tid = bars.add_task(f"{agent.scenario.name}", total=stop_at, info="", visible=False)
    recent = deque(maxlen=20)

    def on_step(s) -> None:
        recent.append(s.success_rate)
        neurons = " ".join(f"{n.split('_')[0][0]}{n.split('_')[-1][0]}:{g.n_neurons}"
                           for n, g in agent.maps().items())
        bars.update(tid, completed=agent.step, visible=True, info=(
            f"step {agent.step}  success {100 * sum(recent) / len(recent):.0f} %  "
            f"median {s.median_cm:.1f} cm  neurons {neurons}"))
    return on_step


# the virtual bus's side channel stopped answering (the bus was stopped mid-run)
FAULT_EXIT_CHANNEL = 27


def _agent(sc, store):
    """The agent of a memory; a memory it cannot continue, or a robot that cannot be used, is
    one line: exit 2 (a servo's fault: its own status)."""
    from nico_life.agent import Agent
    from nico_life.agent.robot import BodyMismatch
    from nico_life.physical import BusFault, BusOpenError, CameraError, MotorTableError
    from nico_life.physical.rpc import RpcError
    from nico_life.store import StoreError

    try:
        return Agent(sc, store)
    except (StoreError, BodyMismatch, BusOpenError, CameraError, MotorTableError,
            RpcError) as exc:
        fail(str(exc))
    except BusFault as exc:
        fail(str(exc), code=exc.exit_status)


BODY_HELP = "simulated (MuJoCo, in this process) or physical (NICO's bus, or a virtual bus's)."
CAMERAS_HELP = "The physical NICO's eyes, RIGHT,LEFT: OpenCV device indices or paths (default 0,1)."


def _with_body(sc, body: str | None, port: str | None, no_truth: bool,
               cameras: str | None = None):
    """The scenario with the command line's body, port, truth and cameras."""
    from dataclasses import replace

    from nico_life.scenario import BODIES

    if body is not None and body not in BODIES:
        fail(f"--body: {body!r}; choose {' or '.join(BODIES)}")
    settings = sc.body
    if body is not None:
        settings = replace(settings, kind=body)
    if port is not None:
        settings = replace(settings, port=port, kind=body or "physical")
    if no_truth:
        settings = replace(settings, truth=False)
    if cameras is not None:
        settings = replace(settings, cameras=cameras)
    if settings.physical and sc.sensing == "simulator":
        fail(f"{sc.source}: sensing: a physical NICO has no simulator to report where its hand "
             "is; use sensing: senses (or schema)")
    return replace(sc, body=settings)


def run_command(
    scenario: Path = typer.Argument(..., help="The scenario file (YAML)."),
    db: Path = typer.Option(..., "--db", help="The memory file to create (SQLite)."),
    quiet: bool = typer.Option(False, "--quiet", help="Only errors on stderr."),
    body: Optional[str] = typer.Option(None, "--body", help=BODY_HELP),
    port: Optional[str] = typer.Option(None, "--port", help="The physical NICO's serial port."),
    no_truth: bool = typer.Option(False, "--no-truth", help="Over a virtual bus: no scorer's "
                                  "truth, as on a physical NICO (no probe; touch judges)."),
    cameras: Optional[str] = typer.Option(None, "--cameras", help=CAMERAS_HELP),
    rerun: bool = typer.Option(False, "--rerun", help=RERUN_HELP),
    rerun_to: Optional[str] = typer.Option(None, "--rerun-to", help=RERUN_TO_HELP),
) -> None:
    """Start a new run: bootstrap the curriculum, then keep learning step after step."""
    from nico_life.store import MemoryStore, StoreError

    _setup_logging(quiet)
    sc = _with_body(_load(scenario), body, port, no_truth, cameras)
    streaming = rerun_stream(rerun, rerun_to, name=db.name)
    try:
        store = MemoryStore.create(db, scenario=sc.text, seed=sc.seed)
    except StoreError as exc:
        fail(str(exc))
    with store:
        agent = _agent(sc, store)
        try:
            _drive(agent, stop_at=sc.steps, quiet=quiet, rerun=streaming)
        finally:
            agent.close()


def resume_command(
    path: Path = typer.Argument(..., help="The memory file of a run."),
    steps: Optional[int] = typer.Option(None, min=1, help="Run this many more steps (default: up "
                                        "to the scenario's end; forever when it has none)."),
    quiet: bool = typer.Option(False, "--quiet", help="Only errors on stderr."),
    body: Optional[str] = typer.Option(None, "--body", help=BODY_HELP),
    port: Optional[str] = typer.Option(None, "--port", help="The physical NICO's serial port."),
    no_truth: bool = typer.Option(False, "--no-truth", help="Over a virtual bus: no scorer's "
                                  "truth, as on a physical NICO."),
    cameras: Optional[str] = typer.Option(None, "--cameras", help=CAMERAS_HELP),
    rerun: bool = typer.Option(False, "--rerun", help=RERUN_HELP),
    rerun_to: Optional[str] = typer.Option(None, "--rerun-to", help=RERUN_TO_HELP),
) -> None:
    """Continue a run from its last checkpoint, exactly where it stopped."""
    from nico_life.agent.state import stored_scenario
    from nico_life.store import SCHEMA_VERSION, MemoryStore, StoreError

    _setup_logging(quiet)
    try:
        store = MemoryStore.open(path, writer=True)
    except StoreError as exc:
        fail(str(exc))
    with store:
        try:
            sc = stored_scenario(store)
        except StoreError as exc:
            fail(str(exc))
        last_body = store.state().get("body") if store.last_step() is not None else None
        if body is None and port is None and not sc.body.physical and last_body not in (
                None, "simulated"):
            fail(f"{path}: its run was on a {last_body}: resume it with --body physical --port "
                 "PORT (or --body simulated to go on in the simulator)")
        sc = _with_body(sc, body, port, no_truth, cameras)
        if store.upgraded_from is not None:
            log.info("%s: upgraded from schema %d to %d", path, store.upgraded_from, SCHEMA_VERSION)
        streaming = rerun_stream(rerun, rerun_to, name=path.name)
        agent = _agent(sc, store)
        try:
            stop_at = agent.step + steps if steps is not None else sc.steps
            if stop_at is not None and agent.step >= stop_at and agent.bootstrapped:
                log.info("%s is already at step %d of %d; use --steps N to go on", path,
                         agent.step, stop_at)
                return
            _drive(agent, stop_at=stop_at, quiet=quiet, rerun=streaming)
        finally:
            agent.close()


@scenario_app.command("validate")
def validate_command(file: Path = typer.Argument(..., help="The scenario file (YAML).")) -> None:
    """Check a scenario file; print every problem with its file and line."""
    sc = _load(file)
    typer.echo(f"{file}: valid: {sc.name!r}, seed {sc.seed}, "
               f"{'unbounded' if sc.steps is None else sc.steps} steps, {len(sc.events)} event(s)")


@scenario_app.command("fields")
def fields_command(
    as_markdown: bool = typer.Option(False, "--markdown", help="A Markdown table."),
) -> None:
    """Every field of a scenario file: its path, default and what it sets (events: `nico-life
    scenario events`)."""
    from nico_life.events import EVENT_KINDS
    from nico_life.scenario import field_rows

    rows = field_rows()
    if as_markdown:
        typer.echo("| field | default | what it sets |\n|---|---|---|")
        for path, default, doc in rows:
            typer.echo(f"| `{path}` | {default} | {doc} |")
    else:
        width = max(len(r[0]) for r in rows)
        for path, default, doc in rows:
            typer.echo(f"{path:<{width}}  {default:<8}  {doc}")
    typer.echo(f"\nevents: a list of {{at: STEP, KIND: {{...}}}}, KIND one of "
               f"{', '.join(EVENT_KINDS)}")


@scenario_app.command("events")
def events_command(
    as_markdown: bool = typer.Option(False, "--markdown", help="A Markdown table."),
) -> None:
    """Every kind of scenario event: its arguments, what it does and what it does to the
    reachability ceiling."""
    from nico_life.events import event_rows

    rows = event_rows()
    if as_markdown:
        typer.echo("| kind | arguments | what it does | the ceiling |\n|---|---|---|---|")
        md = lambda text: text.replace("``", "`")
        for kind, args, does, ceiling in rows:
            typer.echo(f"| `{kind}` | {md(args)} | {md(does)} | {md(ceiling)} |")
        return
    for kind, args, does, ceiling in rows:
        plain = lambda text: text.replace("``", "")
        typer.echo(f"{kind}: {plain(args)}\n    {plain(does)}\n    ceiling: {plain(ceiling)}")


def report_command(
    path: Path = typer.Argument(..., help="The memory file of a run, or a sweep's folder."),
    out: Path = typer.Option(..., "--out", help="Folder for the PNG plots."),
    x: str = typer.Option("step", "--x", help="The probe plot's x axis: step, motions (arm and "
                          "head), or clock (minutes of NICO's motion)."),
) -> None:
    """PNGs: NICO at the table, success and error over steps with events, neurons per map, the
    arm's map."""
    from nico_life.agent.report import PROBE_AXES, write_report
    from nico_life.store import StoreError
    from nico_life.sweep.plots import is_sweep, write_sweep_plots

    if x not in PROBE_AXES:
        fail(f"--x: {x!r} is not one of {', '.join(PROBE_AXES)}")
    try:
        files = write_sweep_plots(path, out) if is_sweep(path) else write_report(path, out, x=x)
    except StoreError as exc:
        fail(str(exc))
    for f in files:
        typer.echo(str(f))
