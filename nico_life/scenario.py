"""Scenario files: what a run does, and when the world or the body changes.

```yaml
name: shoulder-lock
seed: 7
steps: 3000            # agent steps; null runs until stopped
checkpoint_every: 25   # steps
workspace: table       # where targets lie: table | free
world: nico            # nico (the senses) | paper (the paper's ideal simulator); sets sensing
method: maps-stereo    # readout: maps-stereo | chain-stereo (NICO's world); the paper's world also
                       # paper | local | stereo | maps | chain
sensing: senses        # what the learner knows of its hand (the world's): senses | schema | simulator
reality: nico          # ideal (the body is its URDF) | nico (a real NICO's imperfections) | a file
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
                       # or `bootstrap: none`: no curriculum, learning from the first motion
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}   # babbling iterations per step (0 skips one)
  goals: none                              # practice: none (babbling) | random | interest
  replay_epochs: 1                         # passes over replayed experience per step (0: none)
  reach_attempts: 5                        # per step
  corrective: false                        # a corrective sub-movement after each reach
experience_capacity: 20000                 # samples kept per skill (reservoir sampling; 0: none)
learning: true                             # false: a frozen baseline (reaches, learns nothing)
probe: {every: 100, targets: 100}          # held-out targets reached without learning (every: 0: none)
body: {kind: simulated}                    # or {kind: physical, port: /dev/ttyACM0}: NICO's bus
events:
  - at: 1500
    lock_joint: {joint: r_shoulder_z, angle_deg: 0}
  - at: 2500
    unlock_joint: {joint: r_shoulder_z}
  - at: 2600
    target_region: {center_cm: [35, -15, 80], radius_cm: 8}
  - at: 2700
    sensor_noise: {pixels: 0.5}
```

Only safe YAML is read. Every problem is reported as ``file:line: field: message`` and all of them
are reported at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from nico_life.body.reality import IDEAL, RealityError, check_reality, reality_named
from nico_life.events import EVENT_KINDS
from nico_life.skills.tools.interest import GOALS
from nico_life.skills.tools.options import METHODS, SENSES, SENSINGS, SIMULATOR, WORKSPACES
from nico_life.skills.catalog import SKILLS
from nico_life.skills.tools.readouts import LocalReadout, MapsStereoReadout, readout_named, \
    refusal_in_world
from nico_life.worlds import NICO, PAPER, WORLDS, world_settings
from nico_life.yaml_checks import Checker, describe, foreign_tags, is_null

__all__ = ["BODIES", "BodySettings", "Bootstrap", "Event", "FIELDS", "Field", "GRID_FIELDS", "ProbeSchedule", "Scenario",
           "ScenarioError", "Schedule", "field_rows", "load_scenario", "parse_scenario"]



class ScenarioError(Exception):
    """Invalid scenario; ``problems`` holds one ``file:line: field: message`` per problem."""

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = problems


@dataclass(frozen=True)
class Event:
    at: int
    kind: str
    args: dict

    def describe(self) -> str:
        """``lock_joint(joint=r_shoulder_z, angle_deg=0.0)``: the kind and every argument (what
        ``stats --json`` and the logs carry)."""
        inner = ", ".join(f"{k}={v}" for k, v in self.args.items())
        return f"{self.kind}({inner})"

    def label(self) -> str:
        """``lock r_shoulder_z at 0°``: a short label for tables and plots."""
        return EVENT_KINDS[self.kind].label(self.args)


REQUIRED = object()  # a field without a default


@dataclass(frozen=True)
class Field:
    """One field of a scenario file.

    Attributes:
        path: where it is in the file, dotted (``schedule.babble.arm``).
        kind: ``text``, ``integer``, ``number``, ``boolean``, ``choice`` or ``reality`` (a
            name of :data:`~nico_life.body.reality.REALITIES` or a reality file's path).
        default: its value when the file leaves it out (:data:`REQUIRED`: it may not).
        minimum: an integer's smallest value (a number's must be positive).
        maximum: a number's largest value.
        choices: a choice's values.
        nullable: null is a value (``steps: null`` runs until stopped).
        doc: what it sets, for the docs and ``nico-life scenario fields``.
        grid: whether a sweep's grid may vary it.
    """

    path: str
    kind: str
    default: Any = REQUIRED
    minimum: int | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()
    nullable: bool = False
    doc: str = ""
    grid: bool = True

    def read(self, ck: Checker, node):
        """The value in ``node``, or None after reporting a problem."""
        if self.kind == "text":
            return ck.text(node, self.path)
        if self.kind == "choice":
            return ck.choice(node, self.path, self.choices)
        if self.kind == "boolean":
            return ck.boolean(node, self.path)
        if self.kind == "reality":
            value = ck.text(node, self.path)
            try:
                return None if value is None else check_reality(value)
            except RealityError as exc:
                ck.error(node, self.path, str(exc))
                return None
        if self.kind == "number":
            value = ck.number(node, self.path, positive=True)
            if value is not None and self.maximum is not None and value > self.maximum:
                ck.error(node, self.path, f"must be <= {self.maximum}, got {value}")
                return None
            return value
        return ck.integer(node, self.path, minimum=self.minimum, allow_null=self.nullable)


BODIES = ("simulated", "physical")

# every field of a scenario file but its events: the parser, the sweep's grid and the docs read it
FIELDS: tuple[Field, ...] = (
    Field("name", "text", doc="the run's name", grid=False),
    Field("seed", "integer", minimum=0, doc="seeds every random choice of the run", grid=False),
    Field("steps", "integer", minimum=1, nullable=True,
          doc="agent steps (null: until stopped)"),
    Field("checkpoint_every", "integer", 25, minimum=1, doc="steps between checkpoints"),
    Field("workspace", "choice", "table", choices=WORKSPACES, doc="where reach targets lie"),
    Field("world", "choice", NICO, choices=tuple(WORLDS),
          doc="nico (NICO's world: the senses; the readouts fit for them) or paper (the paper's "
              "world: its ideal simulator reports the hand; every readout): sets sensing, which "
              "a scenario may still set alone (memories from before worlds: paper)"),
    Field("reality", "reality", IDEAL,
          doc="how the simulated NICO differs from its URDF: ideal (not at all: the paper's "
              "simulator), nico (a physical NICO's build, servos and cameras, every number with "
              "its source) or a reality file's path (relative to the scenario's folder) with "
              "the numbers of your own robot (the world's; memories from before it: ideal)"),
    Field("method", "choice", MapsStereoReadout.name, choices=METHODS,
          doc="the readout every skill is given (memories from before sensing: local)"),
    Field("sensing", "choice", SENSES, choices=SENSINGS,
          doc="what the learner knows of where its hand is: senses (the eyes see it, touch "
              "feels it), schema (forward kinematics of the encoder readings: the baseline the "
              "eyes are measured against) or simulator (the physics reports it, as the paper's "
              "simulator did; memories from before sensing: simulator)"),
    *(Field(f"bootstrap.{s.name}_iterations", "integer", s.bootstrap, minimum=1,
            doc=f"babbling iterations of the curriculum's {s.name} stage") for s in SKILLS),
    Field("bootstrap.epochs", "integer", 40, minimum=1,
          doc="GWR epochs per learning call of the curriculum"),
    *(Field(f"schedule.babble.{s.name}", "integer", s.babble, minimum=0,
            doc=f"{s.name} practice iterations per step (0 skips it)") for s in SKILLS),
    Field("schedule.goals", "choice", GOALS[0], choices=GOALS,
          doc="how the gaze and eye-hand skills practise: none (the paper's babbling, and on a "
              "table the put-downs), or goal babbling with goals drawn uniformly (random) or by "
              "the learning progress of regions of the sensed space (interest)"),
    Field("schedule.replay_epochs", "integer", 1, minimum=0,
          doc="passes over replayed experience per step (0: none)"),
    Field("schedule.reach_attempts", "integer", 5, minimum=1, doc="reach attempts per step"),
    Field("schedule.corrective", "boolean", False,
          doc="each reach (and probe reach) makes a corrective sub-movement from the seen error "
              "after the first (false: the paper's one-shot reach)"),
    Field("experience_capacity", "integer", 20000, minimum=0,
          doc="samples each skill remembers (reservoir sampling; 0: none, replay is skipped and "
              "the readout answers from the maps: method maps or maps-stereo)"),
    Field("learning", "boolean", True,
          doc="false: after its bootstrap the agent reaches and probes but learns nothing (the "
              "paper's original model, a frozen baseline)"),
    Field("probe.every", "integer", 100, minimum=0,
          doc="steps between probes of held-out targets (0: none)"),
    Field("probe.targets", "integer", 100, minimum=1, doc="the probe's held-out targets"),
    # the paper's a_T of the arm's motor map (skills.arm.MOTOR_PARAMS; a test keeps them equal)
    Field("maps.arm_motor_activity_threshold", "number", 0.1, maximum=1.0,
          doc="a_T of the arm's motor map, in (0, 1] (the paper's 0.1): a neuron is added where "
              "the nearest one's activity exp(-distance in degrees) falls below it, so a smaller "
              "one grows fewer neurons (the cap stays: 6000, 3000 with the maps readouts); the "
              "maps readouts' accuracy lives on them"),
    Field("body.kind", "choice", "simulated", choices=BODIES, grid=False,
          doc="the NICO that learns: simulated (MuJoCo, in this process) or physical (over "
              "NICO's Dynamixel bus, or a virtual bus's: `nico-life virtual-bus`)"),
    Field("body.port", "text", None, grid=False,
          doc="the physical NICO's serial port (or `run --port`)"),
    Field("body.motors", "text", None, grid=False,
          doc="its motor table: nico_humanoid_upper, simulated_nico or a JSON file in the shape "
              "of NICO-software's (default: a virtual bus's own, else nico_humanoid_upper)"),
    Field("body.cameras", "text", None, grid=False,
          doc="the eyes' cameras, RIGHT,LEFT: OpenCV device indices or paths (default: a "
              "virtual bus's own, else 0,1)"),
    Field("body.truth", "boolean", True, grid=False,
          doc="false: over a virtual bus, run as on a physical NICO, with no scorer's truth (no "
              "probe; success is touch)"),
    Field("snapshots.every", "integer", 500, minimum=0, grid=False,
          doc="steps between whole copies of the memory, to restore or fork from (0: none)"),
    Field("snapshots.keep", "integer", 5, minimum=1, grid=False,
          doc="the newest snapshots kept (and one per decade of steps before them)"),
)
FIELD = {f.path: f for f in FIELDS}
GRID_FIELDS = tuple(f.path for f in FIELDS if f.grid)  # what a sweep's grid may vary


@dataclass(frozen=True)
class Bootstrap:
    """The curriculum a run starts with: babbling iterations by skill name, GWR epochs."""

    iterations: dict[str, int]
    epochs: int

    @property
    def none(self) -> bool:
        """``bootstrap: none``: no curriculum; the agent learns from its first motion."""
        return not any(self.iterations.values())


@dataclass(frozen=True)
class Schedule:
    """One lifelong step: practice iterations by skill name, replay, reach attempts."""

    babble: dict[str, int]
    replay_epochs: int
    reach_attempts: int
    corrective: bool = False
    goals: str = GOALS[0]


@dataclass(frozen=True)
class ProbeSchedule:
    """How often the probe runs (0: never) and over how many held-out targets."""

    every: int
    targets: int


@dataclass(frozen=True)
class SnapshotSchedule:
    """``snapshots:``: a whole copy of the memory every ``every`` steps, ``keep`` of them kept."""

    every: int
    keep: int


@dataclass(frozen=True)
class MapSettings:
    """The GWR parameters a scenario may set (the rest are the paper's Table I)."""

    arm_motor_activity_threshold: float = 0.1


@dataclass(frozen=True)
class BodySettings:
    """``body:``: the simulated NICO, or a physical one on ``port`` (with its motor table)."""

    kind: str = "simulated"
    port: str | None = None
    motors: str | None = None
    truth: bool = True
    cameras: str | None = None  # "RIGHT,LEFT"

    def camera_sources(self) -> dict[str, str] | None:
        """``{"right": source, "left": source}`` from :attr:`cameras` (None: the default)."""
        if not self.cameras:
            return None
        parts = [p.strip() for p in self.cameras.split(",")]
        if len(parts) != 2 or not all(parts):
            raise ValueError(f"cameras {self.cameras!r}: expected RIGHT,LEFT (e.g. 0,1 or "
                             "/dev/video2,/dev/video4)")
        return dict(zip(("right", "left"), parts))

    @property
    def physical(self) -> bool:
        return self.kind == "physical"


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario file (its fields in :data:`FIELDS`)."""

    name: str
    seed: int
    steps: int | None
    checkpoint_every: int
    workspace: str
    world: str
    reality: str
    method: str
    sensing: str
    bootstrap: Bootstrap
    schedule: Schedule
    experience_capacity: int
    learning: bool
    probe: ProbeSchedule
    snapshots: SnapshotSchedule
    maps: MapSettings = MapSettings()
    body: BodySettings = BodySettings()
    events: tuple[Event, ...] = ()
    text: str = ""
    source: str = "<scenario>"

    def events_at(self, step: int) -> list[Event]:
        return [e for e in self.events if e.at == step]


def _assemble(values: dict[str, Any], **rest) -> Scenario:
    """A :class:`Scenario` from {field path: value} (every field of :data:`FIELDS`)."""
    v = values
    return Scenario(
        **{f.path: v[f.path] for f in FIELDS if "." not in f.path},
        bootstrap=Bootstrap({s.name: v[f"bootstrap.{s.name}_iterations"] for s in SKILLS},
                            v["bootstrap.epochs"]),
        schedule=Schedule({s.name: v[f"schedule.babble.{s.name}"] for s in SKILLS},
                          v["schedule.replay_epochs"], v["schedule.reach_attempts"],
                          v["schedule.corrective"], v["schedule.goals"]),
        probe=ProbeSchedule(v["probe.every"], v["probe.targets"]),
        snapshots=SnapshotSchedule(v["snapshots.every"], v["snapshots.keep"]),
        maps=MapSettings(v["maps.arm_motor_activity_threshold"]),
        body=BodySettings(v["body.kind"], v["body.port"], v["body.motors"], v["body.truth"],
                          v["body.cameras"]),
        **rest)


def _tree(paths) -> dict:
    """The nesting of dotted paths: {"schedule": {"babble": {"arm": "schedule.babble.arm"}}}."""
    tree: dict = {}
    for path in paths:
        *parents, leaf = path.split(".")
        node = tree
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = path
    return tree


_TREE = _tree(f.path for f in FIELDS)


# what a scenario without these fields meant to memories written before the field existed
LEGACY_DEFAULTS = {"method": LocalReadout.name, "sensing": SIMULATOR, "world": PAPER,
                   "reality": IDEAL}


def parse_scenario(text: str, *, source: str = "<scenario>",
                   defaults: dict[str, Any] | None = None, combined: bool = True) -> Scenario:
    """Validate scenario text; raise :class:`ScenarioError` listing every problem.

    Args:
        defaults: {field path: value} for the fields the text leaves out, instead of
            :data:`FIELDS`' (a memory goes on with what it was started with).
        combined: also check what the fields ask together (a sensing and what it cannot do);
            a sweep checks one grid value alone without it, and each grid point with it.
    """
    ck = Checker(source)
    root = _compose(text, source)
    root, no_bootstrap = _without_bootstrap(ck, root)
    found: dict[str, Any] = {}  # field path -> its value; a path whose value is wrong is absent
    given: set[str] = set()  # the paths the file gives, right or wrong
    top = _read(ck, root, {**_TREE, "events": None}, "", found, given)
    for f in FIELDS:
        if f.default is REQUIRED and f.path not in given and isinstance(root, yaml.MappingNode):
            ck.error(root, f.path, "required" + (" (null runs until stopped)" if f.nullable else ""))
    events = _events(ck, top["events"][1], found.get("steps")) if "events" in top else []
    values = {f.path: found.get(f.path, (defaults or {}).get(f.path, f.default)) for f in FIELDS}
    _resolve_world(values, given, defaults or {}, from_nothing=no_bootstrap)
    if no_bootstrap:
        values.update({f"bootstrap.{s.name}_iterations": 0 for s in SKILLS})
    if combined and not ck.problems:
        refused = _check_world(ck, root, values, no_bootstrap)
        _check_sensing(ck, root, values, method_refused=refused)
        _check_body(ck, root, values)
        _check_reality(ck, root, values, source)
    if ck.problems:
        raise ScenarioError(ck.problems)
    return _assemble(values, events=tuple(sorted(events, key=lambda e: e.at)), text=text,
                     source=source)


NO_BOOTSTRAP = "none"  # `bootstrap: none`


def _without_bootstrap(ck: Checker, root):
    """``root`` without a ``bootstrap: none`` (a start from nothing), and whether it had one; a
    bootstrap that is neither a mapping nor ``none`` is reported."""
    if not isinstance(root, yaml.MappingNode):
        return root, False
    node = next((v for k, v in root.value if k.value == "bootstrap"), None)
    if not isinstance(node, yaml.ScalarNode):
        return root, False
    if node.value != NO_BOOTSTRAP:
        ck.error(node, "bootstrap", f"expected a mapping of the curriculum's sizes "
                 f"({', '.join(f'{s.name}_iterations' for s in SKILLS)}, epochs) or "
                 f"{NO_BOOTSTRAP} (a start from nothing), got {describe(node)}")
    rest = yaml.MappingNode(root.tag, [(k, v) for k, v in root.value if k.value != "bootstrap"],
                            start_mark=root.start_mark, end_mark=root.end_mark)
    return rest, node.value == NO_BOOTSTRAP


def _node(root, path: str):
    """The value node at a dotted ``path`` of the mapping ``root`` (None: not in the file)."""
    node = root
    for key in path.split("."):
        if not isinstance(node, yaml.MappingNode):
            return None
        node = next((v for k, v in node.value if k.value == key), None)
    return node


def _resolve_world(values: dict, given: set, defaults: dict, *, from_nothing: bool) -> None:
    """Put the world's settings (``from_nothing``: for a start from nothing) in ``values``
    where the file does not set them: over ``defaults`` when the file names the world, under
    them when it does not (a memory goes on with what it resolved)."""
    settings = world_settings(values["world"]).fields(from_nothing=from_nothing)
    for path, value in settings.items():
        if path not in given and ("world" in given or path not in defaults):
            values[path] = value


def _check_world(ck: Checker, root, values: dict, from_nothing: bool) -> bool:
    """A readout the world does not offer (or not from nothing), at the field that asks it;
    whether it was refused."""
    why = refusal_in_world(values["method"], world=world_settings(values["world"]),
                           from_nothing=from_nothing)
    if why:
        ck.error(_node(root, "method") or _node(root, "world") or root, "method", why)
    return bool(why)


def _check_sensing(ck: Checker, root, values: dict, *, method_refused: bool = False) -> None:
    """What a sensing other than the simulator cannot do, reported at the field that asks it
    (the method's once: ``method_refused``, the world refused it already)."""
    sensing = values["sensing"]
    if sensing == SIMULATOR:
        return
    where = _node(root, "sensing") or root
    if values["schedule.corrective"]:
        ck.error(_node(root, "schedule.corrective") or where, "schedule.corrective",
                 f"a corrective sub-movement steps by the hand's seen error, which sensing "
                 f"{sensing} does not give of an empty hand; set it false, or sensing: simulator")
    if values["workspace"] == "free" and readout_named(values["method"]).eyes != 2 and \
            not method_refused:
        ck.error(_node(root, "method") or where, "method",
                 f"{values['method']} has one eye, which cannot sense a hand's depth off the "
                 f"table (sensing {sensing}, workspace free); use a two-eyed method (stereo, "
                 "maps-stereo) or sensing: simulator")


def reality_path(name: str, source: str) -> str:
    """A reality file's path as a scenario names it: relative to the scenario's folder (a
    built-in name as it is)."""
    if not name.endswith((".yaml", ".yml")) or Path(name).is_absolute():
        return name
    base = Path(source).parent if not source.startswith("<") else Path(".")
    return str(base / name)


def _check_reality(ck: Checker, root, values: dict, source: str) -> None:
    """A reality file that cannot be read, or a wrong field in it (its own file:line: field);
    a physical NICO is its own reality."""
    name = values["reality"]
    try:
        reality_named(reality_path(name, source))
    except RealityError as exc:
        ck.problems.append(str(exc))
        return
    if values["body.kind"] == "physical" and name != IDEAL and "reality" in \
            {k.value for k, _ in getattr(root, "value", [])}:
        ck.error(_node(root, "reality") or root, "reality",
                 "a physical NICO is its own reality; leave reality out (a virtual bus takes "
                 "`nico-life virtual-bus --reality`)")


def _check_body(ck: Checker, root, values: dict) -> None:
    """A physical NICO learns from its senses: the simulator's truth is not there to report."""
    if values["body.kind"] == "physical" and values["sensing"] == SIMULATOR:
        ck.error(_node(root, "sensing") or root, "sensing",
                 "a physical NICO has no simulator to report where its hand is; use sensing: "
                 "senses (or schema)")


def _read(ck: Checker, node, tree: dict, where: str, found: dict, given: set) -> dict:
    """Check the mapping ``node`` against ``tree`` (a level of :data:`_TREE`), putting each
    field's value in ``found`` and its path in ``given``; returns the level's {key: (key node,
    value node)}."""
    level = ck.mapping(node, where, tuple(tree))
    for key, (_, value) in level.items():
        sub = tree[key]
        if isinstance(sub, dict):
            _read(ck, value, sub, f"{where}.{key}" if where else key, found, given)
        elif sub is not None:
            given.add(sub)
            got = FIELD[sub].read(ck, value)
            if got is not None or (FIELD[sub].nullable and is_null(value)):
                found[sub] = got
    return level


def field_rows() -> list[tuple[str, str, str]]:
    """(path, default, what it sets) for each field: the table of the docs."""
    def shown(f: Field) -> str:
        return "required" if f.default is REQUIRED else str(f.default)
    return [(f.path, shown(f), f.doc) for f in FIELDS]


def _compose(text: str, source: str):
    """The YAML node tree of ``text``: plain YAML only, never empty."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else 1
        raise ScenarioError([f"{source}:{line}: (yaml): {getattr(exc, 'problem', None) or exc}"]) from None
    if root is None:
        raise ScenarioError([f"{source}:1: (file): empty scenario; it needs name, seed and steps"])
    tags = list(foreign_tags(root))
    if tags:  # e.g. !!python/object: safe loading would refuse it; say so plainly
        raise ScenarioError([f"{source}:{n.start_mark.line + 1}: (yaml): tag {n.tag!r} is not "
                             "allowed; scenario files are plain YAML" for n in tags])
    return root


def _events(ck: Checker, node, steps: int | None) -> list[Event]:
    if is_null(node):
        return []
    if not isinstance(node, yaml.SequenceNode):
        ck.error(node, "events", f"expected a list of events, got {describe(node)}")
        return []
    events = [_event(ck, item, f"events[{i}]", steps) for i, item in enumerate(node.value)]
    return [e for e in events if e is not None]


def _event(ck: Checker, node, where: str, steps: int | None) -> Event | None:
    fields = ck.mapping(node, where, ("at", *EVENT_KINDS))
    if not fields:
        return None
    kinds = [k for k in fields if k != "at"]
    if "at" not in fields:
        ck.error(node, f"{where}.at", "required: the step the event happens at")
    if len(kinds) != 1:
        ck.error(node, where, f"needs exactly one of {', '.join(EVENT_KINDS)}, got "
                 f"{', '.join(kinds) or 'none'}")
        return None
    at = ck.integer(fields["at"][1], f"{where}.at", minimum=0) if "at" in fields else None
    if at is not None and steps is not None and at >= steps:
        ck.error(fields["at"][1], f"{where}.at", f"step {at} is after the last step ({steps - 1})")
        at = None
    kind = kinds[0]
    args = EVENT_KINDS[kind].parse(ck, fields[kind][1], f"{where}.{kind}")
    return None if at is None or args is None else Event(at, kind, args)


def read_text(path: Path, kind: str, error=None) -> str:
    """The text of a ``kind`` file (scenario, sweep), or ``error`` (a ScenarioError class) naming
    the file."""
    error = error or ScenarioError
    try:
        return path.read_text()
    except FileNotFoundError:
        raise error([f"{path}:1: (file): no such {kind} file"]) from None
    except (IsADirectoryError, UnicodeDecodeError, PermissionError) as exc:
        raise error([f"{path}:1: (file): cannot be read as text ({exc.__class__.__name__})"]) from None


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    return parse_scenario(read_text(path, "scenario"), source=str(path))
