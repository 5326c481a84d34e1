"""A reality profile: how a NICO differs from its URDF, as a real one does.

``reality: ideal`` is the simulated NICO as it always was: its URDF exactly, servos that settle
on their command, pinhole eyes with noise-free images. ``reality: nico`` is a physical NICO's
imperfections, every number in one data file with its source (``realities/nico.yaml``); a path
names a user's own file of the same shape, with the numbers measured on their robot (a field it
leaves out keeps ``nico``'s).

| part | what | when |
|---|---|---|
| ``robot`` | this robot's deviations: each joint's zero against its encoder, each joint's origin and axis, each eye's mount, focal length, principal point; the lens's distortion | drawn once from the run's seed (standard deviations), or given per joint |
| ``servos`` | encoder steps, backlash, the MX-64's P-only position control (the arm sags with its load), its friction, torque and speed, a move that ends when the servos report no speed | always |
| ``eyes`` | sensor noise, MJPG compression, drifting exposure, white balance and light, a first frame after a move from before it ended | always |

This module is cheap to import (no simulator): validating a scenario reads it.
:class:`~nico_life.body.nico_body.NicoBody` takes a :class:`Reality` and builds what it says.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np
import yaml

from nico_life.yaml_checks import Checker, describe, is_null, scalar

__all__ = ["IDEAL", "NICO_REALITY", "REALITIES", "EyeBehaviour", "Reality", "RealityError",
           "RobotDeviations", "RobotSpread", "ServoBehaviour", "check_reality", "deviations_for",
           "load_reality", "reality_named"]

IDEAL, NICO_REALITY = "ideal", "nico"
REALITIES = (IDEAL, NICO_REALITY)
_DATA = Path(__file__).with_name("realities")
# the joints whose zero and origin a unit's build moves (the wrist joints are fixed, but their
# origins are links of the arm's chain all the same)
DEVIATING_JOINTS = ("head_z", "head_y", "r_shoulder_z", "r_shoulder_y", "r_arm_x", "r_elbow_y",
                    "r_wrist_z", "r_wrist_x")
ENCODED_JOINTS = DEVIATING_JOINTS[:6]


class RealityError(ValueError):
    """A reality file or name that cannot be read; the message is ``file:line: field: why``."""


@dataclass(frozen=True)
class RobotSpread:
    """How far a unit's build departs from its drawing: standard deviations of the draw (or, for
    ``joint_zero_deg``, each joint's measured zero, degrees by joint). The numbers of every part
    are ``realities/nico.yaml``'s (a user's file overrides them), and nowhere else."""

    joint_zero_deg: float | dict
    link_mm: float
    axis_deg: float
    eye_mount_mm: float
    eye_mount_deg: float
    focal_share: float
    principal_point_px: float  # pixels of the 640 x 480 image
    distortion: tuple  # OpenCV's fisheye k1..k4


@dataclass(frozen=True)
class ServoBehaviour:
    """The MX-64 servos as a physical NICO has them (always on)."""

    encoder_step_deg: float
    backlash_deg: float
    stiffness_nm_per_rad: float
    damping_nm_s_per_rad: float
    friction_nm: float
    armature_kg_m2: float
    torque_limit_nm: float
    stopped_deg_s: float


@dataclass(frozen=True)
class EyeBehaviour:
    """The USB cameras as a physical NICO has them (always on)."""

    noise_dn: float
    jpeg_quality: int
    exposure_drift: float
    white_balance_drift: float
    light_drift: float
    drift_looks: float
    frame_age_s: float


@dataclass(frozen=True)
class Reality:
    """A reality: its name (``ideal``, ``nico`` or the file it was read from) and, unless ideal,
    what it holds. ``sources`` is the data file's note of where each number comes from."""

    name: str = IDEAL
    robot: RobotSpread | None = None
    servos: ServoBehaviour | None = None
    eyes: EyeBehaviour | None = None
    sources: dict = field(default_factory=dict)

    @property
    def ideal(self) -> bool:
        return self.robot is None

    def to_json(self) -> dict:
        """What a memory records of the reality it lived in."""
        if self.ideal:
            return {"name": self.name}
        return {"name": self.name, "robot": asdict(self.robot), "servos": asdict(self.servos),
                "eyes": asdict(self.eyes)}

    @classmethod
    def from_json(cls, state: dict | None) -> "Reality":
        s = dict(state or {"name": IDEAL})
        if "robot" not in s:
            return cls(name=str(s.get("name", IDEAL)))
        robot = dict(s["robot"])
        robot["distortion"] = tuple(robot["distortion"])
        return cls(name=str(s["name"]), robot=RobotSpread(**robot),
                   servos=ServoBehaviour(**s["servos"]), eyes=EyeBehaviour(**s["eyes"]))


@dataclass(frozen=True)
class RobotDeviations:
    """One unit's build, as drawn from its seed (or measured): what the URDF does not know.

    Attributes:
        joint_zero_deg: joint -> how much more its encoder reads than the joint's true angle.
        link_offset_mm: joint -> (3,) its origin's displacement in its parent's frame.
        axis_tilt_deg: joint -> (2,) its axis turned about two axes across it.
        eye_offset_mm: eye -> (3,) its optical centre's displacement in the head frame.
        eye_turn_deg: eye -> (yaw, pitch, roll) in the camera's frame.
        focal_share: eye -> its focal length over the nominal one.
        principal_point_px: eye -> (2,) its principal point's offset, pixels of 640 x 480.
        distortion: the lens's fisheye k1..k4.
    """

    joint_zero_deg: dict
    link_offset_mm: dict
    axis_tilt_deg: dict
    eye_offset_mm: dict
    eye_turn_deg: dict
    focal_share: dict
    principal_point_px: dict
    distortion: tuple

    def to_json(self) -> dict:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (tuple, list, np.ndarray)):
        return [float(v) for v in value]
    return float(value)


def deviations_for(reality: Reality, seed: int | None) -> RobotDeviations | None:
    """This robot's deviations under ``reality`` (None when ideal), drawn from ``seed``'s own
    stream ``reality:robot``: the same seed draws the same robot, another seed another.

    Args:
        reality: the profile.
        seed: the run's seed (None: a fresh robot each time).
    """
    if reality.ideal:
        return None
    from nico_life.streams import Streams

    rng = Streams(seed)("reality:robot") if seed is not None else np.random.default_rng()
    s = reality.robot
    zero_sd = s.joint_zero_deg
    eyes = ("right", "left")
    # every draw happens whether or not a spread is given, so one field's spread never moves
    # another's draw
    zeros = rng.normal(0.0, 1.0, len(ENCODED_JOINTS))
    links = rng.normal(0.0, 1.0, (len(DEVIATING_JOINTS), 3))
    axes = rng.normal(0.0, 1.0, (len(DEVIATING_JOINTS), 2))
    eye_pos = rng.normal(0.0, 1.0, (2, 3))
    eye_turn = rng.normal(0.0, 1.0, (2, 3))
    focal = rng.normal(0.0, 1.0, 2)
    principal = rng.normal(0.0, 1.0, (2, 2))
    if isinstance(zero_sd, dict):
        joint_zero = {j: float(zero_sd.get(j, 0.0)) for j in ENCODED_JOINTS}
    else:
        joint_zero = {j: float(zero_sd * z) for j, z in zip(ENCODED_JOINTS, zeros)}
    return RobotDeviations(
        joint_zero_deg=joint_zero,
        link_offset_mm={j: tuple(s.link_mm * v) for j, v in zip(DEVIATING_JOINTS, links)},
        axis_tilt_deg={j: tuple(s.axis_deg * v) for j, v in zip(DEVIATING_JOINTS, axes)},
        eye_offset_mm={e: tuple(s.eye_mount_mm * v) for e, v in zip(eyes, eye_pos)},
        eye_turn_deg={e: tuple(s.eye_mount_deg * v) for e, v in zip(eyes, eye_turn)},
        focal_share={e: float(1.0 + s.focal_share * v) for e, v in zip(eyes, focal)},
        principal_point_px={e: tuple(s.principal_point_px * v) for e, v in zip(eyes, principal)},
        distortion=tuple(float(k) for k in s.distortion))


# ------------------------------------------------------------------------------- reading files
_PARTS = {"robot": RobotSpread, "servos": ServoBehaviour, "eyes": EyeBehaviour}
_POSITIVE = {"encoder_step_deg", "stiffness_nm_per_rad", "torque_limit_nm", "armature_kg_m2",
             "stopped_deg_s", "drift_looks"}


def _read_part(ck: Checker, node, part: str, base):
    cls = _PARTS[part]
    names = tuple(f.name for f in fields(cls))
    found = ck.mapping(node, part, names)
    out = {}
    for key, (_, value) in found.items():
        where = f"{part}.{key}"
        if key == "distortion":
            items = value.value if isinstance(value, yaml.SequenceNode) else None
            nums = [ck.number(v, where) for v in items] if items is not None else None
            if items is None or len(items) != 4:
                ck.error(value, where, f"expected 4 numbers (k1..k4 of OpenCV's fisheye model), "
                         f"got {describe(value)}")
            elif None not in nums:
                out[key] = tuple(nums)
        elif key == "joint_zero_deg" and isinstance(value, yaml.MappingNode):
            zeros = {}
            for j, (_, v) in ck.mapping(value, where, ENCODED_JOINTS).items():
                z = ck.number(v, f"{where}.{j}")
                if z is not None:
                    zeros[j] = z
            out[key] = zeros
        elif key == "jpeg_quality":
            q = ck.integer(value, where, minimum=1)
            if q is not None and q > 100:
                ck.error(value, where, f"must be 1..100 (OpenCV's JPEG quality), got {q}")
            elif q is not None:
                out[key] = q
        else:
            v = ck.number(value, where, positive=key in _POSITIVE, minimum=0.0)
            if v is not None:
                out[key] = v
    if base is None:  # the profile itself: it gives every field
        for name in names:
            if name not in out and name not in found:
                ck.error(node, f"{part}.{name}", "required (the profile gives every field)")
        return cls(**out) if set(out) == set(names) else None
    return cls(**{**asdict(base), **out})


def _parse(text: str, source: str, *, base: Reality | None) -> Reality:
    ck = Checker(source)
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else 1
        raise RealityError(f"{source}:{line}: (file): not valid YAML: "
                           f"{getattr(exc, 'problem', exc)}") from None
    if root is None or is_null(root):
        raise RealityError(f"{source}:1: (file): empty; a reality file has robot:, servos: and "
                           "eyes: (nico-life's realities/nico.yaml shows each field)")
    found = ck.mapping(root, "", (*_PARTS, "sources"))
    parts = {p: None if base is None else getattr(base, p) for p in _PARTS}
    for part in _PARTS:
        if part in found:
            parts[part] = _read_part(ck, found[part][1], part, parts[part])
        elif base is None:
            ck.error(root, part, "required (the profile gives every part)")
    sources = {} if base is None else dict(base.sources)
    if "sources" in found:
        for key, (_, v) in ck.mapping(found["sources"][1], "sources",
                                      tuple(f"{p}.{f.name}" for p, c in _PARTS.items()
                                            for f in fields(c))).items():
            sources[key] = str(scalar(v))
    if ck.problems:
        raise RealityError(ck.problems[0])
    return Reality(source, parts["robot"], parts["servos"], parts["eyes"], sources)


_NICO: Reality | None = None


def _nico() -> Reality:
    global _NICO
    if _NICO is None:
        path = _DATA / "nico.yaml"
        _NICO = _parse(path.read_text(), str(path), base=None)
        _NICO = Reality(NICO_REALITY, _NICO.robot, _NICO.servos, _NICO.eyes, _NICO.sources)
    return _NICO


def load_reality(path: str | Path) -> Reality:
    """A user's reality file: ``nico``'s numbers where it leaves a field out.

    Raises:
        RealityError: it cannot be read, or a field is wrong (``file:line: field: why``).
    """
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise RealityError(f"{p}:1: reality: cannot read the file ({exc.strerror}); give "
                           f"{' or '.join(REALITIES)}, or the path of a reality file") from None
    return _parse(text, str(p), base=_nico())


def reality_named(name: str) -> Reality:
    """The reality ``name`` calls: ``ideal``, ``nico`` or a file's path (ending .yaml/.yml).

    Raises:
        RealityError: no such reality, or a bad file.
    """
    check_reality(name)
    if name == IDEAL:
        return Reality(IDEAL)
    if name == NICO_REALITY:
        return _nico()
    return load_reality(name)


def check_reality(name: str) -> str:
    """``name`` if it can name a reality (``ideal``, ``nico``, a .yaml path); a RealityError
    that says what can otherwise."""
    if name in REALITIES or str(name).endswith((".yaml", ".yml")):
        return name
    raise RealityError(f"unknown reality {name!r}; choose {', '.join(REALITIES)}, or the path of "
                       "a reality file (.yaml)")
