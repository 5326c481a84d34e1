"""Where a step's time goes: by phase, and by the top functions.

Run:  python benchmarks/bench_profile.py [--steps 40] [--method maps-stereo] [--sensing senses]
                                         [--scenario FILE] [--memory DB] [--top 15] [--seed 2]

Runs ``--steps`` steps of a life (by default the speed benchmark's agent of
``bench_agent.py``: a small bootstrap, babble 2/5/2, 5 reach attempts, replay 1, a checkpoint
every 25 and the probe every 100 steps; ``--scenario FILE`` runs that scenario instead) and
prints the share of the steps' time each phase took:

- physics: MuJoCo's steps, forward and kinematics passes (a move's settling);
- rendering: the eyes' images;
- vision: finding the ball in them (``nico_life.vision``);
- GWR: the maps' growth, fits and best-matching-unit queries (and their kernels);
- links: the Hebbian associations;
- neuron models: the maps' neuron models (fits and answers);
- readouts: the skills' answers from their fits (local, chain, model fits);
- replay: drawing remembered rows to replay (the learning it then does is GWR's and the rest's);
- store: the memory (metrics, checkpoints, snapshots);
- other: the skills' own Python (planning, practice, bookkeeping).

A phase's time is its own: a GWR fit inside the probe is GWR's, physics inside a reach is
physics'. Beside that, the probe's and the checkpoints' whole time (all phases inside them).
``--memory DB`` resumes a copy of that memory (made by ``nico-life run``) and profiles its next
``--steps`` steps: a life late in its age against the same life early. ``--top N`` runs the same
steps again under cProfile (its overhead would bend the phases) and prints the N functions with
the most time of their own.
"""

from __future__ import annotations

import argparse
import cProfile
import inspect
import io
import pstats
import sqlite3
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from nico_life.agent import Agent  # first: nico_life sets MUJOCO_GL before mujoco loads
from nico_life.agent.state import stored_scenario
from nico_life.scenario import load_scenario, parse_scenario
from nico_life.skills.tools.readouts import readout_named
from nico_life.store import MemoryStore

import mujoco  # noqa: E402 (after nico_life, above)

PHASES = ("physics", "rendering", "vision", "GWR", "links", "neuron models", "readouts",
          "replay", "store", "other")
WHOLE = ("probe", "checkpoint")  # spans reported whole, beside the phases


class PhaseClock:
    """Time charged to the innermost phase running (a stack of wrapped calls)."""

    def __init__(self) -> None:
        self.own: dict[str, float] = defaultdict(float)
        self.whole: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self.stack = ["other"]
        self.mark = time.perf_counter()

    def reset(self) -> None:
        self.own.clear()
        self.whole.clear()
        self.calls.clear()
        self.mark = time.perf_counter()

    def wrap(self, fn, phase: str):
        clock = self

        def wrapper(*args, **kw):
            now = time.perf_counter()
            clock.own[clock.stack[-1]] += now - clock.mark
            clock.mark = now
            clock.stack.append(phase)
            clock.calls[phase] += 1
            try:
                return fn(*args, **kw)
            finally:
                now = time.perf_counter()
                clock.own[clock.stack.pop()] += now - clock.mark
                clock.mark = now

        wrapper.__wrapped__ = fn
        return wrapper

    def span(self, fn, name: str):
        """Time ``fn`` whole (not a phase: its inner time stays with the phases)."""
        clock = self

        def wrapper(*args, **kw):
            t = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                clock.whole[name] += time.perf_counter() - t

        return wrapper


def _replace_everywhere(original, wrapper) -> None:
    """Put ``wrapper`` wherever a loaded nico_life module (or mujoco) holds ``original``: a
    module attribute imported by name is a reference of its own."""
    for name, module in list(sys.modules.items()):
        if module is None or not (name.startswith("nico_life") or name == "mujoco"):
            continue
        for attr, value in list(vars(module).items()):
            if value is original:
                setattr(module, attr, wrapper)


def _methods(cls) -> list[str]:
    return [n for n, v in vars(cls).items() if inspect.isfunction(v) and not n.startswith("__")]


def instrument(clock: PhaseClock) -> None:
    """Wrap what does each phase's work (classes' methods, modules' functions)."""
    import nico_life.vision as vision
    from nico_life.agent.probe import Probe
    from nico_life.gwr import GWR
    from nico_life.hebbian import Association
    from nico_life.neuron_models import NeuronModels
    from nico_life.body.nico_body import NicoBody
    from nico_life.skills.base import Skill
    from nico_life.skills.tools import chain_fits, local_fits, model_fits
    from nico_life.store import experience, memory

    for fn in ("mj_step", "mj_forward", "mj_kinematics"):
        original = getattr(mujoco, fn)
        _replace_everywhere(original, clock.wrap(original, "physics"))
    setattr(NicoBody, "_render", clock.wrap(NicoBody._render, "rendering"))
    for name, fn in list(vars(vision).items()):
        if inspect.isfunction(fn) and fn.__module__ == vision.__name__:
            _replace_everywhere(fn, clock.wrap(fn, "vision"))
    for cls, phase in ((GWR, "GWR"), (Association, "links"), (NeuronModels, "neuron models"),
                       (memory.MemoryStore, "store")):
        for name in _methods(cls):
            setattr(cls, name, clock.wrap(vars(cls)[name], phase))
    for module in (local_fits, chain_fits, model_fits):
        for cls in vars(module).values():
            if inspect.isclass(cls) and cls.__module__ == module.__name__ \
                    and "__call__" in vars(cls):
                cls.__call__ = clock.wrap(vars(cls)["__call__"], "readouts")
    for cls in [Skill, *Skill.__subclasses__()]:
        if "replay" in vars(cls):
            cls.replay = clock.wrap(vars(cls)["replay"], "replay")
    for cls in vars(experience).values():
        if inspect.isclass(cls) and cls.__module__ == experience.__name__ and "sample" in vars(cls):
            cls.sample = clock.wrap(vars(cls)["sample"], "replay")
    for kernel in ("gwr", "nearest", "neuron_models", "local_fit"):
        module = sys.modules.get(f"nico_life.kernels.{kernel}")
        phase = {"gwr": "GWR", "nearest": "GWR", "neuron_models": "neuron models",
                 "local_fit": "readouts"}[kernel]
        for name, fn in list(vars(module).items()) if module else ():
            if callable(fn) and getattr(fn, "__module__", "") == module.__name__ \
                    and not inspect.isclass(fn):
                _replace_everywhere(fn, clock.wrap(fn, phase))
    Probe.run = clock.span(Probe.run, "probe")
    memory.MemoryStore.checkpoint = clock.span(memory.MemoryStore.checkpoint, "checkpoint")


BENCH_SCENARIO = """name: profile
seed: {seed}
world: {world}
method: {method}
sensing: {sensing}
steps: 1000000
checkpoint_every: 25
bootstrap: {{gaze_iterations: 300, arm_iterations: 300, eye_hand_iterations: 300, epochs: 10}}
schedule: {{babble: {{gaze: 2, arm: 5, eye_hand: 2}}, replay_epochs: 1, reach_attempts: 5}}
"""


def open_life(args, folder: Path) -> tuple[Agent, MemoryStore]:
    """An agent ready to step: a fresh one bootstrapped, or a copy of ``--memory`` resumed."""
    if args.memory is not None:
        db = folder / "life.db"
        # SQLite's backup, not a file copy: a memory's last checkpoints may lie in its WAL file
        source, copy = sqlite3.connect(f"file:{args.memory}?mode=ro", uri=True), sqlite3.connect(db)
        source.backup(copy)
        source.close()
        copy.close()
        store = MemoryStore.open(db, writer=True)
        return Agent(stored_scenario(store), store), store
    sc = load_scenario(args.scenario) if args.scenario else parse_scenario(
        BENCH_SCENARIO.format(seed=args.seed, method=args.method, sensing=args.sensing,
                              # a readout NICO's world does not offer runs in the paper's
                              world="paper" if readout_named(args.method).unfit_for_nico
                              else "nico"))
    store = MemoryStore.create(folder / "life.db", scenario=sc.text, seed=sc.seed)
    agent = Agent(sc, store)
    agent.bootstrap()
    return agent, store


def steps(agent: Agent, n: int) -> float:
    t = time.perf_counter()
    stop = agent.step + n
    while agent.step < stop:
        agent.run_step()
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--method", default="maps-stereo")
    ap.add_argument("--sensing", default="senses")
    ap.add_argument("--scenario", type=Path, default=None)
    ap.add_argument("--memory", type=Path, default=None, help="resume a copy of this memory")
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--cprofile", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.cprofile:
        top_functions(args)
        return
    clock = PhaseClock()
    with tempfile.TemporaryDirectory() as d:
        agent, store = open_life(args, Path(d))
        start = agent.step
        what = f"{agent.scenario.method}, sensing {agent.scenario.sensing}"
        instrument(clock)
        clock.reset()
        total = steps(agent, args.steps)
        clock.own[clock.stack[-1]] += time.perf_counter() - clock.mark
        agent.close()
        store.close()
    print(f"{what}: steps {start}-{start + args.steps} in {total:.1f} s: "
          f"{args.steps / total:.2f} steps/s")
    for phase in PHASES:
        print(f"  {phase:14s} {100 * clock.own[phase] / total:5.1f} %  ({clock.own[phase]:6.1f} s"
              f", {clock.calls[phase] / args.steps:7.1f} calls a step)")
    for name in WHOLE:
        print(f"  the {name}s' whole time: {100 * clock.whole[name] / total:.1f} %")
    if args.top > 0:  # in a process of its own: the wrappers above would bend cProfile's times
        sys.stdout.flush()
        subprocess.run([sys.executable, __file__, *sys.argv[1:], "--cprofile"], check=True)


def top_functions(args) -> None:
    """The same steps under cProfile: the functions with the most time of their own."""
    with tempfile.TemporaryDirectory() as d:
        agent, store = open_life(args, Path(d))
        profile = cProfile.Profile()
        profile.enable()
        steps(agent, args.steps)
        profile.disable()
        agent.close()
        store.close()
    out = io.StringIO()
    pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(args.top)
    print(f"the top {args.top} functions by their own time (cProfile, the same steps again):")
    lines = out.getvalue().splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip().startswith("ncalls"))
    print("\n".join(l for l in lines[start:] if l.strip()))


if __name__ == "__main__":
    main()
