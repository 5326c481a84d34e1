"""What snapshots cost and what forks save: a sweep of 4 lock steps from a shared fork point
against the same sweep from scratch, and the writer's time for one snapshot of a 1500-step memory.

Run:  python benchmarks/bench_lifeline.py [--jobs 2] [--snapshots 7] [--out DIR]

The sweep: ``scenarios/shoulder_lock.yaml`` (1500 steps, seed 7) with its lock at step 600, 800,
1000 or 1200. From scratch every run bootstraps and lives steps 0-1500; forked, a parent lives
steps 0-500 once (the same scenario, stopped at 500) and each run is a fork of it at step 500
(``from:`` and ``step:`` in the sweep file). Both sweeps on ``--jobs`` workers, one after the
other on one machine. Then the snapshot: a writer reopens a finished 1500-step memory and takes
``--snapshots`` snapshots (the median), against the time its own steps 1000-1500 took (from its
checkpoint rows): the share of a 500-step interval that one snapshot costs the writer.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOCK_STEPS = [600, 800, 1000, 1200]
SWEEP = """\
name: lock-steps{suffix}
scenario: shoulder_lock.yaml
seeds: [7]
grid:
  events[0].at: {steps}
"""


def cli(*args) -> float:
    """Run ``nico-life ARGS``; return its wall time in seconds."""
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "nico_life", *map(str, args)], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - t


def snapshot_share(memory: Path, runs: int) -> tuple[float, float, float]:
    """(median ms of one snapshot, seconds of steps 1000-1500, MB) for a finished memory."""
    import sqlite3

    from nico_life.store import MemoryStore

    conn = sqlite3.connect(memory)
    walls = dict(conn.execute("SELECT step, wall_time FROM checkpoints").fetchall())
    conn.close()
    interval = walls[1500] - walls[1000]
    times = []
    with MemoryStore.open(memory) as st:
        for _ in range(runs):
            t = time.perf_counter()
            snap = st.take_snapshot(every=500, keep=5)
            times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times), interval, snap.size_bytes / 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--snapshots", type=int, default=7)
    ap.add_argument("--out", type=Path, default=None, help="keep the sweeps here")
    args = ap.parse_args()
    work = args.out or Path(tempfile.mkdtemp(prefix="bench-lifeline-"))
    work.mkdir(parents=True, exist_ok=True)
    scenario = (ROOT / "scenarios" / "shoulder_lock.yaml").read_text()
    (work / "shoulder_lock.yaml").write_text(scenario)
    # the parent: the same life without its lock (each run's lock comes after the fork point)
    (work / "parent.yaml").write_text(scenario.split("\nevents:")[0].replace("steps: 1500",
                                                                            "steps: 500") + "\n")
    steps = json.dumps(LOCK_STEPS)
    (work / "plain.yaml").write_text(SWEEP.format(suffix="", steps=steps))
    (work / "forked.yaml").write_text(SWEEP.format(suffix="-forked", steps=steps)
                                      + "from: parent.sqlite\nstep: 500\n")

    plain = cli("sweep", work / "plain.yaml", "--out", work / "plain", "--jobs", args.jobs,
                "--quiet")
    parent = cli("run", work / "parent.yaml", "--db", work / "parent.sqlite", "--quiet")
    forked = cli("sweep", work / "forked.yaml", "--out", work / "forked", "--jobs", args.jobs,
                 "--quiet")
    same = _digests(work / "plain") == _digests(work / "forked")
    print(f"sweep of {len(LOCK_STEPS)} lock steps {LOCK_STEPS}, 1500-step runs, --jobs {args.jobs}:")
    print(f"  from scratch        {plain:7.1f} s")
    print(f"  forked at step 500  {forked:7.1f} s  ({forked / plain:.2f}x)   the parent's 500 steps "
          f"{parent:.1f} s; with them {parent + forked:.1f} s ({(parent + forked) / plain:.2f}x)")
    print(f"  every run's digest equal forked and from scratch: {same}")
    ms, interval, mb = snapshot_share(work / "plain" / "at=600-seed7.sqlite", args.snapshots)
    print(f"snapshot of a 1500-step memory ({mb:.1f} MB): {ms:.1f} ms (median of "
          f"{args.snapshots}); steps 1000-1500 took {interval:.1f} s: "
          f"{100 * ms / 1e3 / interval:.2f} % of the interval")
    print(f"(files in {work})")


def _digests(folder: Path) -> dict[str, str]:
    from nico_life.store import stats

    return {p.name: stats(p)["digest"] for p in sorted(folder.glob("*.sqlite"))}


if __name__ == "__main__":
    main()
