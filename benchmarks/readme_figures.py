"""The README's "What you get": Table II side by side, the lifelong probe curve, a still of NICO.

Run:  python benchmarks/readme_figures.py [--out docs] [--quick] [--jobs N] [--life-only]

Every figure comes from a seeded run of the shipped code, so the README can be regenerated and
stays true:

1. ``nico-life eval --workspace table --method M`` for each readout (the paper's protocol, 5
   repeats, seeds 0-4; ``--quick``: the quick protocol, 1 repeat, 100 trials), beside the
   paper's Table II;
2. ``nico-life run scenarios/lock_unlock.yaml`` (the shoulder locked at step 500 and freed at
   1000; ``--quick``: the quickstart scenario): its probe curve with each segment's ceiling, and
   the probe's figures around the lock;
3. the scene still of that memory (NICO at the table, a ball in view).

Writes ``OUT/results.md`` (the tables, also printed), ``OUT/probe.png`` and ``OUT/scene.png``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from nico_life.evaluation import PAPER_TABLE  # noqa: E402

READOUTS = ("paper", "local", "stereo", "maps", "maps-stereo")
LIFE = ROOT / "scenarios" / "lock_unlock.yaml"
QUICK_LIFE = ROOT / "scenarios" / "quickstart.yaml"
SCENE_SIZE = (480, 360)  # a few tens of KB as PNG


def nico_life(*args: str) -> None:
    """Run ``nico-life ARGS`` in a fresh process (as a user would), failing loudly."""
    subprocess.run([sys.executable, "-m", "nico_life", *args], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL)


def evaluations(work: Path, *, quick: bool, jobs: int) -> dict[str, dict]:
    """The table workspace's evaluation for each readout: {readout: eval JSON}."""
    out = {}
    for method in READOUTS:
        path = work / f"eval-{method}.json"
        extra = ["--quick", "--trials", "100"] if quick else ["--jobs", str(jobs)]
        t = time.perf_counter()
        nico_life("eval", "--workspace", "table", "--method", method, "--quiet", "--json",
                  str(path), *extra)
        print(f"eval {method}: {time.perf_counter() - t:.0f} s", file=sys.stderr)
        out[method] = json.loads(path.read_text())
    return out


def _cell(v: dict | None, *, scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
    if v is None:
        return "-"
    spread = f" ± {v['std'] * scale:.{digits}f}" if v["std"] else ""
    return f"{v['mean'] * scale:.{digits}f}{spread}{unit}"


def table_ii(evals: dict[str, dict]) -> list[str]:
    """Markdown: one row per figure of Table II, a column for the paper and each readout."""
    rows = [("gaze median", lambda r: r["gaze"]["median_px"], PAPER_TABLE["gaze"]["median_px"],
             1, 2, " px"),
            ("arm median", lambda r: r["arm"]["median_cm"], PAPER_TABLE["arm"]["median_cm"], 1, 2,
             " cm"),
            ("eye-hand median", lambda r: r["eye_hand"]["median_cm"],
             PAPER_TABLE["eye_hand"]["median_cm"], 1, 2, " cm"),
            ("eye-hand success (3 cm)", lambda r: r["eye_hand"]["success_rate"],
             PAPER_TABLE["eye_hand"]["success_rate"], 100, 1, " %"),
            ("eye-hand within 1 cm", lambda r: r["eye_hand"]["success_1cm_rate"], None, 100, 1,
             " %"),
            ("locked shoulder, original", lambda r: r["env_change"]["original"]["success_rate"],
             PAPER_TABLE["env_change"]["original"]["success_rate"], 100, 1, " %"),
            ("locked shoulder, adapted", lambda r: r["env_change"]["adapted"]["success_rate"],
             PAPER_TABLE["env_change"]["adapted"]["success_rate"], 100, 1, " %"),
            ("... the locked arm's ceiling", lambda r: r["env_change"]["ceiling"], None, 100, 1,
             " %")]
    first = next(iter(evals.values()))
    repeats, trials = len(first["seeds"]), first["protocol"]["trials"]
    lines = [f"| Table II (table workspace; {repeats} repeat{'s' * (repeats > 1)}, {trials} "
             "trials) | paper | " + " | ".join(f"`{m}`" for m in evals) + " |",
             "|---" * (2 + len(evals)) + "|"]
    for name, get, paper, scale, digits, unit in rows:
        cells = [_cell(get(r), scale=scale, digits=digits, unit=unit) for r in evals.values()]
        given = "" if paper is None else f"{paper * scale:.{digits}f}{unit}"
        lines.append(f"| {name} | {given} | " + " | ".join(cells) + " |")
    return lines


def lifelong(work: Path, out: Path, *, quick: bool) -> list[str]:
    """Run the lifelong scenario; write its probe plot and scene still; markdown of its probe."""
    from nico_life.agent.film import scene_still
    from nico_life.agent.report import memory_report, write_plots

    db = work / "life.sqlite"
    scenario = QUICK_LIFE if quick else LIFE
    t = time.perf_counter()
    nico_life("run", str(scenario), "--db", str(db), "--quiet")
    print(f"lifelong run {scenario.name}: {time.perf_counter() - t:.0f} s", file=sys.stderr)
    plots = write_plots(db, work / "plots")
    shutil.copy(next(p for p in plots if p.name == "probe.png"), out / "probe.png")
    scene_still(db, out / "scene.png", size=SCENE_SIZE)
    report = memory_report(db)
    lines = [f"| `{scenario.relative_to(ROOT)}`, probe of held-out targets | step | success | "
             "ceiling | plateau / ceiling |", "|---|---|---|---|---|"]
    pct = lambda v: "-" if v is None else f"{100 * v:.1f} %"
    probes = report["probe"]
    if probes:
        lines.append(f"| first probe | {probes[0]['step']} | {pct(probes[0]['success_rate'])} | "
                     f"{pct(probes[0]['ceiling'])} | |")
    for e in report["probe_adaptation"]:
        before, after, plateau = (e[k] or {} for k in ("before", "after", "plateau"))
        lines.append(f"| {e['label']}: just before | {before.get('step', '-')} | "
                     f"{pct(before.get('success_rate'))} | | |")
        lines.append(f"| {e['label']}: just after | {after.get('step', '-')} | "
                     f"{pct(after.get('success_rate'))} | {pct(e['ceiling'])} | |")
        lines.append(f"| {e['label']}: plateau | | {pct(plateau.get('success_rate'))} | "
                     f"{pct(e['ceiling'])} | {pct(e['plateau_vs_ceiling'])} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs")
    parser.add_argument("--quick", action="store_true", help="small runs (about a minute)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="evaluation repeats at once")
    parser.add_argument("--life-only", action="store_true",
                        help="only the lifelong run (its table, probe.png and scene.png); Table II "
                             "stays as OUT/results.md has it (the evaluations' defaults did not "
                             "change: sensing simulator)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        if args.life_only:
            kept = (args.out / "results.md").read_text().split("\n\n")[0]
            tables = kept.splitlines()
        else:
            tables = table_ii(evaluations(work, quick=args.quick, jobs=args.jobs))
        tables += [""] + lifelong(work, args.out, quick=args.quick)
    command = "python benchmarks/readme_figures.py" + (" --quick" if args.quick else "")
    text = "\n".join(tables + ["", f"Made by `{command}`."]) + "\n"
    (args.out / "results.md").write_text(text)
    print(text)
    for name in ("results.md", "probe.png", "scene.png"):
        print(f"{args.out / name}: {(args.out / name).stat().st_size / 1e3:.0f} KB", file=sys.stderr)


if __name__ == "__main__":
    main()
