"""Films of NICO reaching: a third-person view of every move, the right eye's view as an inset.

Each reach is a clip of a fixed length: the ball appears, the head saccades to it and the arm
moves (frames taken from the physics while the moves settle, played at half speed), then the
outcome stays on screen (error in cm, hit or miss) until the clip ends. The moves come from the
memory's own skills, read-only; targets are drawn from their own seeded generator.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import cv2
import numpy as np

from nico_life.agent.replica import replica
from nico_life.skills.tools.trial import reach_trial, succeeded
from nico_life.skills.tools.workspace import sample_arm_configs
from nico_life.vision import SMALL_HEIGHT, SMALL_WIDTH, find_ball

__all__ = ["FilmResult", "VIDEO_SUFFIXES", "film", "scene_still"]

VIDEO_SUFFIXES = (".mp4", ".avi", ".gif")
SLOW_MOTION = 0.5  # video seconds per simulated second: 2
APPEAR_S = 0.5  # the ball alone on screen before the moves
MIN_OUTCOME_S = 1.0  # the outcome stays at least this long
HIT, MISS, TEXT = (60, 200, 60), (40, 40, 230), (250, 250, 250)  # BGR


@dataclass(frozen=True)
class FilmResult:
    frames: int
    seconds: float  # wall time spent
    bytes: int
    hits: int
    errors_cm: tuple[float, ...]


class _Writer:
    """Frames (BGR) into an .mp4 / .avi (OpenCV) or a .gif (Pillow, at the end)."""

    def __init__(self, out: Path, size: tuple[int, int], fps: float):
        self.out, self.fps, self.frames = out, fps, 0
        self._gif: list | None = [] if out.suffix == ".gif" else None
        self._cv = None
        if self._gif is None:
            fourcc = cv2.VideoWriter_fourcc(*("mp4v" if out.suffix == ".mp4" else "MJPG"))
            self._cv = cv2.VideoWriter(str(out), fourcc, fps, size)
            if not self._cv.isOpened():
                raise OSError(f"{out}: OpenCV cannot write this file (is the folder writable?)")

    def write(self, frame: np.ndarray) -> None:
        self.frames += 1
        if self._gif is None:
            self._cv.write(frame)
            return
        from PIL import Image

        self._gif.append(Image.fromarray(frame[:, :, ::-1]).quantize(colors=128))

    def close(self) -> None:
        if self._cv is not None:
            self._cv.release()
        elif self._gif:
            self._gif[0].save(self.out, save_all=True, append_images=self._gif[1:], loop=0,
                              duration=round(1000 / self.fps))


class _Camera:
    """Renders composed frames of a body: the scene, the eye inset, a caption."""

    def __init__(self, body, size: tuple[int, int]):
        self.body, self.size = body, size
        self.caption, self.colour = "", TEXT
        self.scale = max(1, size[0] // 4 // SMALL_WIDTH)  # the inset: a quarter of the width

    def frame(self) -> np.ndarray:
        w, h = self.size
        img = np.ascontiguousarray(self.body.render_scene(width=w, height=h)[:, :, ::-1])
        eye = self.body.render_eye(width=SMALL_WIDTH, height=SMALL_HEIGHT)
        seen = find_ball(eye)
        k = self.scale
        inset = cv2.resize(np.ascontiguousarray(eye[:, :, ::-1]), (SMALL_WIDTH * k, SMALL_HEIGHT * k),
                           interpolation=cv2.INTER_NEAREST)
        if seen is not None:
            centre = (int((seen.x + 0.5) * k), int((seen.y + 0.5) * k))
            cv2.drawMarker(inset, centre, (255, 255, 0), cv2.MARKER_CROSS, 4 * k, max(1, k // 2))
        y0, x0 = 10, 10
        ih, iw = inset.shape[:2]
        if y0 + ih + 2 <= h and x0 + iw + 2 <= w:
            cv2.rectangle(img, (x0 - 2, y0 - 2), (x0 + iw + 1, y0 + ih + 1), TEXT, 2)
            img[y0:y0 + ih, x0:x0 + iw] = inset
            _text(img, "right eye 80x60", (x0, y0 + ih + 16), TEXT, small=True)
        _text(img, self.caption, (10, h - 14), self.colour)
        return img


def _text(img, text: str, origin, colour, *, small: bool = False) -> None:
    """``text`` on a dark band, readable on any background."""
    if not text:
        return
    scale = (0.45 if small else 0.6) * max(0.5, img.shape[1] / 640)
    (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
    x, y = origin
    band = img[max(0, y - th - 4):y + base + 2, max(0, x - 4):x + tw + 4]
    band[:] = (band * 0.35).astype(img.dtype)
    cv2.putText(img, text, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv2.LINE_AA)


def _clip(first: np.ndarray, moving: list, last: np.ndarray, total: int, fps: float) -> list:
    """``total`` frames: the first held, the moving ones (thinned to fit), the last held."""
    appear = min(round(APPEAR_S * fps), total // 4)
    room = max(0, total - appear - round(MIN_OUTCOME_S * fps))
    if len(moving) > room:
        moving = [moving[i] for i in np.linspace(0, len(moving) - 1, room).round().astype(int)]
    return [first] * appear + moving + [last] * (total - appear - len(moving))


def film(memory, out, *, reaches: int = 5, workspace: str | None = None, seed: int = 0,
         size: tuple[int, int] = (640, 480), fps: float = 30.0, seconds_per_reach: float = 4.0,
         tick: Callable[[int], None] | None = None) -> FilmResult:
    """Film ``reaches`` reach attempts of the memory's agent into ``out``.

    Args:
        memory: the memory file (read only; a running daemon goes on).
        out: .mp4, .avi or .gif.
        workspace: where the targets lie (default: the memory's scenario's).
        seed: seeds the targets.
        size: width, height of the video.
        fps: frames per second.
        seconds_per_reach: the length of each reach's clip.
        tick: called once per reach (a progress bar).

    Returns:
        What was written: ``frames`` = reaches x round(seconds_per_reach x fps).
    """
    out = Path(out)
    t0 = time.perf_counter()
    per_clip = max(1, round(seconds_per_reach * fps))
    errors = []
    with replica(memory) as agent:
        cam = _Camera(agent.body, size)
        targets = sample_arm_configs(np.random.default_rng(seed), reaches,
                                     workspace or agent.scenario.workspace)[1]
        writer = _Writer(out, size, fps)
        try:
            for i, target in enumerate(targets, 1):
                r, clip = _reach_clip(agent, cam, target, f"reach {i}/{reaches}", per_clip, fps)
                errors.append(r.error_cm)
                for frame in clip:
                    writer.write(frame)
                if tick:
                    tick(1)
        finally:
            writer.close()
    return FilmResult(writer.frames, time.perf_counter() - t0, out.stat().st_size,
                      int(np.sum(succeeded(errors))), tuple(errors))


def _reach_clip(agent, cam: _Camera, target, label: str, frames: int, fps: float):
    """One reach for a ball at ``target`` and its clip of ``frames`` frames."""
    body = agent.body
    every = max(1, round(SLOW_MOTION / fps / body.observe_interval_s))
    body.place_ball(target)
    cam.caption, cam.colour = f"{label}: a ball appears", TEXT
    first, moving, calls = cam.frame(), [], [0]

    def capture():
        calls[0] += 1
        if calls[0] % every == 0:
            moving.append(cam.frame())

    cam.caption = f"{label}: look, then reach"
    with body.observed(capture):
        trial = reach_trial(agent.world, agent.skills.reacher, target, truth=agent.body)
    r, hit = trial.reach, trial.success
    cam.caption = (f"{label}: {'hit' if hit else 'miss'}, the hand {r.error_cm:.1f} cm from the "
                   "ball" + ("" if r.seen else " (ball not seen)"))
    cam.colour = HIT if hit else MISS
    return r, _clip(first, moving, cam.frame(), frames, fps)


def scene_still(memory, out_png, *, seed: int = 0, size: tuple[int, int] = (640, 480)) -> Path:
    """The first frame of :func:`film` (NICO at the table, the first ball in view) as a PNG."""
    out_png = Path(out_png)
    with replica(memory) as agent:
        target = sample_arm_configs(np.random.default_rng(seed), 1, agent.scenario.workspace)[1][0]
        agent.body.place_ball(target)
        cam = _Camera(agent.body, size)
        cam.caption = "reach 1: a ball appears"
        cv2.imwrite(str(out_png), cam.frame())
    return out_png
