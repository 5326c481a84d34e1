"""``nico-life doctor``: what a user on another machine needs to know when something fails.

Each check is one line (ok or FAIL, its name, what it found) and, when it fails, a line that says
how to fix it. The checks import what they test only when they run, so a broken install (no
rendering backend, a package missing) is reported, not raised.
"""

from __future__ import annotations

import os
import platform
import sys
import tempfile
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Callable, Iterator

__all__ = ["BACKEND_FIX", "Check", "checks", "run_checks"]

# (distribution, what it is for, required)
PACKAGES = (("mujoco", "physics and rendering", True), ("dm-control", "the MJCF model", True),
            ("numba", "the compiled kernels", True), ("numpy", "arrays", True),
            ("opencv-python-headless", "vision", True), ("ray", "sweeps on a cluster", False))
# what to do about a MUJOCO_GL that mujoco refuses (the CLI says it too, before any command)
BACKEND_FIX = ("set MUJOCO_GL to one of egl (headless: a GPU or Mesa's libEGL), osmesa "
               "(software) or glfw (a desktop session), or unset it (nico-life then uses egl)")
EYE_LOOKS = 20  # renders timed per eye


@dataclass(frozen=True)
class Check:
    """One check's outcome.

    Attributes:
        name: what was checked (``python``, ``mujoco``, ``render right eye``, ...).
        ok: whether it passed.
        detail: what it found.
        fix: what to do, when it failed.
    """

    name: str
    ok: bool
    detail: str
    fix: str = ""

    def lines(self) -> list[str]:
        head = f"{'ok  ' if self.ok else 'FAIL'}  {self.name:<18} {self.detail}"
        return [head] + ([f"      fix: {self.fix}"] if self.fix and not self.ok else [])


def _python() -> Iterator[Check]:
    ok = sys.version_info >= (3, 11)
    yield Check("python", ok, f"{platform.python_version()} ({sys.executable})",
                "nico-life needs Python 3.11 or newer")


def _packages() -> Iterator[Check]:
    for dist, job, required in PACKAGES:
        try:
            version = metadata.version(dist)
        except metadata.PackageNotFoundError:
            if required:
                yield Check(dist, False, f"not installed ({job})", f"pip install {dist}")
            else:
                yield Check(dist, True, f"not installed (optional: {job}; "
                            "pip install 'nico-life[ray]')")
            continue
        yield Check(dist, True, f"{version} ({job})")


def _cores() -> Iterator[Check]:
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    yield Check("cores", True, f"{usable} usable of {os.cpu_count()}; LP_NUM_THREADS="
                f"{os.environ.get('LP_NUM_THREADS', '(unset)')}")


def _numerics() -> Iterator[Check]:
    from nico_life.numerics import numerics_platform

    here = numerics_platform()
    if "blas=auto" in here and "x86_64" in here:
        yield Check("numerics", True, f"{here} (numpy loaded before nico_life: OpenBLAS chose its "
                    "own kernels, so a seed may learn other last bits than on other machines)")
        return
    yield Check("numerics", True, f"{here} (a seed gives one memory on every machine of this line)")


def _numba_cache() -> Iterator[Check]:
    folder = os.environ.get("NUMBA_CACHE_DIR")
    where = Path(folder) if folder else Path(__file__).resolve().parent / "__pycache__"
    try:
        where.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=where, prefix="doctor-"):
            pass
    except OSError as exc:
        yield Check("numba cache", False, f"{where} is not writable ({exc.strerror})",
                    "set NUMBA_CACHE_DIR to a writable folder (the kernels compile on every "
                    "start without it)")
        return
    t = time.perf_counter()
    from nico_life.body.kinematics import forward_cm

    forward_cm({"r_shoulder_z": 0.0})
    yield Check("numba cache", True, f"{where} writable; a kernel loaded in "
                f"{time.perf_counter() - t:.2f} s")


def _rendering() -> Iterator[Check]:
    asked = os.environ.get("MUJOCO_GL", "(unset)")
    try:
        import mujoco  # noqa: F401  (reads MUJOCO_GL when first imported)
        from nico_life.body.nico_body import gl_backend
    except (ImportError, RuntimeError) as exc:
        yield Check("rendering backend", False, f"MUJOCO_GL={asked}: {exc}", BACKEND_FIX)
        return
    backend = gl_backend()
    yield Check("rendering backend", True, f"MUJOCO_GL={asked}, mujoco {mujoco.__version__} "
                f"renders through {backend}")
    yield from _eyes()


def _eyes() -> Iterator[Check]:
    import numpy as np

    from nico_life.body import HEAD, NicoBody, RenderingUnavailable
    from nico_life.skills.tools.perception import Eye
    from nico_life.skills.tools.workspace import centring_head_angles, sample_arm_configs

    rng = np.random.default_rng(0)
    target = sample_arm_configs(rng, 1, "table")[1]
    head = centring_head_angles(target)[0][0]
    try:
        with NicoBody(seed=0) as body:
            body.place_ball(target[0])
            body.move_to(dict(zip(HEAD, head)))
            eye = Eye(body, rng=rng)
            for side in ("right", "left"):
                yield _look(eye, side)
    except RenderingUnavailable as exc:
        yield Check("render eyes", False, f"cannot render ({exc.cause})", exc.fix)


def _look(eye, side: str) -> Check:
    eye.look(eye=side)  # the first look makes the renderer
    seconds = []
    for _ in range(EYE_LOOKS):
        t = time.perf_counter()
        seen = eye.look(eye=side)
        seconds.append(time.perf_counter() - t)
    ms = 1e3 * sorted(seconds)[len(seconds) // 2]
    if seen is None:
        return Check(f"render {side} eye", False, f"{ms:.2f} ms a look, the ball not found",
                     "the image has no red ball: the renderer draws wrongly (try "
                     "MUJOCO_GL=osmesa) or the scene changed")
    return Check(f"render {side} eye", True, f"{ms:.2f} ms a look (80x60, median of "
                 f"{EYE_LOOKS}), ball at ({seen[0]:.1f}, {seen[1]:.1f}) px")


def checks() -> tuple[Callable[[], Iterator[Check]], ...]:
    """The checks, in the order they run."""
    return (_python, _packages, _cores, _numerics, _numba_cache, _rendering)


def run_checks() -> Iterator[Check]:
    """Every check's outcome; a check that raises is reported as failed, never raised."""
    for check in checks():
        try:
            yield from check()
        except Exception as exc:  # a doctor reports what breaks; it must not break itself
            yield Check(check.__name__.strip("_").replace("_", " "), False,
                        f"{type(exc).__name__}: {exc}".splitlines()[0],
                        "report this with the output of `nico-life doctor`")
