"""Does an old life step as fast as a young one? Steps/s resumed from a young and an old memory of
one run, side by side.

Run:  python benchmarks/bench_age.py [--young 200] [--old 1500] [--steps 100] [--runs 3]
      python benchmarks/bench_age.py --memory-young Y.sqlite --memory-old O.sqlite

Without memories it runs ``scenarios/control.yaml`` (no events: what grows is the life, nothing
else) to step ``--old``, keeping its snapshot of step ``--young`` (``snapshots.every`` set to it),
so both memories are the same life at two ages. Each run copies a memory and resumes it for
``--steps`` steps in a fresh process (young and old alternately: a noisy machine slows both
alike); the figure is the median over ``--runs``. It also prints what has grown: rows, neurons,
links and the file.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def cli(*args) -> None:
    subprocess.run([sys.executable, "-m", "nico_life", *map(str, args)], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def steps_per_second(memory: Path, steps: int, work: Path) -> float:
    """Resume a copy of ``memory`` for ``steps`` steps; its steps/s between the first and the
    last checkpoint this resume wrote (the process's start and its kernels' loading left out)."""
    import sqlite3

    copy = work / f"run-{memory.stem}.sqlite"
    for p in work.glob(f"run-{memory.stem}.sqlite*"):
        shutil.rmtree(p) if p.is_dir() else p.unlink()
    shutil.copy(memory, copy)
    started = time.time()
    cli("resume", copy, "--steps", steps, "--quiet")
    conn = sqlite3.connect(copy)
    rows = conn.execute("SELECT step, wall_time FROM checkpoints WHERE wall_time >= ? "
                        "ORDER BY id", (started,)).fetchall()
    conn.close()
    (s0, t0), (s1, t1) = rows[0], rows[-1]
    return (s1 - s0) / (t1 - t0)


def grown(memory: Path) -> str:
    from nico_life.store import stats

    s = stats(memory)
    return (f"step {s['step']}: rows {sum(s['experience'].values())}, neurons "
            f"{sum(m['neurons'] for m in s['maps'].values())}, links "
            f"{sum(a['links'] for a in s['associations'].values())}, "
            f"{s['file_bytes'] / 1e6:.1f} MB")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--young", type=int, default=200)
    ap.add_argument("--old", type=int, default=1500)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--memory-young", type=Path, default=None)
    ap.add_argument("--memory-old", type=Path, default=None)
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-age-"))
    young, old = a.memory_young, a.memory_old
    if young is None or old is None:
        text = (ROOT / "scenarios" / "control.yaml").read_text()
        text = text.replace("steps: 1500", f"steps: {a.old}") + \
            f"snapshots: {{every: {a.young}, keep: 1000}}\n"
        (work / "life.yaml").write_text(text)
        cli("run", work / "life.yaml", "--db", work / "life.sqlite", "--quiet")
        old = work / "life.sqlite"
        young = work / "life.sqlite.snapshots" / f"step-{a.young:06d}.sqlite"
    rates: dict[str, list[float]] = {"young": [], "old": []}
    for _ in range(a.runs):
        for name, memory in (("young", young), ("old", old)):
            rates[name].append(steps_per_second(memory, a.steps, work))
    y, o = statistics.median(rates["young"]), statistics.median(rates["old"])
    print(f"{a.steps} steps resumed, median of {a.runs} runs each, alternately:")
    print(f"  young  {y:6.2f} steps/s   ({grown(young)})")
    print(f"  old    {o:6.2f} steps/s   ({grown(old)})")
    print(f"  old / young: {o / y:.2f}x   (files in {work})")


if __name__ == "__main__":
    main()
