"""``nico-life eval``: the paper's Table II, reproduced in the simulator."""

from __future__ import annotations

import json
from contextlib import contextmanager
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from nico_life.cli.errors import fail
from nico_life.cli.sweep_cmd import RAY_OPTION, open_pool_or_fail
from nico_life.readings import DEFAULT_READING, READINGS
from nico_life.skills.tools.readouts import MapsStereoReadout, PaperReadout, refusal_in_world
from nico_life.worlds import PAPER, world_settings

err = Console(stderr=True)


@contextmanager
def progress_bars(enabled: bool):
    if not enabled:
        yield lambda name, total: (lambda n=1: None)
        return
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=err, transient=True) as bars:
        def task(name: str, total: int):
            tid = bars.add_task(name, total=total)
            done = [0]

            def tick(n: int = 1):
                bars.advance(tid, n)
                done[0] += n
                if done[0] >= total:
                    bars.remove_task(tid)
            return tick

        yield task


def _evaluate_on_pool(jobs: int, ray: str | None, quiet: bool, **kw) -> dict:
    """The repeats on worker processes (or Ray), one progress bar for all of them."""
    from nico_life.evaluation import evaluate
    from nico_life.sweep.worker import eval_repeat, warm_up

    warm_up()
    pool = open_pool_or_fail(jobs, ray)

    def map_repeats(repeats: list[tuple]) -> list[dict]:
        with progress_bars(not quiet) as task:
            tick = task(f"{len(repeats)} repeats on {pool.jobs} {pool.kind} worker(s)", len(repeats))
            futures = [pool.submit(eval_repeat, r) for r in repeats]
            for f in futures:
                f.add_done_callback(lambda _: tick(1))
            return [f.result() for f in futures]

    try:
        return evaluate(map_repeats=map_repeats, **kw)
    finally:
        pool.close()


def _protocol(*, quick: bool, trials: int | None, repeats: int | None, reading: str,
              corrective: bool = False, sensing: str = "simulator", workspace: str = "table",
              method: str = PaperReadout.name, reality: str = "ideal"):
    """The paper's protocol (or the quick one) with the sizes, the reading and the sensing asked
    for; exit 2 with one line when the sensing cannot do what the rest asks."""
    from dataclasses import replace

    from nico_life.evaluation import PAPER_PROTOCOL, QUICK_PROTOCOL, check_protocol

    protocol = replace(QUICK_PROTOCOL if quick else PAPER_PROTOCOL, reading=reading,
                       corrective=corrective, sensing=sensing, reality=reality)
    if trials is not None:
        protocol = replace(protocol, trials=trials, env_change_trials=max(1, trials // 2))
    if repeats is not None:
        protocol = replace(protocol, repeats=repeats)
    try:  # a corrective move from a seen error, or one eye off the table
        check_protocol(protocol, workspace=workspace, method=method)
    except ValueError as exc:
        fail(str(exc))
    return protocol


def _in_world(world: str, method: str | None, sensing: str | None,
              reality: str | None = None) -> tuple[str, str, str]:
    """(method, sensing, reality): those given, else the world's; exit 2 with one line for a
    value that is not a choice, a reality that cannot be read, or a readout the world does not
    offer."""
    from nico_life.body.reality import RealityError, reality_named

    settings = world_settings(world)
    method = method or (PaperReadout.name if world == PAPER else MapsStereoReadout.name)
    sensing = sensing or settings.sensing
    reality = reality or settings.reality
    _check_options(method=method, sensing=sensing)
    try:
        reality_named(reality)
    except RealityError as exc:
        fail(f"--reality: {exc}")
    why = refusal_in_world(method, world=settings, from_nothing=False, paper="--world paper")
    if why:
        fail(f"--method: {why}")
    return method, sensing, reality


def _check_options(**given: str) -> None:
    """Exit 2 with one line naming the option whose value is not one of its choices."""
    from nico_life.evaluation import STAGES
    from nico_life.skills.tools.options import METHODS, SENSINGS, WORKSPACES
    from nico_life.worlds import WORLDS

    allowed = {"stage": STAGES, "workspace": WORKSPACES, "method": METHODS, "reading": READINGS,
               "sensing": SENSINGS, "world": tuple(WORLDS)}
    for name, value in given.items():
        if value not in allowed[name]:
            fail(f"--{name}: {value!r} is not one of {', '.join(allowed[name])}")


REALITY_HELP = ("How the simulated NICO differs from its URDF (default: the world's): ideal (not at "
                "all, the paper's simulator) | nico (a physical NICO's build, servos and cameras) "
                "| a reality file's path.")
WORLD_HELP = ("paper (the paper's world: its simulator reports the hand; the default here, the "
              "reproduction) | nico (NICO's world: the senses, and the readouts fit for them).")
SENSING_HELP = ("What the skills know of the hand (default: the world's): simulator (the physics "
                "reports it, as the paper's did) | senses (the eyes and touch) | schema (forward "
                "kinematics of the encoder readings).")
METHOD_HELP = ("Readout (default: paper in the paper's world, maps-stereo in NICO's): paper (the "
               "reference) | local | stereo (local, and depth from two eyes) | maps (the neurons' "
               "models alone) | maps-stereo (maps, two eyes) | chain | chain-stereo (a chain's "
               "kinematics over every row).")


def eval_command(
    stage: str = typer.Option("all", help="all | gaze | arm | eye-hand | env-change"),
    workspace: str = typer.Option("table", help="Where targets lie: table | free."),
    world: str = typer.Option(PAPER, help=WORLD_HELP),
    method: Optional[str] = typer.Option(None, help=METHOD_HELP),
    corrective: bool = typer.Option(False, "--corrective", help="Also reach with a corrective "
                                    "sub-movement, reported beside the one-shot reach."),
    sensing: Optional[str] = typer.Option(None, help=SENSING_HELP),
    reality: Optional[str] = typer.Option(None, help=REALITY_HELP),
    trials: Optional[int] = typer.Option(None, min=1, help="Test trials per stage (paper: 1000; "
                                         "env-change gets half)."),
    repeats: Optional[int] = typer.Option(None, min=1, help="Repeats, each from scratch (paper: 5)."),
    seed: int = typer.Option(0, help="Seed of the first repeat; repeat r uses seed + r."),
    quick: bool = typer.Option(False, "--quick", help="A small protocol (150 iterations per "
                               "stage, 10 epochs, 200 trials, 1 repeat) for first contact."),
    json_path: Optional[Path] = typer.Option(None, "--json", help="Write the results as JSON."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bars."),
    reading: str = typer.Option(DEFAULT_READING.name, "--reading", help="How the paper's open "
                                "choices are read: " + " | ".join(READINGS) + f" ({DEFAULT_READING.name}: "
                                "the best supported, the default); --readings lists what each "
                                "changes."),
    readings: bool = typer.Option(False, "--readings", help="List the readings and the paper's "
                                  "words each choice rests on, and exit."),
    jobs: int = typer.Option(1, "--jobs", min=1, help="Repeats at once, in worker processes "
                             "(the results are those of a sequential run)."),
    ray: Optional[str] = RAY_OPTION,
) -> None:
    """Train the curriculum and test every stage as the paper does; print Table II."""
    from nico_life.evaluation import evaluate, format_table
    from nico_life.readings import describe_readings

    if readings:
        typer.echo(describe_readings())
        return
    _check_options(stage=stage, workspace=workspace, reading=reading, world=world)
    method, sensing, reality = _in_world(world, method, sensing, reality)
    protocol = _protocol(quick=quick, trials=trials, repeats=repeats, reading=reading,
                         corrective=corrective, sensing=sensing, workspace=workspace, method=method,
                         reality=reality)
    if jobs == 1 and ray is None:
        with progress_bars(not quiet) as task:
            result = evaluate(stage=stage, workspace=workspace, method=method, protocol=protocol,
                              seed=seed, progress=task)
    else:
        result = _evaluate_on_pool(jobs, ray, quiet, stage=stage, workspace=workspace,
                                   method=method, protocol=protocol, seed=seed)
    typer.echo(format_table(result))
    if json_path is not None:
        json_path.write_text(json.dumps(result, indent=2))
        err.print(f"results written to {json_path}")
