"""The typer app behind ``nico-life``."""

from __future__ import annotations

import sys

import typer

from nico_life import __version__

app = typer.Typer(
    name="nico-life",
    help="A simulated NICO humanoid that keeps learning to reach, with a persistent memory.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"nico-life {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """A simulated NICO humanoid that keeps learning to reach, with a persistent memory."""


from nico_life.cli.bus_cmd import calibrate_command, virtual_bus_command  # noqa: E402
from nico_life.cli.doctor_cmd import doctor_command  # noqa: E402
from nico_life.cli.eval_cmd import eval_command  # noqa: E402
from nico_life.cli.lifeline_cmd import fork_command, restore_command, verify_command  # noqa: E402
from nico_life.cli.rerun_cmd import rerun_command  # noqa: E402
from nico_life.cli.run_cmd import (report_command, resume_command, run_command,  # noqa: E402
                                   scenario_app)
from nico_life.cli.stats_cmd import stats_command  # noqa: E402
from nico_life.cli.sweep_cmd import sweep_command  # noqa: E402
from nico_life.cli.view_cmd import video_command, watch_command  # noqa: E402

app.command("run")(run_command)
app.command("resume")(resume_command)
app.command("stats")(stats_command)
app.command("report")(report_command)
app.command("verify")(verify_command)
app.command("restore")(restore_command)
app.command("fork")(fork_command)
app.command("eval")(eval_command)
app.command("sweep")(sweep_command)
app.command("video")(video_command)
app.command("rerun")(rerun_command)
app.command("watch")(watch_command)
app.command("doctor")(doctor_command)
app.command("virtual-bus")(virtual_bus_command)
app.command("calibrate")(calibrate_command)
app.add_typer(scenario_app, name="scenario")


def _ray_without_address(argv: list[str]) -> list[str]:
    """``--ray`` takes an optional ADDRESS: alone, or before another option, it means a local
    Ray instance (click would take the next option for the address)."""
    return ["--ray=local" if a == "--ray" and (i + 1 == len(argv) or argv[i + 1].startswith("-"))
            else a for i, a in enumerate(argv)]


def _check_rendering_backend(argv: list[str]) -> None:
    """A MUJOCO_GL that mujoco refuses fails every command that renders, when mujoco is first
    imported, possibly after a memory file was made: check it before any command runs (but
    ``doctor``, which reports it). The default (egl, set on import) needs no check."""
    import os

    if os.environ.get("MUJOCO_GL") == "egl" or argv[:1] == ["doctor"]:
        return
    try:
        import mujoco  # noqa: F401  (reads MUJOCO_GL once)
    except RuntimeError as exc:
        from nico_life.cli.errors import fail

        try:
            from nico_life.doctor import BACKEND_FIX

            fail(f"{exc}; {BACKEND_FIX}; `nico-life doctor` checks rendering")
        except typer.Exit as done:
            sys.exit(done.exit_code)


def main() -> None:
    argv = _ray_without_address(sys.argv[1:])
    _check_rendering_backend(argv)
    app(args=argv, prog_name="nico-life")
