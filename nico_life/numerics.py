"""Seeded runs that agree from one machine to the next: the BLAS kernels pinned before numpy loads.

OpenBLAS (numpy's and scipy's, which numba's ``np.linalg`` calls) picks its matrix kernels for the
CPU it finds, and kernels for different cores round differently in the last bit. A GWR map decides
to grow on a threshold, so one bit is enough for two machines to learn different maps from one
seed: on one machine, the tiny test scenario's digest moved with ``OPENBLAS_CORETYPE`` (Haswell and
Zen gave one memory, Sandybridge and Prescott two others). Pinning one kernel family on every
x86-64 CPU that can run it makes a seed mean the same run on a laptop, a CI runner and a Ray
cluster's nodes. Our matrices are at most a few hundred rows: the kernel choice costs nothing.

Only the standard library here: this runs before numpy is imported (``nico_life/__init__``).
"""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

# the kernel family every x86-64 CPU with AVX2 and FMA runs (Intel since 2013, AMD since 2015)
PINNED_CORETYPE = "Haswell"
_NEEDS = {"avx2", "fma"}
# x86-64 micro-architecture levels by the flags that define them (v2 below is the baseline)
_V3 = {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "movbe"}
_V4 = {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"}


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> frozenset[str]:
    """The first CPU's feature flags as Linux reports them (empty where there is no /proc).

    Args:
        cpuinfo: the file to read.

    Returns:
        The flags, lower case.
    """
    try:
        with open(cpuinfo, encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return frozenset(line.split(":", 1)[1].split())
    except OSError:
        pass
    return frozenset()


def pin_blas(*, environ=os.environ, flags: frozenset[str] | None = None) -> str | None:
    """Ask OpenBLAS for :data:`PINNED_CORETYPE` where the CPU runs it and nobody chose already.

    Effective only before numpy (or scipy) is first imported: OpenBLAS reads the variable when it
    loads. A user's own ``OPENBLAS_CORETYPE`` stands.

    Args:
        environ: the environment to set it in.
        flags: the CPU's flags (read from /proc/cpuinfo when not given).

    Returns:
        The core type OpenBLAS will use if it is known, else None (another CPU: left alone).
    """
    if "OPENBLAS_CORETYPE" in environ:
        return environ["OPENBLAS_CORETYPE"]
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return None
    if not _NEEDS <= (cpu_flags() if flags is None else flags):
        return None
    environ["OPENBLAS_CORETYPE"] = PINNED_CORETYPE
    return PINNED_CORETYPE


def numerics_platform() -> str:
    """What decides a seeded run's last bits here, in one line: the CPU's level, the BLAS kernels,
    and the versions of the libraries that compute (for a digest pinned on one platform).

    Returns:
        e.g. ``"x86_64-v3 blas=Haswell numpy=2.4 mujoco=4.1"``.
    """
    from importlib.metadata import version  # not imported: mujoco reads MUJOCO_GL on import

    machine = platform.machine().lower()
    level = ""
    if machine in ("x86_64", "amd64"):
        flags = cpu_flags()
        level = "-v4" if _V4 <= flags else "-v3" if _V3 <= flags else "-v2"
    # the variable counts only if it was there when numpy loaded OpenBLAS
    blas = os.environ.get("OPENBLAS_CORETYPE", "auto") if _SET_BEFORE_NUMPY else "auto"
    return (f"{machine}{level} blas={blas} numpy={_minor(version('numpy'))} "
            f"mujoco={_minor(version('mujoco'))}")


def _minor(version: str) -> str:
    return ".".join(version.split(".")[:2])


# this module is imported by nico_life/__init__ before anything that loads numpy
_SET_BEFORE_NUMPY = "numpy" not in sys.modules
