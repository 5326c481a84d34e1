"""The typer app behind ``nico-life``."""

from __future__ import annotations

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


from nico_life.cli.eval_cmd import eval_command  # noqa: E402
from nico_life.cli.run_cmd import (report_command, resume_command, run_command,  # noqa: E402
                                   scenario_app)
from nico_life.cli.stats_cmd import stats_command  # noqa: E402
from nico_life.cli.view_cmd import video_command, watch_command  # noqa: E402

app.command("run")(run_command)
app.command("resume")(resume_command)
app.command("stats")(stats_command)
app.command("report")(report_command)
app.command("eval")(eval_command)
app.command("video")(video_command)
app.command("watch")(watch_command)
app.add_typer(scenario_app, name="scenario")


def main() -> None:
    app()
