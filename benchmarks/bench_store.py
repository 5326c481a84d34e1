"""Memory store speed and size at the paper's scale.

Run:  python benchmarks/bench_store.py [--runs 5] [--steps 300]
Prints: full snapshot time and rows; incremental checkpoint after 100 samples of training (time,
rows, and its ratio to the snapshot, measured in the same run); load time; and the file's growth
per 1000 agent steps of the typical schedule (a real agent run).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from nico_life.skills.repertoire import Repertoire
from nico_life.store import MemoryStore

from bench_gwr import arm_babbling


def paper_memory(rng):
    """The paper's five maps at their reported sizes, wired as the agent's skills wire them, and
    the training pairs of each association."""
    hand, joints = arm_babbling(rng)
    pixels = np.column_stack([rng.uniform(0, 79, 6410), rng.uniform(0, 59, 6410)])
    change = -(pixels - [39.5, 29.5]) * 0.85 + rng.normal(0, 0.3, (6410, 2))
    heads = rng.uniform([-40, 0], [20, 25], (1000, 2))
    data = {"gaze_sensory": pixels, "gaze_motor": change, "arm_sensory": hand, "arm_motor": joints,
            "eye_hand_head": heads}
    pairs = {"gaze": (pixels, change), "arm": (hand, joints), "eye_hand": (heads, hand[:1000])}
    skills = Repertoire(rng=rng)
    for name, gwr in skills.maps().items():
        gwr.fit(data[name])
    for link in skills.links():
        link.assoc.learn(*pairs[link.name])
    return skills, pairs


def copy_of(skills: Repertoire, rng) -> Repertoire:
    """Fresh skills holding the same maps and links, with every change still in their journals."""
    fresh = Repertoire(rng=rng)
    maps = skills.maps()
    for name, gwr in fresh.maps().items():
        gwr.apply_changes(maps[name].snapshot())
    old = skills.associations()
    for link in fresh.links():
        link.assoc.apply_changes(old[link.name].snapshot())
    return fresh


def track(store, skills: Repertoire) -> None:
    for name, gwr in skills.maps().items():
        store.track_map(name, gwr)
    for link in skills.links():
        store.track_association(link.name, link.assoc, sensory=link.sensory, motor=link.motor)


def file_growth(steps: int) -> tuple[float, int, int]:
    """Run a real agent (small bootstrap, the typical schedule, experience capacity 5000 per
    skill); bytes per 1000 steps over the second half of the run, and the file sizes."""
    from nico_life.agent import Agent
    from nico_life.scenario import parse_scenario
    from nico_life.store import stats

    sc = parse_scenario(f"""name: growth
seed: 3
steps: {steps}
checkpoint_every: 25
bootstrap: {{gaze_iterations: 300, arm_iterations: 300, eye_hand_iterations: 300, epochs: 10}}
schedule: {{babble: {{gaze: 2, arm: 5, eye_hand: 2}}, replay_epochs: 1, reach_attempts: 5}}
experience_capacity: 5000
""")
    with tempfile.TemporaryDirectory() as d:
        db = Path(d) / "g.db"
        with MemoryStore.create(db, scenario=sc.text, seed=sc.seed) as store:
            agent = Agent(sc, store)
            agent.bootstrap()
            sizes = {}
            first = steps // 2  # by then the experience reservoirs are full
            while agent.step < steps:
                agent.run_step()
                if agent.step in (first, steps):
                    agent.checkpoint()
                    store.compact_wal()
                    sizes[agent.step] = stats(db)["file_bytes"]
            agent.close()
    return (sizes[steps] - sizes[first]) * 1000 / (steps - first), sizes[first], sizes[steps]


def checkpoint_times(skills: Repertoire, pairs: dict, rng, runs: int):
    """Per run: a full snapshot, incremental checkpoints after 100 and 20 samples per map, and a
    load; their times and rows."""
    full_t, full_rows, inc_t, inc_rows, tot_t, tot_rows, load_t = [], [], [], [], [], [], []
    with tempfile.TemporaryDirectory() as d:
        for r in range(runs):
            fresh = copy_of(skills, rng)
            db = Path(d) / f"m{r}.db"
            with MemoryStore.create(db, scenario="bench", seed=0) as st:
                track(st, fresh)
                t = time.perf_counter()
                info = st.checkpoint(0, state={"rng": rng.bit_generator.state})
                full_t.append(time.perf_counter() - t)
                full_rows.append(info.rows_written)
                for per_map, times, rows in ((100, inc_t, inc_rows), (20, tot_t, tot_rows)):
                    for g in fresh.maps().values():
                        g.partial_fit(g.weights[:per_map] + rng.normal(0, 0.3, (per_map, g.dim)))
                    for link in fresh.links():
                        S, M = pairs[link.name]
                        link.assoc.learn(S[:per_map], M[:per_map])
                    t = time.perf_counter()
                    info = st.checkpoint(1, state={"rng": rng.bit_generator.state})
                    times.append(time.perf_counter() - t)
                    rows.append(info.rows_written)
            t = time.perf_counter()
            with MemoryStore.open(db, writer=False) as st:
                loaded = Repertoire(rng=rng)
                for name, gwr in loaded.maps().items():
                    st.load_map(name, into=gwr)
                for link in loaded.links():
                    st.load_association(link.name, into=link.assoc)
            load_t.append(time.perf_counter() - t)
            assert loaded.describe() == fresh.describe()
    return full_t, full_rows, inc_t, inc_rows, tot_t, tot_rows, load_t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--steps", type=int, default=400, help="agent steps for the growth figure "
                    "(0 skips it)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    skills, pairs = paper_memory(rng)
    print("memory: " + skills.describe() + "; links "
          + ", ".join(f"{n} {a.n_links}" for n, a in skills.associations().items()))
    full_t, full_rows, inc_t, inc_rows, tot_t, tot_rows, load_t = checkpoint_times(skills, pairs, rng,
                                                                                args.runs)
    ft, it = np.median(full_t), np.median(inc_t)
    print(f"full snapshot: {1e3 * ft:.1f} ms, {int(np.median(full_rows)):,} rows (median of {args.runs})")
    print(f"incremental checkpoint after 100 samples per map: {1e3 * it:.1f} ms, "
          f"{int(np.median(inc_rows)):,} rows; {it / ft:.3f} of the snapshot's time "
          f"(target <= 0.05)")
    tt = np.median(tot_t)
    print(f"incremental checkpoint after 100 samples in all (20 per map): {1e3 * tt:.1f} ms, "
          f"{int(np.median(tot_rows)):,} rows; {tt / ft:.3f} of the snapshot's time")
    print(f"load (open + rebuild every map and association): {1e3 * np.median(load_t):.1f} ms")
    if args.steps <= 0:
        return
    per_k, a, b = file_growth(args.steps)
    print(f"file growth with the typical schedule (babble 2/5/2, 5 reaches, checkpoint every 25): "
          f"{per_k / 1e6:.2f} MB per 1000 steps (file {a / 1e6:.1f} MB at step {args.steps // 2}, "
          f"{b / 1e6:.1f} MB at step {args.steps})")


if __name__ == "__main__":
    main()
