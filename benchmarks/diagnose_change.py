"""Why a body change is (or is not) learnt: what a memory holds before and after it.

    python benchmarks/diagnose_change.py MEMORY.db [--change-step 300]

Reads a memory (and its snapshots) and prints, for each checkpoint it has (the memory's last and
each snapshot):

- per skill, the share of its remembered rows stamped at or after the change: how much of what
  the readouts fit is new experience (a uniform reservoir keeps the old rows' share for long);
- for the eye-hand skill, where the new rows' ball lay: the height above the table the ball was
  put down at (the estimate from one eye knows a line of sight, the table gives the depth), as
  the median and the share more than 1 cm off;
- the GWR maps' neuron counts (the cap is 6000);

and, for the memory, its turnovers (a skill's surprise: the step, the rows it made stale).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from nico_life.store import MemoryStore
from nico_life.store.snapshots import SnapshotFolder
from nico_life.skills.tools.workspace import TABLE_BALL_Z_CM


def figures(path, change_step: int) -> dict:
    """The figures of the module's list for one memory file."""
    out = {}
    with MemoryStore.open(path, writer=False) as st:
        out["step"] = st.last_step()
        for skill in ("gaze", "arm", "eye_hand"):
            buf = st.restore_experience(skill, rng=np.random.default_rng(0))
            steps = buf._steps[: len(buf)]
            out[f"{skill}: rows"] = len(buf)
            out[f"{skill}: share new"] = float(np.mean(steps >= change_step)) if len(buf) else 0.0
            if skill == "eye_hand":
                new = buf.layout.split(buf.rows)["hand_cm"][steps >= change_step]
                dz = np.abs(new[:, 2] - TABLE_BALL_Z_CM)
                out["eye_hand: new rows off the table (median cm)"] = \
                    float(np.median(dz)) if len(dz) else float("nan")
                out["eye_hand: new rows > 1 cm off the table"] = \
                    float(np.mean(dz > 1.0)) if len(dz) else float("nan")
        for name in st.map_names():
            out[f"neurons {name}"] = st.restore_map(name, rng=np.random.default_rng(0)).n_neurons
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("memory")
    ap.add_argument("--change-step", type=int, default=300)
    args = ap.parse_args()
    paths = [s.path for s in SnapshotFolder(Path(args.memory)).list()] + [args.memory]
    rows = [figures(p, args.change_step) for p in paths]
    keys = list(rows[-1])
    print(f"{'':52s}" + "".join(f"{'step ' + str(r['step']):>11}" for r in rows))
    for k in keys[1:]:
        cells = []
        for r in rows:
            v = r.get(k)
            cells.append(f"{v:11.2f}" if isinstance(v, float) else f"{v!s:>11}")
        print(f"{k:52s}" + "".join(cells))
    print("turnovers:", ", ".join(f"{skill} at step {step} ({n} rows stale)"
                                  for step, skill, n in turnovers(args.memory)) or "none")


def turnovers(path) -> list[tuple[int, str, int]]:
    with MemoryStore.open(path, writer=False) as st:
        return [(int(s), n.split(":", 1)[1], int(v)) for s, n, v in st.metrics(prefix="turnover:")]


if __name__ == "__main__":
    main()
