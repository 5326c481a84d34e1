"""A long life in one process: does step 20,000 run at the speed of the first thousand, and does
the memory stop growing?

Run:  python benchmarks/bench_long_life.py [--steps 20000] [--seed 29] [--window 1000]
                                           [--scenario scenarios/control.yaml] [--db FILE]

Runs the scenario (by default ``scenarios/control.yaml`` with seed 29: no events, so what grows
is the life itself) for ``--steps`` steps in this process, as ``nico-life run`` would (the same
checkpoints, probes and snapshots), and prints per window of steps: steps/s, the memory file
(its WAL written back) and the process's resident memory. Then the figures of issue 26:
steps/s over the last window against steps 200-1000, the file's growth per 1000 steps after
step 5000, and how far the resident memory strays after step 1000. Steps per CPU second (this
process's CPU time, all its threads) are printed beside steps/s: on a machine whose load changes
during the run they are the fair comparison; alone, the two agree.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rss_mb() -> float:
    """Resident memory now (Linux), else the peak so far."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 1e6
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


def file_mb(store, db: Path) -> float:
    """The memory file's size with its WAL's pages written back into it (the WAL file itself
    is reused, its size a high-water mark of up to a few MB: it would hide slow growth)."""
    store.compact_wal()
    return db.stat().st_size / 1e6


def tables_mb(store) -> str:
    """Where the file's bytes are: the tables of 0.05 MB or more, largest first, and the free
    pages."""
    from nico_life.store import file_breakdown

    sizes = file_breakdown(store.path)
    if sizes is None:  # an SQLite built without the dbstat table
        return ""
    free = sizes.pop("free")
    big = sorted(((v, k) for k, v in sizes.items() if v >= 0.05), reverse=True)
    return " ".join(f"{k} {v:.2f}" for v, k in big) + f" free {free:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=29)
    ap.add_argument("--window", type=int, default=1000)
    ap.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "control.yaml")
    ap.add_argument("--db", type=Path, default=None,
                    help="keep the memory here (default: a temp file)")
    a = ap.parse_args()

    from nico_life.agent import Agent
    from nico_life.scenario import parse_scenario
    from nico_life.store import MemoryStore

    text = a.scenario.read_text()
    text = re.sub(r"^seed: .*$", f"seed: {a.seed}", text, flags=re.M)
    text = re.sub(r"^steps: .*$", f"steps: {a.steps}", text, flags=re.M)
    sc = parse_scenario(text, source=str(a.scenario))
    db = a.db or Path(tempfile.mkdtemp(prefix="bench-long-life-")) / "life.sqlite"
    marks = sorted({m for m in (200, *range(a.window, a.steps + 1, a.window)) if m <= a.steps})
    rows = []  # (step, steps/s since the last mark, file MB, RSS MB, steps per CPU second)
    elapsed, cpu = {}, {}  # step -> wall and CPU seconds of stepping (the bootstrap left out)
    with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
        agent = Agent(sc, store)
        try:
            agent.bootstrap()
            start = last_t = time.perf_counter()
            cpu_start = last_cpu = time.process_time()
            last_step = 0
            print(f"{'step':>7} {'steps/s':>8} {'per CPU s':>9} {'file MB':>8} {'RSS MB':>7}",
                  flush=True)
            for mark in marks:
                while agent.step < mark:
                    agent.run_step()
                now, now_cpu = time.perf_counter(), time.process_time()
                elapsed[mark], cpu[mark] = now - start, now_cpu - cpu_start
                done = mark - last_step
                rows.append((mark, done / (now - last_t), file_mb(store, db), rss_mb(),
                             done / (now_cpu - last_cpu)))
                print(f"{mark:>7} {rows[-1][1]:>8.2f} {rows[-1][4]:>9.2f} {rows[-1][2]:>8.2f} "
                      f"{rows[-1][3]:>7.0f}  {tables_mb(store)}", flush=True)
                last_step, last_t, last_cpu = mark, now, now_cpu
            agent.checkpoint(final=True)
        finally:
            agent.close()

    if 1000 in elapsed and a.steps > 1000:
        rate, rate_cpu = 800 / (elapsed[1000] - elapsed[200]), 800 / (cpu[1000] - cpu[200])
        print(f"steps/s over steps 200-1000: {rate:.2f}; over the last window (to step "
              f"{rows[-1][0]}): {rows[-1][1]:.2f} ({rows[-1][1] / rate:.2f}x)")
        # a machine that got busier or quieter meanwhile moves the wall-clock ratio; the CPU
        # time this process spent per step does not move with it
        print(f"steps per CPU second over steps 200-1000: {rate_cpu:.2f}; over the last window: "
              f"{rows[-1][4]:.2f} ({rows[-1][4] / rate_cpu:.2f}x)")
    late = [r for r in rows if r[0] >= 5000]
    if len(late) >= 2:
        growth = (late[-1][2] - late[0][2]) / (late[-1][0] - late[0][0]) * 1000
        print(f"file growth after step {late[0][0]}: {growth:.3f} MB per 1000 steps "
              f"({late[0][2]:.2f} -> {late[-1][2]:.2f} MB)")
    settled = [r[3] for r in rows if r[0] >= 1000]
    if settled:
        print(f"RSS after step 1000: {min(settled):.0f}-{max(settled):.0f} MB "
              f"({100 * (max(settled) / min(settled) - 1):.1f} % apart)")
    print(f"memory: {db}")


if __name__ == "__main__":
    main()
