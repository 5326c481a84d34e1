"""``nico-life stats``: what a memory holds (readable while a run writes it)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import typer
from rich import box
from rich.console import Console
from rich.table import Table

from nico_life.body.kinematics import GRASP_IN_PALM, RIGHT_ARM
from nico_life.body.mechanics import ROBOT_SPEED_DEG_S
from nico_life.cli.errors import fail
from nico_life.worlds import WORLDS


def _print_moves(console: Console, report: dict) -> None:
    """The physical moves the agent made, when the memory counts them."""
    moves = report.get("moves") or {}
    total = moves.get("total") if moves.get("total") is not None else moves.get("bootstrap")
    if total is not None:
        console.print(f"physical moves: {total} ({moves.get('bootstrap') or 0} in the bootstrap; "
                      "the probe's not counted)")
    motions = report.get("motions") or {}
    total = motions.get("total") if motions.get("total") is not None else motions.get("bootstrap")
    if total is None:
        return
    if motions.get("bootstrap") is None:  # a memory begun before motions were counted
        console.print(f"motions: {total} since a version that counts them resumed it (a babbled "
                      "motion, stopping on its way to record, is one)")
    else:
        console.print(f"motions: {total} ({motions['bootstrap']} in the bootstrap; a babbled "
                      "motion, stopping on its way to record, is one)")
    clock = report.get("clock_s") or {}
    total = clock.get("total") if clock.get("total") is not None else clock.get("bootstrap")
    if total is not None:
        console.print(f"the robot's clock: {total / 60:.1f} min of NICO's motion "
                      f"({(clock.get('bootstrap') or 0) / 60:.1f} in the bootstrap; every joint "
                      f"at {ROBOT_SPEED_DEG_S:.0f} deg/s, NICO's own software's speed)",
                      highlight=False)


_SENSING = {"senses": "the eyes and touch: no learning path reads the simulator's truth",
            "schema": "forward kinematics of the encoder readings, never looked at",
            "simulator": "the simulator reports the hand, as the paper's did"}


_REALITY = {"ideal": "the body is its URDF: exact servos and pinhole eyes",
            "nico": "a physical NICO's build, servos and cameras, as nico_life/body/realities/nico.yaml says"}
_BODY = {"simulated": "the MuJoCo NICO, in-process",
         "virtual bus": "over a virtual bus's Dynamixel wire; its simulated body scores",
         "virtual bus, no truth": "over a virtual bus, as on a physical NICO: no truth",
         "physical": "a physical NICO: no truth"}


def _print_learner(console: Console, report: dict) -> None:
    """The readout and what the learner knew of its hand (the run's ``sensing``), and the body
    it learnt on: without truth, no probe and no ceilings, and success is touch."""
    learner = report.get("learner")
    if learner:
        world = WORLDS.get(learner.get("world"))
        if world is not None:
            console.print(f"world: {world.name} ({world.title})", highlight=False)
        console.print(f"learner: method {learner['method']}, sensing {learner['sensing']} "
                      f"({_SENSING.get(learner['sensing'], '?')})", highlight=False)
    body = report.get("body", "simulated")
    line = f"body: {body} ({_BODY.get(body, '?')})"
    if body in ("physical", "virtual bus, no truth"):
        rate = report.get("touch_rate")
        line += ("; the probe's true error and the ceilings are absent: success is what touch "
                 "judged" + ("" if rate is None else f", {100 * rate:.1f} % of the reaches"))
    console.print(line, highlight=False)
    reality = report.get("reality")
    if reality is not None:
        console.print(f"reality: {reality} ({_REALITY.get(reality, 'a reality file')})",
                      highlight=False)


def _print_arm(console: Console, report: dict) -> None:
    """What the arm knows of itself: its joints' health and its refitted schema."""
    _print_joints(console, report)
    _print_schema_fit(console, report)


def _print_joints(console: Console, report: dict) -> None:
    """Which arm joints proprioception takes to be stuck or held, when the memory says."""
    joints = report.get("joints")
    if joints is None:
        return
    deg = lambda found: ", ".join(f"{j} at {round(a, 1) + 0.0:.1f}°"  # no "-0.0"
                                  for j, a in found.items()) or "none"
    held = {j: a for j, a in joints["held"].items() if j not in joints["stuck"]}
    console.print(f"arm joints: stuck {deg(joints['stuck'])}; held still by the recent moves "
                  f"{deg(held)}", highlight=False)


def _print_schema_fit(console: Console, report: dict) -> None:
    """The arm's schema as last refitted to the eyes after a surprise, when it was."""
    fit = report.get("schema_fit")
    if not fit:
        return
    zeros = ", ".join(f"{j} {z:+.1f}°" for j, z in zip(RIGHT_ARM, fit["zeros_deg"]))
    reach_cm = 100 * float(np.linalg.norm(np.subtract(fit["tip_in_palm_m"], GRASP_IN_PALM)))
    at = "" if fit.get("step") is None else f" at step {fit['step']}"
    # a chain readout's fit over every row reads a refit; the maps' models have it folded in
    chain = (report.get("learner") or {}).get("method", "").startswith("chain")
    read = "the arm's fit reads it" if chain else "folded into the arm's models"
    seen = report.get("seen_fit")
    if fit.get("used", True):
        use = read
    elif seen:  # the chain missed: the eyes' own frame refitted instead
        use = (f"not used; the eyes' frame refitted instead misses them by "
               f"{seen['residual_cm']:.2f} cm: " + (read if seen["used"] else "not used"))
    else:
        use = "not used (no kinematic change explains them)"
    console.print(f"the arm's schema refitted to the eyes{at}: zeros {zeros}; "
                  f"what reaches {reach_cm:.1f} cm from the grasp point; misses the seen hands "
                  f"by {fit['residual_cm']:.2f} cm: {use}", highlight=False)


def _maps_table(report: dict):
    """Neurons, edges, linked neurons and (where a map carries them) neuron models per map."""
    modelled = any("models" in m for m in report["maps"].values())
    maps = _table("map", "neurons", "edges", "connected", *(("models",) if modelled else ()),
                  title="maps")
    for name, m in report["maps"].items():
        maps.add_row(name, str(m["neurons"]), str(m["edges"]), str(m["connected"]),
                     *((str(m.get("models", "-")),) if modelled else ()))
    return maps


def stats_command(
    path: Path = typer.Argument(..., help="The memory file (SQLite) of a run."),
    as_json: bool = typer.Option(False, "--json", help="Print the stats as JSON."),
) -> None:
    """Neurons, edges and links of every map, experience, checkpoints, the memory's digest."""
    from nico_life.agent.report import memory_report
    from nico_life.store import StoreError

    try:
        report = memory_report(path)
    except StoreError as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(report, indent=2))
        return
    console = Console(width=min(Console().width, TABLE_COLUMNS) if Console().is_terminal
                      else TABLE_COLUMNS)
    console.print(f"[bold]{path}[/bold]: step {report['step']}, {report['file_bytes'] / 1e6:.2f} MB, "
                  f"schema {report['schema_version']}, digest {report['digest'][:16]}")
    _print_learner(console, report)
    _print_moves(console, report)
    _print_arm(console, report)
    console.print(_maps_table(report))
    links = _table("association", "links", "experience", "rows", title="links and experience")
    names = list(report["associations"].items())
    exps = list(report["experience"].items())
    for i in range(max(len(names), len(exps))):
        a = names[i] if i < len(names) else ("", {"links": ""})
        e = exps[i] if i < len(exps) else ("", "")
        links.add_row(a[0], str(a[1]["links"]), e[0], str(e[1]))
    console.print(links)
    cp = report["checkpoints"]
    last = cp["last"]
    console.print(f"checkpoints: {cp['count']}" + (f", last at step {last['step']}: "
                  f"{last['rows_written']} rows in {1e3 * last['seconds']:.1f} ms" if last else ""))
    _print_lineage(console, report)
    if report.get("adaptation"):
        ad = _table("event", "step", "before", "after", "plateau", "recovery",
                    title="adaptation, per-step reaches (success, median error; recovery in steps)")
        fmt = lambda w: "-" if w is None or w["success_rate"] is None else \
            f"{100 * w['success_rate']:.1f} % {w['median_cm']:.2f} cm"
        for e in report["adaptation"]:
            ad.add_row(e["label"], str(e["step"]), fmt(e["before"]), fmt(e["after"]),
                       fmt(e["plateau"]), _value(e["recovery_steps"]))
        console.print(ad)
    _print_probes(console, report)
    if report.get("turnovers"):
        console.print("turnovers (a skill's predictions failed; its memory follows the new body): "
                      + ", ".join(f"{t['skill']} at step {t['step']} ({t['stale_rows']} rows stale)"
                                  for t in report["turnovers"]), highlight=False)


TABLE_COLUMNS = 100  # every table fits a terminal this wide


def _print_lineage(console, report: dict) -> None:
    """The memory's parent, if it is a fork, and its snapshots."""
    if report.get("fork"):
        console.print(f"a fork of {report['fork']['parent']} at step {report['fork']['step']}")
    snaps = report.get("snapshots") or []
    if snaps:
        console.print(f"snapshots: {len(snaps)}: " + ", ".join(
            f"step {s['step']} ({s['bytes'] / 1e6:.1f} MB)" for s in snaps))


def _table(*columns: str, title: str) -> Table:
    """A table without side borders (they cost four columns each)."""
    return Table(*columns, title=title, box=box.SIMPLE_HEAD, pad_edge=False, title_justify="left")


def _value(v) -> str:
    """A value, or a dash where there is none."""
    return "-" if v is None else str(v)


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.1f} %"


def _print_probes(console, report: dict, rows: int = 12) -> None:
    """The probe curve (at most ``rows`` probes, evenly, and the last) and its event metrics."""
    probes = report.get("probe") or []
    if probes:
        shown = probes[:: max(1, -(-len(probes) // rows))]
        shown += [] if shown[-1] is probes[-1] else [probes[-1]]
        t = _table("step", "motions", "clock", "success (3 cm)", "within 1 cm", "median",
                   "estimate error", "arm error", "ceiling",
                   title=f"probe: held-out targets, no learning ({len(probes)} probes)")
        cm = lambda v: "-" if v is None else f"{v:.2f} cm"
        for p in shown:
            clock = p.get("clock_s")
            t.add_row(str(p["step"]), _value(p.get("motions")),
                      "-" if clock is None else f"{clock / 60:.1f} min", _pct(p["success_rate"]), _pct(p.get("success_1cm_rate")),
                      cm(p["median_cm"]),
                      cm(p["estimate_cm"]), cm(p["arm_cm"]), _pct(p["ceiling"]))
        console.print(t)
    events = [e for e in report.get("probe_adaptation") or [] if e["before"] or e["after"]]
    if not events:
        return
    t = _table("event", "step", "before", "after", "plateau", "recovery",
               title="adaptation on the probe (success; recovery in steps)")
    val = lambda w: "-" if w is None else _pct(w["success_rate"])
    for e in events:
        t.add_row(e["label"], str(e["step"]), val(e["before"]), val(e["after"]),
                  val(e["plateau"]), _value(e["recovery_steps"]))
    console.print(t)
    t = _table("event", "ceiling", "steps to 95 % of it", "plateau / ceiling", "backward transfer",
               title="the probe against what the body can reach")
    for e in events:
        bt = e.get("backward_transfer")
        t.add_row(e["label"], _pct(e["ceiling"]), _value(e["ceiling_steps"]),
                  _pct(e["plateau_vs_ceiling"]), "-" if bt is None else f"{100 * bt:+.1f} points")
    console.print(t)
