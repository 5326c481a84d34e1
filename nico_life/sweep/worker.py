"""What a worker process does: one run of a sweep (create or resume its memory and live until
its last step, or until the driver's stop file appears), or one repeat of an evaluation."""

from __future__ import annotations

import time
from pathlib import Path

__all__ = ["eval_repeat", "run_memory", "warm_up"]


def run_memory(job: dict) -> dict:
    """Run ``job`` = {"run_id", "path", "scenario", "stop_file"} to its end; say how it went.

    Returns:
        {"run_id", "status": "done" | "stopped" | "failed", "step", "steps_run", "seconds",
        "digest", "error"}.
    """
    from nico_life.agent import Agent, MemoryUnwritable
    from nico_life.agent.state import stored_scenario
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    path, stop_file = Path(job["path"]), Path(job["stop_file"])
    t0 = time.perf_counter()
    store = MemoryStore.open(path) if path.exists() else \
        MemoryStore.create(path, scenario=job["scenario"], seed=parse_scenario(job["scenario"]).seed)
    out = {"run_id": job["run_id"], "error": None}
    with store:
        sc = stored_scenario(store)
        agent = Agent(sc, store)
        start = agent.step if agent.bootstrapped else 0
        try:
            agent.live(sc.steps, should_stop=stop_file.exists)
            out["status"] = "done" if agent.step >= sc.steps else "stopped"
        except MemoryUnwritable as exc:
            out.update(status="failed", error=str(exc))
        finally:
            agent.close()
        out.update(step=agent.step, steps_run=agent.step - start, digest=agent.digest(),
                   seconds=time.perf_counter() - t0)
    return out


def eval_repeat(args: tuple) -> dict:
    """One repeat of ``nico-life eval``: (seed, protocol, stage, workspace, method)."""
    from nico_life.evaluation import run_repeat

    seed, protocol, stage, workspace, method = args
    return run_repeat(seed, protocol, stage=stage, workspace=workspace, method=method)


def warm_up() -> None:
    """Compile (or load from the cache) every GWR kernel once, in the driver, before workers
    start: workers compiling at once could write the cache concurrently."""
    import numpy as np

    from nico_life.gwr import GWR, GWRParams
    from nico_life.hebbian import Association

    rng = np.random.default_rng(0)
    a, b = GWR(3, GWRParams(0.5, 0.5, epochs=1), rng=rng), GWR(2, GWRParams(0.5, 0.5, epochs=1), rng=rng)
    X, Y = rng.uniform(0, 10, (200, 3)), rng.uniform(0, 10, (200, 2))
    a.fit(X)
    a.partial_fit(X[:5])
    b.fit(Y)
    Association(a, b).learn(X, Y)
    copy = GWR(3, a.params, rng=rng)
    copy.apply_changes(a.drain_changes())
    copy.bmu(X)
