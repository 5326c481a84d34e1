"""One BLAS kernel family on every x86-64 machine that runs it, chosen before numpy loads."""

import os
import platform
import subprocess
import sys

import pytest

from nico_life.numerics import PINNED_CORETYPE, cpu_flags, numerics_platform, pin_blas

X86 = platform.machine().lower() in ("x86_64", "amd64")


@pytest.mark.skipif(not X86, reason="the pin is for x86-64 CPUs")
def test_the_pin_asks_for_one_kernel_family_where_the_cpu_runs_it():
    env: dict[str, str] = {}
    assert pin_blas(environ=env, flags=frozenset({"sse2", "avx", "avx2", "fma"})) == PINNED_CORETYPE
    assert env == {"OPENBLAS_CORETYPE": PINNED_CORETYPE}
    old: dict[str, str] = {}
    assert pin_blas(environ=old, flags=frozenset({"sse2", "avx"})) is None and old == {}, \
        "a CPU without AVX2 would die on Haswell kernels: left to OpenBLAS"
    mine = {"OPENBLAS_CORETYPE": "Zen"}
    assert pin_blas(environ=mine, flags=frozenset({"avx2", "fma"})) == "Zen", "a user's choice stands"


def test_cpu_flags_of_a_file(tmp_path):
    f = tmp_path / "cpuinfo"
    f.write_text("processor\t: 0\nflags\t\t: fpu sse2 avx2 fma\n\nprocessor\t: 1\nflags\t: fpu\n")
    assert cpu_flags(f) == {"fpu", "sse2", "avx2", "fma"}
    assert cpu_flags(tmp_path / "none") == frozenset()


def test_importing_nico_life_first_pins_the_kernels_for_the_whole_process():
    code = ("import os, nico_life, numpy; from nico_life.numerics import numerics_platform; "
            "print(os.environ.get('OPENBLAS_CORETYPE'), '|', numerics_platform())")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    pinned, line = out.split(" | ")
    if X86 and {"avx2", "fma"} <= cpu_flags():
        assert pinned == PINNED_CORETYPE and f"blas={PINNED_CORETYPE}" in line
    late = ("import numpy, nico_life; from nico_life.numerics import numerics_platform; "
            "print(numerics_platform())")
    after = subprocess.run([sys.executable, "-c", late], env=env, capture_output=True, text=True,
                           check=True).stdout.strip()
    assert "blas=auto" in after, "numpy loaded first: the variable came too late to count"
    assert numerics_platform().startswith(platform.machine().lower())
