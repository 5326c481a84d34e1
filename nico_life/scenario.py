"""Scenario files: what a run does, and when the world or the body changes.

```yaml
name: shoulder-lock
seed: 7
steps: 3000            # agent steps; null runs until stopped
checkpoint_every: 25   # steps
workspace: table       # where targets lie: table | free
method: local          # readout: paper | local
bootstrap: {gaze_iterations: 1000, arm_iterations: 1000, eye_hand_iterations: 1000, epochs: 40}
schedule:
  babble: {gaze: 2, arm: 5, eye_hand: 2}   # babbling iterations per step (0 skips one)
  replay_epochs: 1                         # passes over replayed experience per step (0: none)
  reach_attempts: 5                        # per step
experience_capacity: 20000                 # samples kept per skill (reservoir sampling)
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
        inner = ", ".join(f"{k}={v}" for k, v in self.args.items())
        return f"{self.kind}({inner})"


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
       "experience_capacity", "events")
BOOTSTRAP = ("gaze_iterations", "arm_iterations", "eye_hand_iterations", "epochs")
SCHEDULE = ("babble", "replay_epochs", "reach_attempts")
BABBLE = ("gaze", "arm", "eye_hand")


def parse_scenario(text: str, *, source: str = "<scenario>") -> Scenario:
    """Validate scenario text; raise :class:`ScenarioError` listing every problem."""
    ck = _Checker(source)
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
    top = ck.mapping(root, "", TOP)
    values: dict[str, Any] = {}
    for key in ("name", "seed", "steps"):
        if key not in top and isinstance(root, yaml.MappingNode):
            ck.error(root, key, "required" + (" (null runs until stopped)" if key == "steps" else ""))
    if "name" in top:
        values["name"] = ck.text(top["name"][1], "name")
    if "seed" in top:
        values["seed"] = ck.integer(top["seed"][1], "seed", minimum=0)
    if "steps" in top:
        values["steps"] = ck.integer(top["steps"][1], "steps", minimum=1, allow_null=True)
    if "checkpoint_every" in top:
        values["checkpoint_every"] = ck.integer(top["checkpoint_every"][1], "checkpoint_every", minimum=1)
    if "experience_capacity" in top:
        values["experience_capacity"] = ck.integer(top["experience_capacity"][1],
                                                   "experience_capacity", minimum=1)
    if "workspace" in top:
        values["workspace"] = ck.choice(top["workspace"][1], "workspace", WORKSPACES)
    if "method" in top:
        values["method"] = ck.choice(top["method"][1], "method", METHODS)
    if "bootstrap" in top:
        for key, (_, v) in ck.mapping(top["bootstrap"][1], "bootstrap", BOOTSTRAP).items():
            values[key] = ck.integer(v, f"bootstrap.{key}", minimum=1)
    if "schedule" in top:
        sched = ck.mapping(top["schedule"][1], "schedule", SCHEDULE)
        if "babble" in sched:
            for key, (_, v) in ck.mapping(sched["babble"][1], "schedule.babble", BABBLE).items():
                values[f"babble_{key}"] = ck.integer(v, f"schedule.babble.{key}", minimum=0)
        if "replay_epochs" in sched:
            values["replay_epochs"] = ck.integer(sched["replay_epochs"][1], "schedule.replay_epochs",
                                                 minimum=0)
        if "reach_attempts" in sched:
            values["reach_attempts"] = ck.integer(sched["reach_attempts"][1],
                                                  "schedule.reach_attempts", minimum=1)
    events: list[Event] = []
    if "events" in top:
        node = top["events"][1]
        if _is_null(node):
            pass
        elif not isinstance(node, yaml.SequenceNode):
            ck.error(node, "events", f"expected a list of events, got {_describe(node)}")
        else:
            for i, item in enumerate(node.value):
                ev = _event(ck, item, f"events[{i}]", values.get("steps"))
                if ev is not None:
                    events.append(ev)
    if ck.problems:
        raise ScenarioError(ck.problems)
    values = {k: v for k, v in values.items() if v is not None or k == "steps"}
    return Scenario(**values, events=tuple(sorted(events, key=lambda e: e.at)), text=text,
                    source=source)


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
    body = fields[kind][1]
    w = f"{where}.{kind}"
    args: dict[str, Any] = {}
    if kind == "lock_joint":
        f = ck.mapping(body, w, ("joint", "angle_deg"))
        for key in ("joint", "angle_deg"):
            if key not in f and f is not None and isinstance(body, yaml.MappingNode):
                ck.error(body, f"{w}.{key}", "required")
        joint = ck.choice(f["joint"][1], f"{w}.joint", MOVABLE_JOINTS) if "joint" in f else None
        angle = ck.number(f["angle_deg"][1], f"{w}.angle_deg") if "angle_deg" in f else None
        if joint and angle is not None:
            spec = JOINTS[joint]
            if not spec.lower_deg <= angle <= spec.upper_deg:
                ck.error(f["angle_deg"][1], f"{w}.angle_deg", f"{angle} degrees is outside "
                         f"{joint}'s range [{spec.lower_deg}, {spec.upper_deg}]")
                angle = None
        if joint is None or angle is None:
            return None
        args = {"joint": joint, "angle_deg": angle}
    elif kind == "unlock_joint":
        f = ck.mapping(body, w, ("joint",))
        if "joint" not in f:
            if isinstance(body, yaml.MappingNode):
                ck.error(body, f"{w}.joint", "required")
            return None
        joint = ck.choice(f["joint"][1], f"{w}.joint", MOVABLE_JOINTS)
        if joint is None:
            return None
        args = {"joint": joint}
    elif kind == "target_region":
        f = ck.mapping(body, w, ("center_cm", "radius_cm"))
        center = None
        if "center_cm" in f:
            c = f["center_cm"][1]
            if not isinstance(c, yaml.SequenceNode) or len(c.value) != 3:
                ck.error(c, f"{w}.center_cm", f"expected [x, y, z] in cm, got {_describe(c)}")
            else:
                center = [ck.number(v, f"{w}.center_cm[{i}]") for i, v in enumerate(c.value)]
                center = None if None in center else center
        elif isinstance(body, yaml.MappingNode):
            ck.error(body, f"{w}.center_cm", "required")
        radius = ck.number(f["radius_cm"][1], f"{w}.radius_cm", positive=True) if "radius_cm" in f \
            else None
        if "radius_cm" not in f and isinstance(body, yaml.MappingNode):
            ck.error(body, f"{w}.radius_cm", "required")
        if center is None or radius is None:
            return None
        args = {"center_cm": center, "radius_cm": radius}
    elif kind == "sensor_noise":
        f = ck.mapping(body, w, ("pixels",))
        if "pixels" not in f:
            if isinstance(body, yaml.MappingNode):
                ck.error(body, f"{w}.pixels", "required")
            return None
        px = ck.number(f["pixels"][1], f"{w}.pixels", minimum=0.0)
        if px is None:
            return None
        args = {"pixels": px}
    return None if at is None else Event(at, kind, args)


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ScenarioError([f"{path}:1: (file): no such scenario file"]) from None
    except (IsADirectoryError, UnicodeDecodeError, PermissionError) as exc:
        raise ScenarioError([f"{path}:1: (file): cannot be read as text ({exc.__class__.__name__})"]) from None
    return parse_scenario(text, source=str(path))
