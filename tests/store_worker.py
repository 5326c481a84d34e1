"""A process that learns and checkpoints, for the kill tests: python store_worker.py DB STEPS SEED.

Each step trains two maps and their links on fresh samples from the run's generator, adds
experience and a metric, and checkpoints. Started on an existing memory it resumes from the last
checkpoint. At the end it prints the memory's digest.
"""

import sys

import numpy as np

from nico_life.gwr import GWR, GWRParams
from nico_life.hebbian import Association
from nico_life.store import ExperienceBuffer, ExperienceLayout, MemoryStore, StoreError, digest_of


def fresh(store, seed):
    rng = np.random.default_rng(seed)
    a = GWR(3, GWRParams(0.5, 0.6, max_age=4, epochs=1), rng=rng)
    b = GWR(2, GWRParams(0.6, 0.6, epochs=1), rng=rng)
    store.track_map("hand", a)
    store.track_map("joints", b)
    assoc = Association(a, b)
    store.track_association("hand_joints", assoc, sensory="hand", motor="joints")
    exp = ExperienceBuffer(ExperienceLayout(hand=3, q=2), capacity=300, rng=rng)
    store.track_experience("arm", exp)
    return rng, a, b, assoc, exp, 0


def resumed(store):
    state = store.state()
    rng = np.random.default_rng()
    rng.bit_generator.state = state["rng"]
    a = store.restore_map("hand", rng=rng)
    b = store.restore_map("joints", rng=rng)
    assoc = store.restore_association("hand_joints")
    exp = store.restore_experience("arm", rng=rng)
    return rng, a, b, assoc, exp, store.last_step()


def main(path, steps, seed):
    try:
        store = MemoryStore.create(path, scenario="kill-test", seed=seed)
    except StoreError:
        store = MemoryStore.open(path, writer=True)
    with store:
        rng, a, b, assoc, exp, step = resumed(store) if store.last_step() is not None \
            else fresh(store, seed)
        while step < steps:
            step += 1
            q = rng.uniform(-1, 1, (60, 2)) * (5 + step % 7)
            hand = np.column_stack([q[:, 0] + q[:, 1], q[:, 0] - q[:, 1], np.sin(q[:, 0])])
            a.partial_fit(hand) if step % 2 else a.fit(hand, epochs=1)
            b.fit(q, epochs=1)
            assoc.learn(hand, q)
            exp.add(np.hstack([hand, q]), step=step)
            store.record_metric(step, "quantization", float(a.bmu(hand)[1].mean()))
            store.checkpoint(step, state={"rng": rng.bit_generator.state})
            print("step", step, flush=True)
        print(digest_of({"hand": a, "joints": b}, {"hand_joints": assoc}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
