"""Rerun recordings (issue 41): how long a 1500-step memory with snapshots takes to record, and
what streaming a running daemon costs its steps.

Run:  python benchmarks/bench_rerun.py [--memory life.db] [--repeats 3] [--live-steps 200]

1. A 1500-step life at the quickstart's sizes (a lock at step 500, repaired at 1000, a snapshot
   every 100 steps, 15 kept), made once into ``--memory`` (kept for the next run), then recorded
   ``--repeats`` times (``nico_life.recording.record``, five reaches as ``nico-life rerun``
   makes): the median seconds and the file's size. Goal: under a minute on 2 cores.
2. The same scenario's first ``--live-steps`` steps run plain and streamed into an .rrd file
   (``run --rerun-to``), the two alternating ``--repeats`` times each (which goes first alternates
   too): the steps per second of
   each (wall time from the first step's end to the last's, checkpoints and the stream's own
   work included; the bootstrap left out) and their ratio, and the share of a streamed step spent
   in the recording's own calls (Rerun's thread that encodes and writes aside), and the process's
   CPU seconds a step of each (every thread, Rerun's included: less swayed by a shared machine
   than the wall clock). Goal: streamed >= 0.9x plain.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nico_life.agent import Agent  # noqa: E402
from nico_life.recording import LiveRecording, record  # noqa: E402
from nico_life.recording.sdk import open_stream  # noqa: E402
from nico_life.scenario import parse_scenario  # noqa: E402
from nico_life.store import MemoryStore  # noqa: E402

LIFE = """\
name: rerun-life
seed: 1
steps: 1500
checkpoint_every: 10
snapshots: {every: 100, keep: 15}
workspace: table
bootstrap: {gaze_iterations: 150, arm_iterations: 150, eye_hand_iterations: 150, epochs: 10}
schedule:
  babble: {gaze: 1, arm: 3, eye_hand: 1}
  replay_epochs: 1
  reach_attempts: 5
probe: {every: 50, targets: 50}
events:
  - at: 500
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
  - at: 1000
    unlock_joint: {joint: r_shoulder_z}
"""


def live(sc, db: Path, *, stream_to: Path | None) -> tuple[float, float, float]:
    """Run ``sc`` into ``db`` (streamed into ``stream_to`` when given): (steps per second, the
    seconds a step spent in the recording's own calls: after each step and each checkpoint, the
    process's CPU seconds a step: every thread, Rerun's included)."""
    ends: list[float] = []
    cpu: list[float] = []
    spent = [0.0]

    def timed(f):
        def call(*args):
            t = time.perf_counter()
            f(*args)
            spent[0] += time.perf_counter() - t
        return call

    with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        try:
            if stream_to is None:
                agent.live(sc.steps, on_step=lambda s: (ends.append(time.perf_counter()),
                                                        cpu.append(time.process_time())))
            else:
                with LiveRecording(agent, open_stream(name=db.name, to=stream_to)) as rec:
                    agent.checkpoint_listeners[:] = [timed(f) for f in agent.checkpoint_listeners]
                    on_step = timed(rec.on_step)
                    agent.live(sc.steps, on_step=lambda s: (on_step(s),
                                                            ends.append(time.perf_counter()),
                                                            cpu.append(time.process_time())))
                    agent.checkpoint_listeners[:] = [rec.log_maps]  # for its close
        finally:
            agent.close()
    return ((len(ends) - 1) / (ends[-1] - ends[0]), spent[0] / len(ends),
            (cpu[-1] - cpu[0]) / (len(cpu) - 1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--memory", type=Path, default=Path("rerun_life.db"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--live-steps", type=int, default=200)
    args = ap.parse_args()
    sc = parse_scenario(LIFE)
    if not args.memory.exists():
        t = time.perf_counter()
        live(sc, args.memory, stream_to=None)
        print(f"made {args.memory}: 1500 steps in {time.perf_counter() - t:.0f} s")
    snaps = sorted((args.memory.parent / (args.memory.name + ".snapshots")).glob("step-*.sqlite"))
    print(f"{args.memory}: {len(snaps)} snapshots")
    with tempfile.TemporaryDirectory() as tmp:
        seconds, size = [], 0
        for i in range(args.repeats):
            result = record(args.memory, Path(tmp) / f"life{i}.rrd", reaches=5)
            seconds.append(result.seconds)
            size = result.bytes
            print(f"recording {i + 1}: {result.seconds:.1f} s, {size / 1e6:.1f} MB, maps at "
                  f"{len(result.map_steps)} steps, {result.metric_rows} metric values, "
                  f"{result.frames} frames")
        print(f"recording: median {statistics.median(seconds):.1f} s ({size / 1e6:.1f} MB)")
        n = args.live_steps  # the events at the same shares of the run
        short = parse_scenario(LIFE.replace("steps: 1500", f"steps: {n}").replace(
            "at: 500", f"at: {n // 3}").replace("at: 1000", f"at: {2 * n // 3}"))
        plain, streamed, own, cpu = [], [], [], []
        for i in range(args.repeats):
            runs = {}
            for kind in ("plain", "streamed")[::1 if i % 2 == 0 else -1]:  # ABBA: no order bias
                runs[kind] = live(short, Path(tmp) / f"{kind}{i}.db", stream_to=None if
                                  kind == "plain" else Path(tmp) / f"{kind}{i}.rrd")
            (rate, _, plain_cpu), (streamed_rate, seconds, streamed_cpu) = \
                runs["plain"], runs["streamed"]
            plain.append(rate)
            streamed.append(streamed_rate)
            own.append(seconds * rate)  # the share of a step
            cpu.append(streamed_cpu / plain_cpu)
            print(f"live {i + 1}: plain {plain[-1]:.2f} steps/s, streamed {streamed[-1]:.2f} "
                  f"steps/s ({streamed[-1] / plain[-1]:.3f}x); the recording's own calls "
                  f"{1e3 * seconds:.1f} ms a step ({100 * own[-1]:.1f} % of it); CPU a step "
                  f"{1e3 * plain_cpu:.0f} ms plain, {1e3 * streamed_cpu:.0f} ms streamed "
                  f"({cpu[-1]:.3f}x)")
        ratios = [s / p for s, p in zip(streamed, plain)]
        print(f"live: plain median {statistics.median(plain):.2f} steps/s, streamed "
              f"{statistics.median(streamed):.2f}; ratio median {statistics.median(ratios):.3f}x; "
              f"the recording's own calls {100 * statistics.median(own):.1f} % of a step; CPU a "
              f"step streamed/plain median {statistics.median(cpu):.3f}x")


if __name__ == "__main__":
    main()
