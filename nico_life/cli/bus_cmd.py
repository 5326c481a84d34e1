"""``nico-life virtual-bus`` (the simulated NICO on the real wire protocol) and
``nico-life calibrate`` (a NICO's zeros, signs and eyes, checked by small moves)."""

from __future__ import annotations

import logging
import signal
import sys
from pathlib import Path

import typer

from nico_life.cli.errors import fail

WORKSPACES = ("table", "free")


def virtual_bus_command(
    seed: int = typer.Option(0, "--seed", help="The simulated body's seed (the scenario's)."),
    workspace: str = typer.Option("table", "--workspace",
                                  help="table or free: the scenario's workspace."),
    motors: str = typer.Option("simulated_nico", "--motors",
                               help="The servos' motor table: a shipped name or a JSON file."),
    fault: list[str] = typer.Option([], "--fault", metavar="KIND:ID[@N]",
                                    help="A servo's fault from its N-th packet on: silent, "
                                         "checksum, overload or missing (repeatable)."),
    camera_size: str = typer.Option("80x60", "--camera-size",
                                    help="The cameras' frames, WIDTHxHEIGHT pixels: the eyes' "
                                         "own size by default (as the in-process NICO renders "
                                         "them); 640x480 is the C905's, downscaled by the "
                                         "backend (a render costs 12.5 ms instead of 0.5)."),
    reality: str = typer.Option("ideal", "--reality",
                                help="How the simulated NICO differs from its URDF: ideal | nico "
                                     "(a physical NICO's build, servos and cameras, drawn from "
                                     "--seed) | a reality file's path."),
) -> None:
    """Serve NICO's servos on a pseudo-terminal, with the MuJoCo NICO behind them, until stopped.

    Prints the port (its first line: `port: /dev/pts/N`); then `nico-life run SCENARIO --body
    physical --port /dev/pts/N` drives the simulated NICO over protocol 1.0, its eyes as the
    cameras, and the simulation scores it.
    """
    from nico_life.physical.motors import MotorTableError
    from nico_life.virtual_bus.server import VirtualBus

    faults, size, real = _bus_options(workspace, fault, camera_size, reality)
    try:
        bus = VirtualBus(seed=seed, workspace=workspace, motors=motors, faults=faults,
                         camera_size=size, reality=real)
    except MotorTableError as exc:
        fail(f"--motors: {exc}")
    signal.signal(signal.SIGTERM, lambda *_: bus.stop())
    signal.signal(signal.SIGINT, lambda *_: bus.stop())
    with bus:
        print(f"port: {bus.port}", flush=True)
        print(f"side channel: {bus.url} (cameras {size[0]}x{size[1]}, experimenter, truth)",
              flush=True)
        print(f"reality: {bus.body.reality.name}", flush=True)
        for f in faults:
            print(f"fault: servo {f.id} {f.kind} from its packet {f.after + 1} on", flush=True)
        print(f"run: nico-life run SCENARIO --body physical --port {bus.port}", flush=True)
        bus.serve()


def _bus_options(workspace: str, fault: list[str], camera_size: str, reality: str) -> tuple:
    """(faults, camera size, reality) of the virtual bus's options; exit 2 with one line
    naming the option that is wrong."""
    from nico_life.body.reality import RealityError, reality_named
    from nico_life.virtual_bus.server import parse_size
    from nico_life.virtual_bus.servos import Fault

    if workspace not in WORKSPACES:
        fail(f"--workspace: {workspace!r}; choose table or free")
    try:
        faults = [Fault.parse(f) for f in fault]
    except ValueError as exc:
        fail(f"--fault: {exc}")
    try:
        size = parse_size(camera_size)
    except ValueError as exc:
        fail(f"--camera-size: {exc}")
    try:
        return faults, size, reality_named(reality)
    except RealityError as exc:
        fail(f"--reality: {exc}")


def calibrate_command(
    port: str = typer.Option(..., "--port", help="NICO's serial port (or a virtual bus's)."),
    motors: str = typer.Option(None, "--motors", help="The motor table (default: the "
                                                      "virtual bus's, or nico_humanoid_upper)."),
    step_deg: float = typer.Option(4.0, "--step-deg", help="How far each small move goes."),
    out: Path = typer.Option(None, "--out", help="Write the findings as JSON here."),
    cameras: str = typer.Option(None, "--cameras", help="The eyes, RIGHT,LEFT: OpenCV device "
                                                        "indices or paths (default 0,1)."),
) -> None:
    """Check each joint's sign and zero by small moves, and the eyes and the ball's detection;
    print what must still be checked by hand."""
    from nico_life.agent.calibration import calibrate
    from nico_life.physical import BusFault, BusOpenError, CameraError, MotorTableError, connect

    from nico_life.scenario import BodySettings

    logging.basicConfig(level=logging.WARNING, format="%(message)s", stream=sys.stderr)
    try:
        sources = BodySettings(cameras=cameras).camera_sources()
    except ValueError as exc:
        fail(f"--cameras: {exc}")
    try:
        nico = connect(port, motors=motors, cameras=sources)
    except (BusOpenError, MotorTableError, CameraError) as exc:
        fail(str(exc))
    except BusFault as exc:
        fail(str(exc), code=exc.exit_status)
    try:
        report = calibrate(nico.body, step_deg=step_deg)
        if nico.truth is not None:  # a virtual bus: what its reality drew, to check the fit
            report.compare_with_drawn(nico.truth.drawn_robot())
    except BusFault as exc:
        fail(str(exc), code=exc.exit_status)
    finally:
        nico.close()
    typer.echo(report.text())
    if out is not None:
        out.write_text(report.to_json())
