"""The sweep file: a base scenario, the seeds, and a grid of scenario fields to vary.

```yaml
name: lock-over-seeds
scenario: shoulder_lock.yaml      # relative to the sweep file
seeds: [1, 2, 3, 4, 5]           # or {first: 1, count: 20}
grid:                            # optional; every combination of the lists
  schedule.reach_attempts: [5, 10]
  method: [paper, local]
  events[0].at: [500, 700]        # an event of the scenario: its step or one of its arguments
```

``scenario:`` may also be a list of scenario files: every one runs with every seed and grid point,
and the point names it (``scenario: NAME``, the file's stem), e.g. one scenario per kind of body
change (``sweeps/changes.yaml``); the grid must suit every one of them.

``from: MEMORY`` (relative to the sweep file) and ``step: N`` start every run as a fork of that
memory at its snapshot of step N (without ``step``: its last checkpoint), so the runs share the
life before N instead of each living it again; every run's past (its seed, bootstrap and the
events before N) must agree with the memory's (``nico_life.agent.fork``).

Every problem is reported as ``file:line: field: message``, all at once, before anything runs: an
unknown key, a grid key that is not a scenario field, a value the scenario would reject.
"""

from __future__ import annotations

import copy
import difflib
import itertools
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from nico_life.scenario import (GRID_FIELDS, ScenarioError, _compose, load_scenario,
                                parse_scenario, read_text)
from nico_life.yaml_checks import Checker, scalar

__all__ = ["GRID_FIELDS", "RunSpec", "Sweep", "SweepError", "load_sweep", "parse_sweep"]

_TOP = ("name", "scenario", "seeds", "grid", "from", "step")
_EVENT_KEY = re.compile(r"^events\[(\d+)\]\.([A-Za-z_][A-Za-z0-9_.]*)$")


class SweepError(ScenarioError):
    """An invalid sweep file; ``problems`` holds one ``file:line: field: message`` each."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its id (the memory is ``<id>.sqlite``), grid point, seed, scenario."""

    run_id: str
    point: tuple[tuple[str, object], ...]
    seed: int
    scenario_text: str
    steps: int | None


@dataclass(frozen=True)
class ForkPoint:
    """``from:`` and ``step:``: the memory every run forks from, and the snapshot's step (None:
    its last checkpoint)."""

    memory: Path
    step: int | None
    at: int = 0  # the step of the copied checkpoint
    parent: object = None  # the Scenario that lived the past


@dataclass(frozen=True)
class Sweep:
    name: str
    source: str
    grid: dict[str, list]
    seeds: tuple[int, ...]
    runs: tuple[RunSpec, ...]
    fork_from: ForkPoint | None = None

    def points(self) -> list[tuple[tuple[str, object], ...]]:
        """The grid points, in order (one empty point without a grid)."""
        return list(dict.fromkeys(r.point for r in self.runs))


def point_label(point) -> str:
    return ", ".join(f"{k}={v}" for k, v in point) or "(base scenario)"


def _run_id(point, seed: int) -> str:
    parts = [f"{k.rsplit('.', 1)[-1]}={v}" for k, v in point] + [f"seed{seed}"]
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", "-".join(parts))


def _with(base: dict, point, seed: int, run_id: str) -> str:
    """The scenario text of one run: the base with the point's values and the seed."""
    data = copy.deepcopy(base)
    for key, value in point:
        m = _EVENT_KEY.match(key)
        node = data
        if m:  # events[i].field...: into the i-th event's mapping
            node, key = data["events"][int(m.group(1))], m.group(2)
        *path, leaf = key.split(".")
        for part in path:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[leaf] = value
    data["seed"] = seed
    data["name"] = f"{data.get('name', 'run')} [{run_id}]"
    return yaml.safe_dump(data, sort_keys=False)


def parse_sweep(text: str, *, source: str = "<sweep>", base_dir: Path = Path(".")) -> Sweep:
    """Validate a sweep file's text; raise :class:`SweepError` listing every problem."""
    ck = Checker(source)
    try:
        root = _compose(text, source)
    except ScenarioError as exc:
        raise SweepError(exc.problems) from None
    top = ck.mapping(root, "", _TOP)
    for key in ("name", "scenario", "seeds"):
        if key not in top and isinstance(root, yaml.MappingNode):
            ck.error(root, key, "required")
    name = ck.text(top["name"][1], "name") if "name" in top else None
    bases = _bases(ck, top["scenario"][1], base_dir) if "scenario" in top else {}
    seeds = _seeds(ck, top["seeds"][1]) if "seeds" in top else ()
    grid = {}
    for text in bases.values() if "grid" in top else ():
        grid = _grid(ck, top["grid"][1], text)
    fork_from = _fork_point(ck, top, base_dir) if "from" in top else None
    if "step" in top and "from" not in top:
        ck.error(top["step"][0], "step", "a fork's step needs `from: MEMORY`")
    if ck.problems:
        raise SweepError(list(dict.fromkeys(ck.problems)))  # one per problem, not per scenario
    runs = []
    for stem, text in bases.items():
        base = yaml.safe_load(text)
        named = (("scenario", stem),) if len(bases) > 1 else ()
        for values in itertools.product(*grid.values()):
            point = named + tuple(zip(grid, values))
            for seed in seeds:
                run_id = _run_id(point, seed)
                scenario = _with(base, point[len(named):], seed, run_id)
                try:
                    steps = parse_scenario(scenario).steps
                except ScenarioError as exc:  # the point's values together (say, a sensing)
                    where = top["grid"][1] if "grid" in top else root
                    for problem in exc.problems:
                        ck.error(where, "grid", f"the point {dict(point)}: "
                                 f"{problem.split(': ', 2)[-1]}")
                    continue
                runs.append(RunSpec(run_id, point, seed, scenario, steps))
    if ck.problems:
        raise SweepError(list(dict.fromkeys(ck.problems)))
    if len(bases) > 1:
        grid = {"scenario": list(bases), **grid}
    if fork_from is not None:
        _check_forks(ck, top["from"][1], fork_from, runs)
        if ck.problems:
            raise SweepError(ck.problems)
    return Sweep(name, source, grid, tuple(seeds), tuple(runs), fork_from)


def _fork_point(ck: Checker, top: dict, base_dir: Path) -> ForkPoint | None:
    """The fork point, after checking that its memory and snapshot are there."""
    from nico_life.agent.fork import fork_source
    from nico_life.agent.state import stored_scenario
    from nico_life.store import MemoryStore, StoreError

    rel = ck.text(top["from"][1], "from")
    step = ck.integer(top["step"][1], "step", minimum=0) if "step" in top else None
    if rel is None or ("step" in top and step is None):
        return None
    memory = base_dir / rel
    try:
        with MemoryStore.open(fork_source(memory, step), writer=False) as st:
            parent, at = stored_scenario(st), st.last_step()
    except StoreError as exc:
        ck.error(top["from"][1], "from", str(exc))
        return None
    if at is None:
        ck.error(top["from"][1], "from", f"{memory}: no checkpoint yet to fork from")
        return None
    return ForkPoint(memory, step, at, parent)


def _check_forks(ck: Checker, node, point: ForkPoint, runs: list[RunSpec]) -> None:
    """Report, at ``from:``'s line, the first run whose past differs from the fork point's."""
    from nico_life.agent.fork import past_differences

    for run in runs:
        diffs = past_differences(point.parent, parse_scenario(run.scenario_text), point.at)
        if diffs:
            ck.error(node, "from", f"run {run.run_id} cannot fork {point.memory} at step "
                     f"{point.at}: its past differs: {'; '.join(diffs)}")
            return


def _bases(ck: Checker, node, base_dir: Path) -> dict[str, str]:
    """{file stem: scenario text} of ``scenario:`` (one file, or a list of them)."""
    items = node.value if isinstance(node, yaml.SequenceNode) else [node]
    where = (lambda i: f"scenario[{i}]") if isinstance(node, yaml.SequenceNode) else \
        (lambda i: "scenario")
    if not items:
        ck.error(node, "scenario", "expected a scenario file or a non-empty list of them")
    out: dict[str, str] = {}
    for i, item in enumerate(items):
        text = _base(ck, item, base_dir, where(i))
        rel = scalar(item)
        stem = Path(str(rel)).stem
        if text is not None and stem in out:
            ck.error(item, where(i), f"two scenario files named {stem!r}: the runs need "
                     "distinct names")
        elif text is not None:
            out[stem] = text
    return out


def _base(ck: Checker, node, base_dir: Path, where: str = "scenario") -> str | None:
    rel = ck.text(node, where)
    if rel is None:
        return None
    path = base_dir / rel
    try:
        if load_scenario(path).steps is None:
            ck.error(node, where, f"{path} runs until stopped (steps: null); a sweep's runs "
                     "need a last step")
            return None
        return path.read_text()
    except ScenarioError as exc:
        ck.error(node, where, f"{path} is not a valid scenario: {exc.problems[0]}")
    return None


def _seeds(ck: Checker, node) -> tuple[int, ...]:
    if isinstance(node, yaml.SequenceNode):
        seeds = [ck.integer(v, f"seeds[{i}]", minimum=0) for i, v in enumerate(node.value)]
        if not seeds:
            ck.error(node, "seeds", "needs at least one seed")
        if len(set(seeds)) != len(seeds):
            ck.error(node, "seeds", "a seed is listed twice")
        return tuple(s for s in seeds if s is not None)
    f = ck.mapping(node, "seeds", ("first", "count"))
    if set(f) != {"first", "count"}:
        if isinstance(node, yaml.MappingNode):
            ck.error(node, "seeds", "expected a list of seeds or {first: N, count: M}")
        return ()
    first = ck.integer(f["first"][1], "seeds.first", minimum=0)
    count = ck.integer(f["count"][1], "seeds.count", minimum=1)
    return tuple(range(first, first + count)) if first is not None and count is not None else ()


def _grid(ck: Checker, node, base_text: str | None) -> dict[str, list]:
    if not isinstance(node, yaml.MappingNode):
        ck.error(node, "grid", "expected a mapping of scenario fields to lists of values")
        return {}
    grid = {}
    base = yaml.safe_load(base_text) if base_text is not None else None
    for k, v in node.value:
        key = str(k.value)
        if _EVENT_KEY.match(key):
            if base is not None and not _event_field(base, key):
                ck.error(k, f"grid.{key}", "the scenario has no such event field (events[I].at or "
                         "events[I].KIND.ARGUMENT, I counting from 0)")
                continue
        elif key not in GRID_FIELDS:
            hint = difflib.get_close_matches(key, GRID_FIELDS, n=1)
            ck.error(k, f"grid.{key}", "not a scenario field a grid can vary" +
                     (f"; did you mean {hint[0]!r}?" if hint else f"; choose from {', '.join(GRID_FIELDS)}"))
            continue
        if not isinstance(v, yaml.SequenceNode) or not v.value:
            ck.error(v, f"grid.{key}", "expected a non-empty list of values")
            continue
        values = [yaml.safe_load(yaml.serialize(item)) for item in v.value]
        if base is not None:
            for i, (item, value) in enumerate(zip(v.value, values)):
                _check_value(ck, item, f"grid.{key}[{i}]", base, key, value)
        grid[key] = values
    return grid


def _event_field(base: dict, key: str) -> bool:
    """Whether ``events[i].a.b`` names a field of the base scenario's i-th event."""
    m = _EVENT_KEY.match(key)
    events = base.get("events") or []
    i = int(m.group(1))
    if i >= len(events) or not isinstance(events[i], dict):
        return False
    node = events[i]
    for part in m.group(2).split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def _check_value(ck: Checker, node, where: str, base: dict, key: str, value) -> None:
    """Report, at the value's line, what the scenario says of it."""
    try:
        parse_scenario(_with(base, ((key, value),), int(base.get("seed", 0) or 0), "check"),
                       combined=False)  # with the other grid values: each point, below
    except ScenarioError as exc:
        for problem in exc.problems:
            ck.error(node, where, problem.split(": ", 2)[-1])  # its own file:line: field is ours


def load_sweep(path) -> Sweep:
    """Read and validate a sweep file (its scenario relative to it)."""
    path = Path(path)
    text = read_text(path, "sweep", SweepError)
    return parse_sweep(text, source=str(path), base_dir=path.parent)
