"""Where a sweep's runs execute: worker processes on this machine, or Ray tasks on a cluster.

Both give ``concurrent.futures.Future`` objects (a Ray ``ObjectRef`` becomes one with
``.future()``), so the driver that schedules, retries and stops runs is one and the same.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Callable

__all__ = ["LocalPool", "RayPool", "RayMissing", "open_pool"]

RAY_HINT = "install it with `pip install 'nico-life[ray]'` (or `pip install ray`)"


class RayMissing(Exception):
    """``--ray`` without Ray installed."""


def _die_with_parent() -> None:
    """A worker whose driver was killed stops too (Linux): its run resumes from the last
    checkpoint when the sweep is run again, instead of running on unseen and holding the lock."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


# One thread a worker: the pool is the parallelism. Left alone, each worker's software renderer
# (Mesa llvmpipe), numba's parallel BMU search and BLAS would each start a thread per core, and
# two workers on two cores would spend their time contending (measured: --jobs 2 no faster).
WORKER_ENV = {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "LP_NUM_THREADS": "0",
              "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1"}


def _worker_env() -> None:
    """Before the worker imports the simulator or the kernel (it imports them per task)."""
    os.environ.update(WORKER_ENV)


def _worker_init() -> None:
    # Ctrl-C goes to the whole terminal group: the driver asks workers to stop between steps
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_env()
    _die_with_parent()


class LocalPool:
    """``jobs`` worker processes (spawned: no inherited GL contexts or threads)."""

    kind = "local"

    def __init__(self, jobs: int):
        self.jobs = jobs
        self._executor = self._new()

    def _new(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self.jobs, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_worker_init)

    def submit(self, fn: Callable, *args) -> Future:
        return self._executor.submit(fn, *args)

    def restart(self) -> None:
        """After a worker died (the executor is broken): a fresh set of workers."""
        self._executor.shutdown(wait=False, cancel_futures=True)
        self._executor = self._new()

    def close(self) -> None:
        self._executor.shutdown(wait=True, cancel_futures=True)


class RayPool:
    """Ray tasks of one CPU each, retried by Ray when a worker dies.

    Args:
        address: None starts a local Ray instance with ``jobs`` CPUs; ``auto`` or an address
            joins a running cluster.
    """

    kind = "ray"

    def __init__(self, jobs: int, address: str | None):
        try:
            import ray
        except ImportError:
            raise RayMissing(f"--ray needs Ray; {RAY_HINT}") from None
        self._ray = ray
        env = {"env_vars": dict(WORKER_ENV)}
        if address is None:
            ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False,
                     runtime_env=env, configure_logging=False)
        else:
            ray.init(address=address, log_to_driver=False, runtime_env=env,
                     configure_logging=False)
        self.jobs = int(ray.cluster_resources().get("CPU", jobs))
        self._remote: dict[Callable, object] = {}

    def submit(self, fn: Callable, *args) -> Future:
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(num_cpus=1, max_retries=3)(_in_ray(fn))
        return remote.remote(*args).future()

    def restart(self) -> None:  # Ray restarts dead workers itself
        pass

    def close(self) -> None:
        self._ray.shutdown()


def _in_ray(fn: Callable) -> Callable:
    def task(*args):
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ray's own workers outlive no driver
        _worker_env()
        return fn(*args)
    task.__name__ = task.__qualname__ = fn.__name__
    return task


def open_pool(jobs: int, *, ray: bool = False, address: str | None = None):
    """The pool a sweep (or an evaluation) runs on."""
    return RayPool(jobs, address) if ray else LocalPool(jobs)
