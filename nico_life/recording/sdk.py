"""Rerun, an optional dependency (the ``[rerun]`` extra): imported here only, on first use, and a
recording stream opened to a file, a viewer at an address, or a viewer spawned."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["INSTALL", "RerunMissing", "ViewerUnavailable", "close_stream", "open_stream", "rerun"]

INSTALL = "pip install 'nico-life[rerun]' (in a clone: .venv/bin/pip install -e '.[rerun]')"
APPLICATION = "nico-life"


class RerunMissing(RuntimeError):
    """rerun-sdk is not installed; the message says how to install it."""


class ViewerUnavailable(RuntimeError):
    """No Rerun viewer could be spawned here; the message says what to do instead."""


def _viewer_on_path() -> None:
    """rerun-sdk's viewer program sits beside this Python (a virtual environment's bin/, which
    need not be on PATH): where spawning looks for it."""
    import os
    import shutil
    import sys

    here = Path(sys.executable).parent
    if shutil.which("rerun") is None and (here / "rerun").exists():
        os.environ["PATH"] = f"{here}{os.pathsep}{os.environ.get('PATH', '')}"


def rerun() -> Any:
    """The ``rerun`` module.

    Raises:
        RerunMissing: rerun-sdk is not installed (one line with the command that installs it).
    """
    try:
        import rerun as rr
    except ImportError:
        raise RerunMissing(f"a Rerun recording needs rerun-sdk, which is not installed: {INSTALL}") \
            from None
    return rr


def open_stream(*, name: str, to: str | Path | None = None, spawn: bool = False):
    """A recording stream named ``name`` that sends what is logged on.

    Args:
        name: the recording's name in the viewer (the memory's file name).
        to: an ``.rrd`` file to write, or a viewer's address (``rerun+http://HOST:PORT/relay``,
            or ``HOST:PORT``); None with ``spawn``: a viewer started on this machine.
        spawn: start a viewer (the ``rerun`` program of rerun-sdk) and stream to it.

    Returns:
        The :class:`rerun.RecordingStream`; ``close_stream`` it when done.

    Raises:
        RerunMissing: rerun-sdk is not installed.
        ViewerUnavailable: ``spawn`` and no viewer could be started.
        ValueError: neither ``to`` nor ``spawn``.
    """
    rr = rerun()
    rec = rr.RecordingStream(APPLICATION)
    rec.send_recording_name(name)
    if to is not None and str(to).endswith(".rrd"):
        rec.save(str(to))
    elif to is not None:
        url = str(to) if "://" in str(to) else f"rerun+http://{to}/relay"
        rec.connect_grpc(url)
    elif spawn:
        _viewer_on_path()
        try:
            rec.spawn()
        except RuntimeError as exc:
            raise ViewerUnavailable(f"the Rerun viewer could not be started ({str(exc).strip().splitlines()[0]}); "
                                    "stream into a file instead (--rerun-to life.rrd) or to a viewer "
                                    "at an address (--rerun-to HOST:PORT)") from None
    else:
        raise ValueError("open_stream: give an .rrd file or a viewer's address (to=), or spawn=True")
    return rec


def close_stream(rec) -> None:
    """Flush what is buffered and end the stream (a file is then whole)."""
    rec.flush()
    rec.disconnect()
