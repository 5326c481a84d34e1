"""The benchmark of changes for a start from nothing (issue 38): each kind of change of
``sweeps/changes.yaml`` made to ``scenarios/from_nothing.yaml``'s learner once it reaches, and
repaired later; how many motions it takes to get back to 95 % of what the body can reach.

Run:  python benchmarks/bench_nothing_changes.py [--scenario scenarios/from_nothing.yaml]
          [--seeds 7] [--at 60] [--repair 100]
          [--steps 130] [--kinds encoder_offset camera_offset ...] [--workers 2] [--out DIR]

Per kind and seed it prints, at the change and at the repair: the probe just before, just after,
the ceiling (forward kinematics), the motions from the change to the first probe at >= 95 % of
the ceiling (the probe runs every 2 steps), and the last probe before the next event.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXE = [sys.executable, "-m", "nico_life"]
# the changes of sweeps/changes.yaml: (the change, its repair)
KINDS = {
    "encoder_offset": ("encoder_offset: {joint: r_elbow_y, degrees: 6}",
                       "encoder_offset: {joint: r_elbow_y, degrees: 0}"),
    "camera_offset": ("camera_offset: {yaw_deg: 2, pitch_deg: 1}",
                      "camera_offset: {yaw_deg: 0, pitch_deg: 0}"),
    "tool": ("tool: {length_cm: 10}", "tool: {length_cm: 0}"),
    "weak_joint": ("weak_joint: {joint: r_shoulder_y, strength: 0.01}",
                   "weak_joint: {joint: r_shoulder_y, strength: 1}"),
    "ball": ("ball: {radius_cm: 1.5}", "ball: {radius_cm: 2.5}"),
    "lock_joint": ("lock_joint: {joint: r_shoulder_z, angle_deg: 0}",
                   "unlock_joint: {joint: r_shoulder_z}"),
}
SHARE = 0.95


def _run(kind: str, seed: int, a, out: Path) -> str:
    change, repair = KINDS[kind]
    text = Path(a.scenario).read_text()
    text = re.sub(r"(?m)^seed: .*$", f"seed: {seed}", text)
    text = re.sub(r"(?m)^steps: .*$", f"steps: {a.steps}", text)
    text += f"events:\n  - at: {a.at}\n    {change}\n  - at: {a.repair}\n    {repair}\n"
    scenario, db = out / f"{kind}_{seed}.yaml", out / f"{kind}_{seed}.db"
    scenario.write_text(text)
    db.unlink(missing_ok=True)
    subprocess.run([*EXE, "run", scenario, "--db", db, "--quiet"], check=True)
    probes = json.loads(subprocess.run([*EXE, "stats", db, "--json"], check=True,
                                       capture_output=True, text=True).stdout)["probe"]
    parts = [f"{kind:14s} seed {seed}"]
    for at, until in ((a.at, a.repair), (a.repair, a.steps)):
        before = [p for p in probes if p["step"] <= at][-1]
        segment = [p for p in probes if at < p["step"] <= until]
        ceiling = segment[-1]["ceiling"]
        hit = next((p for p in segment if p["success_rate"] >= SHARE * ceiling - 1e-9), None)
        back = "not" if hit is None else \
            f"{hit['motions'] - before['motions']} motions ({hit['step'] - at} steps)"
        parts.append(f"step {at}: {100 * before['success_rate']:.0f} % -> "
                     f"{100 * segment[0]['success_rate']:.0f} %, ceiling {100 * ceiling:.0f} %, "
                     f"95 % of it after {back}, last {100 * segment[-1]['success_rate']:.0f} %")
    return " | ".join(parts)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "from_nothing.yaml"),
                    help="the start from nothing changed (its seed and steps replaced)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[7])
    ap.add_argument("--kinds", nargs="+", default=list(KINDS), choices=list(KINDS))
    ap.add_argument("--at", type=int, default=60)
    ap.add_argument("--repair", type=int, default=100)
    ap.add_argument("--steps", type=int, default=130)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out = Path(a.out or tempfile.mkdtemp(prefix="nothing_changes_"))
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(k, s) for k in a.kinds for s in a.seeds]
    print(f"from_nothing.yaml: the change at step {a.at}, its repair at {a.repair}, {a.steps} "
          f"steps; memories in {out}", flush=True)
    with ThreadPoolExecutor(a.workers) as pool:
        for line in pool.map(lambda j: _run(*j, a, out), jobs):
            print(line, flush=True)


if __name__ == "__main__":
    main()
