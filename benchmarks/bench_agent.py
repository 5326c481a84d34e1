"""The lifelong agent's speed: steps per second and where the time goes.

Run:  python benchmarks/bench_agent.py [--steps 100] [--watch SECONDS] [--probe-every N]
                                       [--method local|paper|stereo|maps|maps-stereo]
                                       [--sensing senses|schema|simulator]
                                       [--workspace table|free] [--experience-capacity N]
                                       [--reality ideal|nico|FILE]
      python benchmarks/bench_agent.py --against DIR [--runs 3] [--baseline-method M] [...]
``--against DIR`` times the code in DIR (e.g. an older commit checked out there) and this code,
alternately, ``--runs`` times each, each run a fresh process, and prints both medians and their
ratio: a comparison in one run on one machine.
A real agent (small bootstrap, the typical schedule: babble 2/5/2, 5 reach attempts, replay 1,
checkpoint every 25) runs ``--steps`` steps; rendering, physics, learning (GWR and Hebbian),
readouts and checkpointing are timed by wrapping the functions that do them. ``--watch S`` runs
``nico-life watch`` on the memory (a look every S seconds) while the steps run, to measure what
watching costs the writer.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

# the environment as the user gave it: importing nico_life sets rendering defaults (newer code
# LP_NUM_THREADS=0), and each run of --against starts from this, as it would alone
ENV_AT_START = dict(os.environ)

from nico_life.agent import Agent  # noqa: E402 (after the environment is recorded)
from nico_life.body.nico_body import NicoBody
from nico_life.gwr import GWR
from nico_life.hebbian import Association
from nico_life.scenario import parse_scenario
try:
    from nico_life.skills.tools import local_fits as readout
except ImportError:  # code from before skills/tools/, timed by --against in the same run
    from nico_life.skills import readout
from nico_life.store import MemoryStore

SPENT: dict[str, float] = defaultdict(float)
CALLS: dict[str, int] = defaultdict(int)  # work counts: machine-independent, unlike the times


def timed(owner, name: str, bucket: str) -> None:
    fn = getattr(owner, name)

    def wrapper(*args, **kw):
        t = time.perf_counter()
        try:
            return fn(*args, **kw)
        finally:
            SPENT[bucket] += time.perf_counter() - t
            CALLS[bucket] += 1

    setattr(owner, name, wrapper)


def _cpu_seconds(pid: int) -> float:
    """User + system CPU seconds a process has used so far (Linux /proc)."""
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Watcher:
    """``nico-life watch`` on a memory, in a process of its own, and the CPU it uses."""

    def __init__(self, path: Path, every: float):
        self.proc = subprocess.Popen([sys.executable, "-m", "nico_life", "watch", str(path),
                                      "--every", str(every)], stdout=subprocess.DEVNULL)
        self.started = time.perf_counter()
        self.mark: tuple[float, float] | None = None  # (CPU, time) once it has started up

    def poll(self) -> None:
        if self.mark is None and time.perf_counter() - self.started > 3.0:
            self.mark = (_cpu_seconds(self.proc.pid), time.perf_counter())

    def stop(self) -> tuple[float, float]:
        """(CPU seconds in all, share of one core once started)."""
        cpu = _cpu_seconds(self.proc.pid)
        steady = (cpu - self.mark[0]) / (time.perf_counter() - self.mark[1]) if self.mark else 0.0
        self.proc.terminate()
        self.proc.wait()
        return cpu, steady


def _world(method: str, sensing: str | None) -> str:
    """The paper's world for a readout NICO's world does not offer, with the senses unless a
    sensing is asked for (what such a scenario meant before worlds); code from before worlds:
    nothing."""
    try:
        from nico_life.skills.tools.readouts import READOUTS
    except ImportError:  # code from before skills/tools/
        return ""
    if not getattr(READOUTS[method], "unfit_for_nico", ""):  # fit, or code from before worlds
        return ""
    return "world: paper\n" + ("sensing: senses\n" if sensing is None else "")


def run(steps: int, watch: float | None, probe_every: int | None, *, method: str = "local",
        workspace: str = "table", capacity: int | None = None,
        sensing: str | None = None, reality: str | None = None
        ) -> tuple[float, list, int, tuple | None]:
    """The agent's steps (after a small bootstrap): total time, step times, frames, watch CPU."""
    probe = "" if probe_every is None else f"probe: {{every: {probe_every}}}\n"
    if capacity is not None:  # only when asked for: older code parses the scenario too
        probe += f"experience_capacity: {capacity}\n"
    if sensing is not None:  # likewise (code from before it: the simulator's hand)
        probe += f"sensing: {sensing}\n"
    if reality is not None:  # likewise (code from before it: the ideal body)
        probe += f"reality: {reality}\n"
    # the method always (a scenario without one now reads maps-stereo), the workspace when asked
    # for: code from before it parses the scenario too
    options = f"method: {method}\n" + ("" if workspace == "table" else f"workspace: {workspace}\n")
    options += _world(method, sensing)
    sc = parse_scenario(f"""name: bench
seed: 2
{options}
steps: {steps}
checkpoint_every: 25
bootstrap: {{gaze_iterations: 300, arm_iterations: 300, eye_hand_iterations: 300, epochs: 10}}
schedule: {{babble: {{gaze: 2, arm: 5, eye_hand: 2}}, replay_epochs: 1, reach_attempts: 5}}
{probe}""")
    with tempfile.TemporaryDirectory() as d, \
            MemoryStore.create(Path(d) / "bench.db", scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        agent.bootstrap()
        watcher = None if watch is None else Watcher(store.path, watch)
        SPENT.clear()
        CALLS.clear()
        per_step = []
        t0 = time.perf_counter()
        while agent.step < steps:
            t = time.perf_counter()
            agent.run_step()
            per_step.append(time.perf_counter() - t)
            if watcher is not None:
                watcher.poll()
        total = time.perf_counter() - t0
        cpu = watcher.stop() if watcher is not None else None
        frames = agent.eye.frames
        agent.close()
    return total, per_step, frames, cpu


def against(folder: Path, runs: int, argv: list[str], baseline_argv: list[str]) -> None:
    """This benchmark on the code in ``folder`` (with ``baseline_argv``) and on this code (with
    ``argv``), alternately, ``runs`` times."""
    here = Path(__file__).resolve().parent.parent
    rates: dict[str, list[float]] = {"baseline": [], "this code": []}
    for r in range(runs):
        for label, root, args in (("baseline", folder, baseline_argv), ("this code", here, argv)):
            env = dict(ENV_AT_START, PYTHONPATH=str(root))
            out = subprocess.run([sys.executable, __file__, *args], env=env, capture_output=True,
                                 text=True, check=True).stdout
            line = next(l for l in out.splitlines() if "steps/s" in l)
            rates[label].append(float(line.split(" steps/s")[0].rsplit(" ", 1)[1]))
            print(f"run {r + 1}, {label} ({root}): {line}", flush=True)
    base, new = (float(np.median(v)) for v in rates.values())
    print(f"median steps/s: baseline {base:.2f}, this code {new:.2f}; ratio {new / base:.2f}x "
          f"(per run: {', '.join(f'{n / b:.2f}' for b, n in zip(*rates.values()))})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--watch", type=float, default=None, help="run `nico-life watch --every S`")
    ap.add_argument("--probe-every", type=int, default=None,
                    help="the probe's interval (default: the scenario default, 100; 0: none)")
    ap.add_argument("--method", default="local", help="the readout (stereo: two eyes)")
    ap.add_argument("--workspace", default="table")
    ap.add_argument("--experience-capacity", type=int, default=None,
                    help="rows each skill remembers (default: the scenario's; 0 with --method maps)")
    ap.add_argument("--sensing", default=None,
                    help="what the learner knows of its hand (senses, schema, simulator; default: "
                         "the scenario's, senses; with --against, this code's only)")
    ap.add_argument("--baseline-sensing", default=None,
                    help="the baseline's, with --against (default: none given: code from before "
                         "sensing reports the simulator's hand)")
    ap.add_argument("--baseline-capacity", type=int, default=None,
                    help="the baseline's, with --against (default: the scenario's)")
    ap.add_argument("--reality", default=None,
                    help="how the body differs from its URDF (ideal, nico, a file; default: the "
                         "scenario's)")
    ap.add_argument("--against", type=Path, default=None,
                    help="a folder with other code to time against this (see above)")
    ap.add_argument("--runs", type=int, default=3, help="runs of each, with --against")
    ap.add_argument("--baseline-method", default=None,
                    help="the baseline's readout, with --against (default: --method; code from "
                         "before the second eye has no stereo)")
    args = ap.parse_args()
    if args.against is not None:
        argv = ["--steps", str(args.steps), "--workspace", args.workspace]
        for flag, value in (("--probe-every", args.probe_every), ("--watch", args.watch)):
            if value is not None:
                argv += [flag, str(value)]
        mine, base = ["--method", args.method], ["--method", args.baseline_method or args.method]
        if args.experience_capacity is not None:
            mine += ["--experience-capacity", str(args.experience_capacity)]
        if args.baseline_capacity is not None:
            base += ["--experience-capacity", str(args.baseline_capacity)]
        if args.sensing is not None:
            mine += ["--sensing", args.sensing]
        if args.baseline_sensing is not None:
            base += ["--sensing", args.baseline_sensing]
        against(args.against, args.runs, argv + mine, argv + base)
        return
    timed(NicoBody, "render_eye", "rendering")
    if hasattr(NicoBody, "_settle"):  # code from before the moves ran as generators
        timed(NicoBody, "_settle", "physics")
    else:  # a move's physics steps (its generator runs them between the skills' work)
        import mujoco
        timed(mujoco, "mj_step", "physics")
    for owner, name in ((GWR, "fit"), (GWR, "partial_fit"), (Association, "learn")):
        timed(owner, name, "learning")
    timed(readout.Blend, "__call__", "readout")
    timed(readout.LocalInverse, "__call__", "readout")
    try:  # the maps readouts' answers (code from before them has none)
        from nico_life.skills.tools import model_fits
        timed(model_fits.ModelMapping, "__call__", "readout")
        timed(model_fits.ModelInverse, "__call__", "readout")
        from nico_life.neuron_models import NeuronModels
        timed(NeuronModels, "learn", "learning")
    except ImportError:
        pass
    timed(MemoryStore, "checkpoint", "checkpointing")
    try:  # the probe (held-out targets, every 100 steps by default) spans the buckets above
        from nico_life.agent.probe import Probe
        timed(Probe, "run", "probe")
    except ImportError:  # code from before the probe, for a comparison in the same run
        pass
    total, per_step, frames, cpu = run(args.steps, args.watch, args.probe_every,
                                       method=args.method, workspace=args.workspace,
                                       capacity=args.experience_capacity, sensing=args.sensing,
                                       reality=args.reality)
    watching = "" if args.watch is None else f", watched every {args.watch:g} s"
    sensed = ("" if args.sensing is None else f", sensing {args.sensing}") + \
        ("" if args.reality is None else f", reality {args.reality}")
    print(f"{args.method}, {args.workspace}{sensed}: {args.steps} steps{watching} in {total:.1f} s: "
          f"{args.steps / total:.2f} steps/s (median step {1e3 * np.median(per_step):.0f} ms)")
    # nested calls (a GWR fit inside a readout refresh) do not happen: the buckets are disjoint
    other = total - sum(v for k, v in SPENT.items() if k != "probe")
    for bucket in ("rendering", "physics", "learning", "readout", "checkpointing"):
        print(f"  {bucket:14s} {100 * SPENT[bucket] / total:5.1f} %  ({SPENT[bucket]:.1f} s)")
    print(f"  {'other':14s} {100 * other / total:5.1f} %  (target sampling, vision, bookkeeping)")
    print(f"  frames rendered: {frames} in all (bootstrap included)")
    print(f"  per step: {CALLS['rendering'] / args.steps:.1f} renders, {CALLS['physics'] / args.steps:.1f} "
          f"physics calls, {CALLS['readout'] / args.steps:.1f} readouts (probes included)")
    if SPENT.get("probe"):
        print(f"  of all that, the probe: {100 * SPENT['probe'] / total:.1f} %  "
              f"({SPENT['probe']:.1f} s; its bootstrap probe not counted)")
    if cpu is not None:
        print(f"  watch used {cpu[0]:.2f} s of CPU in all ({100 * cpu[0] / total:.1f} % of one core, "
              f"its start-up included); once started {100 * cpu[1]:.2f} % of one core")


if __name__ == "__main__":
    main()
