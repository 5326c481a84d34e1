"""The metrics history alone over a long life: how big it gets, and how fast it grows once old.

Run:  python benchmarks/bench_history.py [--steps 20000] [--keep-steps N]

Writes what ``scenarios/control.yaml``'s agent writes to the history (ten per-reach rows a step:
five reaches, each its hand's and its gaze's error; every 50 steps the five maps' neuron counts
and the six probe values) into a fresh memory, with a checkpoint (and so the thinning) every 200
steps, and prints per 1000 steps the file, the metrics tables (with their indexes), the free pages and
the rows held. No simulator: seconds, not hours. ``--keep-steps`` tries another
:data:`~nico_life.store.history.KEEP_STEPS` (the steps kept at full rate).
"""

from __future__ import annotations

import argparse
import sqlite3
import tempfile
from pathlib import Path

import numpy as np

MAPS = ("gaze_sensory", "gaze_motor", "arm_sensory", "arm_motor", "eye_hand_head")
PROBES = ("arm_cm", "ceiling", "estimate_cm", "median_cm", "seen_rate", "success_rate")


def sizes(db: Path) -> tuple[float, float, int]:
    """(the metrics table and its indexes MB, free pages MB, metric rows)."""
    from nico_life.store import file_breakdown

    breakdown = file_breakdown(db) or {}
    conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        rows = conn.execute("SELECT count(*) FROM metrics").fetchone()[0]
    finally:
        conn.close()
    return breakdown.get("metrics", float("nan")), breakdown.get("free", float("nan")), rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--keep-steps", type=int, default=None)
    a = ap.parse_args()

    import nico_life.store.history as history
    from nico_life.store import MemoryStore

    if a.keep_steps is not None:
        history.KEEP_STEPS = a.keep_steps
    rng = np.random.default_rng(0)
    db = Path(tempfile.mkdtemp(prefix="bench-history-")) / "m.sqlite"
    marks = {}
    print(f"KEEP_STEPS {history.KEEP_STEPS}, OLD_FACTOR {history.OLD_FACTOR}")
    print(f"{'step':>7} {'file MB':>8} {'metrics MB':>10} {'free MB':>8} {'rows':>7}")
    with MemoryStore.create(db, scenario="steps: 1\n", seed=0) as store:
        for step in range(1, a.steps + 1):
            for _ in range(5):
                store.record_metric(step, "reach_error_cm", float(rng.random()))
                store.record_metric(step, "gaze_error_px", float(rng.random()))
            if step % 50 == 0:
                for name in MAPS:
                    store.record_metric(step, f"neurons:{name}", float(rng.integers(6000)))
                for name in PROBES:
                    store.record_metric(step, f"probe:{name}", float(rng.random()))
            if step % 200 == 0:
                store.checkpoint(step, state={})
            if step % 1000 == 0:
                store.compact_wal()
                marks[step] = db.stat().st_size / 1e6
                metrics, free, rows = sizes(db)
                print(f"{step:>7} {marks[step]:>8.2f} {metrics:>10.2f} {free:>8.2f} {rows:>7}",
                      flush=True)
    late = [s for s in marks if s >= 5000]
    if len(late) >= 2:
        print(f"file growth after step {late[0]}: "
              f"{(marks[late[-1]] - marks[late[0]]) / (late[-1] - late[0]) * 1000:.3f} MB per "
              f"1000 steps")


if __name__ == "__main__":
    main()
