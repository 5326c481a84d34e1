"""Scenario files: what a run does, and when the world or the body changes.

```yaml
name: shoulder-lock
seed: 7
steps: 3000            # agent steps; null runs until stopped
checkpoint_every: 25   # steps
workspace: table       # where targets lie: table | free
method: local          # readout: paper | local | stereo (two eyes)
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}   # babbling iterations per step (0 skips one)
  replay_epochs: 1                         # passes over replayed experience per step (0: none)
  reach_attempts: 5                        # per step
experience_capacity: 20000                 # samples kept per skill (reservoir sampling)
probe: {every: 100, targets: 100}          # held-out targets reached without learning (every: 0: none)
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

import difflib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from nico_life.body.kinematics import HEAD, JOINTS, RIGHT_ARM
from nico_life.skills.options import METHODS, WORKSPACES

__all__ = ["Scenario", "Event", "ScenarioError", "load_scenario", "parse_scenario"]

EVENT_KINDS = ("lock_joint", "unlock_joint", "target_region", "sensor_noise")
MOVABLE_JOINTS = HEAD + RIGHT_ARM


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
        return _EVENT_LABELS[self.kind](self.args)


@dataclass(frozen=True)
class Scenario:
    name: str
    seed: int
    steps: int | None
    checkpoint_every: int = 25
    workspace: str = "table"
    method: str = "local"
    gaze_iterations: int = 1000
    arm_iterations: int = 1000
    eye_hand_iterations: int = 1000
    epochs: int = 40
    babble_gaze: int = 2
    babble_arm: int = 5
    babble_eye_hand: int = 2
    replay_epochs: int = 1
    reach_attempts: int = 5
    experience_capacity: int = 20000
    probe_every: int = 100
    probe_targets: int = 100
    events: tuple[Event, ...] = field(default_factory=tuple)
    text: str = ""
    source: str = "<scenario>"

    def events_at(self, step: int) -> list[Event]:
        return [e for e in self.events if e.at == step]

    @property
    def bootstrap_iterations(self) -> dict[str, int]:
        """Babbling iterations of the bootstrap curriculum, by skill name."""
        return {"gaze": self.gaze_iterations, "arm": self.arm_iterations,
                "eye_hand": self.eye_hand_iterations}

    @property
    def babble(self) -> dict[str, int]:
        """Babbling iterations per agent step, by skill name."""
        return {"gaze": self.babble_gaze, "arm": self.babble_arm, "eye_hand": self.babble_eye_hand}


# ------------------------------------------------------------------------------ the validator
class _Checker:
    def __init__(self, source: str):
        self.source = source
        self.problems: list[str] = []

    def error(self, node, where: str, message: str) -> None:
        line = node.start_mark.line + 1 if node is not None else 1
        self.problems.append(f"{self.source}:{line}: {where}: {message}")

    def mapping(self, node, where: str, allowed: tuple[str, ...]) -> dict[str, tuple[Any, Any]]:
        """{key: (key node, value node)} of a YAML mapping, reporting unknown keys."""
        if not isinstance(node, yaml.MappingNode):
            self.error(node, where, f"expected a mapping, got {_kind(node)}")
            return {}
        out = {}
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else None
            name = f"{where}.{key}" if where else str(key)
            if key not in allowed:
                hint = difflib.get_close_matches(str(key), allowed, n=1)
                self.error(k, name, "unknown key" + (f"; did you mean {hint[0]!r}?" if hint else
                                                      f"; known keys: {', '.join(allowed)}"))
            elif key in out:
                self.error(k, name, "given twice")
            else:
                out[key] = (k, v)
        return out

    def integer(self, node, where: str, *, minimum: int, allow_null: bool = False):
        if allow_null and _is_null(node):
            return None
        value = _scalar(node)
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(node, where, f"expected an integer{' or null' if allow_null else ''}, got "
                       f"{_describe(node)}")
            return None
        if value < minimum:
            self.error(node, where, f"must be {'positive' if minimum == 1 else f'>= {minimum}'}, "
                       f"got {value}")
            return None
        return value

    def number(self, node, where: str, *, minimum: float | None = None, positive: bool = False):
        value = _scalar(node)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value \
                or value in (float("inf"), float("-inf")):
            self.error(node, where, f"expected a finite number, got {_describe(node)}")
            return None
        if positive and value <= 0:
            self.error(node, where, f"must be positive, got {value}")
            return None
        if minimum is not None and value < minimum:
            self.error(node, where, f"must be >= {minimum}, got {value}")
            return None
        return float(value)

    def choice(self, node, where: str, choices: tuple[str, ...]):
        value = _scalar(node)
        if not isinstance(value, str) or value not in choices:
            hint = difflib.get_close_matches(str(value), choices, n=1)
            self.error(node, where, f"{_describe(node)} is not one of {', '.join(choices)}"
                       + (f"; did you mean {hint[0]!r}?" if hint else ""))
            return None
        return value

    def text(self, node, where: str):
        value = _scalar(node)
        if not isinstance(value, str) or not value.strip():
            self.error(node, where, f"expected a non-empty string, got {_describe(node)}")
            return None
        return value


_PLAIN_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "map", "seq")}


def _foreign_tags(node):
    if node.tag not in _PLAIN_TAGS:
        yield node
    children = node.value if isinstance(node, (yaml.SequenceNode, yaml.MappingNode)) else []
    for child in children:
        for sub in (child if isinstance(child, tuple) else (child,)):
            yield from _foreign_tags(sub)


def _scalar(node):
    if not isinstance(node, yaml.ScalarNode):
        return node  # a mapping or sequence: the type checks report it
    return yaml.SafeLoader(" ").construct_object(node) if node is not None else None


def _is_null(node) -> bool:
    return isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null"


def _kind(node) -> str:
    return {yaml.MappingNode: "a mapping", yaml.SequenceNode: "a list"}.get(type(node), "a value")


def _describe(node) -> str:
    if isinstance(node, yaml.ScalarNode):
        return repr(_scalar(node)) if not _is_null(node) else "null"
    return _kind(node)


TOP = ("name", "seed", "steps", "checkpoint_every", "workspace", "method", "bootstrap", "schedule",
       "experience_capacity", "probe", "events")
BOOTSTRAP = ("gaze_iterations", "arm_iterations", "eye_hand_iterations", "epochs")
SCHEDULE = ("babble", "replay_epochs", "reach_attempts")
BABBLE = ("gaze", "arm", "eye_hand")
PROBE = ("every", "targets")


def parse_scenario(text: str, *, source: str = "<scenario>") -> Scenario:
    """Validate scenario text; raise :class:`ScenarioError` listing every problem."""
    ck = _Checker(source)
    root = _compose(text, source)
    top = ck.mapping(root, "", TOP)
    for key in ("name", "seed", "steps"):
        if key not in top and isinstance(root, yaml.MappingNode):
            ck.error(root, key, "required" + (" (null runs until stopped)" if key == "steps" else ""))
    values = _top_values(ck, top)
    if "bootstrap" in top:
        for key, (_, v) in ck.mapping(top["bootstrap"][1], "bootstrap", BOOTSTRAP).items():
            values[key] = ck.integer(v, f"bootstrap.{key}", minimum=1)
    if "schedule" in top:
        values.update(_schedule_values(ck, top["schedule"][1]))
    if "probe" in top:
        for key, (_, v) in ck.mapping(top["probe"][1], "probe", PROBE).items():
            values[f"probe_{key}"] = ck.integer(v, f"probe.{key}", minimum=0 if key == "every" else 1)
    events = _events(ck, top["events"][1], values.get("steps")) if "events" in top else []
    if ck.problems:
        raise ScenarioError(ck.problems)
    values = {k: v for k, v in values.items() if v is not None or k == "steps"}
    return Scenario(**values, events=tuple(sorted(events, key=lambda e: e.at)), text=text,
                    source=source)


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
    tags = list(_foreign_tags(root))
    if tags:  # e.g. !!python/object: safe loading would refuse it; say so plainly
        raise ScenarioError([f"{source}:{n.start_mark.line + 1}: (yaml): tag {n.tag!r} is not "
                             "allowed; scenario files are plain YAML" for n in tags])
    return root


def _top_values(ck: _Checker, top: dict) -> dict[str, Any]:
    checks = {
        "name": lambda n: ck.text(n, "name"),
        "seed": lambda n: ck.integer(n, "seed", minimum=0),
        "steps": lambda n: ck.integer(n, "steps", minimum=1, allow_null=True),
        "checkpoint_every": lambda n: ck.integer(n, "checkpoint_every", minimum=1),
        "experience_capacity": lambda n: ck.integer(n, "experience_capacity", minimum=1),
        "workspace": lambda n: ck.choice(n, "workspace", WORKSPACES),
        "method": lambda n: ck.choice(n, "method", METHODS),
    }
    return {key: check(top[key][1]) for key, check in checks.items() if key in top}


def _schedule_values(ck: _Checker, node) -> dict[str, Any]:
    sched = ck.mapping(node, "schedule", SCHEDULE)
    values: dict[str, Any] = {}
    if "babble" in sched:
        for key, (_, v) in ck.mapping(sched["babble"][1], "schedule.babble", BABBLE).items():
            values[f"babble_{key}"] = ck.integer(v, f"schedule.babble.{key}", minimum=0)
    if "replay_epochs" in sched:
        values["replay_epochs"] = ck.integer(sched["replay_epochs"][1], "schedule.replay_epochs",
                                             minimum=0)
    if "reach_attempts" in sched:
        values["reach_attempts"] = ck.integer(sched["reach_attempts"][1],
                                              "schedule.reach_attempts", minimum=1)
    return values


def _events(ck: _Checker, node, steps: int | None) -> list[Event]:
    if _is_null(node):
        return []
    if not isinstance(node, yaml.SequenceNode):
        ck.error(node, "events", f"expected a list of events, got {_describe(node)}")
        return []
    events = [_event(ck, item, f"events[{i}]", steps) for i, item in enumerate(node.value)]
    return [e for e in events if e is not None]


def _event(ck: _Checker, node, where: str, steps: int | None) -> Event | None:
    fields = ck.mapping(node, where, ("at",) + EVENT_KINDS)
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
    args = _EVENT_ARGS[kind](ck, fields[kind][1], f"{where}.{kind}")
    return None if at is None or args is None else Event(at, kind, args)


def _fields(ck: _Checker, body, where: str, keys: tuple[str, ...]) -> dict[str, Any]:
    """{key: value node} of an event's mapping, each missing key reported as required."""
    found = ck.mapping(body, where, keys)
    for key in keys:
        if key not in found and isinstance(body, yaml.MappingNode):
            ck.error(body, f"{where}.{key}", "required")
    return {k: v for k, (_, v) in found.items()}


def _lock_joint(ck: _Checker, body, w: str) -> dict | None:
    f = _fields(ck, body, w, ("joint", "angle_deg"))
    joint = ck.choice(f["joint"], f"{w}.joint", MOVABLE_JOINTS) if "joint" in f else None
    angle = ck.number(f["angle_deg"], f"{w}.angle_deg") if "angle_deg" in f else None
    if joint and angle is not None:
        spec = JOINTS[joint]
        if not spec.lower_deg <= angle <= spec.upper_deg:
            ck.error(f["angle_deg"], f"{w}.angle_deg", f"{angle} degrees is outside "
                     f"{joint}'s range [{spec.lower_deg}, {spec.upper_deg}]")
            return None
    return None if joint is None or angle is None else {"joint": joint, "angle_deg": angle}


def _unlock_joint(ck: _Checker, body, w: str) -> dict | None:
    f = _fields(ck, body, w, ("joint",))
    joint = ck.choice(f["joint"], f"{w}.joint", MOVABLE_JOINTS) if "joint" in f else None
    return None if joint is None else {"joint": joint}


def _target_region(ck: _Checker, body, w: str) -> dict | None:
    f = _fields(ck, body, w, ("center_cm", "radius_cm"))
    center = None
    if "center_cm" in f:
        c = f["center_cm"]
        if not isinstance(c, yaml.SequenceNode) or len(c.value) != 3:
            ck.error(c, f"{w}.center_cm", f"expected [x, y, z] in cm, got {_describe(c)}")
        else:
            center = [ck.number(v, f"{w}.center_cm[{i}]") for i, v in enumerate(c.value)]
            center = None if None in center else center
    radius = ck.number(f["radius_cm"], f"{w}.radius_cm", positive=True) if "radius_cm" in f else None
    return None if center is None or radius is None else {"center_cm": center, "radius_cm": radius}


def _sensor_noise(ck: _Checker, body, w: str) -> dict | None:
    f = _fields(ck, body, w, ("pixels",))
    px = ck.number(f["pixels"], f"{w}.pixels", minimum=0.0) if "pixels" in f else None
    return None if px is None else {"pixels": px}


# each event kind's arguments: (checker, YAML node, where) -> args, or None after reporting
_EVENT_ARGS = {"lock_joint": _lock_joint, "unlock_joint": _unlock_joint,
               "target_region": _target_region, "sensor_noise": _sensor_noise}


def _number(v: float) -> str:
    return f"{float(v):g}"


# each event kind's short label, from its arguments
_EVENT_LABELS = {
    "lock_joint": lambda a: f"lock {a['joint']} at {_number(a['angle_deg'])}°",
    "unlock_joint": lambda a: f"unlock {a['joint']}",
    "target_region": lambda a: f"targets within {_number(a['radius_cm'])} cm of "
                               f"({', '.join(_number(c) for c in a['center_cm'])})",
    "sensor_noise": lambda a: f"eye noise {_number(a['pixels'])} px",
}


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
