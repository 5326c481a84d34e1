"""Digests pinned per numerics platform: a seed gives one memory on one platform.

A pinned digest says that a change did not move what a seeded run learns. Its last bits belong to
the platform (the CPU's level, the BLAS kernels, numpy's and MuJoCo's versions; nico_life/numerics.py
pins what it can), so each digest is pinned with the platform it was measured on, and the CPU's
model name besides. Elsewhere the
test skips and prints the digest it got, for pinning that platform too; the tests that a resumed or
replayed run equals the uninterrupted one run everywhere.
"""

import platform

import pytest

from nico_life.numerics import numerics_platform


def _cpu_model() -> str:
    """The CPU's model name (Linux), so that a pin is checked only on the CPU it was made on:
    the numerics line names what we know moves the last bits; the model is caution."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


PLATFORM = f"{numerics_platform()} cpu={_cpu_model()}"


def assert_pinned(digest: str, pins: dict[str, str], *, what: str) -> None:
    """Assert ``digest`` is the one pinned for this platform; skip on a platform with no pin.

    Args:
        digest: what this run gave.
        pins: platform line -> digest.
        what: the memory, for the skip's message.
    """
    here = PLATFORM
    if here not in pins:
        pytest.skip(f"{what}: pinned on {sorted(pins)}; this platform is {here!r} and gave "
                    f"{digest} (add it to the pins after checking the change moves nothing)")
    assert digest == pins[here], f"{what} moved on {here}"
